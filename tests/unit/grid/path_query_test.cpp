// Path queries: the supercover walk, the footprint, the severity order, where
// the maxima are, and the errors that name the bad point.
#include "grid/path_query.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "expect_error.hpp"

namespace {
using namespace noctua;
using namespace noctua::grid;
using nlohmann::json;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// 10 x 10 cells of 1 m from (0, 0): ground, step height 0.01 m.
struct Map {
  CellWindow w{0, 0, 1.0, 10, 10};
  cv::Mat step = cv::Mat(10, 10, CV_32F, cv::Scalar(0.01f));
  cv::Mat negative = cv::Mat(10, 10, CV_32F, cv::Scalar(kNaN));  // no evidence of a drop
  cv::Mat classes = cv::Mat(10, 10, CV_8U, cv::Scalar(uint8_t(TerrainClass::ground)));
  PathQueryResult query(std::vector<cv::Point2d> pts, double footprint = 0) const {
    return query_path(w, step, negative, classes, Path{std::move(pts), footprint}, "path.json");
  }
};

std::vector<std::pair<int, int>> rc(const PathQueryResult& q) {
  std::vector<std::pair<int, int>> v;
  for (const PathCell& c : q.cells) v.push_back({c.row, c.col});
  return v;
}

TEST(PathQuery, SupercoverOfADiagonalThroughCorners) {
  // (0.5, 0.5) -> (2.5, 2.5) runs through the corners (1, 1) and (2, 2): the
  // supercover holds all four cells around each corner.
  const Map m;
  const auto q = m.query({{0.5, 0.5}, {2.5, 2.5}});
  const std::vector<std::pair<int, int>> want = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {1, 2}, {2, 1}, {2, 2}};
  EXPECT_EQ(rc(q), want);
  EXPECT_NEAR(q.length_m, 2 * std::sqrt(2.0), 1e-12);
  // A shallow line touches just the cells it passes through (no corner).
  const auto s = m.query({{0.5, 0.2}, {3.5, 1.6}});
  for (const auto& [r, c] : rc(s)) EXPECT_LE(r, 1);
  EXPECT_EQ(rc(s).front(), std::make_pair(0, 0));
  EXPECT_EQ(rc(s).back(), std::make_pair(1, 3));
}

TEST(PathQuery, EachCellOnceInPathOrderAcrossSegments) {
  const Map m;
  // Out and back along row 4: every cell is listed once, at its first visit.
  const auto q = m.query({{0.5, 4.5}, {5.5, 4.5}, {0.5, 4.5}});
  ASSERT_EQ(q.cells.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(q.cells[size_t(i)].col, i);
    EXPECT_EQ(q.cells[size_t(i)].segment, 0);
    EXPECT_NEAR(q.cells[size_t(i)].distance_m, i == 0 ? 0.0 : i == 5 ? 5.0 : i, 1e-12);
  }
  EXPECT_NEAR(q.length_m, 10.0, 1e-12);
  // One point: its cell.
  EXPECT_EQ(rc(m.query({{3.2, 7.9}})), (std::vector<std::pair<int, int>>{{7, 3}}));
}

TEST(PathQuery, FootprintWidensTheStrip) {
  const Map m;
  // Along row 5's centre line with a 1.2 m footprint: 0.6 m to each side reaches
  // rows 4 and 6 (their squares are 0.5 m away), not 3 or 7.
  const auto q = m.query({{2.5, 5.5}, {6.5, 5.5}}, 1.2);
  int rows[10] = {};
  for (const PathCell& c : q.cells) ++rows[c.row];
  EXPECT_EQ(rows[3], 0);
  EXPECT_EQ(rows[7], 0);
  EXPECT_GT(rows[4], 0);
  EXPECT_GT(rows[6], 0);
  // The disc of 0.6 m around the end points reaches the cells beside them, but
  // not the diagonal ones (0.5 * sqrt(2) = 0.71 m away).
  const auto in = [&](int r, int c) {
    return std::any_of(q.cells.begin(), q.cells.end(), [&](const PathCell& x) { return x.row == r && x.col == c; });
  };
  EXPECT_TRUE(in(5, 1));
  EXPECT_TRUE(in(5, 7));
  EXPECT_FALSE(in(4, 1));
  EXPECT_FALSE(in(6, 7));
  EXPECT_TRUE(in(4, 2));
  EXPECT_EQ(q.outside_cells, 0u);
  // At the map edge the footprint reaches outside: those cells count as unknown.
  const auto e = m.query({{0.5, 0.5}, {3.5, 0.5}}, 1.2);
  EXPECT_GT(e.outside_cells, 0u);
  EXPECT_EQ(e.worst_class, TerrainClass::unknown);
  EXPECT_EQ(e.class_cells[size_t(TerrainClass::unknown)], e.outside_cells);
}

