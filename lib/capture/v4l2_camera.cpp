#include "capture/v4l2_camera.hpp"

#include <fcntl.h>
#include <libv4l2.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "capture/frame_pool.hpp"
#include "capture/v4l2_format.hpp"
#include "core/error.hpp"

namespace noctua::capture {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Buffers the driver cycles through: enough that a frame being converted does
// not stall the next one at 100+ fps.
constexpr uint32_t kBuffers = 4;

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = v4l2_ioctl(fd, request, arg);
  while (r == -1 && errno == EINTR);
  return r;
}

std::string errno_text(int e) { return std::strerror(e); }

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// V4L2_CID_EXPOSURE_AUTO's menu (enum v4l2_exposure_auto_type).
std::string exposure_mode(int32_t v) {
  switch (v) {
    case V4L2_EXPOSURE_AUTO:
      return "auto";
    case V4L2_EXPOSURE_MANUAL:
      return "manual";
    case V4L2_EXPOSURE_SHUTTER_PRIORITY:
      return "shutter_priority";
    case V4L2_EXPOSURE_APERTURE_PRIORITY:
      return "aperture_priority";
  }
  return std::to_string(v);
}

int64_t now_ns(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

std::string text32(const uint8_t* s, size_t n) {
  return std::string(reinterpret_cast<const char*>(s), strnlen(reinterpret_cast<const char*>(s), n));
}

// An open device node; closes on destruction.
class DeviceFd {
 public:
  explicit DeviceFd(const std::string& path) : fd_(v4l2_open(path.c_str(), O_RDWR | O_NONBLOCK)), errno_(errno) {}
  ~DeviceFd() {
    if (fd_ >= 0) v4l2_close(fd_);
  }
  DeviceFd(const DeviceFd&) = delete;
  DeviceFd& operator=(const DeviceFd&) = delete;
  int get() const { return fd_; }
  int open_errno() const { return errno_; }

 private:
  int fd_;
  int errno_;
};

struct Capabilities {
  std::string card, driver, bus;
  uint32_t caps = 0;
};

// Why a node with these QUERYCAP answers cannot be captured from ("" if it can).
std::string capture_problem(const v4l2_capability& cap, Capabilities& c) {
  c.card = text32(cap.card, sizeof cap.card);
  c.driver = text32(cap.driver, sizeof cap.driver);
  c.bus = text32(cap.bus_info, sizeof cap.bus_info);
  // device_caps describes this node; capabilities the whole physical device.
  c.caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(c.caps & V4L2_CAP_VIDEO_CAPTURE))
    return (c.caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? "a multi-planar capture device, which is not supported"
                                                    : "not a video capture device";
  if (!(c.caps & V4L2_CAP_STREAMING)) return "a capture device without streaming I/O";
  return "";
}

// QUERYCAP; "" when `fd` is a single-planar streaming capture device, else why not.
std::string query_capture(int fd, Capabilities& c) {
  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) return "not a V4L2 device (VIDIOC_QUERYCAP: " + errno_text(errno) + ")";
  return capture_problem(cap, c);
}

struct OpenFailure {
  bool capture_node;  // false: a node of another kind, which listings leave out
  std::string why;
};

// Why v4l2_open failed (errno `e`). libv4l2 fails with ENOTTY when QUERYCAP
// does, and also on V4L2 nodes that are no capture devices (a UVC camera's
// metadata node answers libv4l2's G_FMT with EINVAL): those are told apart by
// asking the node itself, without libv4l2.
OpenFailure explain_open_failure(const std::string& path, int e) {
  if (e == ENOTTY) return {false, "not a V4L2 device"};
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd >= 0) {
    v4l2_capability cap{};
    const bool v4l2 = ::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0;
    ::close(fd);
    Capabilities c;
    if (!v4l2) return {false, "not a V4L2 device"};
    if (std::string why = capture_problem(cap, c); !why.empty()) return {false, why};
  }
  return {true, "cannot open the V4L2 device: " + errno_text(e)};
}

