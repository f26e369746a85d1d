#include <gtest/gtest.h>

#include <cstring>

#include "core/parallel.hpp"
#include "expect_error.hpp"
#include "filter/filter.hpp"
#include "filter_test_util.hpp"
#include "filter/mask_raster.hpp"
#include "filter/temporal.hpp"
#include "io/pose_json.hpp"

namespace noctua::filter {
namespace {

using test::constant;
using test::count_valid;
using test::kNan;
using noctua::test::error_message;

const stereo::StereoGeometry kGeo{200, 200, 20, 15, 0.5, 0};

TEST(Chain, LabelsEachRemovalWithItsFilterAndValue) {
  OptionSet o;
  for (const auto& f : filter_registry()) f.declare(o);
  o.apply_assignment("blob.min_area_px=5", "test");
  const auto names = parse_chain("blob,median", "chain");
  std::vector<std::unique_ptr<Filter>> owned;
  std::vector<const Filter*> chain;
  for (const auto& n : names) owned.push_back(find_filter(n)->create(o)), chain.push_back(owned.back().get());
  cv::Mat d = constant(10, 10, 7.f);
  d.at<float>(4, 4) = 40.f;  // a one-pixel blob
  ChainResult r;
  run_chain(d, chain, names, {}, r);
  EXPECT_EQ(r.removed_by.at<uint8_t>(4, 4), 1);
  EXPECT_FLOAT_EQ(r.removed_value.at<float>(4, 4), 40.f);
  ASSERT_EQ(r.stats.size(), 2u);
  EXPECT_EQ(r.stats[0].removed, 1);
  EXPECT_EQ(r.stats[0].valid_in, 100);
  EXPECT_EQ(r.stats[1].removed, 0);
  EXPECT_NEAR(r.stats[0].density_after, 0.99, 1e-12);
}

TEST(Chain, OneThreadEqualsTwoThreads) {
  OptionSet o;
  for (const auto& f : filter_registry()) f.declare(o);
  const auto names = parse_chain("fattening,blob,streamer", "chain");
  std::vector<std::unique_ptr<Filter>> owned;
  std::vector<const Filter*> chain;
  for (const auto& n : names) owned.push_back(find_filter(n)->create(o)), chain.push_back(owned.back().get());
  cv::RNG rng(11);
  cv::Mat d(120, 90, CV_32FC1), img(120, 90, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) d.at<float>(y, x) = (x / 15 % 2 ? 30.f : 10.f) + float(rng.uniform(0.0, 1.5));
  FilterInputs in;
  in.image = img;
  ChainResult one, two;
  run_with_threads(1, [&] { run_chain(d, chain, names, in, one); });
  run_with_threads(2, [&] { run_chain(d, chain, names, in, two); });
  EXPECT_EQ(cv::norm(one.removed_by, two.removed_by, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(one.removed_by), cv::countNonZero(two.removed_by));
  EXPECT_GT(cv::countNonZero(one.removed_by), 0);
  for (size_t k = 0; k < one.stats.size(); ++k) EXPECT_EQ(one.stats[k].removed, two.stats[k].removed);
}

// The chain's counts, labels and values against the definition, filter by
// filter on copies (removals only, then a value filter, then removals again),
// and the same when the chain runs on its own previous output.
TEST(Chain, CountsAndLabelsMatchTheirDefinition) {
  OptionSet o;
  for (const auto& f : filter_registry()) f.declare(o);
  o.apply_assignment("blob.min_area_px=8", "test");
  o.apply_assignment("fill.max_gap_px=3", "test");
  const auto names = parse_chain("fattening,blob,fill,median,blob", "chain");
  std::vector<std::unique_ptr<Filter>> owned;
  std::vector<const Filter*> chain;
  for (const auto& n : names) owned.push_back(find_filter(n)->create(o)), chain.push_back(owned.back().get());
  cv::RNG rng(5);
  cv::Mat d(61, 77, CV_32FC1), img(61, 77, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      d.at<float>(y, x) = rng.uniform(0, 9) == 0 ? kNan : (x / 11 % 2 ? 25.f : 8.f) + float(rng.uniform(0, 3));
  FilterInputs in;
  in.image = img;
  ChainResult r;
  run_chain(d, chain, names, in, r);
  cv::Mat cur = d.clone(), by = cv::Mat::zeros(d.size(), CV_8UC1), value(d.size(), CV_32FC1, cv::Scalar(kNan));
  for (size_t k = 0; k < chain.size(); ++k) {
    const cv::Mat before = cur.clone();
    chain[k]->apply(cur, in);
    long long valid = 0, removed = 0, added = 0, changed = 0;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const float b = before.at<float>(y, x), a = cur.at<float>(y, x);
        const bool was = std::isfinite(b), is = std::isfinite(a);
        valid += was, removed += was && !is, added += !was && is;
        changed += was && is && std::memcmp(&a, &b, sizeof a) != 0;
        if (was && !is) by.at<uint8_t>(y, x) = uint8_t(k + 1), value.at<float>(y, x) = b;
      }
    EXPECT_EQ(r.stats[k].valid_in, valid) << k;
    EXPECT_EQ(r.stats[k].removed, removed) << k;
    EXPECT_EQ(r.stats[k].added, added) << k;
    EXPECT_EQ(r.stats[k].changed, changed) << k;
  }
  EXPECT_GT(r.stats[1].removed, 0);
  EXPECT_GT(r.stats[2].added, 0);
  EXPECT_GT(r.stats[3].changed, 0);
  auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
  };
  EXPECT_TRUE(same(r.disparity, cur));
  EXPECT_TRUE(same(r.removed_by, by));
  EXPECT_TRUE(same(r.removed_value, value));
  // On its own output: the input is read before the outputs are overwritten.
  ChainResult again;
  run_chain(r.disparity, chain, names, in, again);
  run_chain(r.disparity, chain, names, in, r);
  EXPECT_TRUE(same(r.disparity, again.disparity));
  EXPECT_TRUE(same(r.removed_by, again.removed_by));
  EXPECT_TRUE(same(r.removed_value, again.removed_value));
  EXPECT_EQ(r.stats[0].valid_in, again.stats[0].valid_in);
}

TEST(Chain, UnknownFilterNamesTheKeyAndSuggests) {
  const std::string m = error_message([] { parse_chain("blob,streamr", "chain"); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "chain");
  EXPECT_CONTAINS(m, "streamer");
  EXPECT_CONTAINS(error_message([] { parse_chain(",", "chain"); }, ExitCode::kUsage), "names no filter");
}

TEST(Temporal, StaticSceneIsConfirmedAndAGhostIsNot) {
  cv::Mat cur = constant(30, 40, 10.f), past = cur.clone();
  cur.at<float>(5, 5) = 30.f;  // appears in this frame only
  check_temporal(cur, {{past, Rigid{}}}, kGeo, {});
  EXPECT_TRUE(std::isnan(cur.at<float>(5, 5)));
  EXPECT_EQ(count_valid(cur), 30 * 40 - 1);
}

TEST(Temporal, ForwardMotionIsCompensated) {
  // A fronto-parallel wall at 10 m (d = 10); the camera moved 1 m towards it:
  // now at 9 m, d = 100 / 9. The past map reprojected must confirm the present.
  const double fb = kGeo.fx * kGeo.baseline_m;
  cv::Mat past = constant(30, 40, float(fb / 10)), cur = constant(30, 40, float(fb / 9));
  Rigid current_from_past;
  current_from_past.t = {0, 0, -1};
  const cv::Mat seen = reproject_disparity(past, current_from_past, kGeo);
  EXPECT_NEAR(seen.at<float>(15, 20), fb / 9, 1e-4);
  cv::Mat kept = cur.clone();
  check_temporal(kept, {{past, current_from_past}}, kGeo, {});
  EXPECT_GT(count_valid(kept), 30 * 40 * 8 / 10);  // the image border gains no past points
  cv::Mat unmoved = cur.clone();
  check_temporal(unmoved, {{past, Rigid{}}}, kGeo, {});  // ignoring the motion rejects all
  EXPECT_EQ(count_valid(unmoved), 0);
}

TEST(Temporal, NoHistoryKeepsEverything) {
  cv::Mat d = constant(4, 4, 3.f);
  check_temporal(d, {}, kGeo, {});
  EXPECT_EQ(count_valid(d), 16);
}

TEST(MaskRaster, BoxesPolygonsAndErrors) {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  draw_frame_mask(nlohmann::json::parse(R"({"frames": {"000001": {"boxes": [[0, 0, 4, 2]],
      "polygons": [[[10, 10], [15, 10], [15, 15]]]}}})"), "track.json", "000001", m);
  EXPECT_EQ(cv::countNonZero(m(cv::Rect(0, 0, 4, 2))), 8);
  EXPECT_EQ(m.at<uint8_t>(2, 0), 0);
  EXPECT_GT(cv::countNonZero(m(cv::Rect(10, 10, 6, 6))), 10);
  const std::string e = error_message(
      [&] { draw_mask_shapes(nlohmann::json::parse(R"({"boxes": [[3, 3, 1, 1]]})"), "self.json", "", m); },
      ExitCode::kUsage);
  EXPECT_CONTAINS(e, "self.json");
  EXPECT_CONTAINS(e, "boxes[0]");
}

TEST(PoseJson, RoundTripAndUnitQuaternion) {
  Rigid p;
  p.R = cv::Matx33d(0, -1, 0, 1, 0, 0, 0, 0, 1);  // 90 degrees about z
  p.t = {1, 2, 3};
  const Rigid q = io::pose_from_json(io::pose_to_json(p), "test", "pose");
  EXPECT_LT(cv::norm(cv::Mat(q.R - p.R)), 1e-12);
  EXPECT_LT(cv::norm(q.t - p.t), 1e-12);
  EXPECT_CONTAINS(error_message([] {
                    io::pose_from_json(nlohmann::json::parse(R"({"translation": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 2]})"),
                                       "m.json", "frames[3].pose");
                  }, ExitCode::kUsage),
                  "frames[3].pose.rotation_xyzw");
}

}  // namespace
}  // namespace noctua::filter
