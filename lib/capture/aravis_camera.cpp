#include "capture/aravis_camera.hpp"

#include <arv.h>
#include <arpa/inet.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <sstream>
#include <thread>

#include "capture/aravis_pixel_format.hpp"
#include "capture/frame_id_tracker.hpp"
#include "capture/frame_pool.hpp"
#include "capture/gvcp_probe.hpp"
#include "core/error.hpp"

namespace noctua::capture {
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kAravisStage = "aravis";
// A stream silent this long gets the device probed (and probed again after each
// further silent second): short enough to stop within ~2 s of a camera dying,
// long enough that a probe per second costs nothing.
constexpr auto kSilence = std::chrono::seconds(1);
// next() waits in slices of this length so that silence is noticed while a
// caller waits with a long timeout.
constexpr auto kSlice = std::chrono::milliseconds(200);
constexpr auto kTemperaturePeriod = std::chrono::seconds(1);

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s.empty() ? "none" : s;
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Owns a GError and frees it, so that every early exit (a throw) cleans up.
class GErr {
 public:
  GErr() = default;
  ~GErr() { clear(); }
  GErr(const GErr&) = delete;
  GErr& operator=(const GErr&) = delete;
  GError** out() {
    clear();
    return &e_;
  }
  explicit operator bool() const { return e_ != nullptr; }
  std::string message() const { return e_ && e_->message ? e_->message : "unknown error"; }

 private:
  void clear() {
    if (e_) g_error_free(e_);
    e_ = nullptr;
  }
  GError* e_ = nullptr;
};

// The strings of an arv_camera_dup_* call: `dup(&n)` returns the array and its
// length; the array (not the strings, which Aravis owns) is freed here.
template <class Dup>
std::vector<std::string> dup_strings(Dup dup) {
  guint n = 0;
  const char** items = dup(&n);
  std::vector<std::string> out;
  for (guint i = 0; items && i < n; ++i)
    if (items[i]) out.emplace_back(items[i]);
  g_free(items);
  return out;
}

// Aravis keeps one process-wide device list; discovery and opening are serialised.
std::mutex& discovery_mutex() {
  static std::mutex m;
  return m;
}

struct Found {
  std::string id, physical_id, serial, vendor, model, address, protocol;
};

std::string text(const char* s) { return s ? s : ""; }

// The devices of the last discovery, or of a fresh one (about 1 s for GigE Vision).
std::vector<Found> discovered(bool refresh) {
  if (refresh) arv_update_device_list();
  std::vector<Found> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i)
    out.push_back({text(arv_get_device_id(i)), text(arv_get_device_physical_id(i)), text(arv_get_device_serial_nbr(i)),
                   text(arv_get_device_vendor(i)), text(arv_get_device_model(i)), text(arv_get_device_address(i)),
                   text(arv_get_device_protocol(i))});
  return out;
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

int64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

// Releases the Aravis objects of a camera that is gone, on a detached thread:
// disposing of a dead GigE Vision device waits for its register writes and its
// heartbeat thread to time out (~10 s measured), which would hold up the
// session's clean stop and then the process's exit. A process that exits first
// takes the objects (and the sockets) with it; nothing else refers to them.
void release_in_background(std::vector<gpointer> objects) {
  std::thread([objects = std::move(objects)] {
    for (gpointer o : objects) g_object_unref(o);
  }).detach();
}

bool feature_available(ArvCamera* cam, const char* feature) {
  GErr e;
  const bool yes = arv_camera_is_feature_available(cam, feature, e.out());
  return yes && !e;
}

class AravisCamera final : public CameraSource {
 public:
  AravisCamera(const CameraConfig& config, ArvCamera* camera, Found found)
      : config_(config), found_(std::move(found)), camera_(camera), device_(arv_camera_get_device(camera)) {
    is_gv_ = arv_camera_is_gv_device(camera_);
    label_ = "camera \"" + config_.name + "\" (" + found_.id + ")";
    lost_handler_ = g_signal_connect(device_, "control-lost", G_CALLBACK(&AravisCamera::on_control_lost), this);
    try {
      configure();
      create_stream();
      read_back();
    } catch (...) {
      release();
      throw;
    }
  }
  ~AravisCamera() override {
    stop();
    release();
  }
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  std::string describe() const override { return "aravis:" + found_.id + " (" + found_.address + ")"; }

