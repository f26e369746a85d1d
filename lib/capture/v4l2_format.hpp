#pragma once
// V4L2 format negotiation and buffer conversion, without a device: what a
// device offers (VIDIOC_ENUM_FMT / ENUM_FRAMESIZES / ENUM_FRAMEINTERVALS) and a
// rig camera's request go in, the format, size and frame interval to set come
// out; a filled capture buffer goes in, the RawFrame image comes out.
// v4l2_camera.cpp does the ioctls around these.
//
// Supported pixel formats (CameraConfig::pixel_format names them by fourcc;
// a trailing space may be left out, "Y16" = "Y16 "):
//   GREY            8-bit mono           -> CV_8UC1, bit_depth 8
//   Y16 , Y12 , Y10 16-bit little-endian containers -> CV_16UC1 as delivered
//                   (not shifted), bit_depth 16 / 12 / 10
//   YUYV, UYVY      4:2:2 YUV            -> the luma plane, CV_8UC1: stereo
//                   matching runs on grey, luma is the only full-resolution
//                   channel and taking it is lossless; chroma is dropped
//   RGB3, BGR3      24-bit colour        -> CV_8UC3 in RGB order. The only way
//                   to record colour: ask for RGB3 (libv4l2 converts YUYV or
//                   MJPG to it when the device does not offer it natively)
//   MJPG            motion JPEG          -> decoded to grey (the JPEG's luma),
//                   CV_8UC1, for the same reason as YUYV; by libjpeg rather
//                   than cv::imdecode, which cannot say that a frame was
//                   truncated or corrupt (it warns and fills in grey, and with
//                   a reused output returns the previous frame on failure)
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "capture/capture_rig.hpp"

