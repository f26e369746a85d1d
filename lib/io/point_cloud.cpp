#include "io/point_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace noctua::io {
namespace {

using Points = std::vector<cv::Point3f>;

void check_sizes(const std::string& path, const Points& xyz, const std::vector<float>& intensity) {
  if (!intensity.empty() && intensity.size() != xyz.size())
    throw_usage("", path, "", "",
                "intensity has " + std::to_string(intensity.size()) + " values for " +
                    std::to_string(xyz.size()) + " points (need one per point, or none)");
}

// Little-endian bytes whatever the host order.
void put_le(std::string& out, float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  const char b[4] = {static_cast<char>(u & 0xff), static_cast<char>((u >> 8) & 0xff),
                     static_cast<char>((u >> 16) & 0xff), static_cast<char>((u >> 24) & 0xff)};
  out.append(b, 4);
}

float get_le(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  const uint32_t u = static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 |
                     static_cast<uint32_t>(b[2]) << 16 | static_cast<uint32_t>(b[3]) << 24;
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}

void put_ascii(std::string& out, float v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  out.append(buf, static_cast<size_t>(n));
}

// Points one after another: x y z [intensity], binary or one line each.
std::string body(const Points& xyz, const std::vector<float>& intensity, CloudEncoding enc) {
  const bool with_i = !intensity.empty();
  std::string out;
  if (enc == CloudEncoding::kBinary) {
    out.reserve(xyz.size() * (with_i ? 16 : 12));
    for (size_t i = 0; i < xyz.size(); ++i) {
      put_le(out, xyz[i].x);
      put_le(out, xyz[i].y);
      put_le(out, xyz[i].z);
      if (with_i) put_le(out, intensity[i]);
    }
  } else {
    out.reserve(xyz.size() * (with_i ? 48 : 36));
    for (size_t i = 0; i < xyz.size(); ++i) {
      put_ascii(out, xyz[i].x);
      out += ' ';
      put_ascii(out, xyz[i].y);
      out += ' ';
      put_ascii(out, xyz[i].z);
      if (with_i) {
        out += ' ';
        put_ascii(out, intensity[i]);
      }
      out += '\n';
    }
  }
  return out;
}

// Header and body into a temporary sibling, then renamed into place; the temporary
// never survives a failure.
void write_atomic(const std::string& path, const std::string& header, const std::string& data) {
  make_parent_dirs(path);
  const std::string tmp = temp_sibling(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw_runtime("", path, std::string("cannot write point cloud: ") + std::strerror(errno));
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw_runtime("", path, "point cloud write failed (disk full?)");
    }
  }
  commit_temp(tmp, path);
}

// ---- reading ---------------------------------------------------------------

// Header lines from the start of a file; remembers where the data begins.
class HeaderReader {
 public:
  HeaderReader(const std::string& text, const std::string& path) : text_(text), path_(path) {}
  // Next line without its "\n" (and "\r"); throws at end of file.
  std::string line() {
    if (pos_ >= text_.size()) fail("header ends before its last line");
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string l = text_.substr(pos_, end - pos_);
    pos_ = std::min(end + 1, text_.size());
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  }
  size_t pos() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const { throw_runtime("", path_, why); }

 private:
  const std::string& text_;
  const std::string& path_;
  size_t pos_ = 0;
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> w;
  for (std::string t; s >> t;) w.push_back(t);
  return w;
}

size_t parse_count(const std::string& t, const HeaderReader& h, const std::string& what) {
  if (t.empty() || !std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); }))
    h.fail("bad " + what + " '" + t + "'");
  errno = 0;
  const unsigned long long v = std::strtoull(t.c_str(), nullptr, 10);
  if (errno == ERANGE) h.fail("bad " + what + " '" + t + "'");
  return static_cast<size_t>(v);
}

