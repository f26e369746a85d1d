#pragma once
// Image files through OpenImageIO: PNG (8/16-bit), TIFF, PGM/PPM, JPEG, EXR
// (half/float), PFM. Pixel depth is preserved: 8-bit -> CV_8U, 16-bit -> CV_16U
// (14-bit thermal data stays 16-bit), half/float/double -> CV_32F. Colour images
// are returned in the file's channel order (RGB, not OpenCV's BGR).
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace noctua::io {

struct ImageInfo {
  int width = 0, height = 0, channels = 0;
  int depth = 0;  // OpenCV depth the file reads as (CV_8U, CV_16U, CV_32F)
  std::string format;  // OIIO format name: "png", "openexr", ...
};

// Inputs are regular files only (io/input_file.hpp). Before any pixel is decoded
// the header's size is checked against a pixel budget: width x height x channels x
// bytes per sample of the decoded buffer must not exceed NOCTUA_IMAGE_LIMIT_MB
// (environment, whole MB, default 1024; the role of OpenImageIO's
// limits:imagesize_MB). A PNG bomb of a few hundred KB is refused from its header.
inline constexpr uint64_t kDefaultImageLimitMB = 1024;
// The budget in bytes; a malformed NOCTUA_IMAGE_LIMIT_MB is a usage Error.
uint64_t image_limit_bytes();
// Runtime Error "<path>: cannot read image: WxHxC decodes to N MB, over the L MB limit".
void check_pixel_budget(int width, int height, int channels, int bytes_per_sample, const std::string& path);

// Header only. Throws a runtime Error "<path>: cannot read image: <reason>".
ImageInfo probe_image(const std::string& path);

// Whole image. Missing, truncated or corrupt files throw a runtime Error naming the path.
cv::Mat read_image(const std::string& path);

// 8-bit grey as the file's own decoder produces it (what cv::imread with
// IMREAD_GRAYSCALE returns: libpng's gamma-aware rgb_to_gray for PNG, the decoded
// luma plane for JPEG). Differs from luma computed on the decoded RGB by about one
// grey level on most pixels — enough to move stereo scores by tenths of a percent,
// so it exists to reproduce numbers measured with OpenCV-based pipelines.
cv::Mat read_gray_like_decoder(const std::string& path);

// Writes atomically (temp + rename), creating parent directories. Format from the
// extension; EXR is written as full 32-bit float, zip-compressed (lossless).
// An unsupported depth for the format (e.g. float into PNG) throws.
void write_image(const std::string& path, const cv::Mat& image);

// PNG (lossless) in memory: 8- or 16-bit, 1..4 channels in the given channel
// order, values untouched (a 14-bit frame in CV_16U stays as it is).
// `compression` is the zlib level 1..9: 1 is several times faster than libpng's
// usual 6 for camera frames and lossless all the same. `out` is cleared and
// refilled; its capacity is kept, so a caller reusing one buffer frame after frame
// does not fault in fresh pages. Throws a runtime Error naming `name` (the file
// the bytes are meant for) on an unsupported image.
void encode_png(const cv::Mat& image, int compression, std::vector<unsigned char>& out,
                const std::string& name);

}  // namespace noctua::io
