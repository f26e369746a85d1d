#pragma once
// One image as a camera delivered it, before pairing: pixels at the depth the
// camera sent (8-bit, or 16-bit holding 10/12/14/16 significant bits) and the
// metadata the per-frame sidecar records.
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace noctua::capture {

struct RawFrame {
  std::string camera;        // rig camera name ("left", "short_left")
  uint64_t frame_id = 0;     // the device's frame counter (gaps show device-side drops)
  int64_t device_ns = 0;     // device timestamp [ns] on the camera's clock; pairing uses it
  int64_t host_ns = 0;       // CLOCK_REALTIME [ns] when the frame reached the host
  cv::Mat image;             // CV_8UC1, CV_16UC1 or CV_8UC3 (RGB); Bayer stays raw CV_8UC1/CV_16UC1
  int bit_depth = 8;         // significant bits per sample: 8, 10, 12, 14, 16
  std::string pixel_format;  // as the camera names it: "Mono14", "BayerRG8", "GREY", "YUYV"
  std::optional<double> exposure_us, gain_db, temperature_c;  // where the camera reports them
};

}  // namespace noctua::capture