  void start() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (streaming_) return;
    if (lost_) throw DeviceLost(describe() + ": the camera is gone");
    if (!stream_) create_stream();
    GErr e;
    arv_camera_start_acquisition(camera_, e.out());
    if (e) throw_runtime(kAravisStage, label_, "cannot start acquisition: " + e.message());
    streaming_ = true;
    last_seen_ = last_probe_ = Clock::now();
  }

  std::optional<RawFrame> next(std::chrono::milliseconds timeout) override {
    if (!streaming_) throw_runtime(kAravisStage, label_, "next() called before start()");
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      // Set by the heartbeat's control-lost signal or by a failed software trigger's probe.
      if (lost_) throw DeviceLost(describe() + ": the camera no longer answers");
      const auto now = Clock::now();
      const auto slice = std::clamp(std::chrono::duration_cast<std::chrono::microseconds>(deadline - now),
                                    std::chrono::microseconds(0), std::chrono::microseconds(kSlice));
      ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(slice.count()));
      const auto after = Clock::now();
      if (buffer) {
        last_seen_ = after;
        std::optional<RawFrame> frame;
        try {
          frame = take(buffer);
        } catch (...) {
          arv_stream_push_buffer(stream_, buffer);
          throw;
        }
        arv_stream_push_buffer(stream_, buffer);
        update_stream_counters();
        if (frame) return frame;
      } else if (after - last_seen_ >= kSilence && after - last_probe_ >= kSilence) {
        last_probe_ = after;
        if (!device_answers()) {
          lost_ = true;
          throw DeviceLost(describe() + ": no frames for " +
                           number(std::chrono::duration<double>(after - last_seen_).count()) +
                           " s and the camera does not answer");
        }
      }
      if (after >= deadline) return std::nullopt;
    }
  }

  void stop() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (streaming_) {
      // A dead camera would only make each command time out (2.5 s apiece).
      if (!lost_) {
        GErr e;
        arv_camera_stop_acquisition(camera_, e.out());
      }
      streaming_ = false;
    }
    if (stream_) {
      if (lost_) release_in_background({stream_});
      else g_object_unref(stream_);
      stream_ = nullptr;
      // No late frame can arrive any more: the pending gaps are final.
      ids_.finish();
      missed_ = ids_.missed();
    }
  }

  SourceStats stats() const override {
    SourceStats s;
    s.delivered = delivered_;
    s.incomplete = incomplete_;
    s.missed = missed_;
    s.resent_packets = resent_packets_;
    s.missing_packets = missing_packets_;
    return s;
  }

  void software_trigger() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!streaming_ || lost_ || config_.trigger != "software") return;
    GErr e;
    arv_camera_software_trigger(camera_, e.out());
    if (!e) return;
    // A trigger that fails because the camera died is reported by next() as DeviceLost.
    if (!device_answers()) {
      lost_ = true;
      return;
    }
    throw_runtime(kAravisStage, label_, "software trigger failed: " + e.message());
  }

  json applied_settings() const override { return applied_; }

 private:
  static void on_control_lost(ArvDevice*, gpointer self) {
    // Runs on Aravis's heartbeat thread: only the flag is touched here.
    static_cast<AravisCamera*>(self)->lost_ = true;
  }

  [[noreturn]] void reject(const std::string& key, const std::string& value, const std::string& why) const {
    throw_usage(kAravisStage, label_, key, value, why);
  }
  void check(const GErr& e, const std::string& key, const std::string& value) const {
    if (e) reject(key, value, "the camera refused it: " + e.message());
  }
  bool has(const char* feature) const { return feature_available(camera_, feature); }

  void configure() {
    configure_pixel_format();
    configure_size("width", "Width", config_.width);
    configure_size("height", "Height", config_.height);
    GErr e;
    if (config_.exposure_us) {
      const double v = *config_.exposure_us;
      if (!arv_camera_is_exposure_time_available(camera_, e.out()) || e)
        reject("exposure_us", number(v), "the camera has no exposure time feature");
      // An automatic exposure would overwrite the value at once.
      if (has("ExposureAuto")) arv_camera_set_exposure_time_auto(camera_, ARV_AUTO_OFF, e.out());
      check_bounds("exposure_us", v, [&](double* lo, double* hi, GError** err) {
        arv_camera_get_exposure_time_bounds(camera_, lo, hi, err);
      });
      arv_camera_set_exposure_time(camera_, v, e.out());
      check(e, "exposure_us", number(v));
    }
    if (config_.gain_db) {
      const double v = *config_.gain_db;
      // GainRaw is in device units, not dB: writing the dB value there would lie.
      if (!has("Gain"))
        reject("gain_db", number(v), has("GainRaw") ? "the camera has no \"Gain\" feature in dB (only \"GainRaw\", in device units)"
                                                    : "the camera has no gain feature");
      if (has("GainAuto")) arv_camera_set_gain_auto(camera_, ARV_AUTO_OFF, e.out());
      check_bounds("gain_db", v, [&](double* lo, double* hi, GError** err) {
        arv_camera_get_float_bounds(camera_, "Gain", lo, hi, err);
      });
      arv_camera_set_float(camera_, "Gain", v, e.out());
      check(e, "gain_db", number(v));
    }
    // Before the trigger: Aravis's frame-rate setter switches the FrameStart trigger off.
    if (config_.frame_rate_hz) {
      const double v = *config_.frame_rate_hz;
      if (!arv_camera_is_frame_rate_available(camera_, e.out()) || e)
        reject("frame_rate_hz", number(v), "the camera has no frame rate feature");
      check_bounds("frame_rate_hz", v, [&](double* lo, double* hi, GError** err) {
        arv_camera_get_frame_rate_bounds(camera_, lo, hi, err);
      });
      arv_camera_set_frame_rate(camera_, v, e.out());
      check(e, "frame_rate_hz", number(v));
    }
    configure_trigger();
    configure_transport();
    if (has("AcquisitionMode")) {
      arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, e.out());
      if (e) throw_runtime(kAravisStage, label_, "cannot select continuous acquisition: " + e.message());
    }
    has_temperature_ = has("DeviceTemperature");
  }

  void configure_pixel_format() {
    GErr e;
    const auto offered =
        dup_strings([&](guint* n) { return arv_camera_dup_available_pixel_formats_as_strings(camera_, n, e.out()); });
    std::vector<std::string> usable;
    for (const auto& o : offered)
      if (pixel_format_by_name(o)) usable.push_back(o);
    const std::string& want = config_.pixel_format;
    if (!want.empty()) {
      if (std::find(offered.begin(), offered.end(), want) == offered.end())
        reject("pixel_format", want, "the camera offers " + join(offered));
      if (!pixel_format_by_name(want))
        reject("pixel_format", want, "packed and other formats that need unpacking are not supported; use one of " + join(usable));
      arv_camera_set_pixel_format_from_string(camera_, want.c_str(), e.out());
      check(e, "pixel_format", want);
    }
    const ArvPixelFormat current = arv_camera_get_pixel_format(camera_, e.out());
    if (e) throw_runtime(kAravisStage, label_, "cannot read the pixel format: " + e.message());
    format_ = pixel_format_by_value(static_cast<uint32_t>(current));
    if (!format_) {
      const char* name = arv_camera_get_pixel_format_as_string(camera_, e.out());
      reject("pixel_format", want.empty() ? text(name) : want,
             "the camera's current format is not supported (packed or unknown); set pixel_format to one of " + join(usable));
    }
  }

  void configure_size(const char* key, const char* feature, const std::optional<int>& value) {
    if (!value) return;
    GErr e;
    gint64 lo = 0, hi = 0;
    arv_camera_get_integer_bounds(camera_, feature, &lo, &hi, e.out());
    if (e) reject(key, std::to_string(*value), std::string("the camera has no ") + feature + " feature");
    if (*value < lo || *value > hi)
      reject(key, std::to_string(*value), "outside the camera's range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    arv_camera_set_integer(camera_, feature, *value, e.out());
    check(e, key, std::to_string(*value));
  }

  template <class Bounds>
  void check_bounds(const std::string& key, double v, Bounds bounds) const {
    GErr e;
    double lo = 0, hi = 0;
    bounds(&lo, &hi, e.out());
    if (!e && (v < lo || v > hi)) reject(key, number(v), "outside the camera's range [" + number(lo) + ", " + number(hi) + "]");
  }

  void configure_trigger() {
    GErr e;
    if (config_.trigger == "free-run") {
      // A camera without trigger features runs free already.
      if (has("TriggerMode")) {
        arv_camera_clear_triggers(camera_, e.out());
        check(e, "trigger", config_.trigger);
      }
      return;
    }
    if (config_.trigger == "software") {
      if (!arv_camera_is_software_trigger_supported(camera_, e.out()) || e)
        reject("trigger", config_.trigger, "the camera has no software trigger");
      arv_camera_set_trigger(camera_, "Software", e.out());
      check(e, "trigger", config_.trigger);
      return;
    }
    const auto sources =
        dup_strings([&](guint* n) { return arv_camera_dup_available_trigger_sources(camera_, n, e.out()); });
    if (std::find(sources.begin(), sources.end(), config_.trigger_source) == sources.end())
      reject("trigger_source", config_.trigger_source, "the camera's trigger sources are " + join(sources));
    arv_camera_set_trigger(camera_, config_.trigger_source.c_str(), e.out());
    check(e, "trigger_source", config_.trigger_source);
  }

  void configure_transport() {
    if (!is_gv_) {
      // USB3 Vision has no packets; the resend default (on) means nothing there.
      auto refuse = [&](const char* key, const std::optional<int>& v) {
        if (v) reject(key, std::to_string(*v), "only GigE Vision cameras have this setting (the camera is " + found_.protocol + ")");
      };
      refuse("packet_size", config_.packet_size);
      refuse("packet_timeout_ms", config_.packet_timeout_ms);
      refuse("frame_retention_ms", config_.frame_retention_ms);
      return;
    }
    GErr e;
    if (config_.packet_size) {
      // The size asked for is kept: Aravis would otherwise shrink it when its test packet fails.
      g_object_set(device_, "packet-size-adjustment", ARV_GV_PACKET_SIZE_ADJUSTMENT_NEVER, nullptr);
      arv_camera_gv_set_packet_size(camera_, *config_.packet_size, e.out());
      check(e, "packet_size", std::to_string(*config_.packet_size));
    } else {
      arv_camera_gv_auto_packet_size(camera_, e.out());
      if (e) throw_runtime(kAravisStage, label_, "packet size negotiation failed: " + e.message());
    }
  }

  void create_stream() {
    GErr e;
    stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, e.out());
    if (!stream_) throw_runtime(kAravisStage, label_, "cannot open the stream: " + e.message());
    if (ARV_IS_GV_STREAM(stream_)) {
      g_object_set(stream_, "packet-resend",
                   config_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
      if (config_.packet_timeout_ms)
        g_object_set(stream_, "packet-timeout", static_cast<guint>(*config_.packet_timeout_ms) * 1000u, nullptr);
      if (config_.frame_retention_ms)
        g_object_set(stream_, "frame-retention", static_cast<guint>(*config_.frame_retention_ms) * 1000u, nullptr);
    }
    resent_info_ = missing_info_ = -1;
    for (guint i = 0, n = arv_stream_get_n_infos(stream_); i < n; ++i) {
      const std::string name = text(arv_stream_get_info_name(stream_, i));
      if (name == "n_resent_packets") resent_info_ = static_cast<int>(i);
      if (name == "n_missing_packets") missing_info_ = static_cast<int>(i);
    }
    const guint payload = arv_camera_get_payload(camera_, e.out());
    if (e || payload == 0) throw_runtime(kAravisStage, label_, "cannot read the payload size: " + e.message());
    // Enough buffers to ride out a stall of the reader (~128 MiB, 4..32 buffers).
    const size_t count = std::clamp<size_t>((size_t{128} << 20) / payload, 4, 32);
    for (size_t i = 0; i < count; ++i) arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload));
  }

  // What the device uses after configuring (it may have rounded), for capture.json
  // and for every frame's exposure and gain.
  void read_back() {
    GErr e;
    json a;
    a["device"] = {{"id", found_.id}, {"serial", found_.serial}, {"vendor", found_.vendor},
                   {"model", found_.model}, {"address", found_.address}, {"protocol", found_.protocol}};
    a["pixel_format"] = format_->name;
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(camera_, &x, &y, &w, &h, e.out());
    if (!e) {
      a["width"] = w;
      a["height"] = h;
      a["offset_x"] = x;
      a["offset_y"] = y;
    }
    if (arv_camera_is_exposure_time_available(camera_, e.out()) && !e) {
      const double v = arv_camera_get_exposure_time(camera_, e.out());
      if (!e) {
        exposure_us_ = v;
        a["exposure_us"] = v;
      }
    }
    if (has("Gain")) {
      const double v = arv_camera_get_float(camera_, "Gain", e.out());
      if (!e) {
        gain_db_ = v;
        a["gain_db"] = v;
      }
    } else if (has("GainRaw")) {
      const gint64 v = arv_camera_get_integer(camera_, "GainRaw", e.out());
      if (!e) a["gain_raw"] = v;
    }
    if (arv_camera_is_frame_rate_available(camera_, e.out()) && !e) {
      const double v = arv_camera_get_frame_rate(camera_, e.out());
      if (!e) a["frame_rate_hz"] = v;
    }
    a["trigger"] = "free-run";
    if (has("TriggerMode")) {
      if (has("TriggerSelector")) arv_camera_set_string(camera_, "TriggerSelector", "FrameStart", e.out());
      const std::string mode = text(arv_camera_get_string(camera_, "TriggerMode", e.out()));
      if (mode == "On") {
        const std::string source = text(arv_camera_get_trigger_source(camera_, e.out()));
        a["trigger"] = source == "Software" ? "software" : "hardware";
        a["trigger_source"] = source;
      }
    }
    if (is_gv_) {
      const guint size = arv_camera_gv_get_packet_size(camera_, e.out());
      if (!e) a["packet_size"] = size;
      guint timeout_us = 0, retention_us = 0;
      ArvGvStreamPacketResend resend = ARV_GV_STREAM_PACKET_RESEND_NEVER;
      g_object_get(stream_, "packet-resend", &resend, "packet-timeout", &timeout_us, "frame-retention", &retention_us, nullptr);
      a["packet_resend"] = resend == ARV_GV_STREAM_PACKET_RESEND_ALWAYS;
      a["packet_timeout_ms"] = timeout_us / 1000.0;
      a["frame_retention_ms"] = retention_us / 1000.0;
    }
    a["temperature"] = has_temperature_;
    applied_ = std::move(a);
  }

  // One buffer off the stream: a complete frame, or nullopt (counted) for a broken one.
  std::optional<RawFrame> take(ArvBuffer* buffer) {
    const guint64 raw_id = arv_buffer_get_frame_id(buffer);
    const auto id = ids_.observe(raw_id);
    if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS ||
        arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE) {
      if (raw_id == 0) ids_.broken_without_id();
      missed_ = ids_.missed();
      ++incomplete_;
      return std::nullopt;
    }
    missed_ = ids_.missed();
    const ArvPixelFormat pf = arv_buffer_get_image_pixel_format(buffer);
    const AravisPixelFormat* f = pixel_format_by_value(static_cast<uint32_t>(pf));
    if (!f) {
      std::ostringstream s;
      s << "the camera sent pixel format 0x" << std::hex << pf << ", not the configured " << format_->name;
      throw_runtime(kAravisStage, label_, s.str());
    }
    const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
    gint x_padding = 0, y_padding = 0;
    arv_buffer_get_image_padding(buffer, &x_padding, &y_padding);
    size_t size = 0;
    const auto* data = static_cast<const uint8_t*>(arv_buffer_get_image_data(buffer, &size));
    const size_t row = static_cast<size_t>(w) * CV_ELEM_SIZE(f->cv_type);
    const size_t stride = row + static_cast<size_t>(std::max(x_padding, 0));
    if (!data || w <= 0 || h <= 0 || size < stride * (h - 1) + row) {
      ++incomplete_;
      return std::nullopt;
    }
    RawFrame frame;
    frame.camera = config_.name;
    frame.frame_id = id.value_or(raw_id);
    frame.device_ns = static_cast<int64_t>(arv_buffer_get_timestamp(buffer));
    const guint64 system_ns = arv_buffer_get_system_timestamp(buffer);
    frame.host_ns = system_ns ? static_cast<int64_t>(system_ns) : realtime_ns();
    frame.image = pool_.acquire(h, w, f->cv_type);
    // Samples are little-endian on the wire (GenICam PFNC), as on the x86/ARM hosts we build for.
    for (int r = 0; r < h; ++r) std::memcpy(frame.image.ptr(r), data + stride * r, row);
    frame.bit_depth = f->bits;
    frame.pixel_format = f->name;
    frame.exposure_us = exposure_us_;
    frame.gain_db = gain_db_;
    frame.temperature_c = temperature();
    ++delivered_;
    return frame;
  }

  std::optional<double> temperature() {
    if (!has_temperature_) return std::nullopt;
    const auto now = Clock::now();
    if (!temperature_read_ || now - *temperature_read_ >= kTemperaturePeriod) {
      temperature_read_ = now;
      GErr e;
      const double v = arv_camera_get_float(camera_, "DeviceTemperature", e.out());
      if (!e) temperature_c_ = v;
    }
    return temperature_c_;
  }

  void update_stream_counters() {
    if (resent_info_ >= 0) resent_packets_ = arv_stream_get_info_uint64(stream_, static_cast<guint>(resent_info_));
    if (missing_info_ >= 0) missing_packets_ = arv_stream_get_info_uint64(stream_, static_cast<guint>(missing_info_));
  }

  bool device_answers() const {
    if (is_gv_) return gvcp_device_answers(found_.address);
    GErr e;
    arv_camera_get_integer(camera_, "Width", e.out());
    return !e;
  }

  void release() {
    // First, so that a late control-lost signal cannot reach a destroyed object.
    if (lost_handler_) g_signal_handler_disconnect(device_, lost_handler_);
    lost_handler_ = 0;
    std::vector<gpointer> objects;
    if (stream_) objects.push_back(stream_);
    if (camera_) objects.push_back(camera_);
    stream_ = nullptr;
    camera_ = nullptr;
    if (lost_) {
      release_in_background(std::move(objects));
    } else {
      for (gpointer o : objects) g_object_unref(o);
    }
  }

  CameraConfig config_;
  Found found_;
  std::string label_;
  ArvCamera* camera_;
  ArvDevice* device_;  // owned by camera_
  ArvStream* stream_ = nullptr;
  bool is_gv_ = false;
  gulong lost_handler_ = 0;
  const AravisPixelFormat* format_ = nullptr;
  json applied_;
  std::optional<double> exposure_us_, gain_db_, temperature_c_;
  bool has_temperature_ = false;
  std::optional<Clock::time_point> temperature_read_;
  int resent_info_ = -1, missing_info_ = -1;

  FramePool pool_;
  FrameIdTracker ids_;
  std::mutex mutex_;  // camera_ and stream_ between software_trigger() and start()/stop()
  std::atomic<bool> streaming_{false}, lost_{false};
  Clock::time_point last_seen_, last_probe_;
  std::atomic<uint64_t> delivered_{0}, incomplete_{0}, missed_{0}, resent_packets_{0}, missing_packets_{0};
};