// n points of `fields` floats each (3 or 4) from the data section.
void read_data(const std::string& text, size_t start, size_t n, size_t fields, CloudEncoding enc,
               const HeaderReader& h, CloudFile& out) {
  out.xyz.resize(n);
  if (fields == 4) out.intensity.resize(n);
  auto store = [&](size_t i, size_t f, float v) {
    if (f == 0) out.xyz[i].x = v;
    else if (f == 1) out.xyz[i].y = v;
    else if (f == 2) out.xyz[i].z = v;
    else out.intensity[i] = v;
  };
  if (enc == CloudEncoding::kBinary) {
    const size_t need = n * fields * 4;
    if (text.size() - start < need) h.fail("truncated point data");
    if (text.size() - start > need) h.fail("unexpected bytes after the point data");
    const char* p = text.data() + start;
    for (size_t i = 0; i < n; ++i)
      for (size_t f = 0; f < fields; ++f, p += 4) store(i, f, get_le(p));
    return;
  }
  const char* p = text.c_str() + start;
  const char* end = text.c_str() + text.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t f = 0; f < fields; ++f) {
      char* next = nullptr;
      const float v = std::strtof(p, &next);
      if (next == p) h.fail("truncated or malformed point data at point " + std::to_string(i));
      store(i, f, v);
      p = next;
    }
  while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
  if (p != end) h.fail("unexpected text after the point data");
}

}  // namespace

const char* cloud_encoding_name(CloudEncoding e) {
  return e == CloudEncoding::kAscii ? "ascii" : "binary";
}

CloudEncoding cloud_encoding_from_name(const std::string& name) {
  if (name == "ascii") return CloudEncoding::kAscii;
  if (name == "binary") return CloudEncoding::kBinary;
  throw_usage("", "", "encoding", name, "must be ascii or binary");
}

void write_ply(const std::string& path, const Points& xyz, const std::vector<float>& intensity,
               CloudEncoding encoding) {
  check_sizes(path, xyz, intensity);
  std::string h = "ply\nformat ";
  h += encoding == CloudEncoding::kBinary ? "binary_little_endian" : "ascii";
  h += " 1.0\n";
  h += "comment noctua camera frame: x right, y down, z forward; metres\n";
  h += "element vertex " + std::to_string(xyz.size()) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (!intensity.empty()) h += "property float intensity\n";
  h += "end_header\n";
  write_atomic(path, h, body(xyz, intensity, encoding));
}

void write_pcd(const std::string& path, const Points& xyz, const std::vector<float>& intensity,
               CloudEncoding encoding) {
  check_sizes(path, xyz, intensity);
  const bool with_i = !intensity.empty();
  const std::string n = std::to_string(xyz.size());
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  h += with_i ? "FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
              : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  h += "WIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\n";
  h += std::string("DATA ") + cloud_encoding_name(encoding) + "\n";
  write_atomic(path, h, body(xyz, intensity, encoding));
}

void write_point_cloud(const std::string& path, const Points& xyz, const std::vector<float>& intensity,
                       CloudEncoding encoding) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".ply") return write_ply(path, xyz, intensity, encoding);
  if (ext == ".pcd") return write_pcd(path, xyz, intensity, encoding);
  throw_usage("", path, "", "", "point cloud files end in .ply or .pcd");
}

