// The Aravis backend against real GigE Vision protocol: arv-fake-gv-camera-0.8
// processes on loopback addresses of a private network namespace.
//
// What the fake camera (Aravis 0.8.26) does, which these tests rely on:
//  - formats BayerBG8/GB8/GR8/RG8, Mono8, RGB8, Mono16; sensor 2048x2048; GainRaw
//    0..10 (no Gain in dB); ExposureTimeAbs 10..1e7 us; AcquisitionFrameRate;
//    TriggerSource Line0 / Software; no DeviceTemperature;
//  - a diagonal ramp: Mono8 (x + y + id) % 255, Mono16 (256 (x + y + id)) % 65535 at
//    gain 0 and 10 ms exposure (the defaults), id the 16-bit block id. Unwrapped
//    ids are congruent to it modulo 255 and 65535, so RawFrame::frame_id checks it;
//  - timestamps are the host's CLOCK_REALTIME (g_get_real_time, microseconds) when it
//    fills the frame, so two fake cameras share one clock;
//  - frames, triggered or free-running, leave on a grid of wall-clock instants: free
//    run at multiples of the frame period, software trigger polled at 25 Hz (a
//    trigger is served at the next multiple of 40 ms, one per tick; before its
//    acquisition runs, an idle fake camera polls every 100 ms off that grid);
//  - -r N drops N per 1000 GVSP packets; it does not serve packet resend requests,
//    so resend on recovers nothing (measured below);
//  - -g FILE serves another GenICam: THERMO adds a DeviceTemperature and a Gain in dB.
#include "capture/aravis_camera.hpp"

#include "capture/gvcp_probe.hpp"

#include <time.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "expect_error.hpp"
#include "fake_gv_cameras.hpp"

namespace noctua::capture {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

enum Cam { kLeft, kRight, kLossy, kDoomed, kThermo };

// The fake camera's GenICam plus what it lacks and real LWIR cores have: a
// DeviceTemperature (constant 36.5 C) and a Gain in dB (a plain stored value).
std::string thermo_genicam() {
  std::string xml = test::fake_camera_genicam();
  const std::string end = "</RegisterDescription>";
  const size_t at = xml.rfind(end);
  if (at == std::string::npos) throw std::runtime_error("fake camera GenICam: no " + end);
  xml.insert(at,
             "<Float Name=\"DeviceTemperature\" NameSpace=\"Standard\"><Value>36.5</Value></Float>\n"
             "<Float Name=\"Gain\" NameSpace=\"Standard\"><Value>0</Value><Min>0</Min><Max>24</Max></Float>\n");
  return xml;
}

class AravisCameraTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // First thing in this process: the private network namespace.
    skip_ = test::enter_private_network();
    if (!skip_.empty()) return;
    try {
      thermo_xml_ = std::filesystem::temp_directory_path() / ("noctua-fake-thermo-" + std::to_string(::getpid()) + ".xml");
      std::ofstream(thermo_xml_) << thermo_genicam();
      cams_ = new test::FakeGvCameras({{"CAML"}, {"CAMR"}, {"LOSSY", 50}, {"DOOMED"}, {"THERMO", 0, thermo_xml_.string()}});
      skip_ = cams_->skip_reason();
    } catch (const std::exception& e) {
      failure_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete cams_;
    cams_ = nullptr;
    std::error_code ignored;
    if (!thermo_xml_.empty()) std::filesystem::remove(thermo_xml_, ignored);
  }
  void SetUp() override {
    if (!failure_.empty()) FAIL() << failure_;
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }

  static CameraConfig config(Cam cam) {
    CameraConfig c;
    c.name = cams_->serial(cam);
    c.backend = "aravis";
    c.id = cams_->id(cam);
    return c;
  }

  static std::string skip_, failure_;
  static std::filesystem::path thermo_xml_;
  static test::FakeGvCameras* cams_;
};
std::string AravisCameraTest::skip_, AravisCameraTest::failure_;
std::filesystem::path AravisCameraTest::thermo_xml_;
test::FakeGvCameras* AravisCameraTest::cams_ = nullptr;

int64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

