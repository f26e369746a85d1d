#pragma once
// Atomic output: every file is written to a temporary sibling and renamed into
// place, so a killed run leaves either the old file, the complete new one, or a
// stray ".noctua-tmp-*" file that the next run ignores — never a truncated output.
#include <cstddef>
#include <string>

#include "core/error.hpp"

namespace noctua::io {

// A write failed because the file system is full (ENOSPC, or EDQUOT: a quota is
// as full as a disk for the writer). A runtime Error whose message says "disk
// full"; a distinct type so that a recorder can stop cleanly instead of failing.
class DiskFull : public Error {
 public:
  explicit DiskFull(const std::string& message) : Error(ExitCode::kRuntime, message) {}
};

// Throws DiskFull for ENOSPC/EDQUOT, otherwise a runtime Error:
// "<path>: <what>: <strerror>" ("<path>: <what>: disk full (...)").
[[noreturn]] void throw_errno(const std::string& path, const std::string& what, int err);

// A temporary path in the same directory as `path` (rename is atomic only within one
// file system) that keeps the extension, because image writers pick the format by it.
std::string temp_sibling(const std::string& path);

// Renames tmp onto path; on failure removes tmp and throws a runtime Error.
void commit_temp(const std::string& tmp, const std::string& path);

// Writes `size` bytes atomically with write(2) (so the failing errno is known:
// ENOSPC throws DiskFull); creates parent directories. On failure no file is
// left under either name.
void write_bytes_atomic(const std::string& path, const void* data, size_t size);

// Writes text atomically (write_bytes_atomic); creates parent directories.
void write_text_atomic(const std::string& path, const std::string& text);

// Creates the parent directories of path (no-op when they exist).
void make_parent_dirs(const std::string& path);

// Whole file as a string; throws a runtime Error naming the file (a usage Error
// when it is not a regular file: check_input_file).
std::string read_text_file(const std::string& path);

bool file_exists(const std::string& path);

// Removes ".noctua-tmp-<pid>-*" files in `dir` left by processes that no longer run
// (a killed run); files of live processes are kept. Returns how many were removed.
int remove_stale_temps(const std::string& dir);

}  // namespace noctua::io
