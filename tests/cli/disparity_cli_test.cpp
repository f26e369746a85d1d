// noctua-disparity as a user runs it: exit codes, one-line error messages that
// name the file/key/value, --help/--print-config/--config agreement, refusing to
// overwrite, determinism over --threads and --shard, per-frame failure isolation.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "cli_helpers.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

constexpr int kW = 120, kH = 90, kDisparity = 6;

RunResult disparity(const std::vector<std::string>& args) { return run_tool("noctua-disparity", args); }

// The synthetic pairs need a small search range only (faster than the default 64).
std::vector<std::string> with_defaults(std::vector<std::string> args) {
  for (const char* a : {"--max_disparity", "16"}) args.push_back(a);
  return args;
}

class cli_test_disparity : public ::testing::Test {
 protected:
  TempDir dir;
  StereoPair pair() { return write_pair(dir.path(), "in/left.png", "in/right.png", kW, kH, kDisparity, 7); }
  // A rectifier's sidecar for the left image: f = 500 px, B = 0.12 m.
  static void write_camera_sidecar(const std::string& left) {
    write_file(left + ".json",
               json{{"camera", {{"width", kW}, {"height", kH}, {"fx", 500}, {"fy", 500}, {"cx", 60}, {"cy", 45},
                                {"baseline_m", 0.12}}}}
                   .dump());
  }
};

TEST_F(cli_test_disparity, SinglePairWritesDisparityAndSidecar) {
  StereoPair p = pair();
  // A rectifier's sidecar: its camera model is carried into the output sidecar.
  write_camera_sidecar(p.left);
  std::string out = dir / "out/left.exr";
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", out}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json summary = r.json();
  EXPECT_EQ(summary["frames"], 1);
  EXPECT_EQ(summary["done"], 1);
  EXPECT_EQ(summary["failed"], json::array());

  cv::Mat d = io::read_disparity(out);
  ASSERT_EQ(d.size(), cv::Size(kW, kH));
  // Away from the left border (no match there) the plane is found exactly.
  int right_on = 0, total = 0;
  for (int y = 10; y < kH - 10; ++y)
    for (int x = 30; x < kW - 10; ++x, ++total)
      if (std::abs(d.at<float>(y, x) - kDisparity) < 0.5f) ++right_on;
  EXPECT_GT(right_on, total * 9 / 10) << "the synthetic plane at d=" << kDisparity << " is not recovered";

  json side = read_json(out + ".json");
  EXPECT_EQ(side["kind"], "disparity");
  EXPECT_EQ(side["provenance"]["tool"], "noctua-disparity");
  EXPECT_EQ(side["provenance"]["inputs"][0]["path"], p.left);
  EXPECT_EQ(side["provenance"]["inputs"][1]["path"], p.right);
  EXPECT_EQ(side["encoding"]["type"], "float");
  EXPECT_EQ(side["range"]["max"], 16);
  EXPECT_EQ(side["camera"]["baseline_m"], 0.12);
  EXPECT_EQ(side["camera"]["fx"], 500.0);
  EXPECT_TRUE(r.err.empty()) << "a clean run is quiet at the default log level\n" << r.describe();
}

// 1. A missing input names the path. Which exit code: the pair is given as two
// literal paths (no glob characters), so the file is simply missing — an I/O
// failure, 1 per core/error.hpp.
TEST_F(cli_test_disparity, MissingLeftInputNamesThePath) {
  StereoPair p = pair();
  std::string missing = dir / "in/no_such_left.png";
  RunResult r = disparity(with_defaults({missing, p.right, "--out", dir / "out/"}));
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  expect_one_line_naming(r, {missing});
  EXPECT_FALSE(exists(dir / "out/no_such_left.exr"));
}

// The same missing file listed in a manifest beside a good frame: that frame fails,
// the batch goes on (exit 3). (A one-frame run exits with the frame's own error.)
TEST_F(cli_test_disparity, MissingInputInManifestFailsTheFrame) {
  StereoPair p = pair();
  std::string missing = dir / "in/no_such_left.png";
  write_file(dir / "m.json",
             json{{"version", 1},
                  {"frames", {{{"id", "f0"}, {"left", missing}, {"right", p.right}},
                              {{"id", "f1"}, {"left", p.left}, {"right", p.right}}}}}.dump());
  RunResult r = disparity(with_defaults({"--manifest", dir / "m.json", "--out", dir / "out"}));
  EXPECT_EQ(r.exit_code, 3) << r.describe();
  expect_one_line_naming(r, {missing});
  json s = r.json();
  ASSERT_EQ(s["failed"].size(), 1u) << r.describe();
  EXPECT_EQ(s["failed"][0]["id"], "f0");
  EXPECT_TRUE(exists(dir / "out/f1.exr"));
}

