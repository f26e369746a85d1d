#include "io/atomic_file.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>

#include <gtest/gtest.h>

#include "io/image_io.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using test::error_message;
using test::TempDir;
namespace fs = std::filesystem;

TEST(AtomicFile, TempSiblingIsInTheSameDirectoryAndKeepsTheExtension) {
  const fs::path a(temp_sibling("/data/out/disp.exr"));
  const fs::path b(temp_sibling("/data/out/disp.exr"));
  EXPECT_EQ(a.parent_path(), fs::path("/data/out"));
  EXPECT_EQ(a.extension(), ".exr");
  EXPECT_EQ(a.filename().string().rfind(".noctua-tmp-", 0), 0u);
  EXPECT_NE(a, b);  // two writers of one path do not share a temp file
  EXPECT_EQ(fs::path(temp_sibling("plain.png")).parent_path(), fs::path());
}

TEST(AtomicFile, WriteTextCreatesParentsAndLeavesNoTemp) {
  TempDir dir;
  const std::string path = dir.file("a/b/c.txt");
  write_text_atomic(path, "hello\n");
  EXPECT_TRUE(file_exists(path));
  EXPECT_EQ(read_text_file(path), "hello\n");
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(AtomicFile, OverwriteReplacesTheWholeFile) {
  TempDir dir;
  const std::string path = dir.file("c.txt");
  write_text_atomic(path, std::string(10000, 'x'));
  write_text_atomic(path, "short");
  EXPECT_EQ(read_text_file(path), "short");
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(AtomicFile, CommitFailureRemovesTheTempAndNamesTheTarget) {
  TempDir dir;
  const std::string target = dir.file("is_a_dir");
  fs::create_directories(fs::path(target) / "child");  // rename onto a non-empty dir fails
  const std::string tmp = temp_sibling(target);
  test::write_bytes(tmp, "data");
  EXPECT_CONTAINS(error_message([&] { commit_temp(tmp, target); }, ExitCode::kRuntime), target);
  EXPECT_FALSE(fs::exists(tmp));
}

// The pid of a process that has exited (and been reaped).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

std::string temp_of(const std::string& writer, long pid, const std::string& name) {
  return std::string(kTempPrefix) + writer + "-" + std::to_string(pid) + "-0-" + name;
}

TEST(AtomicFile, TempNamesCarryThisWritersIdAndPid) {
  const std::string name = fs::path(temp_sibling("/out/disp.exr")).filename().string();
  const std::string head = std::string(kTempPrefix) + temp_writer_id() + "-" + std::to_string(::getpid()) + "-";
  EXPECT_EQ(name.rfind(head, 0), 0u) << name;
  EXPECT_EQ(temp_writer_id().size(), 12u);
}

TEST(AtomicFile, StaleTempsOfDeadProcessesOfThisHostAreRemovedOthersKept) {
  TempDir dir;
  const std::string other_writer = temp_writer_id() == "0123456789ab" ? "ba9876543210" : "0123456789ab";
  const pid_t gone = dead_pid();
  const std::string dead = dir.file(temp_of(temp_writer_id(), gone, "frame.exr"));
  const std::string never = dir.file(temp_of(temp_writer_id(), 999999999, "frame.exr"));  // above any pid_max
  const std::string mine = dir.file(temp_of(temp_writer_id(), ::getpid(), "frame.exr"));
  const std::string live = dir.file(temp_of(temp_writer_id(), ::getppid(), "frame.exr"));
  // Another host, boot or container: its pid says nothing about processes here.
  const std::string foreign = dir.file(temp_of(other_writer, gone, "frame.exr"));
  const std::string legacy = dir.file(std::string(kTempPrefix) + std::to_string(gone) + "-0-frame.exr");
  const std::string garbled = dir.file(temp_of(temp_writer_id(), 0, "frame.exr"));
  const std::string output = dir.file("frame.exr");
  for (const auto& p : {dead, never, mine, live, foreign, legacy, garbled, output}) test::write_bytes(p, "x");
  fs::create_directory(dir.file(temp_of(temp_writer_id(), gone, "dir")));  // only files are removed
  EXPECT_EQ(remove_stale_temps(dir.path().string()), 2);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(never));
  for (const auto& p : {mine, live, foreign, legacy, garbled, output}) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_TRUE(fs::is_directory(dir.file(temp_of(temp_writer_id(), gone, "dir"))));
}

TEST(AtomicFile, NamesUpToNameMaxWriteFineAndKeepTheirExtension) {
  TempDir dir;
  for (size_t len : {200u, 254u, 255u}) {
    const std::string name = std::string(len - 4, 'n') + ".exr";
    ASSERT_EQ(name.size(), len);
    const fs::path tmp(temp_sibling(dir.file(name)));
    EXPECT_LE(tmp.filename().string().size(), static_cast<size_t>(NAME_MAX)) << len;
    EXPECT_EQ(tmp.extension(), ".exr") << len;
    EXPECT_TRUE(is_temp_name(tmp.filename().string()));
  }
  // The writers pick the format by the extension of the temporary name.
  const std::string longest = dir.file(std::string(251, 'd') + ".exr");
  write_image(longest, cv::Mat(2, 3, CV_32FC1, cv::Scalar(1.5f)));
  EXPECT_EQ(read_image(longest).at<float>(1, 2), 1.5f);
  const std::string text = dir.file(std::string(255, 't'));
  write_text_atomic(text, "long");
  EXPECT_EQ(read_text_file(text), "long");
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

// NOCTUA_FAULT_AFTER_WRITES=2: the second commit lands, then the process dies. The
// variable is read once per process, so only the death test's fresh child sets it.
TEST(AtomicFileDeathTest, FaultInjectionKillsRightAfterTheNthCommit) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  TempDir dir;
  EXPECT_EXIT(
      {
        ::setenv("NOCTUA_FAULT_AFTER_WRITES", "2", 1);
        write_text_atomic(dir.file("one.txt"), "1");
        write_text_atomic(dir.file("two.txt"), "2");
        write_text_atomic(dir.file("three.txt"), "3");
      },
      ::testing::KilledBySignal(SIGKILL), "fault injection: killed after atomic write 2: .*two.txt");
}

TEST(AtomicFile, ReadMissingFileNamesIt) {
  TempDir dir;
  EXPECT_CONTAINS(error_message([&] { read_text_file(dir.file("none.txt")); }, ExitCode::kRuntime),
                  dir.file("none.txt"));
  EXPECT_FALSE(file_exists(dir.file("none.txt")));
  EXPECT_FALSE(file_exists(dir.path().string()));  // a directory is not a file
}

TEST(AtomicFile, MakeParentDirsFailsOnAFileInTheWay) {
  TempDir dir;
  test::write_bytes(dir.file("blocker"), "x");
  EXPECT_THROW(make_parent_dirs(dir.file("blocker/sub/out.png")), Error);
  EXPECT_NO_THROW(make_parent_dirs("relative_name_only.png"));
}

TEST(AtomicFile, WriteBytesIsWholeAndAFullDiskIsItsOwnError) {
  TempDir dir;
  const std::string path = dir.file("d/bytes.bin");
  const std::string data(70000, 'z');
  write_bytes_atomic(path, data.data(), data.size());
  EXPECT_EQ(read_text_file(path), data);
  EXPECT_FALSE(test::has_temp_files(dir.path()));
  // The errno decides the type: a recorder stops on DiskFull, fails on the rest.
  try {
    throw_errno("/data/f.png", "cannot write", ENOSPC);
  } catch (const DiskFull& e) {
    EXPECT_CONTAINS(std::string(e.what()), "/data/f.png: cannot write: disk full");
    EXPECT_EQ(e.code(), ExitCode::kRuntime);
  }
  EXPECT_THROW(throw_errno("/data/f.png", "cannot write", EDQUOT), DiskFull);
  bool plain = false;
  try {
    throw_errno("/data/f.png", "cannot write", EIO);
  } catch (const DiskFull&) {
  } catch (const Error& e) {
    plain = true;
    EXPECT_CONTAINS(std::string(e.what()), "/data/f.png");
  }
  EXPECT_TRUE(plain);
  // A directory in the way of the parent: an Error naming it, nothing written.
  test::write_bytes(dir.file("blocker"), "x");
  EXPECT_CONTAINS(error_message([&] { write_bytes_atomic(dir.file("blocker/f.bin"), "a", 1); }, ExitCode::kRuntime),
                  "blocker");
}

}  // namespace
}  // namespace noctua::io
