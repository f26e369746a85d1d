// Hostile inputs through the real tools (issue 20, "Crashes, hangs, memory
// blow-ups"): each case ends within seconds, under the run() memory cap, with one
// stderr line naming the file, key or value, the documented exit code (2 bad
// input, 3 some frames failed), and every input byte-identical afterwards.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "cli_helpers.hpp"
#include "core/sha256.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kW = 96, kH = 64;

std::string nested(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }
std::string deep_object(int levels) {
  std::string s;
  for (int i = 0; i < levels; ++i) s += "{\"a\":";
  return s + "1" + std::string(levels, '}');
}

// Records the sha256 of every regular file under a directory (or of one file) and
// checks, at the end of the test, that none changed.
class InputGuard {
 public:
  void add(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      for (const auto& e : fs::recursive_directory_iterator(path, ec))
        if (std::error_code s; e.is_regular_file(s)) add(e.path().string());
      return;
    }
    if (fs::is_regular_file(path, ec)) hashes_[path] = sha256_file(path);
  }
  void expect_unchanged() const {
    ASSERT_FALSE(hashes_.empty());
    for (const auto& [path, hash] : hashes_) EXPECT_EQ(sha256_file(path), hash) << path << " was modified";
  }

 private:
  std::map<std::string, std::string> hashes_;
};

class hostile_cli_test : public ::testing::Test {
 protected:
  TempDir dir;
  InputGuard inputs;
  StereoPair p;
  void SetUp() override {
    p = write_pair(dir.path(), "in/left.png", "in/right.png", kW, kH, 4, 3);
  }
  void TearDown() override { inputs.expect_unchanged(); }
  // The tool with a 60 s limit: a hang fails the test quickly instead of blocking.
  RunResult tool(const std::string& name, std::vector<std::string> args, const std::string& env = "") {
    if (env.empty()) {
      args.insert(args.begin(), tool_path(name));
      return run(args, "/dev/null", 60);
    }
    std::string cmd = env + " '" + tool_path(name) + "'";
    for (const auto& a : args) cmd += " '" + a + "'";
    return run_shell(cmd, 60);
  }
  RunResult disparity(std::vector<std::string> args, const std::string& env = "") {
    for (const char* a : {"--max_disparity", "16"}) args.push_back(a);
    return tool("noctua-disparity", args, env);
  }
  std::string write(const std::string& name, const std::string& bytes) {
    fs::create_directories(fs::path(dir / name).parent_path());
    write_file(dir / name, bytes);
    inputs.add(dir / name);
    return dir / name;
  }
  std::string manifest(const json& frame_extra) {
    json f = {{"id", "000"}, {"left", p.left}, {"right", p.right}};
    f.update(frame_extra);
    return write("manifest.json", json{{"frames", {f}}}.dump());
  }
};

