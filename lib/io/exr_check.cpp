#include "io/exr_check.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error.hpp"
#include "io/image_io.hpp"

namespace noctua::io {
namespace {

constexpr uint32_t kMagic = 20000630;        // 76 2f 31 01, little-endian
constexpr uint32_t kMultipartFlag = 1u << 12;
constexpr size_t kMaxName = 256;              // with the long-names flag; 32 without
constexpr int kMaxAttributes = 4096;          // a real header has a few dozen

uint32_t le32(const unsigned char* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

class HeaderReader {
 public:
  HeaderReader(const std::string& path, std::ifstream& in, uint64_t size) : path_(path), in_(in), size_(size) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw_runtime("", path_, "corrupt EXR: " + what + " at byte " + std::to_string(pos_));
  }
  // A NUL-terminated string; "" is the end of a header.
  std::string text() {
    std::string s;
    for (char c; in_.get(c);) {
      ++pos_;
      if (c == '\0') return s;
      if (s.size() >= kMaxName) fail("name longer than " + std::to_string(kMaxName) + " bytes");
      s.push_back(c);
    }
    fail("header ends inside a name");
  }
  std::vector<unsigned char> bytes(uint64_t n) {
    if (n > size_ - pos_) fail("attribute of " + std::to_string(n) + " bytes runs past the end of the file");
    std::vector<unsigned char> b(n);
    if (n && !in_.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(n))) fail("short read");
    pos_ += n;
    return b;
  }
  void skip(uint64_t n) {
    if (n > size_ - pos_) fail("attribute of " + std::to_string(n) + " bytes runs past the end of the file");
    in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
    pos_ += n;
  }
  // A chlist: entries of a name and 16 bytes, up to an empty name. Returns the count.
  int channel_list() {
    int count = 0;
    for (std::string c = text(); !c.empty(); c = text()) {
      skip(16);
      if (++count > kMaxAttributes) fail("more than " + std::to_string(kMaxAttributes) + " channels");
    }
    return count;
  }
  // A stringvector of `size` bytes: strings each with a 4-byte length before it.
  void string_vector(uint64_t size) {
    const uint64_t end = pos_ + size;
    if (size > size_ - pos_) fail("attribute of " + std::to_string(size) + " bytes runs past the end of the file");
    while (pos_ < end) {
      const int32_t len = static_cast<int32_t>(le32(bytes(4).data()));
      if (len < 0) fail("string of negative length");
      skip(static_cast<uint64_t>(len));
    }
  }

 private:
  const std::string& path_;
  std::ifstream& in_;
  uint64_t size_, pos_ = 8;  // after magic and version
};

// Bytes OpenEXR reads for an attribute type of fixed layout; 0 for the others.
uint64_t fixed_size(const std::string& type) {
  static const std::pair<const char*, uint64_t> kSizes[] = {
      {"box2f", 16},  {"chromaticities", 32}, {"compression", 1}, {"deepImageState", 1}, {"double", 8},
      {"envmap", 1},  {"float", 4},           {"int", 4},         {"keycode", 28},       {"lineOrder", 1},
      {"m33d", 72},   {"m33f", 36},           {"m44d", 128},      {"m44f", 64},          {"rational", 8},
      {"tiledesc", 9}, {"timecode", 8},       {"v2d", 16},        {"v2f", 8},            {"v2i", 8},
      {"v3d", 24},    {"v3f", 12},            {"v3i", 12}};
  for (const auto& [name, bytes] : kSizes)
    if (type == name) return bytes;
  return 0;
}

}  // namespace

void check_exr_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return;  // the decoder reports unreadable files
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char head[8];
  if (size < 8 || !in.read(reinterpret_cast<char*>(head), 8) || le32(head) != kMagic) return;
  const bool multipart = le32(head + 4) & kMultipartFlag;
  HeaderReader r(path, in, size);
  int attributes = 0;
  // A single-part file has one header; a multi-part file a list ended by an empty one.
  for (bool first = true;; first = false) {
    int64_t width = 0, height = 0;
    int channels = 0;
    std::string name = r.text();
    if (name.empty() && (!multipart || !first)) break;  // no attributes: the end of the header list
    for (; !name.empty(); name = r.text()) {
      if (++attributes > kMaxAttributes) r.fail("more than " + std::to_string(kMaxAttributes) + " attributes");
      const std::string type = r.text();
      const int32_t n = static_cast<int32_t>(le32(r.bytes(4).data()));
      if (n < 0) r.fail("attribute " + name + " of negative size");
      if (type == "box2i") {
        // OpenEXR reads a known type by its own layout, whatever the size field
        // says: the walk has to, or it loses step with the library.
        const auto b = r.bytes(16);
        if (name == "dataWindow") {
          const int64_t x0 = int32_t(le32(&b[0])), y0 = int32_t(le32(&b[4]));
          const int64_t x1 = int32_t(le32(&b[8])), y1 = int32_t(le32(&b[12]));
          width = x1 - x0 + 1, height = y1 - y0 + 1;
          if (width <= 0 || height <= 0) r.fail("empty data window");
        }
      } else if (type == "chlist") {
        channels = r.channel_list();
      } else if (type == "preview") {
        const auto wh = r.bytes(8);
        const uint64_t pixels = uint64_t(le32(&wh[0])) * le32(&wh[4]);  // RGBA8 each; < 2^64
        if (pixels > size / 4) r.fail("preview of " + std::to_string(pixels) + " pixels runs past the end of the file");
        r.skip(pixels * 4);
      } else if (type == "stringvector") {
        r.string_vector(static_cast<uint64_t>(n));
      } else if (auto fixed = fixed_size(type)) {
        r.skip(fixed);
      } else {
        r.skip(static_cast<uint64_t>(n));  // string, floatvector, idmanifest, opaque: as declared
      }
    }
    if (width > 0 && height > 0) {
      // The budget in 64-bit: a window of 2^31 x 2^31 must not wrap.
      if (width > INT32_MAX || height > INT32_MAX) r.fail("data window of " + std::to_string(width) + "x" +
                                                          std::to_string(height));
      // More than 64 channels is refused later anyway; the clamp keeps the product in 64 bits.
      check_pixel_budget(static_cast<int>(width), static_cast<int>(height), std::clamp(channels, 1, 64), 4, path);
    }
    if (!multipart) break;
  }
}

}  // namespace noctua::io