// 2. Corrupt and truncated PNGs as the left input.
TEST_F(cli_test_disparity, CorruptLeftPngNamesTheFile) {
  StereoPair p = pair();
  std::string bytes;
  cv::RNG rng(3);
  for (int i = 0; i < 4096; ++i) bytes.push_back(static_cast<char>(rng.uniform(0, 256)));
  write_file(p.left, bytes);
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/"}));
  EXPECT_NE(r.exit_code, 0) << r.describe();
  EXPECT_LT(r.exit_code, 4) << "a documented exit code, not a crash\n" << r.describe();
  expect_one_line_naming(r, {p.left});
  EXPECT_FALSE(exists(dir / "out/left.exr"));
}

TEST_F(cli_test_disparity, TruncatedLeftPngNamesTheFile) {
  StereoPair p = pair();
  std::string png = read_file(p.left);
  ASSERT_GT(png.size(), 100u);
  write_file(p.left, png.substr(0, png.size() / 2));
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/"}));
  EXPECT_NE(r.exit_code, 0) << r.describe();
  EXPECT_LT(r.exit_code, 4) << r.describe();
  expect_one_line_naming(r, {p.left});
  EXPECT_FALSE(exists(dir / "out/left.exr"));
}

// 3. Left/right size mismatch: both files and both sizes in one line.
TEST_F(cli_test_disparity, SizeMismatchNamesBothFilesAndSizes) {
  StereoPair p = pair();
  ASSERT_TRUE(cv::imwrite(p.right, texture(kW - 20, kH, 9)));
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/"}));
  EXPECT_NE(r.exit_code, 0) << r.describe();
  EXPECT_LT(r.exit_code, 4) << r.describe();
  expect_one_line_naming(r, {p.left, p.right, "100x90", "120x90"});
}

// 4. A rectifier sidecar with a zero baseline is rejected by key and value.
TEST_F(cli_test_disparity, ZeroBaselineInSidecarIsRejected) {
  StereoPair p = pair();
  write_file(
      p.left + ".json",
      json{{"camera",
            {{"width", kW}, {"height", kH}, {"fx", 500}, {"fy", 500}, {"cx", 60}, {"cy", 45}, {"baseline_m", 0}}}}
          .dump());
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/"}));
  EXPECT_NE(r.exit_code, 0) << r.describe();
  EXPECT_LT(r.exit_code, 4) << r.describe();
  expect_one_line_naming(r, {p.left + ".json", "camera.baseline_m", "0"});
  EXPECT_FALSE(exists(dir / "out/left.exr"));
}

// 5. Usage errors: exit 2, one line, the key and value, a suggestion for typos.
TEST_F(cli_test_disparity, UnknownNamesAreUsageErrorsWithTheNearestSuggested) {
  StereoPair p = pair();
  std::vector<std::string> base = with_defaults({p.left, p.right, "--out", dir / "out/"});
  auto with = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return disparity(a);
  };
  {
    SCOPED_TRACE("flag");
    RunResult r = with({"--overwirte"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"--overwirte", "did you mean --overwrite"});
  }
  {
    SCOPED_TRACE("--set");
    RunResult r = with({"--set", "max_disparty=32"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"--set", "max_disparty", "did you mean max_disparity"});
  }
  {
    SCOPED_TRACE("--config, dotted key");
    write_file(dir / "c.json", R"({"sgbm.blokSize": 7})");
    RunResult r = with({"--config", dir / "c.json"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {dir / "c.json", "sgbm.blokSize", "did you mean sgbm.blockSize"});
  }
  EXPECT_FALSE(exists(dir / "out"));
}

// Nested objects and dotted keys mean the same in a config file.
TEST_F(cli_test_disparity, NestedAndDottedConfigKeysAgree) {
  write_file(dir / "nested.json", R"({"sgbm": {"P1": 150, "mode": "hh"}, "input": {"bits": 12}})");
  write_file(dir / "dotted.json", R"({"sgbm.P1": 150, "sgbm.mode": "hh", "input.bits": 12})");
  RunResult dotted = disparity({"--config", dir / "dotted.json", "--print-config"});
  ASSERT_EQ(dotted.exit_code, 0) << dotted.describe();
  EXPECT_EQ(dotted.json()["sgbm"]["P1"], 150);
  RunResult nested = disparity({"--config", dir / "nested.json", "--print-config"});
  ASSERT_EQ(nested.exit_code, 0) << nested.describe();
  EXPECT_EQ(nested.json(), dotted.json());
}