TEST_F(hostile_cli_test, DeepJsonConfigManifestAndSidecarFailCleanly) {
  inputs.add(dir / "in");
  const std::string cfg = write("deep.json", nested(20000));
  RunResult r = disparity({p.left, p.right, "--out", dir / "o.exr", "--config", cfg});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {cfg, "nested deeper than 200 levels"});

  const std::string m = write("deep_manifest.json", deep_object(20000));
  r = disparity({"--manifest", m, "--out", dir / "o"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {m, "nested deeper than 200 levels"});

  fs::create_directories(dir / "disp");
  io::write_disparity(dir / "disp/000.exr", cv::Mat(kH, kW, CV_32FC1, cv::Scalar(4.f)),
                      io::DisparityEncoding::float_exr());
  inputs.add(dir / "disp");
  const std::string boxes = write("boxes.json", "{\"frames\": " + deep_object(20000) + "}");
  r = tool("noctua-detect", {"--input", dir / "disp", "--boxes", boxes, "--out", dir / "det"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {boxes, "nested deeper than 200 levels"});

  // A corrupt sidecar is that frame's error: the batch goes on and exits 3.
  write_sequence(dir / "seq", 2, kW, kH);
  const std::string side = write("seq/left/000.png.json", deep_object(20000));
  inputs.add(dir / "seq");
  r = disparity({"--left", dir / "seq/left/*.png", "--right", dir / "seq/right/*.png", "--out", dir / "seq_out"});
  EXPECT_EQ(r.exit_code, 3) << r.describe();
  expect_one_line_naming(r, {side, "nested deeper than 200 levels"});
  EXPECT_TRUE(exists(dir / "seq_out/001.exr")) << r.describe();
}

TEST_F(hostile_cli_test, FifoDevZeroAndHugeJsonAreRefusedWithoutReading) {
  inputs.add(dir / "in");
  const std::string fifo = dir / "config.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  RunResult r = disparity({p.left, p.right, "--out", dir / "o.exr", "--config", fifo});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {fifo, "not a regular file (a FIFO)"});

  r = tool("noctua-calibrate", {"--import.format", "middlebury", "--import.from", fifo, "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {fifo, "not a regular file (a FIFO)"});

  r = disparity({"--manifest", "/dev/zero", "--out", dir / "o"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"/dev/zero", "not a regular file (a character device)"});

  // A piped config is fine (--print-config | ... --config /dev/stdin); an endless one ends at the limit.
  r = run({tool_path("noctua-disparity"), p.left, p.right, "--out", dir / "o.exr", "--config", "/dev/stdin"},
          "/dev/zero", 60);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"/dev/stdin", "more than 64 MiB"});

  r = disparity({"/dev/zero", p.right, "--out", dir / "o.exr"});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {"/dev/zero", "not a regular file"});

  // 200 MB (sparse, so the test writes nothing): refused from its size, not echoed.
  const std::string huge = dir / "huge.json";
  write_file(huge, "{\"threads\": \"");
  ASSERT_EQ(::truncate(huge.c_str(), 200 << 20), 0);
  inputs.add(huge);
  r = disparity({p.left, p.right, "--out", dir / "o.exr", "--config", huge});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {huge, "209715200 bytes: JSON inputs are limited to 64 MiB"});
  EXPECT_LT(r.err.size(), 400u);
  EXPECT_FALSE(exists(dir / "o.exr"));
}

TEST_F(hostile_cli_test, NumbersOutOfRangeAreUsageErrors) {
  inputs.add(dir / "in");
  for (const std::string threads : {"70000", "1025", "4294967296", "-1"}) {
    RunResult r = disparity({p.left, p.right, "--out", dir / "o.exr", "--threads", threads});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"threads = " + threads, "must be in [0, 1024]"});
  }
  EXPECT_FALSE(exists(dir / "o.exr"));

  // Used as 16 before (4294967312 mod 2^32); 9000 is an int but outside the option's range.
  std::string m = manifest({{"max_disparity", 4294967312ULL}});
  RunResult r = disparity({"--manifest", m, "--out", dir / "o"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {m, "frames[0].max_disparity = 4294967312", "positive integer"});
  m = manifest({{"max_disparity", 9000}});
  r = disparity({"--manifest", m, "--out", dir / "o"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {m, "frame 000", "max_disparity = 9000", "must be in [-1024, 8192]"});

  fs::create_directories(dir / "disp");
  io::write_disparity(dir / "disp/000.exr", cv::Mat(kH, kW, CV_32FC1, cv::Scalar(4.f)),
                      io::DisparityEncoding::float_exr());
  inputs.add(dir / "disp");
  const std::string boxes = write("boxes.json", "{\"frames\": {\"000\": [{\"label\": \"p\", \"box\": [0, 0, 1e999, 4]}]}}");
  r = tool("noctua-detect", {"--input", dir / "disp", "--boxes", boxes, "--out", dir / "det"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {boxes, "number overflow"});
  EXPECT_FALSE(contains(r.err, "json.exception")) << r.describe();
}

TEST_F(hostile_cli_test, ImageBombsAreRefusedFromTheirHeaders) {
  inputs.add(dir / "in");
  const std::string pgm = write("bomb.pgm", "P5 40000 30000 65535\n");  // 21 bytes for 2.4 GB
  RunResult r = disparity({pgm, pgm, "--out", dir / "o.exr"});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {pgm, "truncated netpbm data", "needs 2400000000 bytes, the file has 0"});

  const std::string pfm = write("disp/bomb.pfm", "Pf\n30000 20000\n-1\n");  // 19 bytes
  r = tool("noctua-filter", {pfm, "--out", dir / "f.exr", "--chain", "blob"});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {pfm, "needs 2400000000 bytes"});

  // A 16-bit all-zero PNG: a few hundred KB on disk, 128 MB decoded.
  const std::string bomb = dir / "bomb.png";
  io::write_image(bomb, cv::Mat(8000, 8000, CV_16UC1, cv::Scalar(0)));
  inputs.add(bomb);
  ASSERT_LT(fs::file_size(bomb), 1u << 20);
  r = disparity({bomb, bomb, "--out", dir / "o.exr"}, "NOCTUA_IMAGE_LIMIT_MB=64");
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {bomb, "8000x8000x1 decodes to 122 MB, over the 64 MB limit (NOCTUA_IMAGE_LIMIT_MB)"});
  // Under the default budget the pair's headers are compared before either is decoded.
  r = disparity({p.left, bomb, "--out", dir / "o.exr"});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {bomb, "size 8000x8000 differs from left"});
  EXPECT_FALSE(exists(dir / "o.exr"));
}

