// noctua-capture against real GigE Vision protocol: two arv-fake-gv-camera-0.8
// processes on 127.0.0.1 and 127.0.0.2 of a private network namespace
// (tests/support/fake_gv_cameras.hpp), the tool run as a child in it.
//
// The fake camera fills each frame with a diagonal ramp, Mono8 (x + y + id) % 255
// with id its frame counter, and stamps it with the host's CLOCK_REALTIME; a
// software trigger is served on a 40 ms wall-clock grid, so both cameras stamp
// their frames within about a millisecond (capture_test measures it).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "capture_compare.hpp"
#include "cli_helpers.hpp"
#include "fake_gv_cameras.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"
#include "io/png_check.hpp"
#include "synthetic_rig.hpp"
#include "calib/calibration_json.hpp"

namespace noctua::cli_test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kToleranceMs = 5;

class CaptureAravis : public ::testing::Test {
 protected:
  void SetUp() override {
    // First thing in the process, while it is single-threaded (see the header).
    std::string why = test::enter_private_network();
    if (!why.empty()) GTEST_SKIP() << "SKIPPED: " << why;
  }

  // Starts two fake cameras; a skip reason when that is impossible here.
  std::string start(std::vector<test::FakeCamera> cams) {
    cams_ = std::make_unique<test::FakeGvCameras>(std::move(cams));
    return cams_->skip_reason();
  }

  std::string write_rig(const TempDir& dir, const std::function<void(json&)>& edit = {}) {
    auto camera = [&](const std::string& name, size_t i) {
      return json{{"name", name},       {"backend", "aravis"}, {"serial", cams_->serial(i)},
                  {"pixel_format", "Mono8"}, {"width", calib::synth::kW}, {"height", calib::synth::kH},
                  {"trigger", "software"}};
    };
    json rig = {{"version", 1},
                {"cameras", {camera("left", 0), camera("right", 1)}},
                {"pairs", {{{"name", "main"}, {"left", "left"}, {"right", "right"}, {"tolerance_ms", kToleranceMs}}}},
                {"software_trigger_hz", 20}};
    if (edit) edit(rig);
    std::string path = dir / "rig.json";
    write_file(path, rig.dump(2));
    return path;
  }

  std::unique_ptr<test::FakeGvCameras> cams_;
};

// The fake camera's ramp, so a frame with a lost packet would show.
::testing::AssertionResult is_whole_fake_frame(const std::string& png) {
  cv::Mat img = io::read_image(png);
  json side = read_json(png + ".json");
  uint64_t id = side["frame_id"];
  if (img.type() != CV_8UC1 || img.cols != calib::synth::kW || img.rows != calib::synth::kH)
    return ::testing::AssertionFailure() << png << ": " << img.cols << "x" << img.rows << " type " << img.type();
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (img.at<uint8_t>(y, x) != (x + y + id) % 255)
        return ::testing::AssertionFailure() << png << " (" << x << ", " << y << ") differs from the camera's ramp";
  return ::testing::AssertionSuccess();
}

// Every listed frame is on disk and whole; returns the frames.
std::vector<io::Frame> check_sequence(const std::string& pair_dir) {
  io::Sequence seq = io::read_manifest(pair_dir + "/manifest.json");
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", i);
    EXPECT_EQ(seq.frames[i].id, id);
    for (const auto& p : {seq.frames[i].left, seq.frames[i].right}) {
      EXPECT_NO_THROW(io::check_png_structure(p)) << p;
      EXPECT_TRUE(is_whole_fake_frame(p));
    }
  }
  return seq.frames;
}