// The fake camera's ramp for the frame's (unwrapped) id, pixel by pixel.
::testing::AssertionResult has_fake_pattern(const RawFrame& f) {
  for (int y = 0; y < f.image.rows; ++y)
    for (int x = 0; x < f.image.cols; ++x) {
      const uint64_t s = static_cast<uint64_t>(x + y) + f.frame_id;
      const int want = f.image.depth() == CV_8U ? static_cast<int>(s % 255) : static_cast<int>((256 * s) % 65535);
      const int got = f.image.depth() == CV_8U ? f.image.at<uint8_t>(y, x) : f.image.at<uint16_t>(y, x);
      if (got != want)
        return ::testing::AssertionFailure() << "frame " << f.frame_id << " (" << x << ", " << y << ") = " << got
                                             << ", the fake camera sends " << want;
    }
  return ::testing::AssertionSuccess();
}

RawFrame next_frame(CameraSource& cam, std::chrono::milliseconds timeout = 2000ms) {
  auto f = cam.next(timeout);
  if (!f) throw std::runtime_error(cam.describe() + ": no frame within " + std::to_string(timeout.count()) + " ms");
  return std::move(*f);
}

TEST_F(AravisCameraTest, OpensByIdSerialAndAddress) {
  {
    auto cam = open_aravis_camera(config(kLeft));
    EXPECT_EQ(cam->describe(), "aravis:Aravis-Fake-CAML (127.0.0.1)");
    EXPECT_EQ(cam->applied_settings()["device"]["serial"], "CAML");
  }
  CameraConfig by_serial;
  by_serial.name = "right";
  by_serial.serial = "CAMR";
  EXPECT_EQ(open_aravis_camera(by_serial)->describe(), "aravis:Aravis-Fake-CAMR (127.0.0.2)");
  CameraConfig by_address;
  by_address.name = "right";
  by_address.id = "127.0.0.2";
  EXPECT_EQ(open_aravis_camera(by_address)->describe(), "aravis:Aravis-Fake-CAMR (127.0.0.2)");
}

TEST_F(AravisCameraTest, Mono8AndMono16AtASetSizeCarryTheFakePattern) {
  for (const auto& [format, type, bits] : {std::tuple{"Mono8", CV_8UC1, 8}, std::tuple{"Mono16", CV_16UC1, 16}}) {
    SCOPED_TRACE(format);
    CameraConfig c = config(kLeft);
    c.pixel_format = format;
    c.width = 64;
    c.height = 48;
    c.exposure_us = 10000;  // scale 1 in the fake camera's ramp
    c.frame_rate_hz = 50;
    auto cam = open_aravis_camera(c);
    const auto applied = cam->applied_settings();
    EXPECT_EQ(applied["pixel_format"], format);
    EXPECT_EQ(applied["width"], 64);
    EXPECT_EQ(applied["height"], 48);
    EXPECT_DOUBLE_EQ(applied["exposure_us"].get<double>(), 10000);
    EXPECT_DOUBLE_EQ(applied["frame_rate_hz"].get<double>(), 50);
    EXPECT_EQ(applied["trigger"], "free-run");
    cam->start();
    uint64_t previous = 0;
    for (int i = 0; i < 3; ++i) {
      const RawFrame f = next_frame(*cam);
      EXPECT_EQ(f.camera, "CAML");
      EXPECT_EQ(f.image.type(), type);
      EXPECT_EQ(f.image.cols, 64);
      EXPECT_EQ(f.image.rows, 48);
      EXPECT_EQ(f.bit_depth, bits);
      EXPECT_EQ(f.pixel_format, format);
      EXPECT_EQ(f.exposure_us, 10000.0);
      EXPECT_FALSE(f.gain_db);         // GainRaw only: no dB value to report
      EXPECT_FALSE(f.temperature_c);   // no DeviceTemperature
      EXPECT_TRUE(has_fake_pattern(f));
      EXPECT_NEAR(static_cast<double>(f.host_ns), static_cast<double>(realtime_ns()), 5e9);
      // The fake camera stamps with the host's wall clock, just before sending.
      EXPECT_NEAR(static_cast<double>(f.device_ns), static_cast<double>(f.host_ns), 0.5e9);
      if (i > 0) {
        EXPECT_GT(f.frame_id, previous);
      }
      previous = f.frame_id;
    }
    cam->stop();
    cam->stop();  // idempotent
    EXPECT_GE(cam->stats().delivered, 3u);
  }
}