TEST_F(hostile_cli_test, PfmScaleZeroOrNanIsRefused) {
  inputs.add(dir / "in");
  std::string pixels;
  for (int i = 0; i < 16; ++i) {
    float v = 1.5f;
    pixels.append(reinterpret_cast<const char*>(&v), 4);
  }
  for (const std::string scale : {"0", "nan"}) {
    const std::string pfm = write("disp/s" + scale + ".pfm", "Pf\n4 4\n" + scale + "\n" + pixels);
    RunResult r = tool("noctua-filter", {pfm, "--out", dir / ("f" + scale + ".exr"), "--chain", "blob"});
    EXPECT_NE(r.exit_code, 0) << r.describe();
    expect_one_line_naming(r, {pfm, "PFM scale " + scale, "gives no byte order"});
  }
}

TEST_F(hostile_cli_test, SymlinkLoopFailsItsFrameOnly) {
  inputs.add(dir / "in");
  cv::Mat d(24, 32, CV_32FC1, cv::Scalar(8.f));
  fs::create_directories(dir / "disp");
  io::write_disparity(dir / "disp/a.exr", d, io::DisparityEncoding::float_exr());
  write_file(dir / "disp/a.exr.json", json{{"kind", "disparity"}, {"level", 0}, {"disparity_units", "px"}}.dump());
  fs::create_symlink("b.exr", dir / "disp/b.exr");  // a loop of one
  inputs.add(dir / "disp");
  RunResult r = tool("noctua-filter", {"--input", dir / "disp", "--out", dir / "filt", "--chain", "blob"});
  EXPECT_EQ(r.exit_code, 3) << r.describe();
  expect_one_line_naming(r, {"frame b", dir / "disp/b.exr"});
  EXPECT_EQ(r.json()["done"], 1) << r.describe();
  EXPECT_TRUE(exists(dir / "filt/a.exr")) << r.describe();
}

TEST_F(hostile_cli_test, NonUtf8NamesAreRefusedUpFront) {
  inputs.add(dir / "in");
  write_pair(dir / "bad", "left/caf\xE9.png", "right/caf\xE9.png", kW, kH, 4, 5);
  inputs.add(dir / "bad");
  RunResult r = disparity({"--left", dir / "bad/left/*.png", "--right", dir / "bad/right/*.png", "--out",
                           dir / "o", "--log-json", dir / "log.jsonl"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"caf\\xE9.png", "not valid UTF-8"});
  EXPECT_FALSE(exists(dir / "o"));
  r = disparity({dir / "bad/left/caf\xE9.png", p.right, "--out", dir / "o.exr"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"caf\\xE9.png", "not valid UTF-8"});
}

// A run directory noctua-evaluate lists itself: a name that is not UTF-8 is refused
// (the report is JSON) with one line, not an exception from the JSON library.
TEST_F(hostile_cli_test, NonUtf8NamesInARunDirectoryAreRefused) {
  write("run/disp/caf\xE9.exr.json", json{{"kind", "disparity"}, {"provenance", {{"tool", "noctua-disparity"}}}}.dump());
  RunResult r = tool("noctua-evaluate", {"--run", dir / "run", "--report", dir / "report.html"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"caf\\xE9.exr.json", "not valid UTF-8"});
  EXPECT_FALSE(exists(dir / "report.html"));
}

