#include "io/sidecar.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "io/json_file.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using nlohmann::json;
using test::error_message;
using test::TempDir;

json valid_camera() {
  return json{{"width", 1242}, {"height", 375}, {"fx", 721.5377}, {"fy", 721.5377}, {"cx", 609.5593},
              {"cy", 172.854},  {"baseline_m", 0.5372}, {"doffs", 0.0}, {"level", 1}};
}

std::string camera_error(const json& j) {
  return error_message([&] { CameraModel::from_json(j, "left.exr.json"); }, ExitCode::kUsage);
}

TEST(CameraModel, JsonRoundTrip) {
  const CameraModel c = CameraModel::from_json(valid_camera(), "left.exr.json");
  EXPECT_EQ(c.width, 1242);
  EXPECT_EQ(c.height, 375);
  EXPECT_DOUBLE_EQ(c.fx, 721.5377);
  EXPECT_DOUBLE_EQ(c.cy, 172.854);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.5372);
  EXPECT_EQ(c.level, 1);
  EXPECT_EQ(c.to_json(), valid_camera());
  const CameraModel again = CameraModel::from_json(c.to_json(), "x.json");
  EXPECT_EQ(again.to_json(), c.to_json());
}

TEST(CameraModel, OptionalFieldsDefaultToZero) {
  json j = valid_camera();
  j.erase("doffs");
  j.erase("level");
  const CameraModel c = CameraModel::from_json(j, "x.json");
  EXPECT_EQ(c.doffs, 0.0);
  EXPECT_EQ(c.level, 0);
}

TEST(CameraModel, DepthFromDisparity) {
  CameraModel c = CameraModel::from_json(valid_camera(), "x.json");
  EXPECT_NEAR(c.depth_from_disparity(721.5377 * 0.5372 / 10.0), 10.0, 1e-9);
  c.doffs = 2.0;
  EXPECT_NEAR(c.depth_from_disparity(8.0), 721.5377 * 0.5372 / 10.0, 1e-9);
}

TEST(CameraModel, ZeroBaselineIsAUsageErrorNamingKeyAndValue) {
  json j = valid_camera();
  j["baseline_m"] = 0;
  const std::string m = camera_error(j);
  EXPECT_CONTAINS(m, "left.exr.json");
  EXPECT_CONTAINS(m, "camera.baseline_m");
  EXPECT_CONTAINS(m, "= 0");
  j["baseline_m"] = -0.1;
  EXPECT_CONTAINS(camera_error(j), "camera.baseline_m = -0.1");
}

TEST(CameraModel, NonPositiveFocalOrSizeIsRejected) {
  for (const char* key : {"fx", "fy", "width", "height"}) {
    json j = valid_camera();
    j[key] = -700;
    EXPECT_CONTAINS(camera_error(j), std::string("camera.") + key + " = -700");
    j[key] = 0;
    EXPECT_CONTAINS(camera_error(j), std::string("camera.") + key);
  }
}

TEST(CameraModel, NonFiniteOrNonNumericValuesAreRejected) {
  // JSON has no NaN: a writer that had one produces null or a string.
  for (const json& bad : {json(nullptr), json("nan"), json("721.5"), json(true)}) {
    json j = valid_camera();
    j["fx"] = bad;
    const std::string m = camera_error(j);
    EXPECT_CONTAINS(m, "camera.fx");
    EXPECT_CONTAINS(m, "expected a finite number");
  }
  json j = valid_camera();
  j["cx"] = "nan";
  EXPECT_CONTAINS(camera_error(j), "camera.cx");
  j = valid_camera();
  j["doffs"] = nullptr;
  EXPECT_CONTAINS(camera_error(j), "camera.doffs");
}

TEST(CameraModel, MissingRequiredKeysAreNamed) {
  for (const char* key : {"width", "height", "fx", "fy", "cx", "cy", "baseline_m"}) {
    json j = valid_camera();
    j.erase(key);
    const std::string m = camera_error(j);
    EXPECT_CONTAINS(m, std::string("camera.") + key);
    EXPECT_CONTAINS(m, "missing");
  }
  EXPECT_CONTAINS(camera_error(json::array()), "camera");
}

TEST(CameraModel, LevelOutOfRangeIsRejected) {
  json j = valid_camera();
  j["level"] = -1;
  EXPECT_CONTAINS(camera_error(j), "camera.level = -1");
  j["level"] = 9;
  EXPECT_CONTAINS(camera_error(j), "camera.level = 9");
}

