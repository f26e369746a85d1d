// The input/output overlap check (app/io_overlap.hpp), the last line of defence
// under it (io::protect_input + commit_temp) and the output directory lock
// (app/dir_lock.hpp) taken twice in one process.
#include "app/io_overlap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "app/dir_lock.hpp"
#include "app/tool.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace noctua::app {
namespace {
namespace fs = std::filesystem;

class Scratch {
 public:
  Scratch() {
    std::string t = (fs::temp_directory_path() / "noctua-overlap-XXXXXX").string();
    path_ = ::mkdtemp(t.data());
  }
  ~Scratch() { fs::remove_all(path_); }
  std::string operator/(const std::string& n) const { return path_ + "/" + n; }

 private:
  std::string path_;
};

// The usage Error check_no_overlap throws, or "" when it accepts the plan.
std::string refusal(const IoPlan& plan) {
  try {
    check_no_overlap("t", plan);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    return e.what();
  }
  return "";
}

TEST(io_overlap, AnOutputThatIsAnInputByAnyPathIsRefused) {
  Scratch s;
  fs::create_directories(s / "in");
  io::write_text_atomic(s / "in/a.png", "a");
  fs::create_symlink(s / "in", s / "link");
  ASSERT_EQ(::link((s / "in/a.png").c_str(), (s / "hard.png").c_str()), 0);
  for (const std::string& out : {s / "in/a.png", s / "in/../in/a.png", s / "link/a.png", s / "hard.png"}) {
    const std::string m = refusal({{s / "in/a.png"}, {}, {out}, {}, {}});
    EXPECT_NE(m.find(out), std::string::npos) << m;
    EXPECT_NE(m.find(s / "in/a.png"), std::string::npos) << m;
  }
  // The sidecar of an output is an output too.
  io::write_text_atomic(s / "in/a.png.json", "{}");
  EXPECT_NE(refusal({{s / "in/a.png.json"}, {}, {s / "link/a.png"}, {}, {}}), "");
  EXPECT_EQ(refusal({{s / "in/a.png"}, {}, {s / "out/a.png"}, {s / "out"}, {}}), "");
}

TEST(io_overlap, AnOutputDirectoryMayNotBeOrHoldAnInput) {
  Scratch s;
  io::write_text_atomic(s / "in/a.png", "a");
  io::write_text_atomic(s / "cfg.json", "{}");
  EXPECT_NE(refusal({{s / "in/a.png"}, {}, {}, {s / "in"}, {}}).find("holds an input"), std::string::npos);
  EXPECT_NE(refusal({{s / "in"}, {}, {}, {s / "in/"}, {}}).find("is an input"), std::string::npos);
  // A setting (--config) beside the outputs is fine; writing over it is not.
  EXPECT_EQ(refusal({{}, {s / "cfg.json"}, {s / "out.png"}, {s.operator/("")}, {}}), "");
  EXPECT_NE(refusal({{}, {s / "cfg.json"}, {s / "cfg.json"}, {}, {}}), "");
}

TEST(io_overlap, ALogIsNoInputAndNoOutput) {
  Scratch s;
  io::write_text_atomic(s / "m.json", "{}");
  EXPECT_NE(refusal({{s / "m.json"}, {}, {}, {}, {s / "m.json"}}).find("--log-json"), std::string::npos);
  // Neither exists yet: compared by canonical parent and name.
  EXPECT_NE(refusal({{}, {}, {s / "out/d.exr"}, {}, {s / "out/../out/d.exr.json"}}).find("is an output"), std::string::npos);
  EXPECT_EQ(refusal({{s / "m.json"}, {}, {s / "out/d.exr"}, {}, {s / "run.log"}}), "");
}

TEST(io_overlap, CommitTempNeverReplacesAProtectedInput) {
  Scratch s;
  io::write_text_atomic(s / "raw.png", "raw");
  ASSERT_EQ(::link((s / "raw.png").c_str(), (s / "alias.png").c_str()), 0);
  io::protect_input(s / "raw.png");
  for (const std::string& path : {s / "raw.png", s / "alias.png"}) {
    try {
      io::write_text_atomic(path, "rectified");
      ADD_FAILURE() << path << " was replaced";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(io::read_text_file(s / "raw.png"), "raw");
  for (const auto& e : fs::directory_iterator(s / ""))
    EXPECT_EQ(e.path().filename().string().rfind(".noctua-tmp-", 0), std::string::npos) << e.path();
  io::write_text_atomic(s / "other.png", "ok");  // other files are written as before
  EXPECT_EQ(io::read_text_file(s / "other.png"), "ok");
}

TEST(dir_lock, AnExclusiveLockExcludesEveryOtherAndIsRemovedOnRelease) {
  Scratch s;
  {
    DirLock a("t", s / "out", Shard{});
    EXPECT_THROW(DirLock("t", s / "out", Shard{}), Error);
    EXPECT_THROW(DirLock("t", s / "out", Shard{1, 2}), Error);
    EXPECT_TRUE(fs::exists(s / "out/.noctua-lock"));
  }
  EXPECT_FALSE(fs::exists(s / "out/.noctua-lock"));
  DirLock shard0("t", s / "out", Shard{0, 2}), shard1("t", s / "out", Shard{1, 2});
  EXPECT_THROW(DirLock("t", s / "out", Shard{0, 2}), Error);
  EXPECT_THROW(DirLock("t", s / "out", Shard{2, 3}), Error);
  EXPECT_THROW(DirLock("t", s / "out", Shard{}), Error);
}

}  // namespace
}  // namespace noctua::app