std::string describe_found(const std::vector<Found>& devices) {
  std::vector<std::string> items;
  for (const auto& d : devices) items.push_back(d.id + " (" + d.address + ")");
  return join(items);
}

json features_of(ArvCamera* cam) {
  json f;
  GErr e;
  std::vector<std::string> usable, other;
  for (const auto& p :
       dup_strings([&](guint* n) { return arv_camera_dup_available_pixel_formats_as_strings(cam, n, e.out()); }))
    (pixel_format_by_name(p) ? usable : other).push_back(p);
  f["pixel_formats"] = usable;
  f["other_pixel_formats"] = other;  // offered, but packed or otherwise not stored as delivered
  double lo = 0, hi = 0;
  if (arv_camera_is_exposure_time_available(cam, e.out()) && !e) {
    arv_camera_get_exposure_time_bounds(cam, &lo, &hi, e.out());
    if (!e) f["exposure_us"] = {lo, hi};
  }
  if (feature_available(cam, "Gain")) {
    arv_camera_get_float_bounds(cam, "Gain", &lo, &hi, e.out());
    if (!e) f["gain_db"] = {lo, hi};
  } else if (feature_available(cam, "GainRaw")) {
    gint64 ilo = 0, ihi = 0;
    arv_camera_get_integer_bounds(cam, "GainRaw", &ilo, &ihi, e.out());
    if (!e) f["gain_raw"] = {ilo, ihi};
  }
  if (arv_camera_is_frame_rate_available(cam, e.out()) && !e) {
    arv_camera_get_frame_rate_bounds(cam, &lo, &hi, e.out());
    if (!e) f["frame_rate_hz"] = {lo, hi};
  }
  std::vector<std::string> triggers = {"free-run"};
  const auto sources = dup_strings([&](guint* n) { return arv_camera_dup_available_trigger_sources(cam, n, e.out()); });
  if (arv_camera_is_software_trigger_supported(cam, e.out()) && !e) triggers.push_back("software");
  if (std::any_of(sources.begin(), sources.end(), [](const std::string& s) { return s != "Software"; }))
    triggers.push_back("hardware");
  f["triggers"] = triggers;
  f["trigger_sources"] = sources;
  gint w = 0, h = 0;
  arv_camera_get_sensor_size(cam, &w, &h, e.out());
  if (!e) {
    f["width"] = w;
    f["height"] = h;
  }
  f["temperature"] = feature_available(cam, "DeviceTemperature");
  return f;
}

}  // namespace

