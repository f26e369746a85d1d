#pragma once
// Shared by the libFuzzer targets: most of Noctua's loaders take a path, so a
// target writes the input to a per-process temp file and calls the real loader,
// file-size checks and all. The file lives in $TMPDIR (scripts/fuzz.sh points it
// at a scratch directory in /dev/shm), else /dev/shm, else /tmp, and is removed
// at exit.
//
// Expected failures are noctua::Error (every loader documents it); a target
// catches those and nothing else, so any other exception reaches libFuzzer as
// an abort: a finding, like a crash, a sanitizer report or a leak.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "core/error.hpp"

namespace noctua::fuzz {

// Writes `data` to this process's temp file `<dir>/noctua-fuzz-<pid>-<slot><ext>`
// (truncating it) and returns its path. `slot` tells apart the files of a target
// that needs several at once (left and right camera_info, a file and its sidecar).
std::string write_input(std::string_view data, const std::string& ext, int slot = 0);

// Splits an input at the first "\n%%\n" (two files in one input, e.g. an OpenCV
// intrinsics.yml and extrinsics.yml); `second` is empty and `has_second` false
// without one.
struct SplitInput {
  std::string_view first, second;
  bool has_second = false;
};
SplitInput split_input(std::string_view data);

// Runs each call in turn; a noctua::Error (the documented failure) ends that call
// only, anything else escapes to libFuzzer.
template <class... Calls>
void each_may_fail(Calls&&... calls) {
  auto one = [](auto&& call) {
    try {
      call();
    } catch (const Error&) {
    }
  };
  (one(calls), ...);
}

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace noctua::fuzz
