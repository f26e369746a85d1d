#include "io/manifest.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "io/json_file.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using nlohmann::json;
using test::error_message;
using test::TempDir;
namespace fs = std::filesystem;

std::string write_manifest(const TempDir& dir, const json& m, const std::string& name = "manifest.json") {
  const std::string path = dir.file(name);
  write_json_atomic(path, m);
  return path;
}

std::string manifest_error(const TempDir& dir, const json& m) {
  const std::string path = write_manifest(dir, m);
  std::string msg = error_message([&] { read_manifest(path); }, ExitCode::kUsage);
  EXPECT_CONTAINS(msg, path);
  return msg;
}

TEST(Manifest, FramesFormResolvesPathsAgainstTheManifestDir) {
  TempDir dir;
  const json m = json::parse(R"({
    "version": 1,
    "rig": {"baseline_m": 0.12},
    "frames": [
      {"id": "000000", "t": 0.0, "left": "left/000000.png", "right": "right/000000.png",
       "pose": {"translation": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 1]}},
      {"id": "000001", "t": 0.1, "left": "/abs/left/1.png", "right": "../up/right1.png"}
    ]})");
  fs::create_directories(dir.path() / "seq");
  const std::string path = write_manifest(dir, m, "seq/manifest.json");
  const Sequence s = read_manifest(path);
  EXPECT_EQ(s.source, path);
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.rig["baseline_m"], 0.12);
  const Frame& f0 = s.frames[0];
  EXPECT_EQ(f0.id, "000000");
  EXPECT_EQ(f0.left, (dir.path() / "seq/left/000000.png").string());
  EXPECT_EQ(f0.right, (dir.path() / "seq/right/000000.png").string());
  ASSERT_TRUE(f0.t.has_value());
  EXPECT_EQ(*f0.t, 0.0);
  EXPECT_EQ(f0.pose["rotation_xyzw"][3], 1);
  EXPECT_EQ(f0.gt, "");
  EXPECT_TRUE(f0.gt_encoding.is_null());
  EXPECT_FALSE(f0.max_disparity.has_value());
  const Frame& f1 = s.frames[1];
  EXPECT_EQ(f1.left, "/abs/left/1.png");                          // absolute stays
  EXPECT_EQ(f1.right, (dir.path() / "up/right1.png").string());  // normalized
  EXPECT_DOUBLE_EQ(*f1.t, 0.1);
  EXPECT_TRUE(f1.pose.is_null());
}

TEST(Manifest, PairsFormReadsGroundTruthFields) {
  TempDir dir;
  const json m = json::parse(R"({
    "pairs": [
      {"id": "middlebury/tsukuba", "left": "tsukuba/im2.png", "right": "tsukuba/im6.png",
       "gt": "tsukuba/disp2.png", "gt_encoding": {"type": "png", "divisor": 16, "invalid": 0},
       "max_disparity": 16, "masks": {"nonocc": "tsukuba/nonocc.png", "disc": "/m/disc.png"}},
      {"id": "kitti/000000_10", "left": "k/l.png", "right": "k/r.png", "gt": "k/gt.png",
       "gt_right": "k/gt_r.png"}
    ]})");
  const Sequence s = read_manifest(write_manifest(dir, m));
  ASSERT_EQ(s.frames.size(), 2u);
  const Frame& f = s.frames[0];
  EXPECT_EQ(f.id, "middlebury/tsukuba");
  EXPECT_EQ(f.left, (dir.path() / "tsukuba/im2.png").string());
  EXPECT_EQ(f.gt, (dir.path() / "tsukuba/disp2.png").string());
  EXPECT_EQ(f.gt_encoding["divisor"], 16);
  ASSERT_TRUE(f.max_disparity.has_value());
  EXPECT_EQ(*f.max_disparity, 16);
  ASSERT_EQ(f.masks.size(), 2u);
  EXPECT_EQ(f.masks.at("nonocc"), (dir.path() / "tsukuba/nonocc.png").string());
  EXPECT_EQ(f.masks.at("disc"), "/m/disc.png");
  EXPECT_EQ(s.frames[1].gt_right, (dir.path() / "k/gt_r.png").string());
  EXPECT_TRUE(s.frames[1].masks.empty());
  EXPECT_TRUE(s.rig.is_null());
}

TEST(Manifest, DuplicateIdIsAnError) {
  TempDir dir;
  const std::string m = manifest_error(dir, json::parse(R"({"frames": [
      {"id": "a", "left": "l1.png", "right": "r1.png"},
      {"id": "a", "left": "l2.png", "right": "r2.png"}]})"));
  EXPECT_CONTAINS(m, "frames[1].id = a");
  EXPECT_CONTAINS(m, "duplicate");
}

TEST(Manifest, UnsafeIdsAreErrors) {
  for (const char* id : {"../x", "/abs", "a/../../b", "", "a\\b"}) {
    TempDir dir;
    const std::string m =
        manifest_error(dir, json{{"frames", {{{"id", id}, {"left", "l.png"}, {"right", "r.png"}}}}});
    EXPECT_CONTAINS(m, "id");
  }
  EXPECT_NO_THROW(check_frame_id("kitti/000000_10", "x"));
  EXPECT_THROW(check_frame_id("..", "x"), Error);
}

TEST(Manifest, MissingLeftNamesTheFrameAndKey) {
  TempDir dir;
  const std::string m = manifest_error(dir, json::parse(R"({"frames": [
      {"id": "a", "left": "l1.png", "right": "r1.png"},
      {"id": "b", "right": "r2.png"}]})"));
  EXPECT_CONTAINS(m, "frames[1].left");
  EXPECT_CONTAINS(m, "missing");
}

