#include "capture/v4l2_format.hpp"

#include <jpeglib.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>

#include "core/error.hpp"

namespace noctua::capture {
namespace {

struct FormatSpec {
  const char* name;  // as a rig file writes it (no trailing space)
  int type;
  int bit_depth;
  int bytes_per_pixel;  // 0: compressed
};

// Preference order for pixel_format = "": lossless mono at the highest depth,
// raw colour (whose luma or RGB is lossless too), compressed last.
const FormatSpec kFormats[] = {
    {"Y16", CV_16UC1, 16, 2}, {"Y12", CV_16UC1, 12, 2}, {"Y10", CV_16UC1, 10, 2},
    {"GREY", CV_8UC1, 8, 1},  {"YUYV", CV_8UC1, 8, 2},  {"UYVY", CV_8UC1, 8, 2},
    {"RGB3", CV_8UC3, 8, 3},  {"BGR3", CV_8UC3, 8, 3},  {"MJPG", CV_8UC1, 8, 0},
};

const FormatSpec* find_spec(uint32_t fourcc) {
  for (const auto& f : kFormats)
    if (fourcc_from_name(f.name) == fourcc) return &f;
  return nullptr;
}

int preference(uint32_t fourcc) {
  for (size_t i = 0; i < std::size(kFormats); ++i)
    if (fourcc_from_name(kFormats[i].name) == fourcc) return int(i);
  return int(std::size(kFormats));
}

const FormatSpec& spec_or_throw(uint32_t fourcc) {
  const FormatSpec* s = find_spec(fourcc);
  if (!s) throw_runtime("v4l2", "", "pixel format " + fourcc_display(fourcc) + " has no conversion");
  return *s;
}

// A fraction from 64-bit parts, reduced; parts that still do not fit 32 bits
// are scaled down together (an approximation V4L2 drivers never need).
V4l2Fraction make_fraction(uint64_t n, uint64_t d) {
  const uint64_t g = std::gcd(n, d);
  if (g > 1) n /= g, d /= g;
  while (n > std::numeric_limits<uint32_t>::max() || d > std::numeric_limits<uint32_t>::max()) n >>= 1, d >>= 1;
  return {uint32_t(n), uint32_t(std::max<uint64_t>(d, 1))};
}

// The interval for a rate [Hz]: 1/rate in thousandths, so 29.97 Hz is 100/2997 s.
V4l2Fraction interval_for_rate(double hz) { return make_fraction(1000, uint64_t(std::llround(hz * 1000.0))); }

bool fraction_less(const V4l2Fraction& a, const V4l2Fraction& b) {
  return uint64_t(a.numerator) * b.denominator < uint64_t(b.numerator) * a.denominator;
}

double rate_of(const V4l2Fraction& f) { return f.numerator ? double(f.denominator) / f.numerator : 0.0; }

std::string fps_text(double hz) {
  std::ostringstream s;
  s.precision(4);
  s << hz;
  return s.str();
}

bool size_in(const V4l2SizeRange& r, uint32_t w, uint32_t h) {
  auto in = [](uint32_t v, uint32_t lo, uint32_t hi, uint32_t step, bool stepped) {
    return v >= lo && v <= hi && (!stepped || step == 0 || (v - lo) % step == 0);
  };
  const bool stepped = r.kind != V4l2SizeRange::Kind::kContinuous;
  return in(w, r.min_width, r.max_width, r.step_width, stepped) &&
         in(h, r.min_height, r.max_height, r.step_height, stepped);
}

// The value of one dimension of a range nearest `want` (nullopt: the largest).
uint32_t nearest_in(std::optional<int> want, uint32_t lo, uint32_t hi, uint32_t step) {
  if (!want) {
    if (step <= 1 || hi < lo) return hi;
    return lo + (hi - lo) / step * step;
  }
  const double v = std::clamp(double(*want), double(lo), double(hi));
  if (step <= 1) return uint32_t(std::llround(v));
  const uint64_t top = (hi - lo) / step;
  // Round half up: of two equally near grid sizes the larger one.
  const uint64_t k = std::min<uint64_t>(top, uint64_t(std::floor((v - lo) / step + 0.5)));
  return uint32_t(lo + k * step);
}

struct SizePick {
  uint32_t width = 0, height = 0;
  const V4l2SizeOffer* offer = nullptr;
};

SizePick nearest_size(const std::vector<V4l2SizeOffer>& sizes, const CameraConfig& c) {
  SizePick best;
  double best_distance = std::numeric_limits<double>::infinity();
  uint64_t best_area = 0;
  for (const auto& s : sizes) {
    const auto& r = s.size;
    const bool discrete = r.kind == V4l2SizeRange::Kind::kDiscrete;
    const uint32_t step_w = r.kind == V4l2SizeRange::Kind::kStepwise ? r.step_width : 1;
    const uint32_t step_h = r.kind == V4l2SizeRange::Kind::kStepwise ? r.step_height : 1;
    const uint32_t w = discrete ? r.min_width : nearest_in(c.width, r.min_width, r.max_width, step_w);
    const uint32_t h = discrete ? r.min_height : nearest_in(c.height, r.min_height, r.max_height, step_h);
    double distance = 0;
    if (c.width) distance += std::abs(double(w) - *c.width);
    if (c.height) distance += std::abs(double(h) - *c.height);
    const uint64_t area = uint64_t(w) * h;
    if (distance < best_distance || (distance == best_distance && area > best_area)) {
      best = {w, h, &s};
      best_distance = distance;
      best_area = area;
    }
  }
  return best;
}

// The interval of `ranges` whose rate is nearest `hz` (ties to the faster).
V4l2Fraction nearest_interval(const std::vector<V4l2IntervalRange>& ranges, double hz) {
  const V4l2Fraction target = interval_for_rate(hz);
  std::optional<V4l2Fraction> best;
  auto consider = [&](const V4l2Fraction& f) {
    if (f.numerator == 0 || f.denominator == 0) return;
    if (!best) {
      best = f;
      return;
    }
    const double d = std::abs(rate_of(f) - hz), bd = std::abs(rate_of(*best) - hz);
    if (d < bd || (d == bd && fraction_less(f, *best))) best = f;
  };
  for (const auto& r : ranges) {
    if (r.kind == V4l2IntervalRange::Kind::kDiscrete) {
      consider(r.min);
    } else if (r.kind == V4l2IntervalRange::Kind::kContinuous || r.step.numerator == 0) {
      consider(fraction_less(target, r.min) ? r.min : fraction_less(r.max, target) ? r.max : target);
    } else {
      // min + k * step over a common denominator; the two grid points around
      // the target interval hold the nearest rate.
      const uint64_t den = uint64_t(r.min.denominator) * r.step.denominator;
      const uint64_t lo = uint64_t(r.min.numerator) * r.step.denominator;
      const uint64_t st = uint64_t(r.step.numerator) * r.min.denominator;
      const double top_k = std::floor((r.max.value() - r.min.value()) / r.step.value() + 1e-9);
      const double k = std::clamp((target.value() - r.min.value()) / r.step.value(), 0.0, top_k);
      for (double kk : {std::floor(k), std::ceil(k)}) consider(make_fraction(lo + uint64_t(kk) * st, den));
    }
  }
  return *best;
}

V4l2Fraction fastest_interval(const std::vector<V4l2IntervalRange>& ranges) {
  V4l2Fraction best = ranges.front().min;
  for (const auto& r : ranges)
    if (fraction_less(r.min, best)) best = r.min;
  return best;
}

bool interval_in(const std::vector<V4l2IntervalRange>& ranges, const V4l2Fraction& f) {
  for (const auto& r : ranges) {
    if (r.kind == V4l2IntervalRange::Kind::kDiscrete) {
      if (r.min == f) return true;
    } else if (!fraction_less(f, r.min) && !fraction_less(r.max, f)) {
      if (r.kind == V4l2IntervalRange::Kind::kContinuous || r.step.numerator == 0) return true;
      // (f - min) / step is a whole number: cross-multiplied in 128 bits.
      const unsigned __int128 num =
          (unsigned __int128)(uint64_t(f.numerator) * r.min.denominator - uint64_t(r.min.numerator) * f.denominator) *
          r.step.denominator;
      const unsigned __int128 den = (unsigned __int128)(uint64_t(f.denominator) * r.min.denominator) * r.step.numerator;
      if (num % den == 0) return true;
    }
  }
  return false;
}

std::string rates_text(const std::vector<V4l2IntervalRange>& ranges) {
  std::string s;
  for (const auto& r : ranges) {
    if (!s.empty()) s += ", ";
    if (r.kind == V4l2IntervalRange::Kind::kDiscrete)
      s += fps_text(rate_of(r.min));
    else
      s += fps_text(rate_of(r.max)) + "-" + fps_text(rate_of(r.min));
  }
  return s.empty() ? s : " @ " + s + " fps";
}

// libjpeg reports fatal errors through error_exit (which must not return) and
// corrupt data, including a frame cut short on the bus, as warnings (level -1)
// after which it carries on with grey filler. Both make the frame incomplete.
struct JpegErrors {
  jpeg_error_mgr mgr;  // first: libjpeg hands back a pointer to it
  std::jmp_buf jump;
  bool corrupt;
};

void jpeg_fatal(j_common_ptr c) { std::longjmp(reinterpret_cast<JpegErrors*>(c->err)->jump, 1); }

void jpeg_message(j_common_ptr c, int level) {
  if (level < 0) reinterpret_cast<JpegErrors*>(c->err)->corrupt = true;
}

// Decodes a JPEG's luma into `out` (reused when it is w x h CV_8UC1). Only
// trivially destructible locals live here: longjmp skips destructors.
bool decode_jpeg_grey(const uint8_t* data, size_t n, int w, int h, cv::Mat& out) {
  out.create(h, w, CV_8UC1);  // before libjpeg holds memory: an exception here leaks nothing
  jpeg_decompress_struct jpeg;
  JpegErrors errors;
  jpeg.err = jpeg_std_error(&errors.mgr);
  errors.mgr.error_exit = jpeg_fatal;
  errors.mgr.emit_message = jpeg_message;
  errors.corrupt = false;
  jpeg_create_decompress(&jpeg);
  if (setjmp(errors.jump)) {
    jpeg_destroy_decompress(&jpeg);
    return false;
  }
  jpeg_mem_src(&jpeg, data, static_cast<unsigned long>(n));
  // Motion JPEG from UVC cameras carries no Huffman tables; libjpeg-turbo
  // supplies the standard ones the format implies.
  jpeg_read_header(&jpeg, TRUE);
  if (int(jpeg.image_width) != w || int(jpeg.image_height) != h) {
    jpeg_destroy_decompress(&jpeg);
    return false;
  }
  jpeg.out_color_space = JCS_GRAYSCALE;  // luma only: no chroma upsampling or colour conversion
  jpeg_start_decompress(&jpeg);
  while (jpeg.output_scanline < jpeg.output_height) {
    JSAMPROW row = out.ptr<uint8_t>(int(jpeg.output_scanline));
    jpeg_read_scanlines(&jpeg, &row, 1);
  }
  jpeg_finish_decompress(&jpeg);
  jpeg_destroy_decompress(&jpeg);
  return !errors.corrupt;
}

}  // namespace

std::string V4l2SizeRange::describe() const {
  auto wh = [](uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); };
  switch (kind) {
    case Kind::kDiscrete:
      return wh(min_width, min_height);
    case Kind::kStepwise:
      return wh(min_width, min_height) + "-" + wh(max_width, max_height) + "/" + wh(step_width, step_height);
    case Kind::kContinuous:
      return wh(min_width, min_height) + "-" + wh(max_width, max_height);
  }
  return "";
}