// Settings V4L2 has no standard control for, refused before the device is opened.
const CameraConfig& refuse_unsupported(const CameraConfig& config) {
  auto refuse = [&](const std::string& key, const std::string& value, const std::string& why) {
    throw_usage("camera " + config.name, config.id, key, value, why);
  };
  if (config.gain_db)
    refuse("gain_db", number_text(*config.gain_db),
           "V4L2 gain (V4L2_CID_GAIN) is in device units, not dB; leave gain_db out and set the gain with "
           "v4l2-ctl --set-ctrl gain=N (applied settings report it as gain_raw)");
  if (config.trigger != "free-run") refuse("trigger", config.trigger, "V4L2 cameras run free (\"free-run\" only)");
  if (config.packet_size) refuse("packet_size", std::to_string(*config.packet_size), "a GigE Vision setting");
  if (config.packet_timeout_ms)
    refuse("packet_timeout_ms", std::to_string(*config.packet_timeout_ms), "a GigE Vision setting");
  if (config.frame_retention_ms)
    refuse("frame_retention_ms", std::to_string(*config.frame_retention_ms), "a GigE Vision setting");
  return config;
}

std::vector<V4l2IntervalRange> enumerate_intervals(int fd, uint32_t fourcc, uint32_t w, uint32_t h) {
  std::vector<V4l2IntervalRange> out;
  for (uint32_t i = 0;; ++i) {
    v4l2_frmivalenum e{};
    e.index = i;
    e.pixel_format = fourcc;
    e.width = w;
    e.height = h;
    if (xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &e) < 0) break;
    auto frac = [](const v4l2_fract& f) { return V4l2Fraction{f.numerator, f.denominator}; };
    if (e.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      out.push_back(V4l2IntervalRange::discrete(frac(e.discrete)));
    } else {
      out.push_back({e.type == V4L2_FRMIVAL_TYPE_STEPWISE ? V4l2IntervalRange::Kind::kStepwise
                                                          : V4l2IntervalRange::Kind::kContinuous,
                     frac(e.stepwise.min), frac(e.stepwise.max), frac(e.stepwise.step)});
      break;  // a stepwise or continuous answer is the only one
    }
  }
  return out;
}

std::vector<V4l2FormatOffer> enumerate_offers(int fd) {
  std::vector<V4l2FormatOffer> offers;
  for (uint32_t i = 0;; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd, VIDIOC_ENUM_FMT, &d) < 0) break;
    V4l2FormatOffer o;
    o.fourcc = d.pixelformat;
    o.description = text32(d.description, sizeof d.description);
    o.emulated = d.flags & V4L2_FMT_FLAG_EMULATED;
    for (uint32_t k = 0;; ++k) {
      v4l2_frmsizeenum s{};
      s.index = k;
      s.pixel_format = d.pixelformat;
      if (xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) < 0) break;
      V4l2SizeOffer so;
      if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        so.size = V4l2SizeRange::discrete(s.discrete.width, s.discrete.height);
      } else {
        const auto& w = s.stepwise;
        so.size = {
            s.type == V4L2_FRMSIZE_TYPE_STEPWISE ? V4l2SizeRange::Kind::kStepwise : V4l2SizeRange::Kind::kContinuous,
            w.min_width,
            w.max_width,
            w.step_width,
            w.min_height,
            w.max_height,
            w.step_height};
      }
      so.intervals = enumerate_intervals(fd, d.pixelformat, so.size.max_width, so.size.max_height);
      o.sizes.push_back(so);
      if (s.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;  // a range is the only answer
    }
    offers.push_back(o);
  }
  return offers;
}

V4l2Current read_current(int fd) {
  V4l2Current c;
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_G_FMT, &f) == 0) {
    c.fourcc = f.fmt.pix.pixelformat;
    c.width = f.fmt.pix.width;
    c.height = f.fmt.pix.height;
  }
  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_G_PARM, &p) == 0 && p.parm.capture.timeperframe.numerator > 0 &&
      p.parm.capture.timeperframe.denominator > 0)
    c.interval = V4l2Fraction{p.parm.capture.timeperframe.numerator, p.parm.capture.timeperframe.denominator};
  return c;
}

