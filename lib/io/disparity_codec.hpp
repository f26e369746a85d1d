#pragma once
// Disparity encodings. In memory a disparity is CV_32FC1 in pixels with NaN for
// "no estimate". On disk:
//   float   EXR/PFM/TIFF float, value = disparity, NaN or +/-inf invalid
//   kitti16 16-bit PNG, value = round(disparity * 256), 0 invalid (KITTI devkit);
//           a valid disparity that rounds to 0 (|d| < 1/512 px) is stored as 1, the
//           smallest positive step (1/256 px), so that it stays valid on reading.
//           Negative disparities and values over 255.996 px cannot be stored.
//   png     8- or 16-bit PNG, value = disparity * scale, `invalid` value invalid
//           (Middlebury GT: 8-bit, scale = divisor, 0 unknown)
// Reading an integer-coded disparity without knowing its scale is an error.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace noctua::io {

struct DisparityEncoding {
  std::string type = "float";  // "float" | "kitti16" | "png"
  double scale = 1.0;          // stored value = disparity * scale
  double invalid = 0.0;        // stored value meaning "invalid" (integer types only)

  static DisparityEncoding float_exr() { return {}; }
  static DisparityEncoding kitti16() { return {"kitti16", 256.0, 0.0}; }
  static DisparityEncoding png_divisor(double divisor) { return {"png", divisor, 0.0}; }

  // {"type", "scale", "invalid", "units": "px"}; invalid is "nan" for float.
  nlohmann::json to_json() const;
  // Accepts the block above and the dataset manifest's {"type": "png", "divisor": N,
  // "invalid": 0}. Throws a usage Error naming source and key.
  static DisparityEncoding from_json(const nlohmann::json& j, const std::string& source);
  // "float", "kitti16", "png:DIVISOR" as typed on a command line.
  static DisparityEncoding parse(const std::string& text, const std::string& source);
};

cv::Mat decode_disparity(const cv::Mat& stored, const DisparityEncoding& enc,
                         const std::string& source);
// Throws when a value cannot be represented (negative or too large for the type).
cv::Mat encode_disparity(const cv::Mat& disp, const DisparityEncoding& enc,
                         const std::string& target);

// Reads a disparity file. The encoding comes from `enc` if given, else from the
// file's sidecar (<path>.json "encoding"), else float files are taken as float
// (their values are pixels by definition); anything else is a usage error.
cv::Mat read_disparity(const std::string& path,
                       const std::optional<DisparityEncoding>& enc = std::nullopt);

// Writes atomically; the encoding must fit the extension (float: .exr/.pfm/.tif,
// kitti16/png: .png).
void write_disparity(const std::string& path, const cv::Mat& disp, const DisparityEncoding& enc);

// Extension for an output format name: "exr" -> ".exr", "pfm" -> ".pfm", "kitti-png" -> ".png".
DisparityEncoding encoding_for_format(const std::string& format);
std::string extension_for_format(const std::string& format);

}  // namespace noctua::io
