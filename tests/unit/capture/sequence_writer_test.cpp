#include "capture/sequence_writer.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "expect_error.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/png_check.hpp"
#include "io/sidecar.hpp"
#include "temp_dir.hpp"

namespace noctua::capture {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::error_message;
using test::TempDir;

const json kRig = {{"name", "main"}, {"left", "left"}, {"right", "right"}, {"tolerance_ms", 2}};
const json kProvenance = {{"tool", "noctua-capture"}, {"version", "test"}};

RawFrame make_frame(const std::string& camera, int type, int bits, int64_t device_ns, unsigned seed,
                    int rows = 24, int cols = 32) {
  RawFrame f;
  f.camera = camera;
  f.frame_id = seed;
  f.device_ns = device_ns;
  f.host_ns = device_ns + 12345;
  f.image = cv::Mat(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(f.image, cv::RNG::UNIFORM, 0, double(1 << bits));
  f.bit_depth = bits;
  f.pixel_format = bits == 8 ? "Mono8" : "Mono" + std::to_string(bits);
  return f;
}

FramePair make_pair(int64_t device_ns, unsigned seed, int type = CV_16UC1, int bits = 14) {
  return {make_frame("cam_l", type, bits, device_ns, seed), make_frame("cam_r", type, bits, device_ns + 500, seed + 1)};
}

WriterOptions fast_options() {
  WriterOptions o;
  o.reserve_bytes = 64 << 10;
  return o;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

std::vector<std::string> journal_ids(const std::string& dir) {
  std::ifstream in(dir + "/frames.jsonl");
  std::vector<std::string> ids;
  for (std::string line; std::getline(in, line);) ids.push_back(json::parse(line).at("id").get<std::string>());
  return ids;
}

// Lines of the journal so far, whole or not (polled while another process writes it).
size_t journal_ids_count(const std::string& dir) {
  std::ifstream in(dir + "/frames.jsonl");
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// Every frame the manifest lists has both PNGs whole and both sidecars; ids sorted.
::testing::AssertionResult manifest_matches_disk(const std::string& dir) {
  const json m = io::read_json_file(dir + "/manifest.json");
  std::string previous;
  for (const json& f : m.at("frames")) {
    const std::string id = f.at("id");
    if (!previous.empty() && !(previous < id)) return ::testing::AssertionFailure() << "unsorted at " << id;
    previous = id;
    for (const char* key : {"left", "right"}) {
      const std::string png = dir + "/" + f.at(key).get<std::string>();
      try {
        io::check_png_structure(png);
      } catch (const Error& e) {
        return ::testing::AssertionFailure() << e.what();
      }
      if (!io::file_exists(png) || !io::file_exists(io::sidecar_path(png)))
        return ::testing::AssertionFailure() << "listed but missing: " << png;
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(SequenceWriter, EightSixteenBitAndRgbRoundTripWithSidecars) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  FramePair p8 = make_pair(1'000'000'000, 1, CV_8UC1, 8);
  FramePair p16 = make_pair(2'000'000'000, 3, CV_16UC1, 14);
  p16.left.image.at<uint16_t>(0, 0) = 16383;  // the top of 14 bits survives as is
  p16.left.exposure_us = 5000;
  p16.left.gain_db = 1.5;
  p16.left.temperature_c = 31.25;
  FramePair rgb = make_pair(3'000'000'000, 5, CV_8UC3, 8);
  rgb.left.pixel_format = "RGB8";
  {
    SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kNew);
    const std::string a = w.next_id(), b = w.next_id(), c = w.next_id();
    EXPECT_EQ(a, "000000");
    EXPECT_EQ(c, "000002");
    w.write(a, p8);
    w.write(b, p16);
    w.write(c, rgb);
    EXPECT_EQ(w.frames(), 3u);
    EXPECT_GT(w.bytes_written(), 0u);
    w.close({{"stop_reason", "frames"}, {"dropped", 0}});
  }
  const FramePair* pairs[3] = {&p8, &p16, &rgb};
  for (int i = 0; i < 3; ++i) {
    const std::string id = "00000" + std::to_string(i);
    EXPECT_TRUE(same_pixels(io::read_image(dir + "/raw/left/" + id + ".png"), pairs[i]->left.image)) << id;
    EXPECT_TRUE(same_pixels(io::read_image(dir + "/raw/right/" + id + ".png"), pairs[i]->right.image)) << id;
  }
  const json s16 = *io::read_sidecar(dir + "/raw/left/000001.png");
  EXPECT_EQ(s16["camera_name"], "cam_l");
  EXPECT_FALSE(s16.contains("camera"));  // the camera-model block's key: a raw frame has none
  EXPECT_EQ(s16["pair"], "main");
  EXPECT_EQ(s16["role"], "left");
  EXPECT_EQ(s16["frame_id"], 3);
  EXPECT_EQ(s16["device_ns"], 2'000'000'000);
  EXPECT_EQ(s16["host_ns"], 2'000'012'345);
  EXPECT_EQ(s16["pixel_format"], "Mono14");
  EXPECT_EQ(s16["bit_depth"], 14);
  EXPECT_EQ(s16["exposure_us"], 5000.0);
  EXPECT_EQ(s16["gain_db"], 1.5);
  EXPECT_EQ(s16["temperature_c"], 31.25);
  EXPECT_EQ(s16["encoding"]["type"], "png16");
  EXPECT_EQ(s16["encoding"]["units"], "DN");
  const json s8 = *io::read_sidecar(dir + "/raw/right/000000.png");
  EXPECT_EQ(s8["encoding"]["type"], "png8");
  EXPECT_FALSE(s8.contains("temperature_c"));  // not reported: not made up
  EXPECT_EQ((*io::read_sidecar(dir + "/raw/left/000002.png"))["encoding"]["channels"], "rgb");

  const io::Sequence seq = io::read_manifest(dir + "/manifest.json");
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[1].id, "000001");
  EXPECT_EQ(seq.frames[1].left, (fs::path(dir) / "raw/left/000001.png").string());
  EXPECT_EQ(seq.frames[1].right, (fs::path(dir) / "raw/right/000001.png").string());
  ASSERT_TRUE(seq.frames[1].t.has_value());
  EXPECT_DOUBLE_EQ(*seq.frames[1].t, 2.0);
  EXPECT_EQ(seq.rig, kRig);
  const json m = io::read_json_file(dir + "/manifest.json");
  EXPECT_EQ(m["capture"]["complete"], true);
  EXPECT_EQ(m["capture"]["stop_reason"], "frames");
  EXPECT_EQ(m["capture"]["frames"], 3);
  EXPECT_EQ(m["provenance"], kProvenance);
  EXPECT_TRUE(m["t_clock"].is_string());
  EXPECT_EQ(journal_ids(dir).size(), 3u);
  EXPECT_FALSE(fs::exists(dir + "/.noctua-reserve"));  // close() gives the reserve back
}

TEST(SequenceWriter, FourThreadsOutOfOrderGiveASortedManifestThatNeverListsMissingFiles) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  WriterOptions o = fast_options();
  o.manifest_interval_s = 0;  // rewritten after every frame: each rewrite is checked
  SequenceWriter w(dir, "main", kRig, kProvenance, o, WriterMode::kNew);
  constexpr int kThreads = 4, kPerThread = 8;
  std::vector<std::string> ids;
  for (int i = 0; i < kThreads * kPerThread; ++i) ids.push_back(w.next_id());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      // Each thread writes its ids backwards: the journal cannot come out sorted.
      for (int k = kPerThread - 1; k >= 0; --k) {
        const int i = t * kPerThread + k;
        w.write(ids[i], make_pair(int64_t(i) * 50'000'000, unsigned(i)));
        EXPECT_TRUE(manifest_matches_disk(dir));
      }
    });
  for (auto& th : threads) th.join();
  w.close({{"stop_reason", "frames"}});
  const std::vector<std::string> journal = journal_ids(dir);
  ASSERT_EQ(journal.size(), ids.size());
  EXPECT_FALSE(std::is_sorted(journal.begin(), journal.end()));
  const io::Sequence seq = io::read_manifest(dir + "/manifest.json");
  ASSERT_EQ(seq.frames.size(), ids.size());
  for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(seq.frames[i].id, ids[i]);
  EXPECT_TRUE(manifest_matches_disk(dir));
}

TEST(SequenceWriter, ResumeDropsWhatACrashBrokeAndContinuesNumbering) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  {
    SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kNew);
    for (int i = 0; i < 5; ++i) w.write(w.next_id(), make_pair(int64_t(i) * 1'000'000, unsigned(10 + i)));
  }  // no close(): a run that ended abruptly
  // The crash: a journal line cut short, a truncated PNG, a temp file of a dead
  // process, and a whole frame (000006) whose journal line was never written.
  { std::ofstream(dir + "/frames.jsonl", std::ios::app) << R"({"id": "000005", "t": 0.)"; }
  const std::string cut = dir + "/raw/left/000003.png";
  fs::resize_file(cut, fs::file_size(cut) / 2);
  const std::string stray =
      dir + "/raw/left/" + io::kTempPrefix + io::temp_writer_id() + "-999999999-0-000005.png";  // this host's
  { std::ofstream(stray) << "partial"; }
  for (const char* role : {"left", "right"})
    for (const char* ext : {".png", ".png.json"})
      fs::copy_file(dir + "/raw/" + role + "/000004" + ext, dir + "/raw/" + role + "/000006" + ext);

  SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kResume);
  const ResumeReport& r = w.resume_report();
  EXPECT_EQ(r.kept, 4u);
  EXPECT_EQ(r.adopted, 1u);
  EXPECT_EQ(r.dropped, 1u);
  EXPECT_EQ(r.cut_lines, 1u);
  EXPECT_EQ(r.stale_temps, 1);
  EXPECT_FALSE(fs::exists(stray));
  EXPECT_FALSE(fs::exists(cut));
  EXPECT_TRUE(manifest_matches_disk(dir));
  EXPECT_EQ(journal_ids(dir), (std::vector<std::string>{"000000", "000001", "000002", "000004", "000006"}));
  const std::string next = w.next_id();
  EXPECT_EQ(next, "000007");
  w.write(next, make_pair(7'000'000, 20));
  w.close({{"stop_reason", "signal"}});
  const io::Sequence seq = io::read_manifest(dir + "/manifest.json");
  std::vector<std::string> ids;
  for (const auto& f : seq.frames) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"000000", "000001", "000002", "000004", "000006", "000007"}));
  EXPECT_TRUE(manifest_matches_disk(dir));
  EXPECT_EQ(io::read_json_file(dir + "/manifest.json")["capture"]["resumed"]["dropped"], 1);
}