// The control's range, nullopt when the device has none (or it is disabled).
std::optional<v4l2_queryctrl> query_control(int fd, uint32_t id) {
  v4l2_queryctrl q{};
  q.id = id;
  if (xioctl(fd, VIDIOC_QUERYCTRL, &q) < 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) return std::nullopt;
  return q;
}

std::optional<int32_t> get_control(int fd, uint32_t id) {
  v4l2_control c{};
  c.id = id;
  if (xioctl(fd, VIDIOC_G_CTRL, &c) < 0) return std::nullopt;
  return c.value;
}

double rate_hz(const V4l2Fraction& interval) { return double(interval.denominator) / interval.numerator; }

json offers_json(const std::vector<V4l2FormatOffer>& offers) {
  json formats = json::array();
  for (const auto& o : offers) {
    json sizes = json::array();
    for (const auto& s : o.sizes) {
      json rates = json::array();
      for (const auto& r : s.intervals) {
        if (r.kind == V4l2IntervalRange::Kind::kDiscrete)
          rates.push_back(rate_hz(r.min));
        else
          rates.push_back(json::array({rate_hz(r.max), rate_hz(r.min)}));  // [slowest, fastest]
      }
      sizes.push_back({{"size", s.size.describe()}, {"frame_rate_hz", rates}});
    }
    formats.push_back({{"pixel_format", fourcc_display(o.fourcc)},
                       {"description", o.description},
                       {"emulated", o.emulated},
                       {"supported", is_supported_v4l2_format(o.fourcc)},
                       {"sizes", sizes}});
  }
  return formats;
}

class V4l2Camera final : public CameraSource {
 public:
  explicit V4l2Camera(const CameraConfig& config);
  ~V4l2Camera() override { stop(); }
  std::string describe() const override { return "v4l2:" + caps_.card + " (" + config_.id + ")"; }
  void start() override;
  std::optional<RawFrame> next(std::chrono::milliseconds timeout) override;
  void stop() override;
  SourceStats stats() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
  }
  json applied_settings() const override;

 private:
  [[noreturn]] void usage(const std::string& key, const std::string& value, const std::string& what) const {
    throw_usage(stage_, config_.id, key, value, what);
  }
  [[noreturn]] void runtime(const std::string& what) const { throw_runtime(stage_, config_.id, what); }
  void set_format(const V4l2Choice& choice);
  void set_exposure(double us);

  struct Mapped {
    void* start = MAP_FAILED;
    size_t length = 0;
  };

  CameraConfig config_;
  std::string stage_;
  DeviceFd fd_;
  Capabilities caps_;
  V4l2Layout layout_;
  bool emulated_ = false;
  std::vector<Mapped> buffers_;
  bool streaming_ = false;
  // Buffer timestamps are CLOCK_MONOTONIC (else: host time at dequeue); known
  // from start() on, read by applied_settings() on any thread.
  enum Timestamps { kUnknown, kDevice, kHost };
  std::atomic<int> timestamps_{kUnknown};
  std::optional<uint64_t> last_sequence_;
  std::optional<double> exposure_us_;  // manual exposure read back at start
  FramePool pool_;  // frame images, reused once the writer has let them go
  mutable std::mutex mutex_;  // stats_ (read by other threads)
  SourceStats stats_;
};

V4l2Camera::V4l2Camera(const CameraConfig& config)
    : config_(refuse_unsupported(config)), stage_("camera " + config.name), fd_(config.id) {
  if (fd_.get() < 0) runtime(explain_open_failure(config.id, fd_.open_errno()).why);
  if (const std::string why = query_capture(fd_.get(), caps_); !why.empty()) runtime(why);
  const V4l2Choice choice = negotiate_v4l2_format(enumerate_offers(fd_.get()), read_current(fd_.get()), config);
  set_format(choice);
  if (config.exposure_us) set_exposure(*config.exposure_us);
}

