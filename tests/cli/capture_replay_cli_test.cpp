// noctua-capture on replayed cameras: the whole recording path (pairing, queue,
// writer, manifest, stop handling) without camera hardware. The GigE Vision
// protocol itself is tested against arv-fake-gv-camera in capture_aravis_cli_test.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <functional>
#include <set>
#include <sstream>
#include <thread>

#include "capture_compare.hpp"
#include "cli_helpers.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"
#include "io/png_check.hpp"

namespace noctua::cli_test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// n recorded pairs of 16-bit "thermal" frames (values up to 14 bits) and their manifest.
std::string write_recording(const TempDir& dir, int n, int width = 96, int height = 64) {
  json frames = json::array();
  for (int i = 0; i < n; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "%03d", i);
    for (const char* side : {"left", "right"}) {
      cv::Mat img(height, width, CV_16UC1);
      cv::randu(img, cv::Scalar(0), cv::Scalar(16384));
      img.at<uint16_t>(0, 0) = static_cast<uint16_t>(i);  // frame tag
      std::string path = dir / (std::string("rec/") + side + "/" + id + ".png");
      fs::create_directories(fs::path(path).parent_path());
      cv::imwrite(path, img);
    }
    frames.push_back({{"id", id}, {"left", std::string("left/") + id + ".png"}, {"right", std::string("right/") + id + ".png"}});
  }
  std::string manifest = dir / "rec/manifest.json";
  write_file(manifest, json{{"version", 1}, {"frames", frames}}.dump(2));
  return manifest;
}

std::string write_rig(const TempDir& dir, const std::string& sequence, double speed, double fps = 30,
                      const std::function<void(json&)>& edit = {}) {
  json cam = {{"backend", "replay"}, {"sequence", sequence}, {"speed", speed}, {"frame_rate_hz", fps}};
  json left = cam, right = cam;
  left["name"] = "left", left["role"] = "left";
  right["name"] = "right", right["role"] = "right";
  json rig = {{"version", 1},
              {"cameras", {left, right}},
              {"pairs", {{{"name", "main"}, {"left", "left"}, {"right", "right"}, {"tolerance_ms", 1}}}}};
  if (edit) edit(rig);
  std::string path = dir / "rig.json";
  write_file(path, rig.dump(2));
  return path;
}

// Stamps the frames of write_recording(dir, n) as two cameras on one clock
// would: sidecars with device_ns, host_ns, frame_id and bit_depth. Right is
// skew_ns(i) after left; the first pair's skew (+0.8 ms, then -0.8 / +0.8 ms
// alternating) is what a replay that measured each side from its own first
// frame carried into every later pair. Pairs in `late` get a right frame 20 ms
// late: no partner within the rigs' 1 ms, so both frames are unpaired.
void stamp_recording(const TempDir& dir, int n, const std::set<int>& late = {}) {
  for (int i = 0; i < n; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "%03d", i);
    const int64_t t = 7000000000 + int64_t(i) * 33333333;
    const int64_t skew = late.count(i) ? 20000000 : i == 0 || i % 2 == 1 ? 800000 : -800000;
    write_file(dir / (std::string("rec/left/") + id + ".png.json"),
               json{{"device_ns", t}, {"host_ns", t + 3000000}, {"frame_id", 500 + i}, {"bit_depth", 14}}.dump());
    write_file(dir / (std::string("rec/right/") + id + ".png.json"),
               json{{"device_ns", t + skew}, {"host_ns", t + 3000000 + skew}, {"frame_id", 900 + i}, {"bit_depth", 14}}
                   .dump());
  }
}

// The JSON lines of a --log-json file.
std::vector<json> read_events(const std::string& path) {
  std::vector<json> events;
  std::istringstream in(read_file(path));
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) events.push_back(json::parse(line));
  return events;
}

size_t count_events(const std::vector<json>& events, const std::string& event, const std::string& reason = "") {
  size_t n = 0;
  for (const json& e : events) n += e["event"] == event && (reason.empty() || e["reason"] == reason);
  return n;
}

RunResult capture(const std::vector<std::string>& args) {
  std::vector<std::string> a = {"record"};
  a.insert(a.end(), args.begin(), args.end());
  a.insert(a.end(), {"--progress", "never"});
  return run_tool("noctua-capture", a);
}