TEST_F(AravisCameraTest, SoftwareTriggerOnTwoCamerasStampsWithinAFewMs) {
  std::vector<std::unique_ptr<CameraSource>> cams;
  for (Cam k : {kLeft, kRight}) {
    CameraConfig c = config(k);
    c.trigger = "software";
    c.width = 64;
    c.height = 48;
    cams.push_back(open_aravis_camera(c));
    EXPECT_EQ(cams.back()->applied_settings()["trigger"], "software");
    cams.back()->start();
  }
  constexpr int kRounds = 10;
  double worst_ms = 0, sum_ms = 0;
  // Round 0 is not measured: a fake camera that was idle polls every 100 ms off the
  // 40 ms grid until its acquisition has started, so its first frame can come late.
  for (int round = -1; round < kRounds; ++round) {
    // Fire in the middle of the fake cameras' 40 ms trigger-polling period, so that
    // both triggers land before the same tick (see the header comment).
    const int64_t phase_us = (realtime_ns() / 1000) % 40000;
    std::this_thread::sleep_for(std::chrono::microseconds((20000 - phase_us + 40000) % 40000));
    cams[0]->software_trigger();
    cams[1]->software_trigger();
    const RawFrame l = next_frame(*cams[0]), r = next_frame(*cams[1]);
    const double spread_ms = std::abs(static_cast<double>(l.device_ns - r.device_ns)) / 1e6;
    if (round < 0) continue;
    worst_ms = std::max(worst_ms, spread_ms);
    sum_ms += spread_ms;
  }
  std::printf("[ measure  ] software trigger, 2 fake cameras, %d rounds: device timestamp spread mean %.3f ms, max %.3f ms\n",
              kRounds, sum_ms / kRounds, worst_ms);
  EXPECT_LT(worst_ms, 5.0);
  // No trigger, no frame.
  EXPECT_FALSE(cams[0]->next(150ms));
  for (auto& c : cams) EXPECT_EQ(c->stats().delivered, static_cast<uint64_t>(kRounds + 1));
}

TEST_F(AravisCameraTest, FreeRunFrameRateIsAsSet) {
  CameraConfig c = config(kRight);
  c.width = 64;
  c.height = 48;
  c.frame_rate_hz = 40;
  auto cam = open_aravis_camera(c);
  cam->start();
  std::vector<int64_t> stamps;
  const auto until = Clock::now() + 1500ms;
  while (Clock::now() < until) stamps.push_back(next_frame(*cam).device_ns);
  ASSERT_GE(stamps.size(), 10u);
  std::vector<double> periods;
  for (size_t i = 1; i < stamps.size(); ++i) periods.push_back((stamps[i] - stamps[i - 1]) / 1e6);
  std::nth_element(periods.begin(), periods.begin() + periods.size() / 2, periods.end());
  const double median_ms = periods[periods.size() / 2];
  std::printf("[ measure  ] free run at 40 Hz: %zu frames in 1.5 s, median period %.3f ms\n", stamps.size(), median_ms);
  EXPECT_NEAR(median_ms, 25.0, 2.5);
  EXPECT_GE(stamps.size(), 40u);  // 60 expected; a loaded machine may drop some
}

TEST_F(AravisCameraTest, PacketLossIsCountedAndNoBrokenFrameIsReturned) {
  for (bool resend : {false, true}) {
    SCOPED_TRACE(resend ? "resend on" : "resend off");
    CameraConfig c = config(kLossy);
    // 19200 bytes: 14 data packets, so at 5% loss about half the frames break.
    c.width = 160;
    c.height = 120;
    c.exposure_us = 10000;
    c.frame_rate_hz = 50;
    c.packet_resend = resend;
    auto cam = open_aravis_camera(c);
    EXPECT_EQ(cam->applied_settings()["packet_resend"], resend);
    cam->start();
    const auto until = Clock::now() + 2s;
    while (Clock::now() < until) {
      const auto f = cam->next(500ms);
      if (!f) continue;
      ASSERT_EQ(f->image.cols, 160);
      ASSERT_EQ(f->image.rows, 120);
      ASSERT_TRUE(has_fake_pattern(*f));
    }
    cam->stop();
    const SourceStats s = cam->stats();
    std::printf("[ measure  ] -r 50, resend %s, 2 s at 50 Hz: delivered %llu, incomplete %llu, missed %llu, "
                "resent packets %llu, missing packets %llu\n",
                resend ? "on " : "off", static_cast<unsigned long long>(s.delivered),
                static_cast<unsigned long long>(s.incomplete), static_cast<unsigned long long>(s.missed),
                static_cast<unsigned long long>(s.resent_packets), static_cast<unsigned long long>(s.missing_packets));
    EXPECT_GT(s.delivered, 10u);
    EXPECT_GT(s.incomplete, 5u);
    EXPECT_GT(s.missing_packets, 0u);
  }
}