namespace noctua::capture {

// A V4L2 fraction; frame intervals are seconds per frame.
struct V4l2Fraction {
  uint32_t numerator = 0, denominator = 1;
  double value() const { return double(numerator) / double(denominator); }
  bool operator==(const V4l2Fraction& o) const {
    return uint64_t(numerator) * o.denominator == uint64_t(o.numerator) * denominator;
  }
};

// A range of frame sizes: discrete (min == max, the common UVC case), stepwise
// (min + k * step in each dimension) or continuous (any size in [min, max]).
struct V4l2SizeRange {
  enum class Kind { kDiscrete, kStepwise, kContinuous };
  Kind kind = Kind::kDiscrete;
  uint32_t min_width = 0, max_width = 0, step_width = 1;
  uint32_t min_height = 0, max_height = 0, step_height = 1;
  static V4l2SizeRange discrete(uint32_t w, uint32_t h) { return {Kind::kDiscrete, w, w, 1, h, h, 1}; }
  std::string describe() const;  // "640x480", "16x16-1920x1080/2x2", "16x16-1920x1080"
};

// A range of frame intervals, same three kinds (discrete: min == max).
struct V4l2IntervalRange {
  enum class Kind { kDiscrete, kStepwise, kContinuous };
  Kind kind = Kind::kDiscrete;
  V4l2Fraction min, max, step;
  static V4l2IntervalRange discrete(V4l2Fraction f) { return {Kind::kDiscrete, f, f, {0, 1}}; }
};

// The intervals of a stepwise or continuous size range are those the device
// reports at its largest size (ENUM_FRAMEINTERVALS takes one size, a range has
// too many to ask about); S_PARM / G_PARM show what applies at the chosen one.
struct V4l2SizeOffer {
  V4l2SizeRange size;
  std::vector<V4l2IntervalRange> intervals;  // empty: the driver does not enumerate them
};

struct V4l2FormatOffer {
  uint32_t fourcc = 0;
  std::string description;           // VIDIOC_ENUM_FMT's, for listings
  bool emulated = false;             // converted by libv4l2 in software (V4L2_FMT_FLAG_EMULATED)
  std::vector<V4l2SizeOffer> sizes;  // empty: the driver does not enumerate them
};

// The device's format before negotiation (G_FMT / G_PARM): settings the rig
// leaves out keep these values when the chosen format allows them.
struct V4l2Current {
  uint32_t fourcc = 0, width = 0, height = 0;
  std::optional<V4l2Fraction> interval;
};

struct V4l2Choice {
  uint32_t fourcc = 0, width = 0, height = 0;
  std::optional<V4l2Fraction> interval;  // nullopt: leave the frame interval alone
  bool emulated = false;
};

// "GREY", "Y16 " (with the fourcc's own trailing space; trimmed for display by
// fourcc_display) from a 32-bit V4L2 fourcc, and back; fourcc_from_name
// pads short names with spaces and returns 0 for a name longer than 4 characters.
std::string fourcc_name(uint32_t fourcc);
std::string fourcc_display(uint32_t fourcc);
uint32_t fourcc_from_name(const std::string& name);
// The pixel formats this backend converts ("GREY", "Y16", ... in preference order).
std::vector<std::string> supported_v4l2_formats();
bool is_supported_v4l2_format(uint32_t fourcc);

// Chooses format, size and interval for `config` (pixel_format, width, height,
// frame_rate_hz; the others are not looked at) among `offers`:
//  - pixel_format named: it must be supported and offered, else a usage Error
//    "camera <name>: <device>: pixel_format = <value>: ..." that lists what the
//    device offers (formats with their sizes and frame rates);
//  - pixel_format empty: the best supported offer, in supported_v4l2_formats()
//    order (lossless mono deepest first, then raw colour, compressed last),
//    formats the device delivers natively before those libv4l2 emulates;
//  - size: the requested one when offered, else the nearest (least
//    |dw| + |dh| over the dimensions given; ties to the larger image). Left
//    out: the current size when the format offers it, else the largest;
//  - interval: the offered one whose rate is nearest frame_rate_hz (ties to the
//    faster); left out: the current interval when offered, else the fastest.
//    With no intervals enumerated, the requested rate is passed on as 1/rate
//    (the driver rounds it, G_PARM reads back what applies).
V4l2Choice negotiate_v4l2_format(const std::vector<V4l2FormatOffer>& offers, const V4l2Current& current,
                                 const CameraConfig& config);

// One line per format: "GREY (Greyscale 8-bit): 640x480 @ 30, 15 fps; 320x240 @ 60 fps".
std::string describe_v4l2_offers(const std::vector<V4l2FormatOffer>& offers);

// The layout of the buffers the driver fills, from S_FMT's reply.
struct V4l2Layout {
  uint32_t fourcc = 0, width = 0, height = 0;
  uint32_t bytes_per_line = 0;  // >= width * bytes per pixel (rows may be padded); unused for MJPG
};

// The image type and significant bits a supported format converts to.
int v4l2_output_type(uint32_t fourcc);  // CV_8UC1, CV_16UC1 or CV_8UC3
int v4l2_bit_depth(uint32_t fourcc);    // 8, 10, 12 or 16
// Bytes a complete buffer holds at least: (height - 1) * bytes_per_line +
// width * bytes per pixel (the last row's padding may be left out). 0 for MJPG,
// whose size varies.
size_t v4l2_min_bytes(const V4l2Layout& layout);

// Converts one filled buffer (`bytes_used` bytes at `data`) into `out`
// (reallocated only when its size or type differ, so that a caller reusing a
// Mat across frames does not pay fresh pages; `out` must not share data with a
// frame still in use). Returns false, leaving `out` unspecified, when the frame
// is incomplete: fewer bytes than v4l2_min_bytes, or a JPEG that libjpeg finds
// truncated or corrupt (any warning counts), or of another size than the layout.
// Throws a runtime Error for a layout it cannot convert (unsupported fourcc,
// bytes_per_line too small), which negotiation never produces.
bool convert_v4l2_frame(const uint8_t* data, size_t bytes_used, const V4l2Layout& layout, cv::Mat& out);

}  // namespace noctua::capture
