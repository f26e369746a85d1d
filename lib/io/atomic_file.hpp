#pragma once
// Atomic output: every file is written to a temporary sibling and renamed into
// place, so a killed run leaves either the old file, the complete new one, or a
// stray ".noctua-tmp-*" file that the next run ignores — never a truncated output.
// Every writer of lib/io (bytes, text, JSON, images, point clouds) commits through
// commit_temp, the one commit point.
//
// Fault injection (tests only): with NOCTUA_FAULT_AFTER_WRITES=N in the environment,
// the process writes one line "fault injection: killed after atomic write N: <path>"
// to stderr and kills itself with SIGKILL right after the N-th successful commit
// (counted over the whole process, from 1), so that a test can stop a run at every
// write point. Unset, empty or 0: no fault. Any other value that is not a positive
// integer is ignored too, so a typo never kills a production run.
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

// Every temporary file's name begins with this; a frame id may not (io::check_frame_id).
inline constexpr const char* kTempPrefix = ".noctua-tmp-";
// True when a file name (no directory) begins with kTempPrefix.
bool is_temp_name(const std::string& filename);

// A temporary path in the same directory as `path` (rename is atomic only within one
// file system) that keeps the extension, because image writers pick the format by it.
// Its name is ".noctua-tmp-<writer>-<pid>-<n>-<name>": <writer> is 12 hex digits of
// a hash of this host's name, boot id and PID namespace, so that remove_stale_temps
// can tell a dead writer's file from a live one of another host, boot or container.
// The name stays within NAME_MAX (255 bytes) for any legal output name: when the
// whole name would not fit, <name> is replaced by a hash of it plus its extension.
std::string temp_sibling(const std::string& path);

// Renames tmp onto path (the commit point of every atomic write); on failure removes
// tmp and throws a runtime Error. Refuses (usage Error, tmp removed) when path is a
// file protect_input() registered. Honours NOCTUA_FAULT_AFTER_WRITES (see above).
void commit_temp(const std::string& tmp, const std::string& path);

// Registers a file this process reads (by device and inode, so any path or link to
// it counts): commit_temp never replaces it. The last line of defence under the
// tools' up-front input/output check. Thread-safe; missing files are ignored.
void protect_input(const std::string& path);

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

// Removes the temporary files in `dir` (not recursive) that are provably dead: named
// by temp_sibling of this host, boot and PID namespace, with a pid that no longer
// runs (a killed run). Kept: files of another host, boot or container (their pid
// means nothing here), of a live pid, and names of any other form (an older
// version's), since none of those can be proven dead. Returns how many were removed.
int remove_stale_temps(const std::string& dir);

// The 12 hex digits that identify this host, boot and PID namespace in temp names.
const std::string& temp_writer_id();

}  // namespace noctua::io
