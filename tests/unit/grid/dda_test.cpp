// The DDA against a brute-force sampler: every voxel a dense sampling of the
// segment lands in must be visited, every visited voxel must hold the middle of
// its interval, intervals must tile the clipped segment in order, and a voxel
// the sampler missed may only be one the segment barely touches.
#include "grid/dda.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace {

using noctua::grid::GridGeometry;

struct Visit {
  size_t idx;
  double te, tx;
};

std::vector<Visit> run(const GridGeometry& g, cv::Vec3d o, cv::Vec3d d, double t0, double t1) {
  std::vector<Visit> v;
  noctua::grid::traverse(g, o, d, t0, t1, [&](size_t idx, double te, double tx) {
    v.push_back({idx, te, tx});
    return true;
  });
  return v;
}

long voxel_of(const GridGeometry& g, const cv::Vec3d& p) {
  int i[3];
  for (int a = 0; a < 3; ++a) i[a] = int(std::floor((p[a] - g.min_corner[a]) / g.resolution));
  if (!g.contains(i[0], i[1], i[2])) return -1;
  return long(g.index(i[0], i[1], i[2]));
}

void check_against_sampler(const GridGeometry& g, cv::Vec3d o, cv::Vec3d d, double t0, double t1) {
  const std::vector<Visit> v = run(g, o, d, t0, t1);
  const int n = 20000;
  std::set<long> sampled;
  for (int k = 0; k < n; ++k) {
    const long idx = voxel_of(g, o + (t0 + (t1 - t0) * (k + 0.5) / n) * d);
    if (idx >= 0) sampled.insert(idx);
  }
  std::set<long> visited;
  const double tiny = 2 * (t1 - t0) / n;
  for (size_t k = 0; k < v.size(); ++k) {
    SCOPED_TRACE(k);
    ASSERT_TRUE(visited.insert(long(v[k].idx)).second) << "voxel visited twice";
    ASSERT_GT(v[k].tx, v[k].te);
    if (k > 0) {
      EXPECT_NEAR(v[k].te, v[k - 1].tx, 1e-9);
    } else {
      EXPECT_GE(v[k].te, t0 - 1e-12);
    }
    EXPECT_LE(v[k].tx, t1 + 1e-12);
    // Rounding can leave a sliver (~1e-16) where the ray passes a lattice edge;
    // its midpoint is on the edge, so only intervals of some length are checked.
    if (v[k].tx - v[k].te > 1e-9) {
      EXPECT_EQ(voxel_of(g, o + 0.5 * (v[k].te + v[k].tx) * d), long(v[k].idx)) << "interval outside its voxel";
    }
    if (!sampled.count(long(v[k].idx))) {
      EXPECT_LT(v[k].tx - v[k].te, tiny) << "unsampled voxel with length";
    }
  }
  for (long s : sampled) EXPECT_TRUE(visited.count(s)) << "sampled voxel " << s << " not visited";
}

GridGeometry small_grid() {
  GridGeometry g;
  g.min_corner = {-1.1, 0.3, -0.7};
  g.resolution = 0.37;
  g.nx = 7, g.ny = 5, g.nz = 6;
  return g;
}

TEST(Dda, RandomSegmentsMatchSampler) {
  const GridGeometry g = small_grid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 3);
  for (int k = 0; k < 200; ++k) {
    SCOPED_TRACE(k);
    cv::Vec3d o(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    if (cv::norm(d) < 1e-3) continue;
    d /= cv::norm(d);
    check_against_sampler(g, o, d, 0, 4);
  }
}

TEST(Dda, AxisAlignedAndFaceRays) {
  const GridGeometry g = small_grid();
  // Along x inside a row; exactly on a y face (belongs to the upper voxel, as floor);
  // through voxel corners (diagonal of the lattice: two or three faces at one t).
  check_against_sampler(g, {-1.0, 0.5, 0.0}, {1, 0, 0}, 0, 3);
  check_against_sampler(g, {-1.0, 0.3 + 2 * 0.37, 0.0}, {1, 0, 0}, 0, 3);
  const double s = 1 / std::sqrt(3.0);
  check_against_sampler(g, {-1.1, 0.3, -0.7}, {s, s, s}, 0, 3);
  const double h = 1 / std::sqrt(2.0);
  check_against_sampler(g, {-1.1, 0.3, 0.1}, {h, h, 0}, 0, 3);
  check_against_sampler(g, {1.4, 2.0, 1.5}, {-h, 0, -h}, 0, 4);
}

TEST(Dda, CornerCrossingVisitsNoZeroLengthVoxel) {
  GridGeometry g = small_grid();
  g.min_corner = {-1, 0.5, -0.75};  // binary-exact lattice: the x and y face times tie exactly
  g.resolution = 0.25;
  const double h = 1 / std::sqrt(2.0);
  // From a lattice point along the xy diagonal: each step crosses an edge, so the
  // voxels on the two sides of the edge have zero length and must be skipped.
  const auto v = run(g, {-1, 0.5, -0.2}, {h, h, 0}, 0, 3 * 0.25 * std::sqrt(2.0));
  ASSERT_EQ(v.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(v[k].idx, g.index(k, k, 2));
}

TEST(Dda, ClipsToGridAndStopsEarly) {
  const GridGeometry g = small_grid();
  EXPECT_TRUE(run(g, {-5, 1, 0}, {0, 1, 0}, 0, 10).empty());  // parallel to the box, outside
  EXPECT_TRUE(run(g, {-5, 1, 0}, {1, 0, 0}, 0, 1).empty());   // ends before the box
  const auto all = run(g, {-5, 1, 0}, {1, 0, 0}, 0, 100);
  ASSERT_EQ(all.size(), 7u);
  EXPECT_NEAR(all.front().te, 3.9, 1e-12);
  EXPECT_NEAR(all.back().tx, 3.9 + 7 * 0.37, 1e-12);
  int calls = 0;
  noctua::grid::traverse(g, {-5, 1, 0}, {1, 0, 0}, 0, 100, [&](size_t, double, double) { return ++calls < 3; });
  EXPECT_EQ(calls, 3);
}

}  // namespace