TEST_F(AravisCameraTest, KilledCameraProcessGivesDeviceLostPromptly) {
  CameraConfig c = config(kDoomed);
  c.width = 64;
  c.height = 48;
  auto cam = open_aravis_camera(c);
  cam->start();
  next_frame(*cam);
  cams_->kill(kDoomed);
  const auto killed = Clock::now();
  double lost_after_s = -1;
  while (Clock::now() - killed < 10s) {
    try {
      cam->next(200ms);
    } catch (const DeviceLost& e) {
      lost_after_s = std::chrono::duration<double>(Clock::now() - killed).count();
      EXPECT_PRED_FORMAT2(::testing::IsSubstring, "Aravis-Fake-DOOMED", e.what());
      break;
    }
  }
  const auto stopping = Clock::now();
  cam->stop();
  cam->stop();
  cam.reset();
  const double teardown_s = std::chrono::duration<double>(Clock::now() - stopping).count();
  std::printf("[ measure  ] SIGKILL of the camera process: DeviceLost after %.2f s; stop + destruction %.2f s\n",
              lost_after_s, teardown_s);
  ASSERT_GE(lost_after_s, 0) << "no DeviceLost within 10 s";
  EXPECT_LT(lost_after_s, 3.0);
}

TEST_F(AravisCameraTest, TemperatureAndGainInDbComeWithEveryFrame) {
  CameraConfig c = config(kThermo);
  c.pixel_format = "Mono16";
  c.width = 64;
  c.height = 48;
  c.gain_db = 6;
  auto cam = open_aravis_camera(c);
  const auto applied = cam->applied_settings();
  EXPECT_DOUBLE_EQ(applied["gain_db"].get<double>(), 6);
  EXPECT_EQ(applied["temperature"], true);
  cam->start();
  for (int i = 0; i < 3; ++i) {
    const RawFrame f = next_frame(*cam);
    EXPECT_EQ(f.gain_db, 6.0);
    EXPECT_EQ(f.temperature_c, 36.5);
    EXPECT_TRUE(has_fake_pattern(f));  // the added Gain is not the one the ramp scales by
  }
}

TEST_F(AravisCameraTest, TransportSettingsAreAppliedAndReadBack) {
  CameraConfig c = config(kRight);
  c.pixel_format = "Mono8";
  c.width = 160;
  c.height = 120;
  c.exposure_us = 10000;
  c.packet_size = 1024;
  c.packet_resend = false;
  c.packet_timeout_ms = 30;
  c.frame_retention_ms = 150;
  auto cam = open_aravis_camera(c);
  const auto applied = cam->applied_settings();
  EXPECT_EQ(applied["packet_size"], 1024);
  EXPECT_EQ(applied["packet_resend"], false);
  EXPECT_DOUBLE_EQ(applied["packet_timeout_ms"].get<double>(), 30);
  EXPECT_DOUBLE_EQ(applied["frame_retention_ms"].get<double>(), 150);
  cam->start();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(has_fake_pattern(next_frame(*cam)));
  // Left out, the packet size is negotiated (Aravis keeps the current one when its
  // test packet passes) and frames still arrive whole.
  cam.reset();
  c.packet_size.reset();
  cam = open_aravis_camera(c);
  EXPECT_GE(cam->applied_settings()["packet_size"].get<int>(), 576);
  cam->start();
  EXPECT_TRUE(has_fake_pattern(next_frame(*cam)));
}

TEST_F(AravisCameraTest, LivenessProbeTellsALiveCameraFromNone) {
  EXPECT_TRUE(gvcp_device_answers(cams_->address(kLeft)));
  const auto t0 = Clock::now();
  EXPECT_FALSE(gvcp_device_answers("127.0.0.200"));  // nothing listens there: refused at once
  EXPECT_LT(Clock::now() - t0, 1s);
  EXPECT_FALSE(gvcp_device_answers("not an address"));
}

