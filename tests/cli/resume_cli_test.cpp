// noctua-disparity --resume: a batch killed with SIGKILL half-way and resumed ends
// exactly like an uninterrupted run; resume redoes frames whose options changed and
// skips the ones that are current.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "cli_helpers.hpp"
#include "io/disparity_codec.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

// --threads 1 unless extra sets it.
std::vector<std::string> batch_args(const TempDir& dir, const std::string& out, std::vector<std::string> extra) {
  std::vector<std::string> a{"--left", dir / "left/*.png", "--right", dir / "right/*.png", "--out",
                             out,      "--max_disparity",  "32"};
  if (std::find(extra.begin(), extra.end(), "--threads") == extra.end())
    extra.push_back("--threads"), extra.push_back("1");
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

size_t count_complete(const std::string& out, const std::vector<std::string>& ids) {
  size_t n = 0;
  for (const auto& id : ids) n += exists(out + "/" + id + ".exr.json");
  return n;
}

std::vector<std::string> temp_files(const std::string& dir) {
  std::vector<std::string> t;
  for (const auto& f : list_dir(dir))
    if (contains(f, ".noctua-tmp-")) t.push_back(f);
  return t;
}

TEST(cli_test_resume, KilledBatchResumesToTheUninterruptedResult) {
  TempDir dir;
  const int n = 40;
  auto ids = write_sequence(dir.path(), n, 320, 240, 100);
  std::string out = dir / "killed";
  std::filesystem::create_directories(out);
  // A stray temp file as a killed writer leaves it: must be ignored, not taken for an output.
  const std::string planted = ".noctua-tmp-999999-0-005.exr";
  write_file(out + "/" + planted, "half a file");

  std::vector<std::string> argv{tool_path("noctua-disparity")};
  for (auto& a : batch_args(dir, out, {"--sgbm.mode", "hh"})) argv.push_back(a);
  pid_t pid = spawn(argv, dir / "killed.out", dir / "killed.err");
  // Kill as soon as one frame is complete (its sidecar is written last).
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_complete(out, ids) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int code = wait_exit(pid);
  size_t done_before = count_complete(out, ids);
  ASSERT_EQ(code, 128 + SIGKILL) << "the batch finished before it could be killed:\n"
                                 << read_file(dir / "killed.err");
  ASSERT_GE(done_before, 1u);
  ASSERT_LT(done_before, ids.size()) << "every frame was done before the kill; make the batch longer";
  std::vector<std::string> strays = temp_files(out);

  std::vector<std::string> resume = batch_args(dir, out, {"--sgbm.mode", "hh", "--resume"});
  RunResult r = run_tool("noctua-disparity", resume);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["frames"], n);
  EXPECT_GE(s["skipped"].get<int>(), static_cast<int>(done_before)) << s.dump(2);
  EXPECT_EQ(s["skipped"].get<int>() + s["done"].get<int>(), n) << s.dump(2);
  EXPECT_EQ(s["failed"], json::array());

  // Temp files: the resumed run leaves none of its own and removes the killed run's
  // (a dead pid of this host); the planted one, of no writer it can identify, is
  // kept and ignored (atomic_file.hpp).
  EXPECT_EQ(temp_files(out), std::vector<std::string>{planted});
  std::cout << "[ note     ] frames complete at the kill: " << done_before << "/" << n
            << ", temp files after the kill: " << strays.size() << ", after the resume: " << temp_files(out).size()
            << " (killed pid " << pid << ")\n";

  RunResult full = run_tool("noctua-disparity", batch_args(dir, dir / "full", {"--sgbm.mode", "hh"}));
  ASSERT_EQ(full.exit_code, 0) << full.describe();
  for (const auto& id : ids) {
    std::string a = out + "/" + id + ".exr", b = dir / ("full/" + id + ".exr");
    ASSERT_TRUE(exists(a) && exists(a + ".json")) << id << " missing after --resume";
    cv::Mat d = io::read_disparity(a);  // decodes
    EXPECT_EQ(d.size(), cv::Size(320, 240)) << id;
    EXPECT_TRUE(same_bytes(a, b)) << id << ": differs from the uninterrupted run";
    EXPECT_EQ(without_timing(read_json(a + ".json")), without_timing(read_json(b + ".json"))) << id;
  }
}

class cli_test_resume_options : public ::testing::Test {
 protected:
  TempDir dir;
  std::vector<std::string> ids;
  void SetUp() override {
    ids = write_sequence(dir.path(), 5, 120, 90, 200);
    RunResult first = run_tool("noctua-disparity", batch_args(dir, dir / "out", {}));
    ASSERT_EQ(first.exit_code, 0) << first.describe();
  }
};