void V4l2Camera::set_format(const V4l2Choice& choice) {
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.pixelformat = choice.fourcc;
  f.fmt.pix.width = choice.width;
  f.fmt.pix.height = choice.height;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_.get(), VIDIOC_S_FMT, &f) < 0)
    runtime("VIDIOC_S_FMT " + fourcc_display(choice.fourcc) + " " + std::to_string(choice.width) + "x" +
            std::to_string(choice.height) + ": " + errno_text(errno) +
            (errno == EBUSY ? " (another program is streaming from it)" : ""));
  const auto& p = f.fmt.pix;
  if (p.pixelformat != choice.fourcc)
    runtime("the driver set " + fourcc_display(p.pixelformat) + " instead of " + fourcc_display(choice.fourcc));
  // Interlaced fields would interleave two instants in one image.
  if (p.field != V4L2_FIELD_NONE)
    runtime("the driver delivers interlaced fields (field " + std::to_string(p.field) + ")");
  layout_ = {p.pixelformat, p.width, p.height, p.bytesperline};
  emulated_ = choice.emulated;

  if (!choice.interval) return;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const bool settable =
      xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME);
  if (!settable) {
    if (config_.frame_rate_hz)
      usage("frame_rate_hz", number_text(*config_.frame_rate_hz),
            "the device cannot set its frame rate (no V4L2_CAP_TIMEPERFRAME)");
    return;  // keeping the device's own rate, as asked
  }
  parm.parm.capture.timeperframe = {choice.interval->numerator, choice.interval->denominator};
  if (xioctl(fd_.get(), VIDIOC_S_PARM, &parm) < 0) runtime("VIDIOC_S_PARM: " + errno_text(errno));
}

void V4l2Camera::set_exposure(double us) {
  const std::string value = number_text(us);
  const auto range = query_control(fd_.get(), V4L2_CID_EXPOSURE_ABSOLUTE);
  if (!range) usage("exposure_us", value, "the device has no V4L2_CID_EXPOSURE_ABSOLUTE control");
  const long units = std::lround(us / 100.0);  // the control counts 100 us
  if (units < range->minimum || units > range->maximum)
    usage("exposure_us", value,
          "outside the device's range [" + std::to_string(int64_t(range->minimum) * 100) + ", " +
              std::to_string(int64_t(range->maximum) * 100) + "] us");
  // Auto exposure owns the absolute control until it is switched to manual.
  if (query_control(fd_.get(), V4L2_CID_EXPOSURE_AUTO)) {
    v4l2_control c{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL};
    if (xioctl(fd_.get(), VIDIOC_S_CTRL, &c) < 0)
      usage("exposure_us", value, "cannot switch V4L2_CID_EXPOSURE_AUTO to manual: " + errno_text(errno));
  }
  v4l2_control c{V4L2_CID_EXPOSURE_ABSOLUTE, int32_t(units)};
  if (xioctl(fd_.get(), VIDIOC_S_CTRL, &c) < 0)
    usage("exposure_us", value, "VIDIOC_S_CTRL exposure_absolute: " + errno_text(errno));
}

void V4l2Camera::start() {
  if (streaming_) runtime("start() while streaming");
  v4l2_requestbuffers req{};
  req.count = kBuffers;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_.get(), VIDIOC_REQBUFS, &req) < 0) runtime("VIDIOC_REQBUFS: " + errno_text(errno));
  buffers_.assign(req.count, Mapped{});  // from here on stop() gives them back
  // With one buffer the driver has nowhere to write while we convert.
  if (req.count < 2) {
    stop();
    runtime("the driver granted " + std::to_string(req.count) + " buffer(s), at least 2 are needed");
  }
  auto fail = [&](const std::string& what) {
    const std::string message = what + ": " + errno_text(errno);
    stop();
    runtime(message);
  };
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &b) < 0) fail("VIDIOC_QUERYBUF");
    timestamps_ = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC ? kDevice : kHost;
    void* p = v4l2_mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), b.m.offset);
    if (p == MAP_FAILED) fail("v4l2_mmap");
    buffers_[i] = {p, b.length};
    if (xioctl(fd_.get(), VIDIOC_QBUF, &b) < 0) fail("VIDIOC_QBUF");
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  streaming_ = true;
  if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) < 0) fail("VIDIOC_STREAMON");
  last_sequence_.reset();
  exposure_us_.reset();
  const auto mode = get_control(fd_.get(), V4L2_CID_EXPOSURE_AUTO);
  if (!mode || *mode == V4L2_EXPOSURE_MANUAL)
    if (const auto units = get_control(fd_.get(), V4L2_CID_EXPOSURE_ABSOLUTE)) exposure_us_ = *units * 100.0;
}

