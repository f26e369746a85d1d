// Hostile and corrupt inputs at the readers: each ends in one Error naming the
// file (and key, value) before anything large is read, allocated or recursed.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/image_io.hpp"
#include "io/input_file.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/netpbm.hpp"
#include "io/object_reader.hpp"
#include "io/sidecar.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using nlohmann::json;
using test::error_message;
using test::TempDir;
using test::write_bytes;

std::string nested(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

TEST(HostileJson, DepthIsLimitedBeforeParsing) {
  EXPECT_NO_THROW(parse_json(nested(kMaxJsonDepth), "ok.json"));
  std::string m = error_message([] { parse_json(nested(20000), "deep.json"); }, ExitCode::kUsage);
  EXPECT_EQ(m, "deep.json: invalid JSON: nested deeper than 200 levels at byte 200");
  // Brackets inside strings are text, an escaped quote does not end the string.
  const std::string in_string = "{\"a\": \"\\\"" + std::string(5000, '[') + "\"}";
  EXPECT_EQ(parse_json(in_string, "s.json")["a"].get<std::string>().size(), 5001u);
  std::string objects;
  for (int i = 0; i < 300; ++i) objects += "{\"k\":";
  objects += "1" + std::string(300, '}');
  EXPECT_CONTAINS(error_message([&] { parse_json(objects, "cfg.json"); }, ExitCode::kUsage), "nested deeper");
}

TEST(HostileJson, NumberOverflowIsAUsageErrorNamingTheFile) {
  TempDir dir;
  write_bytes(dir.file("boxes.json"), "{\"boxes\": [[0, 0, 1e999, 4]]}");
  std::string m = error_message([&] { read_json_file(dir.file("boxes.json")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, dir.file("boxes.json") + ": invalid JSON: number overflow");
  EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
}

TEST(HostileJson, OversizedFileFailsFromItsSizeWithoutEchoingIt) {
  TempDir dir;
  const std::string path = dir.file("huge.json");
  {
    std::ofstream out(path);
    out << "[\"";
  }
  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(kMaxJsonBytes + 1)), 0);  // sparse: nothing is written
  std::string m = error_message([&] { read_json_file(path); }, ExitCode::kUsage);
  EXPECT_EQ(m, path + ": " + std::to_string(kMaxJsonBytes + 1) + " bytes: JSON inputs are limited to 64 MiB");
  EXPECT_CONTAINS(error_message([] { parse_json(std::string(kMaxJsonBytes + 1, ' '), "x.json"); }, ExitCode::kUsage),
                  "x.json: invalid JSON: 67108865 bytes exceed the 64 MiB limit");
}

TEST(HostileJson, LongBadTokensAreCutInTheMessage) {
  const std::string text = "[" + std::string(100000, 'x') + "]";
  std::string m = error_message([&] { parse_json(text, "t.json"); }, ExitCode::kUsage);
  EXPECT_LT(m.size(), 500u) << m.size();
  EXPECT_CONTAINS(m, "t.json: invalid JSON: ");
}

TEST(HostileInputs, FifoAndDevicesAreRefusedBeforeOpening) {
  TempDir dir;
  const std::string fifo = dir.file("config.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);  // opening it for reading would block
  EXPECT_EQ(error_message([&] { read_json_file(fifo); }, ExitCode::kUsage), fifo + ": not a regular file (a FIFO)");
  EXPECT_EQ(error_message([&] { read_text_file(fifo); }, ExitCode::kUsage), fifo + ": not a regular file (a FIFO)");
  EXPECT_EQ(error_message([] { read_text_file("/dev/zero"); }, ExitCode::kUsage),
            "/dev/zero: not a regular file (a character device)");
  EXPECT_EQ(error_message([] { read_image("/dev/zero"); }, ExitCode::kUsage),
            "/dev/zero: not a regular file (a character device)");
  ASSERT_EQ(::mkfifo(dir.file("f.pgm").c_str(), 0600), 0);
  EXPECT_CONTAINS(error_message([&] { read_image(dir.file("f.pgm")); }, ExitCode::kUsage), "a FIFO");
  EXPECT_CONTAINS(error_message([&] { read_image(dir.path().string()); }, ExitCode::kUsage), "a directory");
}

TEST(HostileNetpbm, HeaderIsCheckedAgainstTheFileSizeBeforeAllocating) {
  TempDir dir;
  write_bytes(dir.file("bomb.pgm"), "P5 40000 30000 65535\n");  // 21 bytes claiming 2.4 GB
  std::string m = error_message([&] { read_image(dir.file("bomb.pgm")); }, ExitCode::kRuntime);
  EXPECT_EQ(m, dir.file("bomb.pgm") + ": cannot read image: truncated netpbm data (the header's 40000x30000 needs "
                                      "2400000000 bytes, the file has 0)");
  write_bytes(dir.file("bomb.pfm"), "Pf\n30000 20000\n-1\n");  // 19 bytes
  EXPECT_CONTAINS(error_message([&] { probe_image(dir.file("bomb.pfm")); }, ExitCode::kRuntime),
                  "needs 2400000000 bytes, the file has 0");
  write_bytes(dir.file("short.pgm"), "P5 4 2 255\n" + std::string(7, 'a'));
  EXPECT_CONTAINS(error_message([&] { read_image(dir.file("short.pgm")); }, ExitCode::kRuntime), "the file has 7");
  write_bytes(dir.file("whole.pgm"), "P5 4 2 255\n" + std::string(8, 'a'));
  EXPECT_EQ(read_image(dir.file("whole.pgm")).size(), cv::Size(4, 2));
  write_bytes(dir.file("token.pgm"), "P5 " + std::string(100000, '1'));
  EXPECT_LT(error_message([&] { read_image(dir.file("token.pgm")); }, ExitCode::kRuntime).size(), 200u);
}

TEST(HostileNetpbm, PfmScaleWithoutASignIsRefused) {
  TempDir dir;
  float v = 1.5f;
  const std::string pixel(reinterpret_cast<const char*>(&v), 4);
  for (const std::string scale : {"0", "0.0", "nan", "inf"}) {
    write_bytes(dir.file("s.pfm"), "Pf\n1 1\n" + scale + "\n" + pixel);
    std::string m = error_message([&] { read_image(dir.file("s.pfm")); }, ExitCode::kRuntime);
    EXPECT_CONTAINS(m, dir.file("s.pfm") + ": cannot read image: PFM scale ");
    EXPECT_CONTAINS(m, "gives no byte order");
  }
  write_bytes(dir.file("s.pfm"), "Pf\n1 1\n-1\n" + pixel);
  EXPECT_EQ(read_image(dir.file("s.pfm")).at<float>(0, 0), 1.5f);
}

// Sets NOCTUA_IMAGE_LIMIT_MB for one test.
struct ImageLimit {
  explicit ImageLimit(const char* mb) { ::setenv("NOCTUA_IMAGE_LIMIT_MB", mb, 1); }
  ~ImageLimit() { ::unsetenv("NOCTUA_IMAGE_LIMIT_MB"); }
};

TEST(HostileImages, PixelBudgetIsCheckedFromTheHeader) {
  TempDir dir;
  // 2048 x 1024 x 16-bit = 4 MB decoded, a few KB on disk.
  write_image(dir.file("big.png"), cv::Mat(1024, 2048, CV_16UC1, cv::Scalar(0)));
  write_image(dir.file("big.pgm"), cv::Mat(1024, 2048, CV_16UC1, cv::Scalar(0)));
  EXPECT_EQ(image_limit_bytes(), kDefaultImageLimitMB << 20);
  EXPECT_EQ(read_image(dir.file("big.png")).cols, 2048);
  ImageLimit limit("3");
  for (const char* name : {"big.png", "big.pgm"}) {
    std::string m = error_message([&] { read_image(dir.file(name)); }, ExitCode::kRuntime);
    EXPECT_EQ(m, dir.file(name) + ": cannot read image: 2048x1024x1 decodes to 4 MB, over the 3 MB limit "
                                  "(NOCTUA_IMAGE_LIMIT_MB)");
    EXPECT_CONTAINS(error_message([&] { probe_image(dir.file(name)); }, ExitCode::kRuntime), "over the 3 MB limit");
  }
  EXPECT_CONTAINS(error_message([&] { read_gray_like_decoder(dir.file("big.png")); }, ExitCode::kRuntime),
                  "over the 3 MB limit");
  ImageLimit bad("lots");
  EXPECT_EQ(error_message([] { image_limit_bytes(); }, ExitCode::kUsage),
            "NOCTUA_IMAGE_LIMIT_MB = lots: expected a whole number of MB in [1, 16777216]");
}

TEST(HostileManifest, MaxDisparityIsRangeCheckedBeforeNarrowing) {
  TempDir dir;
  for (const std::string v : {"4294967312", "0", "-3", "2147483648", "1.5"}) {
    write_bytes(dir.file("m.json"),
                "{\"frames\": [{\"id\": \"a\", \"left\": \"l.png\", \"right\": \"r.png\", \"max_disparity\": " + v + "}]}");
    std::string m = error_message([&] { read_manifest(dir.file("m.json")); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, dir.file("m.json") + ": frames[0].max_disparity = " + v + ": expected a positive integer");
  }
  write_bytes(dir.file("m.json"),
              "{\"frames\": [{\"id\": \"a\", \"left\": \"l.png\", \"right\": \"r.png\", \"max_disparity\": 2147483647}]}");
  EXPECT_EQ(*read_manifest(dir.file("m.json")).frames[0].max_disparity, 2147483647);
}

TEST(HostileManifest, SymlinkLoopIsOneEntryNotTheWholeListing) {
  TempDir dir;
  write_bytes(dir.file("a.exr"), "x");
  std::filesystem::create_symlink("b.exr", dir.file("loop.exr"));
  std::filesystem::create_symlink("loop.exr", dir.file("b.exr"));
  std::filesystem::create_symlink("dangling-target", dir.file("gone.exr"));
  const auto ids = disparity_ids(dir.path().string(), ".exr");
  // A dangling link is an entry too: its frame fails with "cannot open" (exit 3).
  EXPECT_EQ(ids, (std::vector<std::string>{"a", "b", "gone", "loop"}));
  EXPECT_CONTAINS(error_message([&] { read_image(dir.file("loop.exr")); }, ExitCode::kRuntime),
                  "loop.exr: cannot open: Too many levels of symbolic links");
}

TEST(HostileNames, NonUtf8NamesAreRefusedUpFrontAndShownEscaped) {
  TempDir dir;
  const std::string bad = dir.file("caf\xE9.png");
  write_image(bad, cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
  write_image(dir.file("r.png"), cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
  std::string m = error_message([&] { sequence_from_globs(dir.file("*.png"), dir.file("*.png")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "caf\\xE9.png: not valid UTF-8");
  EXPECT_TRUE(is_utf8(m));
  EXPECT_CONTAINS(error_message([&] { single_pair(bad, dir.file("r.png")); }, ExitCode::kUsage), "left = ");
  write_bytes(dir.file("caf\xE9.exr"), "x");
  EXPECT_CONTAINS(error_message([&] { disparity_ids(dir.path().string(), ".exr"); }, ExitCode::kUsage),
                  "input = caf\\xE9.exr: not valid UTF-8");
  EXPECT_EQ(escape_bytes("ok \xC3\xA9 \xFF\n"), "ok \xC3\xA9 \\xFF\\x0A");
}

json camera() {
  return {{"width", 1242}, {"height", 375}, {"fx", 721.5}, {"fy", 721.5}, {"cx", 609.6},
          {"cy", 172.9},  {"baseline_m", 0.54}, {"doffs", 0.0}, {"level", 0}};
}

TEST(HostileSidecar, ImplausibleCameraValuesNameKeyAndValue) {
  EXPECT_NO_THROW(CameraModel::from_json(camera(), "l.png.json"));
  const std::vector<std::pair<std::string, json>> bad = {
      {"fx", 1e300},      {"fy", 2e6},       {"cx", 1e9},          {"cy", -1e4},   {"baseline_m", 1e-300},
      {"baseline_m", 5e3}, {"doffs", 1e300}, {"width", 4294967296.0}, {"height", 1e6}, {"level", 64.0}};
  for (const auto& [key, value] : bad) {
    json j = camera();
    j[key] = value;
    std::string m = error_message([&] { CameraModel::from_json(j, "l.png.json"); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "l.png.json: camera." + key + " = " + value.dump() + ": must be in ");
  }
}

TEST(HostileSidecar, StoredLevelIsCheckedBeforeNarrowing) {
  TempDir dir;
  write_bytes(dir.file("d.exr"), "x");
  for (const std::string v : {"4294967296", "-1", "9", "\"2\"", "1.5"}) {
    write_bytes(dir.file("d.exr.json"), "{\"level\": " + v + "}");
    EXPECT_CONTAINS(error_message([&] { read_level_sidecar(dir.file("d.exr")); }, ExitCode::kUsage),
                    dir.file("d.exr.json") + ": level = " + v + ": must be a whole number in [0, 8]");
  }
  write_bytes(dir.file("d.exr.json"), "{\"level\": 3}");
  EXPECT_EQ((*read_level_sidecar(dir.file("d.exr")))["level"], 3);
}

TEST(HostileObjectReader, IntegersOutsideIntAreRefused) {
  const json j = {{"seed", 4294967296LL}, {"n", -4294967296LL}};
  ObjectReader r(j, "scene.json", "");
  EXPECT_CONTAINS(error_message([&] { r.integer("seed", 0); }, ExitCode::kUsage), "scene.json: seed = 4294967296");
  EXPECT_CONTAINS(error_message([&] { r.integer("n", 0); }, ExitCode::kUsage), "scene.json: n = -4294967296");
}

}  // namespace
}  // namespace noctua::io
