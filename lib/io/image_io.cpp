#include "io/image_io.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "io/file_extension.hpp"
#include "io/atomic_file.hpp"
#include "io/exr_check.hpp"
#include "io/input_file.hpp"
#include "io/netpbm.hpp"
#include "io/png_check.hpp"

namespace noctua::io {
namespace {

int depth_for(OIIO::TypeDesc t) {
  if (t == OIIO::TypeDesc::UINT8) return CV_8U;
  if (t == OIIO::TypeDesc::UINT16) return CV_16U;
  return CV_32F;  // half, float, double, and the rare signed/32-bit integer files
}

OIIO::TypeDesc type_for(int depth) {
  switch (depth) {
    case CV_8U: return OIIO::TypeDesc::UINT8;
    case CV_16U: return OIIO::TypeDesc::UINT16;
    case CV_32F: return OIIO::TypeDesc::FLOAT;
  }
  return OIIO::TypeDesc::UNKNOWN;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Missing: "no such file"; a FIFO, device or symlink loop: check_input_file's error.
void check_image_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::symlink_status(path, ec).type() == std::filesystem::file_type::not_found)
    throw_runtime("", path, "cannot read image: no such file");
  check_input_file(path);
}

int bytes_per_sample(int depth) { return depth == CV_8U ? 1 : depth == CV_16U ? 2 : 4; }

// The header is read and the pixel budget checked before any pixel is decoded.
std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path) {
  check_image_file(path);
  check_png_structure(path);
  check_exr_header(path);
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw_runtime("", path, "cannot read image: " + one_line(OIIO::geterror()));
  const OIIO::ImageSpec& s = in->spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.nchannels > 4)
    throw_runtime("", path, "cannot read image: unsupported size or channel count");
  check_pixel_budget(s.width, s.height, s.nchannels, bytes_per_sample(depth_for(s.format)), path);
  return in;
}

}  // namespace

uint64_t image_limit_bytes() {
  const char* env = std::getenv("NOCTUA_IMAGE_LIMIT_MB");
  if (!env || !*env) return kDefaultImageLimitMB << 20;
  char* end = nullptr;
  errno = 0;
  const unsigned long long mb = std::strtoull(env, &end, 10);
  if (*end != '\0' || errno != 0 || mb < 1 || mb > (uint64_t{1} << 24) || env[0] == '-')
    throw_usage("", "", "NOCTUA_IMAGE_LIMIT_MB", env, "expected a whole number of MB in [1, 16777216]");
  return static_cast<uint64_t>(mb) << 20;
}

void check_pixel_budget(int width, int height, int channels, int bytes_per_sample, const std::string& path) {
  const uint64_t bytes = uint64_t(width) * uint64_t(height) * uint64_t(channels) * uint64_t(bytes_per_sample);
  const uint64_t limit = image_limit_bytes();
  if (bytes > limit)
    throw_runtime("", path, "cannot read image: " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                                std::to_string(channels) + " decodes to " + std::to_string(bytes >> 20) +
                                " MB, over the " + std::to_string(limit >> 20) + " MB limit (NOCTUA_IMAGE_LIMIT_MB)");
}

ImageInfo probe_image(const std::string& path) {
  if (is_netpbm_path(path)) {
    NetpbmInfo n = probe_netpbm(path);
    return {n.width, n.height, n.channels, n.depth, "pnm"};
  }
  auto in = open_input(path);
  const OIIO::ImageSpec& s = in->spec();
  return {s.width, s.height, s.nchannels, depth_for(s.format), in->format_name()};
}