TEST_F(AravisCameraTest, MissingCameraNamesWhatWasLookedForAndFound) {
  CameraConfig c;
  c.name = "left";
  c.serial = "NOPE";
  const std::string m = test::error_message([&] { open_aravis_camera(c); }, ExitCode::kRuntime);
  EXPECT_CONTAINS(m, "aravis: camera \"left\": no camera with serial \"NOPE\" (found: ");
  EXPECT_CONTAINS(m, "Aravis-Fake-CAML (127.0.0.1)");
  EXPECT_CONTAINS(m, "Aravis-Fake-CAMR (127.0.0.2)");
}

TEST_F(AravisCameraTest, SettingsTheCameraCannotTakeAreUsageErrors) {
  auto message = [&](auto edit) {
    CameraConfig c = config(kLeft);
    edit(c);
    return test::error_message([&] { open_aravis_camera(c); }, ExitCode::kUsage);
  };
  std::string m = message([](CameraConfig& c) { c.pixel_format = "Mono12Packed"; });
  EXPECT_CONTAINS(m, "aravis: camera \"CAML\" (Aravis-Fake-CAML): pixel_format = Mono12Packed: the camera offers ");
  EXPECT_CONTAINS(m, "Mono16");
  m = message([](CameraConfig& c) { c.pixel_format = "RGB8"; c.width = 100000; });
  EXPECT_CONTAINS(m, "width = 100000: outside the camera's range [");
  m = message([](CameraConfig& c) { c.gain_db = 3; });
  EXPECT_CONTAINS(m, "gain_db = 3: the camera has no \"Gain\" feature in dB (only \"GainRaw\"");
  m = message([](CameraConfig& c) { c.exposure_us = 1; });
  EXPECT_CONTAINS(m, "exposure_us = 1: outside the camera's range [10, ");
  m = message([](CameraConfig& c) { c.trigger = "hardware"; c.trigger_source = "Line7"; });
  EXPECT_CONTAINS(m, "trigger_source = Line7: the camera's trigger sources are Line0, Software");
  // A hardware line the camera has is accepted, and read back as such.
  CameraConfig c = config(kLeft);
  c.trigger = "hardware";
  c.trigger_source = "Line0";
  const auto applied = open_aravis_camera(c)->applied_settings();
  EXPECT_EQ(applied["trigger"], "hardware");
  EXPECT_EQ(applied["trigger_source"], "Line0");
}

TEST_F(AravisCameraTest, ListFindsTheCamerasWithTheirFeatures) {
  const auto cameras = list_aravis_cameras();
  for (Cam k : {kLeft, kRight}) {
    const auto it = std::find_if(cameras.begin(), cameras.end(), [&](const CameraInfo& i) { return i.id == cams_->id(k); });
    ASSERT_NE(it, cameras.end()) << cams_->id(k);
    EXPECT_EQ(it->backend, "aravis");
    EXPECT_EQ(it->serial, cams_->serial(k));
    EXPECT_EQ(it->address, cams_->address(k));
    EXPECT_EQ(it->vendor, "Aravis");
    EXPECT_EQ(it->model, "Fake");
    const auto& f = it->features;
    for (const char* format : {"Mono8", "Mono16", "BayerRG8"})
      EXPECT_NE(std::find(f["pixel_formats"].begin(), f["pixel_formats"].end(), format), f["pixel_formats"].end()) << format;
    EXPECT_EQ(f["triggers"], nlohmann::json({"free-run", "software", "hardware"}));
    EXPECT_EQ(f["width"], 2048);
    EXPECT_EQ(f["height"], 2048);
    EXPECT_EQ(f["exposure_us"][0], 10.0);
    EXPECT_TRUE(f.contains("frame_rate_hz"));
    EXPECT_EQ(f["protocol"], "GigEVision");
    EXPECT_EQ(f["temperature"], false);
    EXPECT_EQ(f["gain_raw"], nlohmann::json({0, 10}));
  }
  const auto thermo = std::find_if(cameras.begin(), cameras.end(), [&](const CameraInfo& i) { return i.serial == "THERMO"; });
  ASSERT_NE(thermo, cameras.end());
  EXPECT_EQ(thermo->features["temperature"], true);
  EXPECT_EQ(thermo->features["gain_db"], nlohmann::json({0.0, 24.0}));
}

}  // namespace
}  // namespace noctua::capture
