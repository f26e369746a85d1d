#include "synth/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "expect_error.hpp"
#include "synth_test_util.hpp"

namespace noctua::synth {
namespace {
using nlohmann::json;

std::string error_of(const json& doc) {
  return noctua::test::error_message([&] { parse_scene(doc, "bad.json"); }, ExitCode::kUsage);
}

TEST(SynthScene, ParsesTheSmallSceneWithDefaultsAndMaterials) {
  Scene s = test::small_scene();
  ASSERT_EQ(s.rigs.size(), 1u);
  EXPECT_EQ(s.rigs[0].width, 64);
  EXPECT_DOUBLE_EQ(s.rigs[0].cx, 31.5);  // pixel centres at integers
  EXPECT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.materials[s.objects[0].material].name, "wall");
  EXPECT_EQ(s.materials[s.objects[1].material].name, "default");
  EXPECT_EQ(s.frames, 2);
  EXPECT_NEAR(s.light.direction.norm(), 1.0, 1e-12);
}

TEST(SynthScene, LensAndPixelPitchGiveTheFocalLength) {
  json j = test::small_scene_json();
  j["rigs"][0].erase("focal_px");
  j["rigs"][0]["lens_mm"] = 13.0;
  j["rigs"][0]["pixel_pitch_um"] = 17.0;
  EXPECT_NEAR(parse_scene(j, "x").rigs[0].fx, 13000.0 / 17.0, 1e-9);
}

TEST(SynthScene, UnknownKeySuggestsTheNearestName) {
  json j = test::small_scene_json();
  j["objects"][2]["radus"] = 0.1;
  std::string e = error_of(j);
  EXPECT_CONTAINS(e, "bad.json");
  EXPECT_CONTAINS(e, "objects[2].radus = 0.1");
  EXPECT_CONTAINS(e, "did you mean radius?");
}

TEST(SynthScene, OutOfRangeValueNamesFileKeyAndValue) {
  json j = test::small_scene_json();
  j["rigs"][0]["baseline_m"] = -0.3;
  EXPECT_EQ(error_of(j), "bad.json: rigs[0].baseline_m = -0.3: must be > 0");
}

TEST(SynthScene, MissingRequiredKeyIsNamed) {
  json j = test::small_scene_json();
  j["objects"][0].erase("size");
  EXPECT_EQ(error_of(j), "bad.json: objects[0].size = missing: required");
}

TEST(SynthScene, UnknownMaterialSuggestsADefinedOne) {
  json j = test::small_scene_json();
  j["objects"][0]["material"] = "wal";
  std::string e = error_of(j);
  EXPECT_CONTAINS(e, "objects[0].material = \"wal\": no such material (did you mean wall?)");
}

TEST(SynthScene, FocalLengthMustBeGivenExactlyOnce) {
  json j = test::small_scene_json();
  j["rigs"][0]["lens_mm"] = 8.0;
  EXPECT_CONTAINS(error_of(j), "give focal_px, or lens_mm with pixel_pitch_um");
  j["rigs"][0].erase("focal_px");
  EXPECT_CONTAINS(error_of(j), "rigs[0].pixel_pitch_um = missing: required");
}

TEST(SynthScene, WrongTypesAndChoicesAreRejected) {
  json j = test::small_scene_json();
  j["objects"][1]["type"] = "boks";
  EXPECT_CONTAINS(error_of(j), "objects[1].type = \"boks\": expected one of box|cylinder|rock|log|sign|sparse|board (did you mean box?)");
  j = test::small_scene_json();
  j["sequence"]["frames"] = 2.5;
  EXPECT_CONTAINS(error_of(j), "sequence.frames = 2.5: expected a whole number");
  j = test::small_scene_json();
  j["objects"][0]["position"] = {1, 2};
  EXPECT_CONTAINS(error_of(j), "objects[0].position = [1,2]: expected an array of 3 numbers");
}

TEST(SynthScene, WaypointTimesMustIncreaseAndIlluminatorsNeedNir) {
  json j = test::small_scene_json();
  j["trajectory"] = {{"type", "waypoints"},
                     {"waypoints", {{{"t", 1.0}, {"position", {0, 0, 0}}}, {{"t", 1.0}, {"position", {1, 0, 0}}}}}};
  EXPECT_CONTAINS(error_of(j), "trajectory.waypoints[1].t = 1.0: waypoint times must increase");
  j = test::small_scene_json();
  j["rigs"][0]["illuminators"] = json::array({{{"power_w", 1}, {"beam_fov_deg", 30}}});
  EXPECT_CONTAINS(error_of(j), "rigs[0].illuminators");
  EXPECT_CONTAINS(error_of(j), "only a nir rig has illuminators");
}

TEST(SynthScene, ErrorsAreOneLine) {
  json j = test::small_scene_json();
  j["terrain"]["features"] = json::array({{{"type", "ditch"}, {"center", {1, 1}}, {"length", 2}, {"width", 1}}});
  std::string e = error_of(j);
  EXPECT_EQ(e, "bad.json: terrain.features[0].depth = missing: required");
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace noctua::synth
