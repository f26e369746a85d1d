#include "io/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace noctua::io {
namespace {

const char* kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  return "a special file";
}

}  // namespace

uint64_t check_input_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw_runtime("", path, std::string("cannot open: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw Error(ExitCode::kUsage, format_message("", path, "", "", std::string("not a regular file (") +
                                                                       kind(st.st_mode) + ")"));
  return static_cast<uint64_t>(st.st_size);
}

void check_utf8_name(const std::string& name, const std::string& source, const std::string& key) {
  if (!is_utf8(name))
    throw_usage("", source, key, escape_bytes(name),
                "not valid UTF-8: Noctua's JSON sidecars and logs cannot hold this name; rename it");
}

}  // namespace noctua::io