void V4l2Camera::stop() {
  // Errors are ignored: after an unplug every call fails, and stop() must not.
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  if (buffers_.empty()) return;
  for (const auto& b : buffers_)
    if (b.start != MAP_FAILED) v4l2_munmap(b.start, b.length);
  buffers_.clear();
  v4l2_requestbuffers req{};
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  xioctl(fd_.get(), VIDIOC_REQBUFS, &req);  // count 0 frees the driver's buffers
}

std::optional<RawFrame> V4l2Camera::next(std::chrono::milliseconds timeout) {
  if (!streaming_) runtime("next() before start()");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd_.get(), POLLIN, 0};
    const int r = poll(&p, 1, int(std::max<int64_t>(0, left.count())));
    if (r < 0) {
      if (errno == EINTR) continue;
      runtime("poll: " + errno_text(errno));
    }
    if (r == 0) return std::nullopt;
    // Buffers are always queued while streaming, so an error here means the device is gone.
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) throw DeviceLost(describe() + ": device lost (poll error)");

    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_.get(), VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN) continue;  // woken, but libv4l2 had no complete frame yet
      if (errno == ENODEV || errno == EIO)
        throw DeviceLost(describe() + ": device lost (VIDIOC_DQBUF: " + errno_text(errno) + ")");
      runtime("VIDIOC_DQBUF: " + errno_text(errno));
    }
    RawFrame f;
    f.host_ns = now_ns(CLOCK_REALTIME);
    f.device_ns = timestamps_ == kDevice
                      ? int64_t(b.timestamp.tv_sec) * 1000000000 + int64_t(b.timestamp.tv_usec) * 1000
                      : now_ns(CLOCK_MONOTONIC);
    // The 32-bit sequence extended to 64 bits; a driver that does not count
    // (the sequence stays put) gets consecutive ids and no misses.
    uint64_t missed = 0;
    if (!last_sequence_) {
      f.frame_id = b.sequence;
    } else {
      const uint32_t step = b.sequence - uint32_t(*last_sequence_);
      f.frame_id = *last_sequence_ + std::max<uint32_t>(step, 1);
      if (step > 1) missed = step - 1;
    }
    last_sequence_ = f.frame_id;

    cv::Mat image = pool_.acquire(int(layout_.height), int(layout_.width), v4l2_output_type(layout_.fourcc));
    const bool complete =
        b.index < buffers_.size() && !(b.flags & V4L2_BUF_FLAG_ERROR) &&
        convert_v4l2_frame(static_cast<const uint8_t*>(buffers_[b.index].start), b.bytesused, layout_, image);
    if (xioctl(fd_.get(), VIDIOC_QBUF, &b) < 0) {
      if (errno == ENODEV || errno == EIO)
        throw DeviceLost(describe() + ": device lost (VIDIOC_QBUF: " + errno_text(errno) + ")");
      runtime("VIDIOC_QBUF: " + errno_text(errno));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.missed += missed;
      if (complete)
        ++stats_.delivered;
      else
        ++stats_.incomplete;
    }
    if (!complete) continue;
    f.camera = config_.name;
    f.image = image;
    f.bit_depth = v4l2_bit_depth(layout_.fourcc);
    f.pixel_format = fourcc_display(layout_.fourcc);
    f.exposure_us = exposure_us_;
    return f;
  }
}