// The header promises "size > 0" and integer fields; a fractional size must not be
// truncated into a different (here: zero) size.
TEST(CameraModel, FractionalSizeOrLevelIsRejected) {
  json j = valid_camera();
  j["width"] = 0.5;  // passes "> 0", then static_cast<int> makes it 0
  EXPECT_CONTAINS(camera_error(j), "camera.width");
  j = valid_camera();
  j["height"] = 374.6;
  EXPECT_CONTAINS(camera_error(j), "camera.height");
  j = valid_camera();
  j["level"] = 1.5;
  EXPECT_CONTAINS(camera_error(j), "camera.level");
}

TEST(Sidecar, WriteAddsSchemaAndReadsBack) {
  TempDir dir;
  const std::string file = dir.file("disp.exr");
  EXPECT_EQ(sidecar_path(file), file + ".json");
  EXPECT_FALSE(read_sidecar(file).has_value());
  test::write_bytes(file, "disparity bytes");
  write_sidecar(file, json{{"tool", "noctua-disparity"}, {"camera", valid_camera()}});
  const auto side = read_sidecar(file);
  ASSERT_TRUE(side.has_value());
  EXPECT_EQ((*side)["schema"], kSidecarSchema);
  EXPECT_EQ((*side)["tool"], "noctua-disparity");
  EXPECT_EQ(CameraModel::from_json((*side)["camera"], sidecar_path(file)).width, 1242);
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

// The sidecar records the bytes it describes: a file replaced after its sidecar
// was written (a run killed between the two) is told apart.
TEST(Sidecar, RecordsTheFilesSizeAndSha256) {
  TempDir dir;
  const std::string file = dir.file("disp.exr");
  EXPECT_CONTAINS(error_message([&] { write_sidecar(file, json::object()); }, ExitCode::kRuntime), file);
  EXPECT_FALSE(read_sidecar(file).has_value()) << "no sidecar for a file that is not there";
  test::write_bytes(file, "abc");
  write_sidecar(file, json{{"tool", "x"}});
  const json side = *read_sidecar(file);
  EXPECT_EQ(side["file"]["bytes"], 3);
  EXPECT_EQ(side["file"]["sha256"], "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_TRUE(sidecar_describes(side, file));
  test::write_bytes(file, "abd");  // same size, other bytes
  EXPECT_FALSE(sidecar_describes(side, file));
  test::write_bytes(file, "abcd");
  EXPECT_FALSE(sidecar_describes(side, file));
  test::write_bytes(file, "abc");
  json old = side;
  old.erase("file");  // a sidecar of an older version
  EXPECT_FALSE(sidecar_describes(old, file));
  old["file"] = {{"bytes", "3"}, {"sha256", side["file"]["sha256"]}};
  EXPECT_FALSE(sidecar_describes(old, file));
  EXPECT_FALSE(sidecar_describes(side, dir.file("gone.exr")));
}

TEST(Sidecar, MalformedSidecarIsAUsageErrorNamingIt) {
  TempDir dir;
  const std::string file = dir.file("disp.exr");
  test::write_bytes(sidecar_path(file), "{\"tool\": ");
  EXPECT_CONTAINS(error_message([&] { read_sidecar(file); }, ExitCode::kUsage), sidecar_path(file));
  test::write_bytes(sidecar_path(file), "[1, 2]");
  EXPECT_CONTAINS(error_message([&] { read_sidecar(file); }, ExitCode::kUsage), sidecar_path(file));
}

TEST(JsonFile, MissingOrMalformedFilesAreUsageErrors) {
  TempDir dir;
  EXPECT_CONTAINS(error_message([&] { read_json_file(dir.file("none.json")); }, ExitCode::kUsage),
                  dir.file("none.json"));
  test::write_bytes(dir.file("bad.json"), "{,}");
  const std::string m = error_message([&] { read_json_file(dir.file("bad.json")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, dir.file("bad.json"));
  EXPECT_CONTAINS(m, "invalid JSON");
  write_json_atomic(dir.file("ok.json"), json{{"a", 1}});
  EXPECT_EQ(read_json_file(dir.file("ok.json")), json({{"a", 1}}));
}

}  // namespace
}  // namespace noctua::io
