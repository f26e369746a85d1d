#include "fuzz_input.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>

namespace noctua::fuzz {
namespace {

std::string temp_dir() {
  if (const char* t = std::getenv("TMPDIR"); t && *t) return t;
  if (access("/dev/shm", W_OK) == 0) return "/dev/shm";
  return "/tmp";
}

// Every path handed out, removed at exit (a crash leaves them to the scratch
// directory that scripts/fuzz.sh removes).
std::set<std::string>& written() {
  static auto* paths = new std::set<std::string>;  // outlives static destructors
  return *paths;
}

void remove_written() {
  for (const auto& path : written()) std::remove(path.c_str());
}

}  // namespace

std::string write_input(std::string_view data, const std::string& ext, int slot) {
  static const std::string prefix =
      temp_dir() + "/noctua-fuzz-" + std::to_string(getpid()) + "-";
  const std::string path = prefix + std::to_string(slot) + ext;
  if (written().empty()) std::atexit(remove_written);
  written().insert(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  out.close();
  // Not a finding of the code under test: stop loudly rather than fuzz nothing.
  if (!out) throw std::runtime_error("fuzz: cannot write " + path);
  return path;
}

SplitInput split_input(std::string_view data) {
  static constexpr std::string_view kSeparator = "\n%%\n";
  const size_t at = data.find(kSeparator);
  if (at == std::string_view::npos) return {data, {}, false};
  return {data.substr(0, at), data.substr(at + kSeparator.size()), true};
}

}  // namespace noctua::fuzz