json V4l2Camera::applied_settings() const {
  json j = {{"backend", "v4l2"},     {"id", config_.id},      {"card", caps_.card},   {"driver", caps_.driver},
            {"bus_info", caps_.bus}, {"trigger", "free-run"}, {"emulated", emulated_}};
  const int fd = fd_.get();
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_G_FMT, &f) == 0) {
    j["pixel_format"] = fourcc_display(f.fmt.pix.pixelformat);
    j["width"] = f.fmt.pix.width;
    j["height"] = f.fmt.pix.height;
    j["bytes_per_line"] = f.fmt.pix.bytesperline;
  }
  const V4l2Current current = read_current(fd);
  if (current.interval) j["frame_rate_hz"] = rate_hz(*current.interval);
  if (const auto mode = get_control(fd, V4L2_CID_EXPOSURE_AUTO)) j["exposure_auto"] = exposure_mode(*mode);
  if (const auto units = get_control(fd, V4L2_CID_EXPOSURE_ABSOLUTE)) j["exposure_us"] = *units * 100.0;
  if (const auto gain = get_control(fd, V4L2_CID_GAIN)) j["gain_raw"] = *gain;
  if (timestamps_ != kUnknown)
    j["timestamps"] = timestamps_ == kDevice ? "device (CLOCK_MONOTONIC)" : "host (CLOCK_MONOTONIC at dequeue)";
  return j;
}

// /dev/videoN paths in the order of N.
std::vector<std::string> video_nodes() {
  std::vector<std::pair<long, std::string>> nodes;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("video", 0) != 0 || name.size() == 5) continue;
    const std::string digits = name.substr(5);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    nodes.emplace_back(std::stol(digits), e.path().string());
  }
  std::sort(nodes.begin(), nodes.end());
  std::vector<std::string> paths;
  for (auto& n : nodes) paths.push_back(n.second);
  return paths;
}

}  // namespace

std::unique_ptr<CameraSource> open_v4l2_camera(const CameraConfig& config) {
  return std::make_unique<V4l2Camera>(config);
}

std::vector<CameraInfo> list_v4l2_cameras() {
  std::vector<CameraInfo> out;
  for (const auto& path : video_nodes()) {
    CameraInfo info;
    info.backend = "v4l2";
    info.id = path;
    DeviceFd fd(path);
    if (fd.get() < 0) {
      const OpenFailure failure = explain_open_failure(path, fd.open_errno());
      if (!failure.capture_node) continue;  // metadata, output or non-V4L2 nodes
      info.features = {{"error", failure.why}};
      out.push_back(info);
      continue;
    }
    Capabilities caps;
    if (!query_capture(fd.get(), caps).empty()) continue;  // metadata, output or non-V4L2 nodes
    info.model = caps.card;
    info.vendor = caps.driver;
    info.address = caps.bus;
    const auto offers = enumerate_offers(fd.get());
    json formats = json::array();
    for (const auto& o : offers) formats.push_back(fourcc_display(o.fourcc));
    info.features = {{"pixel_formats", formats}, {"formats", offers_json(offers)}, {"triggers", {"free-run"}}};
    const V4l2Current current = read_current(fd.get());
    info.features["width"] = current.width;
    info.features["height"] = current.height;
    double slowest = 0, fastest = 0;
    for (const auto& o : offers)
      for (const auto& s : o.sizes)
        for (const auto& r : s.intervals) {
          const double lo = rate_hz(r.max), hi = rate_hz(r.min);
          slowest = slowest == 0 ? lo : std::min(slowest, lo);
          fastest = std::max(fastest, hi);
        }
    if (fastest > 0) info.features["frame_rate_hz"] = {slowest, fastest};
    if (current.interval) info.features["current_frame_rate_hz"] = rate_hz(*current.interval);
    if (const auto q = query_control(fd.get(), V4L2_CID_EXPOSURE_ABSOLUTE))
      info.features["exposure_us"] = {int64_t(q->minimum) * 100, int64_t(q->maximum) * 100};
    if (const auto q = query_control(fd.get(), V4L2_CID_GAIN)) info.features["gain_raw"] = {q->minimum, q->maximum};
    out.push_back(info);
  }
  return out;
}

}  // namespace noctua::capture