// Every manifest frame has both images, whole PNGs, and sidecars; ids are
// contiguous (or, after a write error, at least increasing: a frame another
// writer thread had in flight may be missing).
void expect_consistent(const std::string& pair_dir, size_t expect_frames, bool contiguous = true) {
  io::Sequence seq = io::read_manifest(pair_dir + "/manifest.json");
  EXPECT_EQ(seq.frames.size(), expect_frames);
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", i);
    if (contiguous) {
      EXPECT_EQ(seq.frames[i].id, id);
    } else if (i > 0) {
      EXPECT_LT(std::stoi(seq.frames[i - 1].id), std::stoi(seq.frames[i].id));
    }
    for (const auto& p : {seq.frames[i].left, seq.frames[i].right}) {
      ASSERT_TRUE(exists(p)) << p;
      EXPECT_NO_THROW(io::read_image(p)) << p;
      EXPECT_TRUE(exists(p + ".json")) << p;
    }
  }
}

TEST(CaptureReplay, RecordsEveryPairBitExactWithSidecarsAndManifest) {
  TempDir dir;
  std::string rec = write_recording(dir, 12);
  RunResult r = capture({write_rig(dir, rec, 0), "--out", dir / "out"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  expect_consistent(dir / "out/main", 12);
  io::Sequence src = io::read_manifest(rec), got = io::read_manifest(dir / "out/main/manifest.json");
  for (size_t i = 0; i < 12; ++i) {
    cv::Mat a = io::read_image(src.frames[i].left), b = io::read_image(got.frames[i].left);
    ASSERT_EQ(b.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << "frame " << i;
    json l = read_json(got.frames[i].left + ".json"), rr = read_json(got.frames[i].right + ".json");
    EXPECT_EQ(l["device_ns"], rr["device_ns"]);
    EXPECT_EQ(l["camera_name"], "left");
  }
  json summary = read_json(dir / "out/capture.json");
  EXPECT_EQ(summary["complete"], true);
  EXPECT_EQ(summary["result"]["stop_reason"], "end of replay");
  EXPECT_EQ(summary["result"]["pairs"]["main"]["written"], 12);
  EXPECT_EQ(summary["result"]["pairs"]["main"]["pairing"]["unpaired_left"], 0);
}

TEST(CaptureReplay, AReplayedRecordingGivesBackEveryRecordedPairAtEverySpeed) {
  TempDir dir;
  constexpr int kPairs = 60;
  std::string rec = write_recording(dir, kPairs, 32, 24);
  stamp_recording(dir, kPairs);
  // A recording as noctua-capture makes one, of two cameras whose first
  // frames are 0.8 ms apart ...
  RunResult a = capture({write_rig(dir, rec, 0), "--out", dir / "a"});
  ASSERT_EQ(a.exit_code, 0) << a.describe();
  EXPECT_EQ(read_json(dir / "a/capture.json")["result"]["pairs"]["main"]["written"], kPairs);
  // ... replayed as fast as possible and at twice the recorded pace.
  for (double speed : {0.0, 2.0}) {
    std::string out = dir / ("b" + std::to_string(int(speed)));
    RunResult b = capture({write_rig(dir, dir / "a/main", speed), "--out", out});
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    json pairing = read_json(out + "/capture.json")["result"]["pairs"]["main"]["pairing"];
    EXPECT_EQ(pairing["paired"], kPairs) << "speed " << speed << ": " << pairing.dump();
    EXPECT_EQ(pairing["unpaired_left"], 0) << "speed " << speed;
    expect_same_pairs(dir / "a/main", out + "/main");
  }
}

TEST(CaptureReplay, LogJsonNamesEveryUnpairedFrameThenTheSummary) {
  TempDir dir;
  std::string rec = write_recording(dir, 20, 32, 24);
  stamp_recording(dir, 20, {5, 9});
  RunResult r = capture({write_rig(dir, rec, 0), "--out", dir / "out", "--log-json", dir / "log.jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json pairing = read_json(dir / "out/capture.json")["result"]["pairs"]["main"]["pairing"];
  EXPECT_EQ(pairing["paired"], 18);
  EXPECT_EQ(pairing["unpaired_left"], 2);
  EXPECT_EQ(pairing["unpaired_right"], 2);
  std::vector<json> events = read_events(dir / "log.jsonl");
  ASSERT_EQ(count_events(events, "unpaired"), 4u) << read_file(dir / "log.jsonl");
  std::multiset<std::pair<std::string, uint64_t>> frames;
  for (const json& e : events)
    if (e["event"] == "unpaired") {
      EXPECT_EQ(e["pair"], "main");
      EXPECT_EQ(e["reason"], "no partner within tolerance");
      frames.insert({e["camera"].get<std::string>(), e["frame_id"].get<uint64_t>()});
    }
  EXPECT_EQ(frames, (std::multiset<std::pair<std::string, uint64_t>>{{"left", 505}, {"left", 509}, {"right", 905}, {"right", 909}}));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["event"], "end");
  EXPECT_EQ(events.back()["summary"]["pairs"]["main"]["written"], 18);
}

TEST(CaptureReplay, StopsAtTheFrameCountAndResumesAfterTheLastFrame) {
  TempDir dir;
  std::string rig = write_rig(dir, write_recording(dir, 20), 0);
  ASSERT_EQ(capture({rig, "--out", dir / "out", "--frames", "5"}).exit_code, 0);
  expect_consistent(dir / "out/main", 5);
  // A second run into the same directory is refused, naming what exists.
  RunResult again = capture({rig, "--out", dir / "out", "--frames", "5"});
  EXPECT_EQ(again.exit_code, 2);
  expect_one_line_naming(again, {"capture.json", "--resume"});
  RunResult more = capture({rig, "--out", dir / "out", "--frames", "3", "--resume"});
  ASSERT_EQ(more.exit_code, 0) << more.describe();
  expect_consistent(dir / "out/main", 8);
}

TEST(CaptureReplay, SigintStopsCleanlyWithAClosedManifest) {
  TempDir dir;
  std::string rig = write_rig(dir, write_recording(dir, 300), 1.0, 30);  // 10 s of recording
  pid_t pid = spawn({tool_path("noctua-capture"), "record", rig, "--out", dir / "out", "--progress", "always",
                     "--manifest_interval", "0.2"},
                    dir / "stdout", dir / "stderr");
  // Wait until frames are on disk, then interrupt mid-recording.
  for (int i = 0; i < 100 && list_dir(dir / "out/main/raw/left").size() < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int code = wait_exit(pid);
  EXPECT_EQ(code, 0) << read_file(dir / "stderr");
  json summary = read_json(dir / "out/capture.json");
  EXPECT_EQ(summary["result"]["stop_reason"], "signal");
  size_t written = summary["result"]["pairs"]["main"]["written"];
  EXPECT_GT(written, 5u);
  EXPECT_LT(written, 300u);
  expect_consistent(dir / "out/main", written);
  json manifest = read_json(dir / "out/main/manifest.json");
  EXPECT_EQ(manifest["capture"]["complete"], true);
  // The status line reported rates while recording.
  EXPECT_TRUE(contains(read_file(dir / "stderr"), "fps")) << read_file(dir / "stderr");
}

TEST(CaptureReplay, AFullQueueDropsAndCountsPairsWithoutGapsInTheIds) {
  TempDir dir;
  std::string rig = write_rig(dir, write_recording(dir, 60, 320, 256), 0);
  RunResult r = capture({rig, "--out", dir / "out", "--queue", "1", "--threads", "1", "--png_compression", "9",
                         "--log-json", dir / "log.jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json result = read_json(dir / "out/capture.json")["result"];
  uint64_t written = result["pairs"]["main"]["written"], paired = result["pairs"]["main"]["pairing"]["paired"];
  uint64_t dropped = result["queue"]["dropped_full"];
  EXPECT_EQ(paired, 60u);
  EXPECT_EQ(written + dropped, paired);
  expect_consistent(dir / "out/main", written);
  // One event per dropped pair, naming both frames.
  std::vector<json> events = read_events(dir / "log.jsonl");
  EXPECT_EQ(count_events(events, "dropped", "queue full"), dropped);
  EXPECT_EQ(count_events(events, "dropped"), dropped);
  for (const json& e : events) {
    if (e["event"] == "dropped") {
      EXPECT_EQ(e["left"]["camera"], "left") << e.dump();
    }
  }
}

TEST(CaptureReplay, DiskFullStopsCleanlyKeepingEveryWholeFrame) {
  if (system("unshare -m true 2>/dev/null") != 0 && system("unshare -rm true 2>/dev/null") != 0)
    GTEST_SKIP() << "SKIPPED: cannot make a mount namespace (unshare -m / -rm) for a small tmpfs; disk-full test not run";
  TempDir dir;
  std::string rig = write_rig(dir, write_recording(dir, 200, 160, 128), 0);
  fs::create_directories(dir / "small");
  // A 16 MiB tmpfs in a private mount namespace (8 MiB of it the writer's
  // reserve for the final manifest) fills after about 100 of the 200 pairs of
  // incompressible 16-bit noise; what it holds is copied out before the
  // namespace (and the tmpfs) goes.
  std::string cmd = "unshare -m sh -c 'mount -t tmpfs -o size=16m tmpfs " + dir / "small" + " && " +
                    tool_path("noctua-capture") + " record " + rig + " --out " + dir / "small/out" +
                    " --progress never --png_compression 1 --queue 500 --log-json " + dir / "log.jsonl" +
                    "; echo $? > " + dir / "rc" + "; cp -r " + dir / "small/out" +
                    " " + dir / "kept" + "' 2> " + dir / "stderr";
  if (geteuid() != 0) cmd.replace(0, 10, "unshare -rm");
  run_shell(cmd);
  EXPECT_EQ(read_file(dir / "rc"), "1\n") << read_file(dir / "stderr");
  std::string err = read_file(dir / "stderr");
  EXPECT_TRUE(contains(err, "disk full")) << err;
  json summary = read_json(dir / "kept/capture.json");
  EXPECT_EQ(summary["result"]["stop_reason"], "disk full");
  size_t written = summary["result"]["pairs"]["main"]["written"];
  EXPECT_GT(written, 3u);
  EXPECT_LT(written, 200u);
  // Every pair is accounted for: written, or dropped for a reason, each one logged.
  const json& q = summary["result"]["queue"];
  uint64_t disk_full = q["dropped_disk_full"], discarded = q["discarded_after_write_error"];
  EXPECT_GE(disk_full, 1u) << q.dump();
  EXPECT_EQ(written + q["dropped_full"].get<uint64_t>() + disk_full + q["dropped_write_failed"].get<uint64_t>() + discarded,
            summary["result"]["pairs"]["main"]["pairing"]["paired"].get<uint64_t>())
      << summary["result"].dump(2);
  std::vector<json> events = read_events(dir / "log.jsonl");
  EXPECT_EQ(count_events(events, "dropped", "disk full"), disk_full);
  EXPECT_EQ(count_events(events, "dropped", "discarded after write error"), discarded);
  for (const json& e : events)
    if (e["event"] == "dropped" && e["reason"] == "disk full") {
      EXPECT_TRUE(contains(e["error"].get<std::string>(), "disk full")) << e.dump();
      EXPECT_TRUE(e.contains("id")) << e.dump();
    }
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["event"], "end");
  EXPECT_EQ(events.back()["summary"]["stop_reason"], "disk full");
  expect_consistent(dir / "kept/main", written, false);
  for (const auto& f : list_dir(dir / "kept/main/raw/left"))
    if (f.size() > 4 && f.substr(f.size() - 4) == ".png") {
      EXPECT_NO_THROW(io::check_png_structure(dir / ("kept/main/raw/left/" + f)));
    }
}

TEST(CaptureReplay, EveryPairOfAMultiPairRigIsItsOwnSequence) {
  // A trinocular rig: the middle camera belongs to a narrow and a wide pair.
  TempDir dir;
  std::string rec = write_recording(dir, 6);
  std::string rig = write_rig(dir, rec, 0, 30, [](json& r) {
    json far = r["cameras"][1];
    far["name"] = "far";  // replays the same side again: files, unlike devices, can be opened twice
    r["cameras"].push_back(far);
    r["pairs"].push_back({{"name", "wide"}, {"left", "left"}, {"right", "far"}, {"tolerance_ms", 1}});
  });
  RunResult r = capture({rig, "--out", dir / "out"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  expect_consistent(dir / "out/main", 6);
  expect_consistent(dir / "out/wide", 6);
  json summary = read_json(dir / "out/capture.json");
  EXPECT_EQ(summary["pairs"]["wide"], "wide/manifest.json");
  EXPECT_EQ(read_json(dir / "out/wide/raw/right/000003.png.json")["camera_name"], "far");
}

TEST(CaptureReplay, BadRigFilesGiveOneLineNamingFileAndKey) {
  TempDir dir;
  std::string rec = write_recording(dir, 2);
  struct Case {
    std::function<void(json&)> edit;
    std::vector<std::string> needles;
  } cases[] = {
      {[](json& r) { r["cameras"][0]["exposure"] = 5; }, {"rig.json", "exposure", "unknown key"}},
      {[](json& r) { r["pairs"][0]["right"] = "left"; }, {"rig.json", "pairs[0].right", "two different cameras"}},
      {[](json& r) { r["pairs"][0]["right"] = "nope"; }, {"rig.json", "pairs[0].right", "nope"}},
      {[](json& r) { r["cameras"][1]["name"] = "left"; }, {"rig.json", "duplicate camera name"}},
      {[](json& r) { r["pairs"][0]["tolerance_ms"] = -1; }, {"rig.json", "tolerance_ms", "-1"}},
      {[](json& r) { r["cameras"][0]["trigger"] = "software"; }, {"rig.json", "software_trigger_hz"}},
      {[&](json& r) { r["cameras"][0]["sequence"] = dir / "missing.json"; }, {"missing.json"}},
  };
  for (const auto& c : cases) {
    RunResult r = capture({write_rig(dir, rec, 0, 30, c.edit), "--out", dir / "out"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, c.needles);
    EXPECT_FALSE(exists(dir / "out")) << "a refused run wrote output";
  }
  RunResult missing = capture({dir / "nope.json", "--out", dir / "out"});
  EXPECT_EQ(missing.exit_code, 2);
  expect_one_line_naming(missing, {"nope.json"});
}

}  // namespace
}  // namespace noctua::cli_test