TEST(SequenceWriter, KilledMidRunThenResumedListsExactlyTheWholeFramesOnDisk) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0) << std::strerror(errno);
  if (pid == 0) {  // the recorder, killed with SIGKILL at some point of its loop
    try {
      WriterOptions o = fast_options();
      o.manifest_interval_s = 0.01;
      SequenceWriter w(dir, "main", kRig, kProvenance, o, WriterMode::kNew);
      for (int i = 0; i < 100000; ++i) w.write(w.next_id(), make_pair(int64_t(i) * 1000, unsigned(i)));
    } catch (...) {
    }
    ::_exit(1);
  }
  // Kill it once some frames are journaled: wherever it is in a frame.
  for (int spin = 0; spin < 4000 && journal_ids_count(dir) < 20; ++spin) ::usleep(1000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the recorder ended before it was killed";
  EXPECT_TRUE(manifest_matches_disk(dir));  // the manifest of the killed run, as it was left

  SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kResume);
  EXPECT_GE(w.frames(), 20u) << w.resume_report().to_json().dump();
  EXPECT_TRUE(manifest_matches_disk(dir));
  size_t pngs = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".noctua-tmp-"), std::string::npos) << e.path();
    pngs += e.path().extension() == ".png";
  }
  EXPECT_EQ(pngs, 2 * w.frames());  // nothing on disk that the sequence does not list
  EXPECT_EQ(journal_ids(dir).size(), w.frames());
  const std::string next = w.next_id();
  EXPECT_EQ(std::stoull(next), std::stoull(journal_ids(dir).back()) + 1);
}