CloudFile read_ply(const std::string& path) {
  const std::string text = read_text_file(path);
  HeaderReader h(text, path);
  if (h.line() != "ply") h.fail("not a PLY file");
  CloudFile out;
  bool have_format = false, have_vertex = false;
  size_t n = 0;
  std::vector<std::string> props;
  for (;;) {
    const std::string l = h.line();
    const auto w = words(l);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format" && w.size() == 3 && w[2] == "1.0") {
      if (w[1] == "ascii") out.encoding = CloudEncoding::kAscii;
      else if (w[1] == "binary_little_endian") out.encoding = CloudEncoding::kBinary;
      else h.fail("unsupported PLY format '" + w[1] + "'");
      have_format = true;
    } else if (w[0] == "element" && w.size() == 3) {
      if (w[1] != "vertex" || have_vertex) h.fail("unsupported PLY element '" + w[1] + "' (vertex only)");
      n = parse_count(w[2], h, "vertex count");
      have_vertex = true;
    } else if (w[0] == "property" && w.size() == 3 && have_vertex) {
      if (w[1] != "float" && w[1] != "float32") h.fail("unsupported PLY property type '" + w[1] + "'");
      props.push_back(w[2]);
    } else {
      h.fail("unsupported PLY header line '" + l + "'");
    }
  }
  if (!have_format || !have_vertex) h.fail("PLY header lacks format or element vertex");
  const std::vector<std::string> xyz{"x", "y", "z"}, xyzi{"x", "y", "z", "intensity"};
  if (props != xyz && props != xyzi) h.fail("PLY vertex properties must be float x y z [intensity]");
  read_data(text, h.pos(), n, props.size(), out.encoding, h, out);
  return out;
}

CloudFile read_pcd(const std::string& path) {
  const std::string text = read_text_file(path);
  HeaderReader h(text, path);
  CloudFile out;
  std::vector<std::string> fields;
  size_t width = 0, height = 0, points = 0;
  size_t sizes = 0, types = 0, counts = 0;
  bool have_points = false;
  for (;;) {
    const std::string l = h.line();
    const auto w = words(l);
    if (w.empty() || w[0][0] == '#') continue;
    auto rest = [&w] { return std::vector<std::string>(w.begin() + 1, w.end()); };
    if (w[0] == "VERSION") {
      if (w.size() != 2 || (w[1] != "0.7" && w[1] != ".7")) h.fail("unsupported PCD version");
    } else if (w[0] == "FIELDS") {
      fields = rest();
    } else if (w[0] == "SIZE") {
      for (const auto& s : rest()) if (s != "4") h.fail("unsupported PCD field size '" + s + "'");
      sizes = w.size() - 1;
    } else if (w[0] == "TYPE") {
      for (const auto& s : rest()) if (s != "F") h.fail("unsupported PCD field type '" + s + "'");
      types = w.size() - 1;
    } else if (w[0] == "COUNT") {
      for (const auto& s : rest()) if (s != "1") h.fail("unsupported PCD field count '" + s + "'");
      counts = w.size() - 1;
    } else if (w[0] == "WIDTH" && w.size() == 2) {
      width = parse_count(w[1], h, "WIDTH");
    } else if (w[0] == "HEIGHT" && w.size() == 2) {
      height = parse_count(w[1], h, "HEIGHT");
    } else if (w[0] == "VIEWPOINT") {
      // Ignored: Noctua clouds are in the camera frame.
    } else if (w[0] == "POINTS" && w.size() == 2) {
      points = parse_count(w[1], h, "POINTS");
      have_points = true;
    } else if (w[0] == "DATA" && w.size() == 2) {
      if (w[1] == "ascii") out.encoding = CloudEncoding::kAscii;
      else if (w[1] == "binary") out.encoding = CloudEncoding::kBinary;
      else h.fail("unsupported PCD DATA '" + w[1] + "' (ascii or binary)");
      break;
    } else {
      h.fail("unsupported PCD header line '" + l + "'");
    }
  }
  const std::vector<std::string> xyz{"x", "y", "z"}, xyzi{"x", "y", "z", "intensity"};
  if (fields != xyz && fields != xyzi) h.fail("PCD FIELDS must be x y z [intensity]");
  if (sizes != fields.size() || types != fields.size() || counts != fields.size())
    h.fail("PCD SIZE, TYPE and COUNT need one entry per field");
  if (!have_points || points != width * height)
    h.fail("PCD POINTS must equal WIDTH x HEIGHT");
  read_data(text, h.pos(), points, fields.size(), out.encoding, h, out);
  return out;
}

}  // namespace noctua::io
