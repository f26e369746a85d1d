#include "io/disparity_codec.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "io/image_io.hpp"
#include "io/sidecar.hpp"

namespace noctua::io {
using nlohmann::json;

json DisparityEncoding::to_json() const {
  json j{{"type", type}, {"scale", scale}, {"units", "px"}};
  j["invalid"] = type == "float" ? json("nan") : json(invalid);
  return j;
}

DisparityEncoding DisparityEncoding::from_json(const json& j, const std::string& source) {
  if (!j.is_object()) throw_usage("", source, "encoding", j.dump(), "expected an object");
  DisparityEncoding e;
  e.type = j.value("type", std::string());
  if (e.type == "float") return e;
  if (e.type == "kitti16") return kitti16();
  if (e.type != "png" && e.type != "png8")
    throw_usage("", source, "encoding.type", e.type, "expected float, kitti16 or png");
  e.type = "png";
  auto num = [&](const char* key, double fallback) {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_number()) throw_usage("", source, std::string("encoding.") + key, j[key].dump(), "expected a number");
    return j[key].get<double>();
  };
  e.scale = num("scale", num("divisor", 0.0));
  e.invalid = num("invalid", 0.0);
  if (!(e.scale > 0) || !std::isfinite(e.scale))
    throw_usage("", source, "encoding.scale", json(e.scale).dump(),
                "an integer-coded disparity needs a positive scale (divisor)");
  return e;
}

DisparityEncoding DisparityEncoding::parse(const std::string& text, const std::string& source) {
  if (text == "float") return float_exr();
  if (text == "kitti16") return kitti16();
  if (text.rfind("png:", 0) == 0) {
    try {
      size_t pos = 0;
      double d = std::stod(text.substr(4), &pos);
      if (pos == text.size() - 4 && d > 0 && std::isfinite(d)) return png_divisor(d);
    } catch (const std::exception&) {
    }
  }
  throw_usage("", source, "encoding", text, "expected float, kitti16 or png:DIVISOR");
}

cv::Mat decode_disparity(const cv::Mat& stored, const DisparityEncoding& enc,
                         const std::string& source) {
  if (stored.channels() != 1)
    throw_usage("", source, "", "", "a disparity image must have one channel, this has " +
                                        std::to_string(stored.channels()));
  cv::Mat out(stored.size(), CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (enc.type == "float") {
    if (stored.depth() != CV_32F)
      throw_usage("", source, "encoding.type", "float", "the file holds integers, not floats");
    for (int y = 0; y < stored.rows; ++y) {
      const float* s = stored.ptr<float>(y);
      float* d = out.ptr<float>(y);
      for (int x = 0; x < stored.cols; ++x) d[x] = std::isfinite(s[x]) ? s[x] : nan;
    }
    return out;
  }
  if (stored.depth() != CV_8U && stored.depth() != CV_16U)
    throw_usage("", source, "encoding.type", enc.type, "the file holds floats, not integers");
  if (enc.type == "kitti16" && stored.depth() != CV_16U)
    throw_usage("", source, "encoding.type", "kitti16", "needs a 16-bit PNG");
  cv::Mat s32;
  stored.convertTo(s32, CV_32F);
  for (int y = 0; y < s32.rows; ++y) {
    const float* s = s32.ptr<float>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < s32.cols; ++x)
      d[x] = s[x] == static_cast<float>(enc.invalid) ? nan : static_cast<float>(s[x] / enc.scale);
  }
  return out;
}

cv::Mat encode_disparity(const cv::Mat& disp, const DisparityEncoding& enc,
                         const std::string& target) {
  if (disp.type() != CV_32FC1) throw_runtime("", target, "disparity must be CV_32FC1");
  if (enc.type == "float") {
    cv::Mat out = disp.clone();
    return out;
  }
  // kitti16 is 16-bit by definition; "png" is written as 8-bit (Middlebury style).
  const double max_code = enc.type == "kitti16" ? 65535.0 : 255.0;
  cv::Mat out(disp.size(), max_code > 255 ? CV_16U : CV_8U);
  for (int y = 0; y < disp.rows; ++y) {
    const float* s = disp.ptr<float>(y);
    for (int x = 0; x < disp.cols; ++x) {
      double code = enc.invalid;
      if (std::isfinite(s[x])) {
        code = std::round(s[x] * enc.scale);
        // KITTI's 0 means invalid: a valid disparity that rounds to 0 is stored as
        // the smallest positive step (1/256 px), as the header documents.
        if (enc.type == "kitti16" && code == 0) code = 1;
        if (code < 0 || code > max_code || code == enc.invalid)
          throw_runtime("", target,
                        "disparity " + std::to_string(s[x]) + " at (" + std::to_string(x) + ", " +
                            std::to_string(y) + ") cannot be stored as " + enc.type +
                            " (use --format exr)");
      }
      if (max_code > 255) out.ptr<uint16_t>(y)[x] = static_cast<uint16_t>(code);
      else out.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(code);
    }
  }
  return out;
}

cv::Mat read_disparity(const std::string& path, const std::optional<DisparityEncoding>& enc) {
  cv::Mat stored = read_image(path);
  if (enc) return decode_disparity(stored, *enc, path);
  if (auto side = read_sidecar(path); side && side->contains("encoding"))
    return decode_disparity(stored, DisparityEncoding::from_json((*side)["encoding"], sidecar_path(path)), path);
  if (stored.depth() == CV_32F) return decode_disparity(stored, DisparityEncoding::float_exr(), path);
  throw_usage("", path, "encoding", "unknown",
              "integer disparity file without a sidecar encoding block: state its encoding "
              "(float, kitti16 or png:DIVISOR)");
}

void write_disparity(const std::string& path, const cv::Mat& disp, const DisparityEncoding& enc) {
  std::string ext = std::filesystem::path(path).extension().string();
  bool float_ext = ext == ".exr" || ext == ".pfm" || ext == ".tif" || ext == ".tiff";
  if ((enc.type == "float") != float_ext)
    throw_runtime("", path, "encoding " + enc.type + " does not fit the extension " + ext);
  write_image(path, encode_disparity(disp, enc, path));
}

DisparityEncoding encoding_for_format(const std::string& format) {
  return format == "kitti-png" ? DisparityEncoding::kitti16() : DisparityEncoding::float_exr();
}

std::string extension_for_format(const std::string& format) {
  if (format == "pfm") return ".pfm";
  if (format == "kitti-png") return ".png";
  return ".exr";
}

}  // namespace noctua::io
