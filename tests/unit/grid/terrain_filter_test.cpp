// The age-weighted running-sum filter against the direct weighted mean of its
// documented weights; holes stay holes; same result for 1 and 2 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/parallel.hpp"
#include "grid/terrain_filter.hpp"

namespace noctua::grid {
namespace {

struct Field {
  cv::Mat elev, count, age;
};

Field random_field(int rows, int cols, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> z(-0.5f, 0.5f), n(1, 40), a(0, 6), u(0, 1);
  Field f{cv::Mat(rows, cols, CV_32FC1), cv::Mat(rows, cols, CV_32FC1), cv::Mat(rows, cols, CV_32FC1)};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      f.elev.at<float>(r, c) = u(rng) < 0.2f ? NAN : z(rng);
      f.count.at<float>(r, c) = n(rng);
      f.age.at<float>(r, c) = a(rng);
    }
  return f;
}

double direct(const Field& f, int r, int c, const TerrainFilterOptions& o) {
  double sw = 0, swe = 0;
  for (int rr = r - o.radius; rr <= r + o.radius; ++rr)
    for (int cc = c - o.radius; cc <= c + o.radius; ++cc) {
      if (rr < 0 || cc < 0 || rr >= f.elev.rows || cc >= f.elev.cols) continue;
      const float e = f.elev.at<float>(rr, cc);
      if (!std::isfinite(e)) continue;
      const double w = o.age_weighting ? std::min<double>(f.count.at<float>(rr, cc), o.count_cap) / o.count_cap *
                                             std::pow(0.5, f.age.at<float>(rr, cc) / o.age_half_life_s)
                                       : 1.0;
      sw += w, swe += w * e;
    }
  return swe / sw;
}

TEST(terrain_filter, EqualsDirectWeightedMean) {
  const Field f = random_field(70, 150, 3);  // more columns than one column chunk
  for (bool aw : {true, false})
    for (int radius : {1, 3}) {
      TerrainFilterOptions o;
      o.radius = radius, o.age_weighting = aw;
      cv::Mat out;
      TerrainFilterScratch s;
      age_weighted_filter(f.elev, f.count, f.age, o, out, s);
      for (int r = 0; r < f.elev.rows; ++r)
        for (int c = 0; c < f.elev.cols; ++c) {
          if (!std::isfinite(f.elev.at<float>(r, c))) {
            EXPECT_TRUE(std::isnan(out.at<float>(r, c))) << r << "," << c;  // holes are not filled
            continue;
          }
          ASSERT_NEAR(out.at<float>(r, c), direct(f, r, c, o), 2e-6) << r << "," << c << " aw " << aw << " k " << radius;
        }
    }
}

TEST(terrain_filter, AgeWeightingFavoursRecentCells) {
  // A recent cell at 0 m beside an old one at 1 m: the weighted mean leans to 0.
  cv::Mat elev = (cv::Mat_<float>(1, 2) << 0.f, 1.f), count = (cv::Mat_<float>(1, 2) << 20.f, 20.f),
          age = (cv::Mat_<float>(1, 2) << 0.f, 4.f);
  TerrainFilterOptions o;  // half-life 2 s: the old cell weighs 1/4
  cv::Mat out;
  TerrainFilterScratch s;
  age_weighted_filter(elev, count, age, o, out, s);
  EXPECT_NEAR(out.at<float>(0, 0), 0.25 / 1.25, 1e-6);
  o.age_weighting = false;
  age_weighted_filter(elev, count, age, o, out, s);
  EXPECT_NEAR(out.at<float>(0, 0), 0.5, 1e-6);
}

TEST(terrain_filter, SameForOneAndTwoThreads) {
  const Field f = random_field(200, 300, 9);
  TerrainFilterOptions o;
  o.radius = 2;
  cv::Mat a, b;
  TerrainFilterScratch s1, s2;
  run_with_threads(1, [&] { age_weighted_filter(f.elev, f.count, f.age, o, a, s1); });
  run_with_threads(2, [&] { age_weighted_filter(f.elev, f.count, f.age, o, b, s2); });
  EXPECT_EQ(0, std::memcmp(a.data, b.data, a.total() * a.elemSize()));
}

}  // namespace
}  // namespace noctua::grid