TEST_F(cli_test_disparity, InvalidValuesAreOneLineUsageErrors) {
  StereoPair p = pair();
  {
    SCOPED_TRACE("P2 <= P1");
    RunResult r =
        disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--sgbm.P1", "200", "--sgbm.P2", "100"}));
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"sgbm.P2", "100", "sgbm.P1", "200"});
  }
  {
    SCOPED_TRACE("not an integer");
    RunResult r = disparity({p.left, p.right, "--out", dir / "out/", "--max_disparity", "abc"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"max_disparity", "abc"});
  }
  {
    SCOPED_TRACE("unknown matcher");
    RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--matcher", "nope"}));
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, {"matcher", "nope", "opencv-sgbm"});
  }
  EXPECT_FALSE(exists(dir / "out"));
}

// Every violation of one command line is reported at once (range, choice, type of
// several keys, from flags, --set and --config alike).
TEST_F(cli_test_disparity, SeveralViolationsAreReportedTogether) {
  StereoPair p = pair();
  write_file(dir / "c.json", R"({"input.bits": 20})");
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--config", dir / "c.json", "--set",
                                         "sgbm.uniquenessRatio=200", "--format", "tiff"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"input.bits = 20", "sgbm.uniquenessRatio = 200", "format", "tiff"});
}

// A range violation and a matcher-level constraint (P2 > P1) in the same command:
// both are reported, so the user does not fix one just to meet the next.
TEST_F(cli_test_disparity, ViolationsOfDifferentCheckersAreReportedTogether) {
  StereoPair p = pair();
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--sgbm.uniquenessRatio", "200",
                                         "--sgbm.P1", "200", "--sgbm.P2", "100"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"sgbm.uniquenessRatio = 200", "sgbm.P2 = 100"});
}

