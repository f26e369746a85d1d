// Issue 20, "two writers on one output directory": a run locks its output
// directory (flock on <dir>/.noctua-lock). A second writer is refused with exit 2
// and one line naming the directory and the holder; the shards of one run
// (--shard K/N) share the directory. The test holds the locks itself, as a
// running writer would, so that the outcome does not depend on timing.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>

#include "cli_helpers.hpp"

namespace noctua::cli_test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// A lock as a writer holds it: flock(op) on `path`, its holder note written.
class HeldLock {
 public:
  HeldLock(const std::string& path, int op, const std::string& shard) {
    fs::create_directories(fs::path(path).parent_path());
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    EXPECT_GE(fd_, 0) << path;
    EXPECT_EQ(::flock(fd_, op | LOCK_NB), 0) << path;
    const std::string note = json{{"tool", "lock-holder-test"}, {"pid", ::getpid()}, {"host", "node-7"},
                                  {"shard", shard}, {"started", "2026-12-24T00:00:00Z"}}.dump();
    if (op == LOCK_EX) {
      EXPECT_EQ(::write(fd_, note.data(), note.size()), ssize_t(note.size()));
    }
  }
  ~HeldLock() { ::close(fd_); }

 private:
  int fd_ = -1;
};

std::vector<std::string> disparity_args(const TempDir& dir, const std::string& out) {
  return {"--left", dir / "seq/left/*.png", "--right", dir / "seq/right/*.png", "--out", out, "--max_disparity", "16",
          "--progress", "never"};
}

RunResult disparity(std::vector<std::string> args, const std::vector<std::string>& extra = {}) {
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tool("noctua-disparity", args);
}

// argv of `tool args... --shard shard`.
std::vector<std::string> concat(const std::string& tool, std::vector<std::string> args, const std::string& shard) {
  args.insert(args.begin(), tool);
  args.insert(args.end(), {"--shard", shard});
  return args;
}

TEST(cli_test_dir_lock, SecondWriterIsRefusedNamingTheHolder) {
  TempDir dir;
  write_sequence(dir / "seq", 2, 64, 48);
  const std::string out = dir / "disp";
  {
    HeldLock held(out + "/.noctua-lock", LOCK_EX, "0/1");
    for (const std::vector<std::string>& extra : {std::vector<std::string>{}, {"--resume"}, {"--shard", "1/2"}}) {
      RunResult r = disparity(disparity_args(dir, out), extra);
      EXPECT_EQ(r.exit_code, 2) << r.describe();
      expect_one_line_naming(r, {out, "in use by lock-holder-test", "pid " + std::to_string(::getpid()), "node-7"});
    }
    EXPECT_EQ(list_dir(out), std::vector<std::string>{".noctua-lock"}) << "a refused writer writes nothing";
  }
  // Once the holder is gone the run goes ahead, and the last holder removes the lock file.
  RunResult r = disparity(disparity_args(dir, out));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(list_dir(out).size(), 4u);
  EXPECT_FALSE(exists(out + "/.noctua-lock"));
}

TEST(cli_test_dir_lock, ShardsOfOneRunShareTheDirectory) {
  TempDir dir;
  write_sequence(dir / "seq", 4, 64, 48);
  const std::string out = dir / "disp";
  {
    // A running shard 0/2: shard 1/2 may join, no second 0/2, no unsharded run, no 0/3.
    HeldLock dir_lock(out + "/.noctua-lock", LOCK_SH, "0/2");
    HeldLock own(out + "/.noctua-lock.shard-0-of-2", LOCK_EX, "0/2");
    RunResult joined = disparity(disparity_args(dir, out), {"--shard", "1/2"});
    EXPECT_EQ(joined.exit_code, 0) << joined.describe();
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{"--shard", "0/2"}, {"--resume"}, {"--shard", "0/3", "--resume"}}) {
      RunResult r = disparity(disparity_args(dir, out), extra);
      EXPECT_EQ(r.exit_code, 2) << r.describe();
      expect_one_line_naming(r, {out, "in use by lock-holder-test", "shard 0/2"});
    }
  }
  // Two shards started together on one directory both finish, and together they
  // write what an unsharded run writes.
  const std::string both = dir / "both";
  pid_t a = spawn(concat(tool_path("noctua-disparity"), disparity_args(dir, both), "0/2"), dir / "a.out", dir / "a.err");
  pid_t b = spawn(concat(tool_path("noctua-disparity"), disparity_args(dir, both), "1/2"), dir / "b.out", dir / "b.err");
  EXPECT_EQ(wait_exit(a), 0) << read_file(dir / "a.err");
  EXPECT_EQ(wait_exit(b), 0) << read_file(dir / "b.err");
  ASSERT_EQ(disparity(disparity_args(dir, dir / "full")).exit_code, 0);
  EXPECT_EQ(list_dir(both), list_dir(dir / "full"));
  EXPECT_EQ(list_dir(both).size(), 8u);
}

}  // namespace
}  // namespace noctua::cli_test
