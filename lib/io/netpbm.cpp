#include "io/netpbm.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/error.hpp"
#include "io/file_extension.hpp"
#include "io/image_io.hpp"
#include "io/input_file.hpp"

namespace noctua::io {
namespace {

// Next whitespace-separated header token, skipping '#' comments.
std::string token(std::istream& in, const std::string& path) {
  std::string t;
  int c;
  while ((c = in.get()) != EOF) {
    if (c == '#') {
      while ((c = in.get()) != EOF && c != '\n') {
      }
      continue;
    }
    if (std::isspace(c)) {
      if (!t.empty()) break;
      continue;
    }
    t.push_back(static_cast<char>(c));
    if (t.size() > 32) throw_runtime("", path, "cannot read image: bad netpbm header value '" + t + "...'");
  }
  if (t.empty()) throw_runtime("", path, "cannot read image: truncated netpbm header");
  return t;
}

double number(std::istream& in, const std::string& path) {
  std::string t = token(in, path);
  try {
    size_t pos = 0;
    double v = std::stod(t, &pos);
    if (pos == t.size()) return v;
  } catch (const std::exception&) {
  }
  throw_runtime("", path, "cannot read image: bad netpbm header value '" + t + "'");
}

std::string json_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

bool little_endian_host() {
  uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

}  // namespace

bool is_netpbm_path(const std::string& path) {
  std::string e = lower_ext(path);
  return e == ".pgm" || e == ".ppm" || e == ".pnm" || e == ".pfm";
}

namespace {

struct Header {
  int cols = 0, rows = 0, channels = 1;
  bool pfm = false, wide = false, file_le = false;
};

// Parses the header and checks it against the file before anything is allocated:
// a 21-byte file that claims 1e6 x 1e6 pixels is "truncated", not 2 TB to fill.
Header read_header(std::ifstream& in, const std::string& path) {
  const uint64_t file_size = check_input_file(path);
  in.open(path, std::ios::binary);
  if (!in) throw_runtime("", path, std::string("cannot read image: ") + std::strerror(errno));
  std::string magic = token(in, path);
  Header h;
  h.pfm = magic == "Pf" || magic == "PF";
  if (!h.pfm && magic != "P5" && magic != "P6")
    throw_runtime("", path, "cannot read image: unsupported netpbm type '" + magic + "' (need P5, P6, Pf or PF)");
  h.channels = (magic == "P6" || magic == "PF") ? 3 : 1;
  double w = number(in, path), ht = number(in, path), third = number(in, path);
  if (w < 1 || ht < 1 || w > 1e6 || ht > 1e6 || w != std::floor(w) || ht != std::floor(ht))
    throw_runtime("", path, "cannot read image: bad netpbm size");
  h.cols = static_cast<int>(w), h.rows = static_cast<int>(ht);
  if (h.pfm) {
    // The scale's sign is the byte order; 0 or NaN has none, and guessing
    // big-endian turns 1.5 into about 0.
    if (!(third != 0) || !std::isfinite(third))
      throw_runtime("", path, "cannot read image: PFM scale " + json_number(third) +
                                  " gives no byte order (need a finite non-zero number)");
    h.file_le = third < 0;
  } else {
    if (third < 1 || third > 65535 || third != std::floor(third))
      throw_runtime("", path, "cannot read image: bad netpbm maxval");
    h.wide = third > 255;
  }
  const uint64_t sample = h.pfm ? 4 : h.wide ? 2 : 1;
  const uint64_t need = uint64_t(h.cols) * uint64_t(h.rows) * uint64_t(h.channels) * sample;
  const auto at = in.tellg();
  const uint64_t have = at < 0 ? 0 : file_size - std::min<uint64_t>(file_size, static_cast<uint64_t>(at));
  if (have < need)
    throw_runtime("", path, "cannot read image: truncated netpbm data (the header's " + std::to_string(h.cols) + "x" +
                                std::to_string(h.rows) + " needs " + std::to_string(need) + " bytes, the file has " +
                                std::to_string(have) + ")");
  check_pixel_budget(h.cols, h.rows, h.channels, static_cast<int>(sample), path);
  return h;
}

}  // namespace

NetpbmInfo probe_netpbm(const std::string& path) {
  std::ifstream in;
  Header h = read_header(in, path);
  return {h.cols, h.rows, h.channels, h.pfm ? CV_32F : h.wide ? CV_16U : CV_8U};
}

cv::Mat read_netpbm(const std::string& path) {
  std::ifstream in;
  const Header h = read_header(in, path);
  const int cols = h.cols, rows = h.rows, channels = h.channels;
  cv::Mat img;
  if (h.pfm) {
    img.create(rows, cols, CV_32FC(channels));
    for (int y = rows - 1; y >= 0; --y) {  // PFM stores the bottom row first
      in.read(reinterpret_cast<char*>(img.ptr(y)), static_cast<std::streamsize>(cols * channels * 4));
      if (h.file_le != little_endian_host()) {
        uint8_t* p = img.ptr(y);
        for (int i = 0; i < cols * channels; ++i) std::reverse(p + 4 * i, p + 4 * i + 4);
      }
    }
  } else {
    const bool wide = h.wide;
    img.create(rows, cols, CV_MAKETYPE(wide ? CV_16U : CV_8U, channels));
    for (int y = 0; y < rows; ++y) {
      in.read(reinterpret_cast<char*>(img.ptr(y)), static_cast<std::streamsize>(cols * channels * (wide ? 2 : 1)));
      if (wide && little_endian_host()) {  // netpbm samples are big-endian
        uint8_t* p = img.ptr(y);
        for (int i = 0; i < cols * channels; ++i) std::swap(p[2 * i], p[2 * i + 1]);
      }
    }
  }
  if (!in) throw_runtime("", path, "cannot read image: truncated netpbm data");
  return img;
}

void write_netpbm(const std::string& tmp, const std::string& path, const cv::Mat& image) {
  const int ch = image.channels();
  if (ch != 1 && ch != 3) throw_runtime("", path, "netpbm needs 1 or 3 channels");
  const bool pfm = lower_ext(path) == ".pfm";
  if (pfm != (image.depth() == CV_32F))
    throw_runtime("", path, pfm ? "PFM holds float images" : "PGM/PPM hold 8- or 16-bit images");
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw_runtime("", path, std::string("cannot write image: ") + std::strerror(errno));
  if (pfm) {
    out << (ch == 3 ? "PF" : "Pf") << "\n" << image.cols << " " << image.rows << "\n"
        << (little_endian_host() ? "-1.0" : "1.0") << "\n";
    for (int y = image.rows - 1; y >= 0; --y)
      out.write(reinterpret_cast<const char*>(image.ptr(y)), static_cast<std::streamsize>(image.cols * ch * 4));
  } else {
    const bool wide = image.depth() == CV_16U;
    if (!wide && image.depth() != CV_8U) throw_runtime("", path, "PGM/PPM hold 8- or 16-bit images");
    out << (ch == 3 ? "P6" : "P5") << "\n" << image.cols << " " << image.rows << "\n" << (wide ? 65535 : 255) << "\n";
    std::vector<uint8_t> row(static_cast<size_t>(image.cols) * ch * (wide ? 2 : 1));
    for (int y = 0; y < image.rows; ++y) {
      std::memcpy(row.data(), image.ptr(y), row.size());
      if (wide && little_endian_host())
        for (size_t i = 0; i + 1 < row.size(); i += 2) std::swap(row[i], row[i + 1]);
      out.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size()));
    }
  }
  out.flush();
  if (!out) throw_runtime("", path, "cannot write image: write failed (disk full?)");
}

}  // namespace noctua::io
