#pragma once
#include <string>

namespace noctua {
// Lower-case hex sha256 of bytes (OpenSSL libcrypto).
std::string sha256_hex(const std::string& bytes);
// sha256 of a file's content; throws a runtime Error naming the file if unreadable.
std::string sha256_file(const std::string& path);
}  // namespace noctua
