#pragma once
// Checks every input path passes before it is opened. Noctua runs unattended, so
// an input that is not a regular file (a FIFO blocks a read forever, /dev/zero
// never ends) or a name it cannot carry through its JSON outputs must be one clean
// error up front, not a hang, a memory blow-up or a half-written frame.
#include <cstdint>
#include <string>

namespace noctua::io {

// Size in bytes of the regular file `path` (symlinks followed), by stat(2) before
// any open. Missing or unreadable: runtime Error "<path>: cannot open: <why>".
// A directory, FIFO, socket or device: usage Error "<path>: not a regular file (a FIFO)".
uint64_t check_input_file(const std::string& path);

// Noctua's sidecars, manifests and logs are JSON, which holds UTF-8 only; a path or
// frame id that is not valid UTF-8 is refused (usage Error naming `source` and the
// name with its bad bytes shown as \xHH, core/error.hpp escape_bytes) rather than
// supported half-way. Option values are checked the same way by OptionSet.
void check_utf8_name(const std::string& name, const std::string& source, const std::string& key);

}  // namespace noctua::io