std::unique_ptr<CameraSource> open_aravis_camera(const CameraConfig& config) {
  std::lock_guard<std::mutex> lock(discovery_mutex());
  auto matches = [&](const Found& f) {
    if (!config.serial.empty() && f.serial != config.serial) return false;
    if (!config.id.empty() && f.id != config.id && f.address != config.id && f.physical_id != config.id) return false;
    return true;
  };
  // The last discovery first: opening the second camera of a rig then costs no second one.
  std::vector<Found> devices = discovered(false);
  auto it = std::find_if(devices.begin(), devices.end(), matches);
  bool fresh = false;
  if (it == devices.end()) {
    devices = discovered(true);
    fresh = true;
    it = std::find_if(devices.begin(), devices.end(), matches);
  }
  Found found;
  if (it != devices.end()) {
    found = *it;
  } else if (config.serial.empty() && is_ipv4(config.id)) {
    // Discovery broadcasts do not cross subnets; Aravis can still open a camera by address.
    found.id = found.address = config.id;
  } else {
    std::string wanted = !config.serial.empty() ? "serial \"" + config.serial + "\"" : "";
    if (!config.id.empty()) wanted += (wanted.empty() ? "" : " and ") + std::string("id \"") + config.id + "\"";
    throw Error(ExitCode::kRuntime, std::string(kAravisStage) + ": camera \"" + config.name + "\": no camera with " +
                                        (wanted.empty() ? std::string("any id") : wanted) +
                                        " (found: " + describe_found(devices) + ")");
  }
  GErr e;
  ArvCamera* camera = arv_camera_new(found.id.c_str(), e.out());
  if (!camera && !fresh && it != devices.end()) {
    // The camera may have moved since the last discovery.
    discovered(true);
    camera = arv_camera_new(found.id.c_str(), e.out());
  }
  if (!camera) throw_runtime(kAravisStage, "camera \"" + config.name + "\" (" + found.id + ")", "cannot open: " + e.message());
  if (found.serial.empty()) {
    // Opened by address without discovery: fill in what the device says about itself.
    GErr ignored;
    found.serial = text(arv_camera_get_device_serial_number(camera, ignored.out()));
    found.vendor = text(arv_camera_get_vendor_name(camera, ignored.out()));
    found.model = text(arv_camera_get_model_name(camera, ignored.out()));
    found.protocol = arv_camera_is_gv_device(camera) ? "GigEVision" : "USB3Vision";
  }
  return std::make_unique<AravisCamera>(config, camera, found);
}

std::vector<CameraInfo> list_aravis_cameras() {
  std::lock_guard<std::mutex> lock(discovery_mutex());
  std::vector<CameraInfo> out;
  for (const auto& d : discovered(true)) {
    CameraInfo info;
    info.backend = "aravis";
    info.id = d.id;
    info.serial = d.serial;
    info.vendor = d.vendor;
    info.model = d.model;
    info.address = d.address;
    GErr e;
    ArvCamera* cam = arv_camera_new(d.id.c_str(), e.out());
    if (cam) {
      info.features = features_of(cam);
      g_object_unref(cam);
    } else {
      info.features = {{"error", e.message()}};
    }
    info.features["protocol"] = d.protocol;
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace noctua::capture