TEST(SequenceWriter, NewRefusesAnExistingSequenceOverwriteClearsItResumeChecksTheRig) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  {
    SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kNew);
    w.write(w.next_id(), make_pair(0, 1));
    w.write(w.next_id(), make_pair(1, 2));
    w.close({});
  }
  const std::string msg = error_message(
      [&] { SequenceWriter(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kNew); }, ExitCode::kUsage);
  EXPECT_CONTAINS(msg, dir + "/manifest.json");
  EXPECT_EQ(io::read_manifest(dir + "/manifest.json").frames.size(), 2u);  // refusing touched nothing

  json other_rig = kRig;
  other_rig["tolerance_ms"] = 5;
  EXPECT_CONTAINS(error_message([&] { SequenceWriter(dir, "main", other_rig, kProvenance, fast_options(),
                                                     WriterMode::kResume); },
                                ExitCode::kUsage),
                  "rig");

  SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kOverwrite);
  EXPECT_EQ(w.frames(), 0u);
  EXPECT_EQ(w.next_id(), "000000");
  EXPECT_FALSE(fs::exists(dir + "/raw/left/000001.png"));
  EXPECT_TRUE(journal_ids(dir).empty());
}

TEST(SequenceWriter, BadFramesThrowAndLeaveNothing) {
  TempDir tmp;
  const std::string dir = tmp.file("main");
  SequenceWriter w(dir, "main", kRig, kProvenance, fast_options(), WriterMode::kNew);
  FramePair bad = make_pair(0, 1);
  bad.right.image = cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0f));
  const std::string id = w.next_id();
  EXPECT_CONTAINS(error_message([&] { w.write(id, bad); }, ExitCode::kRuntime), "raw/right/000000.png");
  FramePair deep = make_pair(0, 1, CV_8UC1, 8);
  deep.left.bit_depth = 12;  // 12 significant bits cannot sit in an 8-bit image
  EXPECT_CONTAINS(error_message([&] { w.write(id, deep); }, ExitCode::kRuntime), "bit_depth = 12");
  EXPECT_FALSE(fs::exists(dir + "/raw/left/000000.png"));
  EXPECT_TRUE(journal_ids(dir).empty());
  w.write(id, make_pair(0, 1));
  EXPECT_CONTAINS(error_message([&] { w.write(id, make_pair(0, 1)); }, ExitCode::kRuntime), "twice");
  EXPECT_EQ(w.frames(), 1u);
}

