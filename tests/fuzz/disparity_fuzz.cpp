// Disparity codecs (lib/io/disparity_codec): read_disparity on a PNG, PGM, PFM or
// EXR file (chosen by its magic) with no encoding stated (there is no sidecar: float
// files read as float, integer ones are refused), as kitti16 and as png:4, then
// encode_disparity of what was read (the write path).
#include <optional>

#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "image_warm_up.hpp"
#include "io/disparity_codec.hpp"

namespace {

std::string extension_of(std::string_view d) {
  if (d.substr(0, 4) == std::string_view("\x76\x2f\x31\x01", 4)) return ".exr";
  if (d.size() >= 2 && d[0] == 'P' && (d[1] == 'f' || d[1] == 'F')) return ".pfm";
  if (d.size() >= 2 && d[0] == 'P' && (d[1] == '5' || d[1] == '6')) return ".pgm";
  return ".png";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  using io::DisparityEncoding;
  const std::string_view bytes = fuzz::as_text(data, size);
  const std::string path = fuzz::write_input(bytes, extension_of(bytes));
  for (const std::optional<DisparityEncoding>& enc :
       {std::optional<DisparityEncoding>(), std::optional(DisparityEncoding::kitti16()),
        std::optional(DisparityEncoding::png_divisor(4))}) {
    try {
      const cv::Mat disp = io::read_disparity(path, enc);
      io::encode_disparity(disp, DisparityEncoding::kitti16(), path);
    } catch (const Error&) {
    }
  }
  return 0;
}