TEST_F(hostile_cli_test, ImplausibleSidecarCameraNamesKeyAndValue) {
  inputs.add(dir / "in");
  const json cam = {{"width", kW}, {"height", kH}, {"fx", 1e300}, {"fy", 500}, {"cx", 48},
                    {"cy", 32},    {"baseline_m", 0.12}};
  const std::string side = write("in/left.png.json", json{{"camera", cam}}.dump());
  RunResult r = disparity({p.left, p.right, "--out", dir / "o.exr", "--depth"});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  expect_one_line_naming(r, {side, "camera.fx = 1e+300", "must be in (0, 1e+06]"});
}

TEST_F(hostile_cli_test, CalibrationImportersRefuseHugeImageSizes) {
  inputs.add(dir / "in");
  const std::string mb = write("calib.txt",
                               "cam0=[500 0 320; 0 500 240; 0 0 1]\ncam1=[500 0 320; 0 500 240; 0 0 1]\n"
                               "doffs=0\nbaseline=120\nwidth=1e10\nheight=480\n");
  RunResult r = tool("noctua-calibrate", {"--import.format", "middlebury", "--import.from", mb, "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {mb, "width = 10000000000", "whole number in [1, 32768]"});
  const std::string ros = write("left.yaml",
                                "image_width: 1e10\nimage_height: 480\ncamera_name: l\ncamera_matrix:\n  rows: 3\n"
                                "  cols: 3\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndistortion_model: plumb_bob\n"
                                "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n");
  r = tool("noctua-calibrate", {"--import.format", "ros", "--import.from", ros, "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {ros, "image_width = 10000000000"});
  EXPECT_FALSE(exists(dir / "x.json"));
}

// KITTI's 0 is "invalid": every matcher's valid zeros must survive --format kitti-png.
TEST_F(hostile_cli_test, KittiPngWorksForEveryMatcherAndKeepsValidity) {
  inputs.add(dir / "in");
  RunResult list = tool("noctua-disparity", {p.left, p.right, "--out", dir / "unused.exr", "--list-matchers"});
  ASSERT_EQ(list.exit_code, 0) << list.describe();
  // A plane at disparity 0: almost every valid pixel is a valid zero.
  const StereoPair zero = write_pair(dir / "zero", "left.png", "right.png", kW, kH, 0, 9);
  inputs.add(dir / "zero");
  std::istringstream lines(list.out);
  std::string line;
  int matchers = 0;
  while (std::getline(lines, line)) {
    const std::string name = line.substr(0, line.find('\t'));
    if (name.empty()) continue;
    SCOPED_TRACE(name);
    ++matchers;
    const std::string base = dir / ("out/" + name);
    std::vector<std::string> common = {zero.left, zero.right, "--matcher", name, "--min_disparity", "0", "--max_disparity", "16"};
    std::vector<std::string> as_png = common, as_exr = common;
    as_png.insert(as_png.end(), {"--out", base + ".png", "--format", "kitti-png"});
    as_exr.insert(as_exr.end(), {"--out", base + ".exr"});
    RunResult png = tool("noctua-disparity", as_png);
    ASSERT_EQ(png.exit_code, 0) << png.describe();
    RunResult exr = tool("noctua-disparity", as_exr);
    ASSERT_EQ(exr.exit_code, 0) << exr.describe();
    const cv::Mat k = io::read_disparity(base + ".png"), f = io::read_disparity(base + ".exr");
    ASSERT_EQ(k.size(), f.size());
    int valid_k = 0, valid_f = 0, zeros = 0;
    for (int y = 0; y < f.rows; ++y) {
      for (int x = 0; x < f.cols; ++x) {
        valid_k += std::isfinite(k.at<float>(y, x));
        valid_f += std::isfinite(f.at<float>(y, x));
        zeros += f.at<float>(y, x) == 0.f;
        if (std::isfinite(f.at<float>(y, x))) {
          EXPECT_NEAR(k.at<float>(y, x), std::max(f.at<float>(y, x), 1.f / 256), 0.5 / 256) << x << "," << y;
        }
      }
    }
    EXPECT_EQ(valid_k, valid_f);
    EXPECT_GT(zeros, valid_f / 2) << "the plane at d = 0 is not found";
  }
  EXPECT_GE(matchers, 2);
}

}  // namespace
}  // namespace noctua::cli_test