std::string fourcc_name(uint32_t fourcc) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[i] = char((fourcc >> (8 * i)) & 0xff);
  return s;
}

std::string fourcc_display(uint32_t fourcc) {
  std::string s = fourcc_name(fourcc);
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

uint32_t fourcc_from_name(const std::string& name) {
  if (name.empty() || name.size() > 4) return 0;
  const std::string padded = name + std::string(4 - name.size(), ' ');
  uint32_t f = 0;
  for (int i = 0; i < 4; ++i) f |= uint32_t(uint8_t(padded[i])) << (8 * i);
  return f;
}

std::vector<std::string> supported_v4l2_formats() {
  std::vector<std::string> v;
  for (const auto& f : kFormats) v.push_back(f.name);
  return v;
}

bool is_supported_v4l2_format(uint32_t fourcc) { return find_spec(fourcc) != nullptr; }

int v4l2_output_type(uint32_t fourcc) { return spec_or_throw(fourcc).type; }
int v4l2_bit_depth(uint32_t fourcc) { return spec_or_throw(fourcc).bit_depth; }

std::string describe_v4l2_offers(const std::vector<V4l2FormatOffer>& offers) {
  std::string out;
  for (const auto& o : offers) {
    if (!out.empty()) out += "; ";
    out += fourcc_display(o.fourcc);
    if (!o.description.empty() || o.emulated || !is_supported_v4l2_format(o.fourcc)) {
      std::string notes = o.description;
      auto note = [&](const char* n) { notes += (notes.empty() ? "" : ", ") + std::string(n); };
      if (o.emulated) note("emulated by libv4l2");
      if (!is_supported_v4l2_format(o.fourcc)) note("not supported");
      out += " (" + notes + ")";
    }
    std::string sizes;
    for (const auto& s : o.sizes) sizes += (sizes.empty() ? "" : ", ") + s.size.describe() + rates_text(s.intervals);
    if (!sizes.empty()) out += " " + sizes;
  }
  return out.empty() ? "no formats" : out;
}

V4l2Choice negotiate_v4l2_format(const std::vector<V4l2FormatOffer>& offers, const V4l2Current& current,
                                 const CameraConfig& config) {
  const std::string stage = "camera " + config.name;
  auto fail = [&](const std::string& what) {
    throw_usage(stage, config.id, "pixel_format", config.pixel_format, what);
  };
  std::string supported;
  for (const auto& f : kFormats) supported += (supported.empty() ? "" : ", ") + std::string(f.name);

  const V4l2FormatOffer* offer = nullptr;
  if (!config.pixel_format.empty()) {
    const uint32_t want = fourcc_from_name(config.pixel_format);
    if (!is_supported_v4l2_format(want)) {
      // Rig files mix backends: GenICam names are the likely slip.
      const std::pair<const char*, const char*> genicam[] = {
          {"Mono8", "GREY"}, {"Mono10", "Y10"}, {"Mono12", "Y12"}, {"Mono16", "Y16"}};
      std::string hint;
      for (const auto& [name, fourcc] : genicam)
        if (config.pixel_format == name) hint = "; the V4L2 name of " + std::string(name) + " is " + fourcc;
      fail("not a V4L2 pixel format this backend converts (" + supported + ")" + hint);
    }
    for (const auto& o : offers)
      if (o.fourcc == want) offer = &o;
    if (!offer) fail("not offered by the device, which offers " + describe_v4l2_offers(offers));
  } else {
    for (const auto& o : offers) {
      if (!is_supported_v4l2_format(o.fourcc)) continue;
      // Native before emulated: libv4l2's conversions cost CPU and may be lossy.
      if (!offer ||
          std::make_pair(o.emulated, preference(o.fourcc)) < std::make_pair(offer->emulated, preference(offer->fourcc)))
        offer = &o;
    }
    if (!offer)
      fail("the device offers none of the formats this backend converts (" + supported + "), only " +
           describe_v4l2_offers(offers));
  }

  V4l2Choice choice;
  choice.fourcc = offer->fourcc;
  choice.emulated = offer->emulated;
  const V4l2SizeOffer* size_offer = nullptr;
  if (offer->sizes.empty()) {
    // Not enumerated: ask for the request (or keep the current size); S_FMT rounds.
    choice.width = config.width ? uint32_t(*config.width) : current.width;
    choice.height = config.height ? uint32_t(*config.height) : current.height;
  } else {
    if (!config.width && !config.height && current.width > 0) {
      for (const auto& s : offer->sizes)
        if (!size_offer && size_in(s.size, current.width, current.height)) size_offer = &s;
      if (size_offer) choice.width = current.width, choice.height = current.height;
    }
    if (!size_offer) {
      const SizePick pick = nearest_size(offer->sizes, config);
      choice.width = pick.width;
      choice.height = pick.height;
      size_offer = pick.offer;
    }
  }

  const std::vector<V4l2IntervalRange> none;
  const auto& intervals = size_offer ? size_offer->intervals : none;
  if (intervals.empty()) {
    if (config.frame_rate_hz) choice.interval = interval_for_rate(*config.frame_rate_hz);
  } else if (config.frame_rate_hz) {
    choice.interval = nearest_interval(intervals, *config.frame_rate_hz);
  } else if (current.interval && interval_in(intervals, *current.interval)) {
    choice.interval = current.interval;
  } else {
    choice.interval = fastest_interval(intervals);
  }
  return choice;
}

size_t v4l2_min_bytes(const V4l2Layout& layout) {
  const FormatSpec& s = spec_or_throw(layout.fourcc);
  if (s.bytes_per_pixel == 0 || layout.width == 0 || layout.height == 0) return 0;
  const size_t row = size_t(layout.width) * s.bytes_per_pixel;
  const size_t stride = layout.bytes_per_line ? layout.bytes_per_line : row;
  return (size_t(layout.height) - 1) * stride + row;
}

bool convert_v4l2_frame(const uint8_t* data, size_t bytes_used, const V4l2Layout& layout, cv::Mat& out) {
  const FormatSpec& s = spec_or_throw(layout.fourcc);
  const int w = int(layout.width), h = int(layout.height);
  if (s.bytes_per_pixel == 0) return decode_jpeg_grey(data, bytes_used, w, h, out);
  const size_t row = size_t(w) * s.bytes_per_pixel;
  const size_t stride = layout.bytes_per_line ? layout.bytes_per_line : row;
  if (stride < row)
    throw_runtime("v4l2", "",
                  "bytesperline " + std::to_string(stride) + " < " + std::to_string(row) + " bytes of a " +
                      fourcc_display(layout.fourcc) + " row");
  if (bytes_used < v4l2_min_bytes(layout)) return false;
  out.create(h, w, s.type);
  const std::string name = s.name;
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = data + size_t(y) * stride;
    if (s.type == CV_16UC1) {
      // Little-endian containers, assembled bytewise so the result does not
      // depend on the host's byte order.
      uint16_t* dst = out.ptr<uint16_t>(y);
      for (int x = 0; x < w; ++x) dst[x] = uint16_t(src[2 * x] | (src[2 * x + 1] << 8));
    } else if (name == "YUYV" || name == "UYVY") {
      uint8_t* dst = out.ptr<uint8_t>(y);
      const int luma = name == "YUYV" ? 0 : 1;
      for (int x = 0; x < w; ++x) dst[x] = src[2 * x + luma];
    } else if (name == "BGR3") {
      uint8_t* dst = out.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        dst[3 * x] = src[3 * x + 2];
        dst[3 * x + 1] = src[3 * x + 1];
        dst[3 * x + 2] = src[3 * x];
      }
    } else {  // GREY, RGB3: rows as they are
      std::memcpy(out.ptr<uint8_t>(y), src, row);
    }
  }
  return true;
}

}  // namespace noctua::capture