TEST_F(cli_test_resume_options, UnchangedOptionsSkipEveryFrame) {
  std::string before = read_file(dir / "out/002.exr.json");
  RunResult r = run_tool("noctua-disparity", batch_args(dir, dir / "out", {"--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["skipped"], ids.size()) << s.dump(2);
  EXPECT_EQ(s["done"], 0) << s.dump(2);
  EXPECT_EQ(read_file(dir / "out/002.exr.json"), before) << "a skipped frame was rewritten";

  // --threads and --progress do not shape the output: still nothing to redo.
  RunResult t = run_tool("noctua-disparity", batch_args(dir, dir / "out", {"--resume", "--threads", "2"}));
  ASSERT_EQ(t.exit_code, 0) << t.describe();
  EXPECT_EQ(t.json()["skipped"], ids.size()) << t.out;
}

TEST_F(cli_test_resume_options, ChangedOptionRedoesEveryFrame) {
  RunResult r = run_tool("noctua-disparity", batch_args(dir, dir / "out", {"--resume", "--sgbm.P1", "150"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["skipped"], 0) << s.dump(2);
  EXPECT_EQ(s["done"], ids.size()) << s.dump(2);
  for (const auto& id : ids)
    EXPECT_EQ(read_json(dir / ("out/" + id + ".exr.json"))["provenance"]["options"]["sgbm"]["P1"], 150) << id;
}

TEST_F(cli_test_resume_options, MissingOrForeignFramesAreRedone) {
  std::filesystem::remove(dir / "out/001.exr");       // output gone, sidecar left
  std::filesystem::remove(dir / "out/003.exr.json");  // output left, sidecar gone
  json side = read_json(dir / "out/004.exr.json");    // written with other options
  side["provenance"]["options_hash"] = "0000";
  write_file(dir / "out/004.exr.json", side.dump());
  RunResult r = run_tool("noctua-disparity", batch_args(dir, dir / "out", {"--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["skipped"], 2) << s.dump(2);
  EXPECT_EQ(s["done"], 3) << s.dump(2);
  for (const auto& id : ids) EXPECT_TRUE(exists(dir / ("out/" + id + ".exr"))) << id;
  EXPECT_NE(read_json(dir / "out/004.exr.json")["provenance"]["options_hash"], "0000");
}

// Names near NAME_MAX: an output whose sidecar name just fits is written and resumed;
// one longer is refused before anything is written (its sidecar could not exist).
TEST(cli_test_resume, LongFrameNamesWorkUpToTheSidecarsLimit) {
  TempDir dir;
  const std::string fits(246, 'f'), too_long(251, 'g');  // <id>.exr.json: 255 and 260 bytes
  for (const auto& id : {fits, too_long}) write_pair(dir / id, "left/" + id + ".png", "right/" + id + ".png", 64, 48, 5, 9);
  auto args = [&](const std::string& id, const std::string& out) {
    return std::vector<std::string>{"--left", dir / (id + "/left/*.png"), "--right", dir / (id + "/right/*.png"),
                                    "--out", out, "--max_disparity", "16"};
  };
  RunResult r = run_tool("noctua-disparity", args(fits, dir / "ok"));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(exists(dir / ("ok/" + fits + ".exr.json")));
  EXPECT_TRUE(temp_files(dir / "ok").empty());
  auto again = args(fits, dir / "ok");
  again.push_back("--resume");
  RunResult resumed = run_tool("noctua-disparity", again);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
  EXPECT_EQ(resumed.json()["skipped"], 1);

  RunResult refused = run_tool("noctua-disparity", args(too_long, dir / "long"));
  EXPECT_EQ(refused.exit_code, 2) << refused.describe();
  expect_one_line_naming(refused, {"frame " + too_long, "sidecar", "255"});
  EXPECT_FALSE(std::filesystem::exists(dir / "long")) << "nothing is written";
}

// An output named like a temporary file would be deleted as a dead writer's: refused.
TEST(cli_test_resume, FrameIdsWithTheTempPrefixAreRefused) {
  TempDir dir;
  const std::string id = ".noctua-tmp-0123456789ab-1-0-x";
  write_pair(dir.path(), "left/" + id + ".png", "right/" + id + ".png", 64, 48, 5, 9);
  write_file(dir / "manifest.json",
             json{{"frames", {{{"id", id}, {"left", "left/" + id + ".png"}, {"right", "right/" + id + ".png"}}}}}.dump());
  RunResult m = run_tool("noctua-disparity", {"--manifest", dir / "manifest.json", "--out", dir / "out"});
  EXPECT_EQ(m.exit_code, 2) << m.describe();
  expect_one_line_naming(m, {dir / "manifest.json", id, ".noctua-tmp-"});
  RunResult g = run_tool("noctua-disparity", {"--left", dir / "left/.*.png", "--right", dir / "right/.*.png", "--out",
                                              dir / "out"});
  EXPECT_EQ(g.exit_code, 2) << g.describe();
  expect_one_line_naming(g, {id, ".noctua-tmp-"});
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace noctua::cli_test