TEST_F(CaptureAravis, RecordsAHundredPairsThatRectifyAndDisparityTakeAsTheyAre) {
  if (auto why = start({{"CAML"}, {"CAMR"}}); !why.empty()) GTEST_SKIP() << "SKIPPED: " << why;
  TempDir dir;
  RunResult r = run_tool("noctua-capture", {"record", write_rig(dir), "--out", dir / "out", "--frames", "100",
                                            "--progress", "never"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  std::vector<io::Frame> frames = check_sequence(dir / "out/main");
  ASSERT_EQ(frames.size(), 100u);
  json manifest = read_json(dir / "out/main/manifest.json");
  int64_t worst_skew = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const json& f = manifest["frames"][i];
    int64_t skew = std::llabs(f["left_device_ns"].get<int64_t>() - f["right_device_ns"].get<int64_t>());
    worst_skew = std::max(worst_skew, skew);
    EXPECT_LE(skew, kToleranceMs * 1e6) << "frame " << i;
    if (i > 0) {
      EXPECT_GT(f["left_frame_id"], manifest["frames"][i - 1]["left_frame_id"]);
      EXPECT_GT(f["t"], manifest["frames"][i - 1]["t"]);
    }
  }
  std::printf("[ measure  ] 100 pairs at 20 Hz software trigger: worst left/right skew %.3f ms\n", worst_skew / 1e6);
  json summary = read_json(dir / "out/capture.json");
  EXPECT_EQ(summary["result"]["stop_reason"], "frames");
  EXPECT_EQ(summary["result"]["pairs"]["main"]["written"], 100);
  EXPECT_EQ(summary["result"]["queue"]["dropped_full"], 0);
  EXPECT_EQ(summary["result"]["cameras"]["left"]["settings"]["pixel_format"], "Mono8");
  EXPECT_EQ(manifest["capture"]["complete"], true);

  // Replayed with the same pairing (tolerance, clock), the recording comes back
  // pair for pair, however far apart the two cameras' first frames were.
  json cam = {{"backend", "replay"}, {"sequence", dir / "out/main"}, {"speed", 0}};
  json left = cam, right = cam;
  left["name"] = "left", left["role"] = "left", right["name"] = "right", right["role"] = "right";
  json replay_rig = {{"version", 1},
                     {"cameras", {left, right}},
                     {"pairs", {{{"name", "main"}, {"left", "left"}, {"right", "right"}, {"tolerance_ms", kToleranceMs}}}}};
  write_file(dir / "replay.json", replay_rig.dump(2));
  RunResult replay = run_tool("noctua-capture", {"record", dir / "replay.json", "--out", dir / "replayed", "--progress", "never"});
  ASSERT_EQ(replay.exit_code, 0) << replay.describe();
  expect_same_pairs(dir / "out/main", dir / "replayed/main");

  // The recording is a sequence every tool reads: rectify, then disparity.
  write_file(dir / "calib.json", calib::calibration_to_json(calib::synth::truth_rig()).dump(2));
  RunResult rect = run_tool("noctua-rectify", {"--manifest", dir / "out/main/manifest.json", "--calibration",
                                               dir / "calib.json", "--out", dir / "rect", "--set", "verify=false",
                                               "--progress", "never"});
  ASSERT_EQ(rect.exit_code, 0) << rect.describe();
  RunResult disp = run_tool("noctua-disparity", {"--manifest", dir / "rect/manifest.json", "--out", dir / "disp",
                                                 "--shard", "0/25", "--progress", "never"});
  ASSERT_EQ(disp.exit_code, 0) << disp.describe();
  EXPECT_TRUE(exists(dir / "disp/000000.exr"));
}

TEST_F(CaptureAravis, PacketLossIsCountedAndNoBrokenFrameIsWritten) {
  // 2 % of GVSP packets lost on each camera: at 640x480 Mono8 (about 210
  // packets of 1500 bytes) nearly every frame misses a packet or two.
  if (auto why = start({{"CAML", 2}, {"CAMR", 2}}); !why.empty()) GTEST_SKIP() << "SKIPPED: " << why;
  TempDir dir;
  std::string rig = write_rig(dir, [](json& r) {
    for (auto& c : r["cameras"]) c["packet_resend"] = false;
  });
  RunResult r = run_tool("noctua-capture", {"record", rig, "--out", dir / "out", "--duration", "6", "--progress", "never"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json result = read_json(dir / "out/capture.json")["result"];
  uint64_t broken = 0;
  for (const char* cam : {"left", "right"}) broken += result["cameras"][cam]["stats"]["incomplete"].get<uint64_t>();
  EXPECT_GT(broken, 0u) << result.dump(2);
  std::vector<io::Frame> frames = check_sequence(dir / "out/main");  // every written frame is the camera's whole ramp
  EXPECT_EQ(frames.size(), result["pairs"]["main"]["written"].get<size_t>());
  // A frame lost on one side leaves its partner unpaired, never paired with a neighbour.
  json pairing = result["pairs"]["main"]["pairing"];
  std::printf("[ measure  ] 2/1000 packets lost, no resend, 6 s: %llu broken frames, %zu pairs written, %llu + %llu unpaired\n",
              (unsigned long long)broken, frames.size(), (unsigned long long)pairing["unpaired_left"].get<uint64_t>(),
              (unsigned long long)pairing["unpaired_right"].get<uint64_t>());
}

TEST_F(CaptureAravis, AKilledCameraStopsTheRecordingCleanly) {
  if (auto why = start({{"CAML"}, {"CAMR"}}); !why.empty()) GTEST_SKIP() << "SKIPPED: " << why;
  TempDir dir;
  pid_t pid = spawn({tool_path("noctua-capture"), "record", write_rig(dir), "--out", dir / "out", "--duration", "60",
                     "--manifest_interval", "0.2", "--progress", "never"},
                    dir / "stdout", dir / "stderr");
  for (int i = 0; i < 200 && list_dir(dir / "out/main/raw/left").size() < 30; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto killed = std::chrono::steady_clock::now();
  cams_->kill(1);
  int code = wait_exit(pid);
  double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  std::string err = read_file(dir / "stderr");
  EXPECT_EQ(code, 1) << err;
  EXPECT_TRUE(contains(err, "camera \"right\" lost")) << err;
  EXPECT_LT(stop_s, 15.0);
  std::printf("[ measure  ] camera killed: recording stopped %.2f s later\n", stop_s);
  json summary = read_json(dir / "out/capture.json");
  EXPECT_EQ(summary["complete"], true);
  EXPECT_EQ(summary["result"]["stop_reason"], "camera lost");
  std::vector<io::Frame> frames = check_sequence(dir / "out/main");
  EXPECT_GE(frames.size(), 10u);
  EXPECT_EQ(frames.size(), summary["result"]["pairs"]["main"]["written"].get<size_t>());
  EXPECT_EQ(read_json(dir / "out/main/manifest.json")["capture"]["complete"], true);
}

TEST_F(CaptureAravis, ListShowsTheCamerasAndDryRunConfiguresWithoutRecording) {
  if (auto why = start({{"CAML"}, {"CAMR"}}); !why.empty()) GTEST_SKIP() << "SKIPPED: " << why;
  RunResult list = run_tool("noctua-capture", {"list", "--backend", "aravis"});
  ASSERT_EQ(list.exit_code, 0) << list.describe();
  json cams = list.json();
  ASSERT_EQ(cams.size(), 2u) << cams.dump(2);
  for (const auto& c : cams) {
    EXPECT_EQ(c["backend"], "aravis");
    EXPECT_TRUE(c["serial"] == "CAML" || c["serial"] == "CAMR") << c.dump();
    EXPECT_FALSE(c["features"]["pixel_formats"].empty()) << c.dump();
  }
  TempDir dir;
  RunResult dry = run_tool("noctua-capture", {"record", write_rig(dir), "--dry-run", "--out", dir / "out"});
  ASSERT_EQ(dry.exit_code, 0) << dry.describe();
  json settings = dry.json();
  EXPECT_EQ(settings["left"]["settings"]["pixel_format"], "Mono8");
  EXPECT_EQ(settings["right"]["settings"]["width"], calib::synth::kW);
  EXPECT_FALSE(exists(dir / "out")) << "a dry run wrote output";
  // A setting the camera cannot take fails before anything is written.
  RunResult bad = run_tool("noctua-capture", {"record", write_rig(dir, [](json& r) {
                                                r["cameras"][1]["pixel_format"] = "Mono14";
                                              }), "--out", dir / "out"});
  EXPECT_EQ(bad.exit_code, 2) << bad.describe();
  expect_one_line_naming(bad, {"right", "pixel_format", "Mono14"});
  EXPECT_FALSE(exists(dir / "out"));
}

}  // namespace
}  // namespace noctua::cli_test