// --- disk full, on a 2 MiB tmpfs mounted in a private mount namespace -------

constexpr int kSkip = 77;

// Runs in the forked child; returns its exit code and writes what it found to `report`.
int disk_full_child(const std::string& base, std::ostringstream& report) {
  if (::unshare(CLONE_NEWNS) != 0) {
    report << "unshare(CLONE_NEWNS) failed: " << std::strerror(errno) << " (needs root / CAP_SYS_ADMIN)";
    return kSkip;
  }
  // Private propagation: the tmpfs must not appear in (or outlive) the parent's namespace.
  if (::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
    report << "making mounts private failed: " << std::strerror(errno);
    return kSkip;
  }
  const std::string mnt = base + "/mnt";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=2m") != 0) {
    report << "mounting a tmpfs failed: " << std::strerror(errno);
    return kSkip;
  }
  const std::string dir = mnt + "/main";
  WriterOptions o;
  o.manifest_interval_s = 0;
  o.reserve_bytes = 64 << 10;
  std::string error;
  size_t written = 0;
  bool ok = true;
  auto check = [&](bool cond, const std::string& what) {
    if (!cond) {
      report << "FAILED: " << what << "\n";
      ok = false;
    }
  };
  try {
    SequenceWriter w(dir, "main", kRig, kProvenance, o, WriterMode::kNew);
    for (int i = 0; i < 1000 && error.empty(); ++i) {
      const std::string id = w.next_id();
      FramePair p = {make_frame("l", CV_16UC1, 14, i, 2 * i, 96, 128), make_frame("r", CV_16UC1, 14, i, 2 * i + 1, 96, 128)};
      try {
        w.write(id, p);
        ++written;
      } catch (const io::DiskFull& e) {
        error = e.what();
      }
    }
    w.close({{"stop_reason", "disk full"}});
    report << "frames written before the disk filled: " << written << "; error: " << error << "\n";
    check(written > 5, "some frames fit on 2 MiB");
    check(error.find("disk full") != std::string::npos, "the error says \"disk full\"");
    check(w.frames() == written, "frames() counts the written frames");
    const io::Sequence seq = io::read_manifest(dir + "/manifest.json");
    check(seq.frames.size() == written, "the manifest lists every written frame");
    const json m = io::read_json_file(dir + "/manifest.json");
    check(m["capture"]["complete"] == true, "the manifest is complete");
    check(m["capture"]["stop_reason"] == "disk full", "the summary is in the manifest");
    check(journal_ids(dir).size() == written, "the journal lists every written frame");
    for (const auto& f : seq.frames)
      for (const std::string& png : {f.left, f.right}) {
        try {
          io::read_image(png);
        } catch (const Error& e) {
          check(false, e.what());
        }
      }
    size_t pngs = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      check(name.find(".noctua-tmp-") == std::string::npos, "no temp file left: " + name);
      pngs += e.path().extension() == ".png";
    }
    check(pngs == 2 * written, "no PNG under a final name besides the listed ones");
  } catch (const std::exception& e) {
    report << "FAILED: unexpected exception: " << e.what() << "\n";
    ok = false;
  }
  return ok ? 0 : 1;
}

TEST(SequenceWriterDiskFull, StopsCleanlyWithACompleteManifestOfWholeFrames) {
  TempDir tmp;
  const std::string report_path = tmp.file("report.txt");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0) << std::strerror(errno);
  if (pid == 0) {
    std::ostringstream report;
    int rc = kSkip;
    try {
      rc = disk_full_child(tmp.path().string(), report);
    } catch (const std::exception& e) {
      report << "FAILED: " << e.what();
      rc = 1;
    }
    std::ofstream(report_path) << report.str();
    ::_exit(rc);  // no gtest teardown, no TempDir cleanup in the child
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::ifstream in(report_path);
  const std::string report((std::istreambuf_iterator<char>(in)), {});
  ASSERT_TRUE(WIFEXITED(status)) << "child died: " << report;
  if (WEXITSTATUS(status) == kSkip) GTEST_SKIP() << "disk-full test skipped: " << report;
  EXPECT_EQ(WEXITSTATUS(status), 0) << report;
  std::cout << report;
}

}  // namespace
}  // namespace noctua::capture
