#include "io/png_check.hpp"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error.hpp"

namespace noctua::io {

void check_png_structure(const std::string& path) {
  static const unsigned char kSignature[8] = {137, 'P', 'N', 'G', 13, 10, 26, 10};
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the decoder reports unreadable files
  std::vector<unsigned char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < 8 || std::memcmp(buf.data(), kSignature, 8) != 0) return;
  size_t pos = 8;
  auto be32 = [&](size_t at) {
    return (uint32_t(buf[at]) << 24) | (uint32_t(buf[at + 1]) << 16) | (uint32_t(buf[at + 2]) << 8) | buf[at + 3];
  };
  while (true) {
    if (pos + 8 > buf.size())
      throw_runtime("", path, "corrupt PNG: truncated after " + std::to_string(pos) + " bytes (no IEND chunk)");
    uint32_t len = be32(pos);
    std::string type(reinterpret_cast<const char*>(&buf[pos + 4]), 4);
    if (len > buf.size() || pos + 12 + size_t(len) > buf.size())
      throw_runtime("", path, "corrupt PNG: truncated inside chunk " + type + " at byte " + std::to_string(pos));
    uint32_t crc = static_cast<uint32_t>(crc32(0L, &buf[pos + 4], len + 4));
    if (crc != be32(pos + 8 + len))
      throw_runtime("", path, "corrupt PNG: CRC mismatch in chunk " + type + " at byte " + std::to_string(pos));
    pos += 12 + size_t(len);
    if (type == "IEND") return;
  }
}

bool png_ends_with_iend(const std::string& path) {
  // Length 0, type "IEND", and the CRC of "IEND".
  static const unsigned char kIend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  if (size < 8 + 12) return false;
  unsigned char tail[12];
  in.seekg(size - 12);
  if (!in.read(reinterpret_cast<char*>(tail), 12)) return false;
  return std::memcmp(tail, kIend, 12) == 0;
}

}  // namespace noctua::io