TEST(Manifest, BadFieldsAreNamed) {
  TempDir dir;
  auto frame = [](json extra) {
    json f{{"id", "a"}, {"left", "l.png"}, {"right", "r.png"}};
    f.update(extra);
    return json{{"pairs", {f}}};
  };
  EXPECT_CONTAINS(manifest_error(dir, frame({{"left", 3}})), "pairs[0].left = 3");
  EXPECT_CONTAINS(manifest_error(dir, frame({{"max_disparity", 0}})), "pairs[0].max_disparity");
  EXPECT_CONTAINS(manifest_error(dir, frame({{"max_disparity", 12.5}})), "pairs[0].max_disparity");
  EXPECT_CONTAINS(manifest_error(dir, frame({{"t", "noon"}})), "pairs[0].t");
  EXPECT_CONTAINS(manifest_error(dir, frame({{"masks", {{"nonocc", 1}}}})), "pairs[0].masks.nonocc");
  EXPECT_CONTAINS(manifest_error(dir, json{{"pairs", {"not an object"}}}), "pairs[0]");
  EXPECT_CONTAINS(manifest_error(dir, json{{"frames", json::array()}}), "no frames");
  EXPECT_CONTAINS(manifest_error(dir, json{{"version", 1}}), "frames");
  EXPECT_CONTAINS(manifest_error(dir, json::array()), "JSON object");
}

TEST(Manifest, MissingManifestIsAUsageError) {
  TempDir dir;
  EXPECT_CONTAINS(error_message([&] { read_manifest(dir.file("none.json")); }, ExitCode::kUsage),
                  dir.file("none.json"));
}

void touch(const std::string& path) {
  fs::create_directories(fs::path(path).parent_path());
  test::write_bytes(path, "x");
}

TEST(SequenceFromGlobs, SortedPairsWithStemIds) {
  TempDir dir;
  for (const char* n : {"0002", "0000", "0010", "0001"}) {
    touch(dir.file(std::string("left/") + n + ".png"));
    touch(dir.file(std::string("right/") + n + ".png"));
  }
  const Sequence s = sequence_from_globs(dir.file("left/*.png"), dir.file("right/*.png"));
  ASSERT_EQ(s.frames.size(), 4u);
  const char* expected[] = {"0000", "0001", "0002", "0010"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s.frames[i].id, expected[i]);
    EXPECT_EQ(s.frames[i].left, dir.file(std::string("left/") + expected[i] + ".png"));
    EXPECT_EQ(s.frames[i].right, dir.file(std::string("right/") + expected[i] + ".png"));
  }
}

TEST(SequenceFromGlobs, MismatchedCountsAreAnError) {
  TempDir dir;
  for (const char* n : {"a", "b", "c"}) touch(dir.file(std::string("l/") + n + ".png"));
  for (const char* n : {"a", "b"}) touch(dir.file(std::string("r/") + n + ".png"));
  const std::string m = error_message(
      [&] { sequence_from_globs(dir.file("l/*.png"), dir.file("r/*.png")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "2 files");
  EXPECT_CONTAINS(m, "3");
  EXPECT_CONTAINS(error_message([&] { sequence_from_globs(dir.file("l/*.png"), dir.file("none/*.png")); },
                                ExitCode::kUsage),
                  "matches no file");
}

TEST(SinglePair, IdIsTheLeftStem) {
  const Sequence s = single_pair("/data/l/frame_07.png", "/data/r/frame_07.png");
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_EQ(s.frames[0].id, "frame_07");
  EXPECT_EQ(s.frames[0].right, "/data/r/frame_07.png");
}

// An output named like a temporary file would be deleted as a dead writer's leftover.
TEST(Manifest, IdsWithTheTempPrefixAreRefusedNamingTheSource) {
  for (const char* id : {".noctua-tmp-0-0-x", "seq/.noctua-tmp-a"}) {
    TempDir dir;
    const std::string m =
        manifest_error(dir, json{{"frames", {{{"id", id}, {"left", "l.png"}, {"right", "r.png"}}}}});
    EXPECT_CONTAINS(m, std::string("id = ") + id);
    EXPECT_CONTAINS(m, ".noctua-tmp-");
  }
  TempDir dir;
  touch(dir.file("l/.noctua-tmp-1.png"));
  touch(dir.file("r/.noctua-tmp-1.png"));
  EXPECT_CONTAINS(error_message([&] { sequence_from_globs(dir.file("l/.*.png"), dir.file("r/.*.png")); },
                                ExitCode::kUsage),
                  dir.file("l/.noctua-tmp-1.png"));
  EXPECT_CONTAINS(error_message([&] { single_pair(dir.file("l/.noctua-tmp-1.png"), "r.png"); }, ExitCode::kUsage),
                  ".noctua-tmp-1");
  EXPECT_NO_THROW(check_frame_id("noctua-tmp-ok", "x"));
}

// A file being written (or left by a killed writer) beside the disparities is no frame.
TEST(DisparityIds, TemporaryFilesAreNoFrames) {
  TempDir dir;
  touch(dir.file("a.exr"));
  touch(dir.file(".noctua-tmp-0123456789ab-77-0-b.exr"));
  touch(dir.file("sub/.noctua-tmp-c.exr"));
  EXPECT_EQ(disparity_ids(dir.path().string(), ".exr"), std::vector<std::string>{"a"});
}

}  // namespace
}  // namespace noctua::io