// 6. --help documents every configuration key with its default.
TEST_F(cli_test_disparity, HelpMentionsEveryConfigKeyWithItsDefault) {
  RunResult help = run_tool("noctua-disparity", {"--help"});
  ASSERT_EQ(help.exit_code, 0) << help.describe();
  RunResult config = run_tool("noctua-disparity", {"--print-config"});
  ASSERT_EQ(config.exit_code, 0) << config.describe();
  std::vector<std::string> keys = dotted_keys(config.json());
  ASSERT_GT(keys.size(), 30u) << config.out;
  for (const char* k : {"matcher", "max_disparity", "sgbm.P1", "bm.blockSize", "input.gray", "threads", "shard"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << "--print-config lacks " << k;
  for (const auto& k : keys) {
    std::string entry = help_entry(help.out, k);
    EXPECT_FALSE(entry.empty()) << "--help does not mention --" << k;
    if (!entry.empty()) {
      EXPECT_TRUE(contains(entry, "default:")) << "--help gives no default for --" << k << ":\n" << entry;
    }
  }
}

// 14. --version.
TEST_F(cli_test_disparity, VersionNamesToolAndGitRevision) {
  RunResult r = run_tool("noctua-disparity", {"--version"});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(^noctua-disparity \d+\.\d+\.\d+ \(git [0-9a-f]{7,40}(-dirty)?\)\n$)")))
      << r.describe();
  EXPECT_TRUE(r.err.empty()) << r.describe();
}

// 7. --print-config fed back with --config reproduces the run, byte for byte.
TEST_F(cli_test_disparity, PrintConfigFedBackReproducesTheRun) {
  StereoPair p = pair();
  std::vector<std::string> args{p.left,  p.right,       "--max_disparity", "16", "--sgbm.P1", "150",
                                "--set", "sgbm.P2=700", "--sgbm.mode",     "hh", "--threads", "1"};
  auto with_out = [&](std::vector<std::string> a, const std::string& out) {
    a.push_back("--out");
    a.push_back(out);
    return a;
  };
  RunResult first = disparity(with_out(args, dir / "a/left.exr"));
  ASSERT_EQ(first.exit_code, 0) << first.describe();

  auto print = with_out(args, dir / "a/left.exr");
  print.push_back("--print-config");
  RunResult printed = disparity(print);
  ASSERT_EQ(printed.exit_code, 0) << printed.describe();
  json cfg = printed.json();
  EXPECT_EQ(cfg["sgbm"]["P1"], 150);
  EXPECT_EQ(cfg["sgbm"]["P2"], 700);
  EXPECT_EQ(cfg["sgbm"]["mode"], "hh");
  write_file(dir / "config.json", printed.out);

  // From a file, with only the output moved elsewhere.
  RunResult again = disparity({"--config", dir / "config.json", "--out", dir / "b/left.exr"});
  ASSERT_EQ(again.exit_code, 0) << again.describe();
  EXPECT_TRUE(same_bytes(dir / "b/left.exr", dir / "a/left.exr")) << "outputs differ";
  EXPECT_EQ(without_timing(read_json(dir / "b/left.exr.json")), without_timing(read_json(dir / "a/left.exr.json")));

  // The printed configuration of the fed-back run is the same configuration.
  RunResult reprinted = disparity({"--config", dir / "config.json", "--print-config"});
  ASSERT_EQ(reprinted.exit_code, 0) << reprinted.describe();
  EXPECT_EQ(reprinted.json(), cfg);

  // Through a pipe into /dev/stdin.
  std::string cmd = "'" + tool_path("noctua-disparity") + "'";
  for (const auto& a : print) cmd += " '" + a + "'";
  cmd += " | '" + tool_path("noctua-disparity") + "' --config /dev/stdin --out '" + (dir / "c/left.exr") + "'";
  RunResult piped = run_shell(cmd);
  ASSERT_EQ(piped.exit_code, 0) << cmd << "\n" << piped.describe();
  EXPECT_TRUE(same_bytes(dir / "c/left.exr", dir / "a/left.exr")) << "outputs differ";
  EXPECT_EQ(without_timing(read_json(dir / "c/left.exr.json")), without_timing(read_json(dir / "a/left.exr.json")));
}

// 8. Never overwrite silently.
TEST_F(cli_test_disparity, RefusesToOverwriteWithoutOverwrite) {
  StereoPair p = pair();
  std::string out = dir / "out/left.exr";
  RunResult first = disparity(with_defaults({p.left, p.right, "--out", out}));
  ASSERT_EQ(first.exit_code, 0) << first.describe();
  std::string before = read_file(out);
  std::string side_before = read_file(out + ".json");

  RunResult second = disparity(with_defaults({p.left, p.right, "--out", out, "--sgbm.P1", "100"}));
  EXPECT_EQ(second.exit_code, 2) << second.describe();
  expect_one_line_naming(second, {out, "--overwrite"});
  EXPECT_TRUE(read_file(out) == before) << "the existing output was touched";
  EXPECT_EQ(read_file(out + ".json"), side_before);

  RunResult third = disparity(with_defaults({p.left, p.right, "--out", out, "--sgbm.P1", "100", "--overwrite"}));
  EXPECT_EQ(third.exit_code, 0) << third.describe();
  EXPECT_EQ(read_json(out + ".json")["provenance"]["options"]["sgbm"]["P1"], 100);
}

// 9. --threads does not change any byte of the results.
TEST_F(cli_test_disparity, ThreadCountDoesNotChangeResults) {
  auto ids = write_sequence(dir.path(), 6, kW, kH, 11);
  auto run_with = [&](const std::string& threads, const std::string& out) {
    return disparity(with_defaults(
        {"--left", dir / "left/*.png", "--right", dir / "right/*.png", "--out", out, "--threads", threads}));
  };
  RunResult one = run_with("1", dir / "t1");
  ASSERT_EQ(one.exit_code, 0) << one.describe();
  RunResult two = run_with("2", dir / "t2");
  ASSERT_EQ(two.exit_code, 0) << two.describe();
  EXPECT_EQ(without_timing(one.json()), without_timing(two.json()));
  ASSERT_EQ(list_dir(dir / "t1").size(), 2 * ids.size());
  EXPECT_EQ(list_dir(dir / "t1"), list_dir(dir / "t2"));
  for (const auto& id : ids) {
    std::string a = dir / ("t1/" + id + ".exr"), b = dir / ("t2/" + id + ".exr");
    EXPECT_TRUE(same_bytes(a, b)) << id << ": disparity differs between --threads 1 and 2";
    EXPECT_EQ(without_timing(read_json(a + ".json")), without_timing(read_json(b + ".json"))) << id;
  }
}

// 11. Two shards together are the full run.
TEST_F(cli_test_disparity, ShardsTogetherEqualTheFullRun) {
  auto ids = write_sequence(dir.path(), 5, kW, kH, 21);
  auto run_shard = [&](const std::string& shard, const std::string& out) {
    return disparity(with_defaults({"--left", dir / "left/*.png", "--right", dir / "right/*.png", "--out", out,
                                    "--threads", "1", "--shard", shard}));
  };
  RunResult full = run_shard("0/1", dir / "full");
  ASSERT_EQ(full.exit_code, 0) << full.describe();
  RunResult s0 = run_shard("0/2", dir / "sharded");
  ASSERT_EQ(s0.exit_code, 0) << s0.describe();
  EXPECT_EQ(s0.json()["selected"], 3);
  RunResult s1 = run_shard("1/2", dir / "sharded");
  ASSERT_EQ(s1.exit_code, 0) << s1.describe();
  EXPECT_EQ(s1.json()["selected"], 2);

  EXPECT_EQ(list_dir(dir / "sharded"), list_dir(dir / "full"));
  for (const auto& id : ids) {
    std::string a = dir / ("full/" + id + ".exr"), b = dir / ("sharded/" + id + ".exr");
    EXPECT_TRUE(same_bytes(a, b)) << id;
    EXPECT_EQ(without_timing(read_json(a + ".json")), without_timing(read_json(b + ".json"))) << id;
  }
}

TEST_F(cli_test_disparity, MalformedShardIsAUsageError) {
  StereoPair p = pair();
  for (const char* shard : {"2/2", "a/b"}) {
    RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--shard", shard}));
    EXPECT_EQ(r.exit_code, 2) << shard << "\n" << r.describe();
    expect_one_line_naming(r, {"shard", shard});
  }
}

// 12. One corrupt pair among several: exit 3, the others are written, the summary
// lists the failed frame.
TEST_F(cli_test_disparity, OneFailedFrameInABatchExitsThreeAndKeepsTheOthers) {
  auto ids = write_sequence(dir.path(), 4, kW, kH, 31);
  write_file(dir / "left/002.png", "not a png at all");
  RunResult r = disparity(with_defaults(
      {"--left", dir / "left/*.png", "--right", dir / "right/*.png", "--out", dir / "out", "--threads", "2"}));
  EXPECT_EQ(r.exit_code, 3) << r.describe();
  expect_one_line_naming(r, {"002", dir / "left/002.png"});
  json s = r.json();
  EXPECT_EQ(s["frames"], 4);
  EXPECT_EQ(s["done"], 3);
  ASSERT_EQ(s["failed"].size(), 1u) << s.dump(2);
  EXPECT_EQ(s["failed"][0]["id"], "002");
  EXPECT_TRUE(contains(s["failed"][0]["error"].get<std::string>(), dir / "left/002.png"));
  for (const auto& id : ids) {
    bool expected = id != "002";
    EXPECT_EQ(exists(dir / ("out/" + id + ".exr")), expected) << id;
    EXPECT_EQ(exists(dir / ("out/" + id + ".exr.json")), expected) << id;
  }
  for (const auto& f : list_dir(dir / "out")) EXPECT_FALSE(contains(f, ".noctua-tmp-")) << f;
}

// Noctua's own matcher with the range products: two pyramid levels, depth, sigma
// and a point cloud, each with a sidecar whose camera block is the level's.
TEST_F(cli_test_disparity, LevelsDepthAndCloudWithLevelCameras) {
  StereoPair p = pair();
  write_camera_sidecar(p.left);
  std::string out = dir / "out";
  RunResult r = disparity({p.left, p.right, "--out", out, "--matcher", "sad5", "--max_disparity", "16", "--levels",
                           "0,1", "--depth", "--cloud", "ply", "--confidence", "--progress", "never"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  for (const char* f : {"left.L0.exr", "left.L1.exr", "left.L0.depth.exr", "left.L1.sigma.exr", "left.L0.ply",
                        "left.L1.confidence.exr"})
    EXPECT_TRUE(exists(out + "/" + f) && exists(out + "/" + f + ".json")) << f;
  json l1 = read_json(dir / "out/left.L1.exr.json");
  EXPECT_EQ(l1["level"], 1);
  EXPECT_EQ(l1["camera"]["fx"], 250.0);
  EXPECT_EQ(l1["camera"]["cx"], (60 + 0.5) / 2 - 0.5);
  EXPECT_EQ(l1["range"]["max"], 8);
  // Depth of the synthetic plane: Z = f B / d at L0.
  cv::Mat z = io::read_image(dir / "out/left.L0.depth.exr");
  EXPECT_NEAR(z.at<float>(kH / 2, kW / 2), 500 * 0.12 / kDisparity, 0.05);
}

TEST_F(cli_test_disparity, DepthWithoutCameraModelIsAUsageError) {
  StereoPair p = pair();
  RunResult r = disparity(with_defaults({p.left, p.right, "--out", dir / "out/", "--depth"}));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"camera"});
}

}  // namespace
}  // namespace noctua::cli_test
