#include "capture/replay_source.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "capture/frame_pairing.hpp"
#include "core/error.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/sidecar.hpp"
#include "temp_dir.hpp"

namespace noctua::capture {
namespace {
using nlohmann::json;

constexpr int64_t kMs = 1000000;
constexpr int kFrames = 40;

// Left/right skew of recorded pair i: +0.8 ms for the first pair, then
// alternating -0.8 / +0.8 ms, all within a 1 ms tolerance. Measured per side
// from its own first frame, every other pair would be 1.6 ms apart.
int64_t skew_ns(int i) { return i == 0 || i % 2 == 1 ? 800000 : -800000; }

struct Recorded {
  int64_t left_device, right_device, left_host, right_host;
  uint64_t left_id, right_id;
};

// A recording as noctua-capture writes one: PNGs with sidecars holding both
// cameras' stamps and frame counters; `clock` is the pair's clock in the rig block.
std::vector<Recorded> write_recording(const test::TempDir& dir, const std::string& clock,
                                      int64_t right_device_offset_ns) {
  std::vector<Recorded> rec;
  json frames = json::array();
  for (int i = 0; i < kFrames; ++i) {
    const int64_t t = 5000 * kMs + i * 33333333;
    Recorded r{t, t + skew_ns(i) + right_device_offset_ns, t + 7 * kMs, t + 7 * kMs + skew_ns(i),
               uint64_t(100 + i), uint64_t(200 + i)};
    rec.push_back(r);
    const std::string id = std::to_string(1000 + i);
    for (const char* side : {"left", "right"}) {
      const bool left = side[0] == 'l';
      cv::Mat img(8, 12, CV_16UC1, cv::Scalar(left ? 3 * i : 3 * i + 1));
      const std::string png = dir.file(std::string(side) + "/" + id + ".png");
      io::write_image(png, img);
      io::write_sidecar(png, {{"device_ns", left ? r.left_device : r.right_device},
                              {"host_ns", left ? r.left_host : r.right_host},
                              {"frame_id", left ? r.left_id : r.right_id},
                              {"bit_depth", 14}});
    }
    frames.push_back({{"id", id}, {"left", "left/" + id + ".png"}, {"right", "right/" + id + ".png"}});
  }
  io::write_json_atomic(dir.file("manifest.json"), {{"version", 1}, {"rig", {{"clock", clock}}}, {"frames", frames}});
  return rec;
}

std::unique_ptr<CameraSource> open(const test::TempDir& dir, const std::string& role) {
  CameraConfig c;
  c.name = role;
  c.backend = "replay";
  c.sequence = dir.file("manifest.json");
  c.role = role;
  c.speed = 0;
  return open_replay_source(c);
}

// Replays both sides at speed 0 (one thread, taking turns as the lock step
// allows) through a pairer on `host_clock`.
std::vector<std::pair<RawFrame, RawFrame>> replay(const test::TempDir& dir, bool host_clock) {
  auto left = open(dir, "left"), right = open(dir, "right");
  left->start();
  right->start();
  FramePairer pairer(1.0, host_clock);
  std::vector<std::pair<RawFrame, RawFrame>> pairs;
  CameraSource* sources[2] = {left.get(), right.get()};
  for (int spins = 0; spins < 10000 && !(left->exhausted() && right->exhausted()); ++spins)
    for (int s = 0; s < 2; ++s)
      if (auto f = sources[s]->next(std::chrono::milliseconds(1)))
        for (auto& p : pairer.push(s == 0 ? Side::kLeft : Side::kRight, std::move(*f))) pairs.push_back(std::move(p));
  for (auto& p : pairer.flush()) pairs.push_back(std::move(p));
  left->stop();
  right->stop();
  EXPECT_EQ(pairer.stats().unpaired_left + pairer.stats().unpaired_right, 0u);
  return pairs;
}

void expect_recorded_pairing(const std::vector<Recorded>& rec, const std::vector<std::pair<RawFrame, RawFrame>>& got) {
  ASSERT_EQ(got.size(), rec.size());
  for (size_t i = 0; i < rec.size(); ++i) {
    const RawFrame &l = got[i].first, &r = got[i].second;
    EXPECT_EQ(l.frame_id, rec[i].left_id) << "pair " << i;
    EXPECT_EQ(r.frame_id, rec[i].right_id) << "pair " << i;
    // The recorded skews and spacing on both clocks, relative to the first frame.
    EXPECT_EQ(r.device_ns - l.device_ns, rec[i].right_device - rec[i].left_device) << "pair " << i;
    EXPECT_EQ(r.host_ns - l.host_ns, rec[i].right_host - rec[i].left_host) << "pair " << i;
    EXPECT_EQ(l.device_ns - got[0].first.device_ns, rec[i].left_device - rec[0].left_device) << "pair " << i;
    EXPECT_EQ(l.image.at<uint16_t>(0, 0), 3 * i);
    EXPECT_EQ(r.image.at<uint16_t>(0, 0), 3 * i + 1);
    EXPECT_EQ(l.bit_depth, 14);
  }
}

TEST(ReplaySource, KeepsTheRecordedPairingWhenTheFirstPairIsSkewed) {
  test::TempDir dir;
  auto rec = write_recording(dir, "device", 0);
  expect_recorded_pairing(rec, replay(dir, false));
}

TEST(ReplaySource, AHostClockRecordingReplaysOnTheHostClock) {
  // Independent device clocks (the right one 3 s ahead), paired by arrival time.
  test::TempDir dir;
  auto rec = write_recording(dir, "host", 3000 * kMs);
  expect_recorded_pairing(rec, replay(dir, true));
}

// A recording is user data: a sidecar value of the wrong type or range is a usage
// error naming the sidecar and the key, not a JSON-library exception.
TEST(ReplaySource, ABadSidecarValueIsAUsageErrorNamingIt) {
  for (const json& bad : {json("fourteen"), json(1e300), json(-3)}) {
    SCOPED_TRACE(bad.dump());
    test::TempDir dir;
    write_recording(dir, "device", 0);
    const std::string side = io::sidecar_path(dir.file("left/1000.png"));
    json j = io::read_json_file(side);
    j["bit_depth"] = bad;
    io::write_json_atomic(side, j);
    auto left = open(dir, "left"), right = open(dir, "right");
    left->start();
    right->start();
    try {
      for (int k = 0; k < 100; ++k) left->next(std::chrono::milliseconds(1)), right->next(std::chrono::milliseconds(1));
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(side + ": bit_depth = " + bad.dump()), std::string::npos) << e.what();
    }
    left->stop();
    right->stop();
  }
}

}  // namespace
}  // namespace noctua::capture
