#include "io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>

#include <filesystem>

#include <gtest/gtest.h>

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

TEST(AtomicFile, StaleTempsOfDeadProcessesAreRemovedLiveOnesKept) {
  TempDir dir;
  // Linux pids stay below 2^22, so this one never runs.
  const std::string dead = dir.file(".noctua-tmp-999999999-0-frame.exr");
  const std::string live = dir.file(".noctua-tmp-" + std::to_string(::getpid()) + "-0-frame.exr");
  const std::string other = dir.file("frame.exr");
  for (const auto& p : {dead, live, other}) test::write_bytes(p, "x");
  EXPECT_EQ(remove_stale_temps(dir.path().string()), 1);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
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