TEST(PathQuery, WorstClassBySeverityAndWhereTheMaximaAre) {
  Map m;
  m.classes.at<uint8_t>(4, 2) = uint8_t(TerrainClass::sparse_vegetation);
  m.classes.at<uint8_t>(4, 3) = uint8_t(TerrainClass::unknown);
  m.step.at<float>(4, 3) = kNaN;
  m.classes.at<uint8_t>(4, 5) = uint8_t(TerrainClass::positive_obstacle);
  m.step.at<float>(4, 5) = 0.3f;
  m.classes.at<uint8_t>(4, 7) = uint8_t(TerrainClass::negative_obstacle);
  m.step.at<float>(4, 7) = 0.2f;
  auto worst = [&](double x1) { return m.query({{0.5, 4.5}, {x1, 4.5}}); };
  EXPECT_EQ(worst(1.5).worst_class, TerrainClass::ground);
  EXPECT_EQ(worst(2.5).worst_class, TerrainClass::sparse_vegetation);
  EXPECT_EQ(worst(3.5).worst_class, TerrainClass::unknown);
  EXPECT_EQ(worst(5.5).worst_class, TerrainClass::positive_obstacle);
  const auto q = worst(9.5);
  EXPECT_EQ(q.worst_class, TerrainClass::negative_obstacle);
  EXPECT_EQ(q.cells[size_t(q.worst_cell)].col, 7);
  EXPECT_FLOAT_EQ(q.max_step_height, 0.3f);  // the NaN cell does not count
  EXPECT_EQ(q.cells[size_t(q.max_step_cell)].col, 5);
  EXPECT_EQ(q.class_cells[size_t(TerrainClass::ground)], 6u);
  // No known step anywhere: NaN, no cell.
  m.step.setTo(kNaN);
  const auto n = worst(9.5);
  EXPECT_TRUE(std::isnan(n.max_step_height));
  EXPECT_EQ(n.max_step_cell, -1);
}

TEST(PathQuery, ADitchIsItsDropNotItsLips) {
  // Row 4 crosses a 0.45 m ditch at columns 4-5: the lips' step is 0.017 m, the
  // ditch cells are unknown with the drop bound; the far lip is classed positive
  // (the map lets positive win) but bounds the drop too.
  Map m;
  m.step.at<float>(4, 3) = 0.017f;
  m.step.at<float>(4, 4) = m.step.at<float>(4, 5) = kNaN;
  m.classes.at<uint8_t>(4, 4) = m.classes.at<uint8_t>(4, 5) = uint8_t(TerrainClass::unknown);
  m.negative.at<float>(4, 4) = 0.45f, m.negative.at<float>(4, 5) = 0.4f;
  m.negative.at<float>(4, 2) = 0;  // seen as no ditch: a 0 bound is no obstacle
  m.classes.at<uint8_t>(4, 6) = uint8_t(TerrainClass::positive_obstacle);
  m.negative.at<float>(4, 6) = 0.3f;
  const auto q = m.query({{0.5, 4.5}, {9.5, 4.5}});
  EXPECT_FLOAT_EQ(q.max_step_height, 0.017f);
  EXPECT_FLOAT_EQ(q.max_step_down, 0.45f);
  EXPECT_EQ(q.cells[size_t(q.max_step_down_cell)].col, 4);
  EXPECT_FLOAT_EQ(q.max_step, 0.45f);
  EXPECT_EQ(q.worst_class, TerrainClass::negative_obstacle);
  EXPECT_EQ(q.class_cells[size_t(TerrainClass::negative_obstacle)], 3u);
  EXPECT_EQ(q.class_cells[size_t(TerrainClass::positive_obstacle)], 0u);
  // Only the positive lip on the path: still the drop's class.
  const auto lip = m.query({{6.5, 3.5}, {6.5, 5.5}});
  EXPECT_EQ(lip.worst_class, TerrainClass::negative_obstacle);
  EXPECT_EQ(lip.cells[size_t(lip.worst_cell)].row, 4);
  // No drop anywhere: max_step is the step height.
  const Map flat;
  const auto f = flat.query({{0.5, 4.5}, {9.5, 4.5}});
  EXPECT_TRUE(std::isnan(f.max_step_down));
  EXPECT_EQ(f.max_step_down_cell, -1);
  EXPECT_FLOAT_EQ(f.max_step, 0.01f);
}

TEST(PathQuery, BadPathsNameThePoint) {
  const Map m;
  auto err = [&](std::vector<cv::Point2d> pts) {
    return test::error_message([&] { m.query(std::move(pts)); }, ExitCode::kUsage);
  };
  EXPECT_TRUE(test::contains(err({}), "path.json: points = []: empty path"));
  EXPECT_TRUE(test::contains(err({{1, 1}, {NAN, 2}}), "points[1] = [nan, 2]: not a finite point"));
  EXPECT_TRUE(test::contains(err({{1, 1}, {2, 2}, {10, 5}}), "points[2] = [10, 5]: outside the map (x in [0, 10)"));
  EXPECT_TRUE(test::contains(err({{-0.1, 1}}), "points[0]"));
}

TEST(PathQuery, PathFileFormat) {
  const Path a = path_from_json(json::parse(R"({"points": [[1, 2], [3.5, 4]], "footprint_m": 0.4})"), "p.json");
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.points[1], cv::Point2d(3.5, 4));
  EXPECT_EQ(a.footprint_m, 0.4);
  const Path b = path_from_json(json::parse("[[0, 0]]"), "p.json");
  EXPECT_EQ(b.points.size(), 1u);
  EXPECT_EQ(b.footprint_m, 0.0);
  auto err = [](const char* text) {
    return test::error_message([&] { path_from_json(json::parse(text), "p.json"); }, ExitCode::kUsage);
  };
  EXPECT_TRUE(test::contains(err(R"({"points": [[1, 2, 3]]})"), "p.json: points[0] = [1,2,3]: must be [x, y]"));
  EXPECT_TRUE(test::contains(err(R"({"points": [[1, 2]], "footprint_m": -1})"), "footprint_m = -1"));
  EXPECT_TRUE(test::contains(err(R"({"pionts": [[1, 2]]})"), "pionts"));
  EXPECT_TRUE(test::contains(err(R"({"points": []})"), "empty path"));
  EXPECT_TRUE(test::contains(err(R"({"footprint_m": 1})"), "points = missing"));
}

}  // namespace