cv::Mat read_image(const std::string& path) {
  if (is_netpbm_path(path)) {
    check_image_file(path);
    return read_netpbm(path);
  }
  auto in = open_input(path);
  const OIIO::ImageSpec& s = in->spec();
  int depth = depth_for(s.format);
  cv::Mat img(s.height, s.width, CV_MAKETYPE(depth, s.nchannels));
  if (!in->read_image(0, 0, 0, s.nchannels, type_for(depth), img.data))
    throw_runtime("", path, "cannot read image: " + one_line(in->geterror()));
  // A truncated PNG can decode "successfully" with an error message left behind.
  std::string pending = in->geterror();
  if (!pending.empty()) throw_runtime("", path, "cannot read image: " + one_line(pending));
  in->close();
  return img;
}

cv::Mat read_gray_like_decoder(const std::string& path) {
  open_input(path)->close();  // the same checks and budget as read_image, from the header
  cv::Mat g;
  try {
    g = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw_runtime("", path, "cannot read image: " + one_line(e.err));
  }
  if (g.empty()) throw_runtime("", path, "cannot read image: the decoder failed");
  return g;
}

void write_image(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw_runtime("", path, "cannot write an empty image");
  OIIO::TypeDesc t = type_for(image.depth());
  if (t == OIIO::TypeDesc::UNKNOWN) throw_runtime("", path, "unsupported pixel depth");
  std::string ext = lower_ext(path);
  if ((ext == ".png" || ext == ".jpg" || ext == ".jpeg") && image.depth() == CV_32F)
    throw_runtime("", path, "float images need EXR, PFM or TIFF");
  make_parent_dirs(path);
  std::string tmp = temp_sibling(path);
  if (is_netpbm_path(path)) {
    try {
      write_netpbm(tmp, path, image);
    } catch (const Error&) {
      std::remove(tmp.c_str());
      throw;
    }
    commit_temp(tmp, path);
    return;
  }
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw_runtime("", path, "cannot write image: " + one_line(OIIO::geterror()));
  OIIO::ImageSpec spec(image.cols, image.rows, image.channels(), t);
  if (ext == ".exr") spec.attribute("compression", "zip");
  // OIIO stamps EXR/TIFF with the current time unless told otherwise; identical runs
  // must give identical bytes (the sidecar records when a file was made).
  if (ext == ".exr" || ext == ".tif" || ext == ".tiff") spec.attribute("DateTime", "");
  cv::Mat contiguous = image.isContinuous() ? image : image.clone();
  bool ok = out->open(tmp, spec) && out->write_image(t, contiguous.data) && out->close();
  if (!ok) {
    std::string why = one_line(out->geterror());
    std::remove(tmp.c_str());
    throw_runtime("", path, "cannot write image: " + why);
  }
  commit_temp(tmp, path);
}

void encode_png(const cv::Mat& image, int compression, std::vector<unsigned char>& out,
                const std::string& name) {
  if (image.empty()) throw_runtime("", name, "cannot write an empty image");
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || image.channels() > 4)
    throw_runtime("", name, "PNG holds 8- or 16-bit images of 1 to 4 channels");
  if (compression < 1 || compression > 9)
    throw_runtime("", name, "PNG compression level " + std::to_string(compression) + " is not in [1, 9]");
  OIIO::TypeDesc t = type_for(image.depth());
  // The name only selects the PNG plugin; the bytes go to `out` through the proxy.
  auto png = OIIO::ImageOutput::create("frame.png");
  if (!png) throw_runtime("", name, "cannot write image: " + one_line(OIIO::geterror()));
  out.clear();
  OIIO::Filesystem::IOVecOutput proxy(out);
  if (!png->set_ioproxy(&proxy)) throw_runtime("", name, "cannot write image: " + one_line(png->geterror()));
  OIIO::ImageSpec spec(image.cols, image.rows, image.channels(), t);
  spec.attribute("png:compressionLevel", compression);
  cv::Mat contiguous = image.isContinuous() ? image : image.clone();
  bool ok = png->open("frame.png", spec) && png->write_image(t, contiguous.data) && png->close();
  if (!ok) throw_runtime("", name, "cannot encode PNG: " + one_line(png->geterror()));
}

}  // namespace noctua::io
