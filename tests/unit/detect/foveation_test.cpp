// Foveation geometry (log-polar rings and sectors, the fovea grid, a heading
// point, wrap-around neighbours) and the per-node medians, on images whose
// values are known per node; the same nodes for 1 and 2 threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "detect/foveation.hpp"
#include "segment_scene.hpp"

namespace noctua::detect {
namespace {

TEST(Foveation, RingsSectorsAndFoveaCoverTheImage) {
  FoveationOptions o;
  o.rings = 10, o.sectors = 16, o.fovea_radius_px = 30, o.fovea_grid = 3;
  const Foveation f(cv::Size(320, 240), o);
  ASSERT_EQ(f.nodes(), 10 * 16 + 9);
  EXPECT_DOUBLE_EQ(f.centre().x, 159.5);
  EXPECT_DOUBLE_EQ(f.centre().y, 119.5);
  int total = 0;
  for (int n = 0; n < f.nodes(); ++n) total += f.pixel_count(n);
  EXPECT_EQ(total, 320 * 240);
  const double rmax = std::hypot(159.5, 119.5) + 0.5;
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(300, 20), cv::Point(170, 230), cv::Point(200, 119), cv::Point(160, 120)}) {
    const double x = p.x - 159.5, y = p.y - 119.5, r = std::hypot(x, y);
    const int node = f.node_map().at<int>(p);
    if (r < 30) {
      EXPECT_GE(node, 160) << p;
      EXPECT_EQ(node - 160, int((y + 30) / 20) * 3 + int((x + 30) / 20)) << p;
    } else {
      EXPECT_EQ(node / 16, int(std::floor(10 * std::log(r / 30) / std::log(rmax / 30)))) << p;
      EXPECT_EQ(node % 16, int(std::floor(16 * (std::atan2(y, x) + M_PI) / (2 * M_PI))) % 16) << p;
    }
  }
  // Each node's pixels are its own, in row-major order.
  for (int n = 0; n < f.nodes(); ++n)
    for (int k = 0; k < f.pixel_count(n); ++k) {
      const int idx = f.pixels(n)[k];
      ASSERT_EQ(f.node_map().at<int>(idx / 320, idx % 320), n);
      if (k) {
        ASSERT_LT(f.pixels(n)[k - 1], idx);
      }
    }
}

TEST(Foveation, NeighboursWrapAroundAndLinkTheFovea) {
  FoveationOptions o;
  o.rings = 6, o.sectors = 12, o.fovea_radius_px = 20, o.fovea_grid = 2;
  const Foveation f(cv::Size(200, 200), o);
  const auto& e = f.edges();
  auto has = [&](int a, int b) { return std::binary_search(e.begin(), e.end(), std::make_pair(std::min(a, b), std::max(a, b))); };
  // The image is square and the centre central: every node has pixels.
  for (int ring = 0; ring < 6; ++ring) {
    EXPECT_TRUE(has(ring * 12 + 11, ring * 12)) << "sector wrap, ring " << ring;
    for (int s = 0; s + 1 < 12; ++s) EXPECT_TRUE(has(ring * 12 + s, ring * 12 + s + 1));
    if (ring + 1 < 6) {
      EXPECT_TRUE(has(ring * 12 + 3, ring * 12 + 15));
    }
  }
  EXPECT_FALSE(has(0, 2));
  EXPECT_FALSE(has(0, 13));  // not diagonal
  // Fovea cells: grid neighbours and ring 0.
  const int lp = 72;
  EXPECT_TRUE(has(lp, lp + 1));
  EXPECT_TRUE(has(lp, lp + 2));
  EXPECT_FALSE(has(lp, lp + 3));
  int fovea_ring0 = 0, fovea_outer = 0;
  for (const auto& [a, b] : e)
    if (b >= lp && a < lp) (a < 12 ? fovea_ring0 : fovea_outer)++;
  EXPECT_GE(fovea_ring0, 12);
  EXPECT_EQ(fovea_outer, 0);
  EXPECT_TRUE(std::is_sorted(e.begin(), e.end()));
}

TEST(Foveation, HeadingPointMovesTheCentre) {
  FoveationOptions o;
  o.centre_x = 50, o.centre_y = 60;
  const Foveation f(cv::Size(320, 240), o);
  EXPECT_EQ(f.centre(), cv::Point2d(50, 60));
  EXPECT_GE(f.node_map().at<int>(60, 50), f.log_polar_nodes());
  EXPECT_LT(f.node_map().at<int>(119, 159), f.log_polar_nodes());
  // Far-side nodes fall outside the image: inactive, no edges.
  int inactive = 0;
  for (int n = 0; n < f.nodes(); ++n) inactive += f.pixel_count(n) == 0;
  EXPECT_GT(inactive, 0);
  for (const auto& [a, b] : f.edges()) EXPECT_TRUE(f.pixel_count(a) > 0 && f.pixel_count(b) > 0);
}

TEST(Foveation, MediansPerNode) {
  FoveationOptions o;
  o.rings = 8, o.sectors = 16, o.fovea_radius_px = 24, o.fovea_grid = 2;
  const cv::Size size(320, 240);
  const Foveation f(size, o);
  // Node n's pixels: intensity 3 n % 250 except every third one 255; disparity
  // 0.5 n + 1 on every fourth pixel (by its rank in the node), +100 on every
  // eighth of those (a minority of outliers), NaN elsewhere.
  cv::Mat image(size, CV_16UC1), disp(size, CV_32FC1, cv::Scalar(NAN));
  for (int n = 0; n < f.nodes(); ++n)
    for (int k = 0; k < f.pixel_count(n); ++k) {
      const int idx = f.pixels(n)[k];
      image.at<uint16_t>(idx / 320, idx % 320) = k % 3 == 2 ? 255 : uint16_t(3 * n % 250);
      if (k % 4 == 0) disp.at<float>(idx / 320, idx % 320) = float(0.5 * n + 1 + (k % 32 == 0 ? 100 : 0));
    }
  FoveatedNodes out;
  f.foveate(image, disp, out);
  for (int n = 0; n < f.nodes(); ++n) {
    if (f.pixel_count(n) < 8) continue;
    EXPECT_EQ(out.intensity[size_t(n)], float(3 * n % 250)) << n;
    EXPECT_EQ(out.valid[size_t(n)], (f.pixel_count(n) + 3) / 4) << n;
    EXPECT_EQ(out.disparity[size_t(n)], float(0.5 * n + 1)) << n;
  }
  // A quarter of the pixels valid: no node disparity when a third is required.
  FoveationOptions strict = o;
  strict.min_valid_fraction = 0.34;
  const Foveation g(size, strict);
  g.foveate(image, disp, out);
  for (int n = 0; n < g.nodes(); ++n)
    if (g.pixel_count(n) >= 8) {
      EXPECT_TRUE(std::isnan(out.disparity[size_t(n)])) << n;
    }
}

TEST(Foveation, SameMedianForEveryIntensityType) {
  // Random 8-bit values (the histogram path) as 8U, 16U and 32F: every node's
  // median is the lower middle of its sorted pixels, whatever the type.
  const cv::Size size(160, 120);
  cv::Mat u8(size, CV_8UC1);
  cv::RNG(5).fill(u8, cv::RNG::UNIFORM, 0, 256);
  cv::Mat u16, f32;
  u8.convertTo(u16, CV_16U);
  u8.convertTo(f32, CV_32F);
  const Foveation f(size, FoveationOptions{});
  const cv::Mat disp(size, CV_32FC1, cv::Scalar(1));
  FoveatedNodes a, b, c;
  f.foveate(u8, disp, a);
  f.foveate(u16, disp, b);
  f.foveate(f32, disp, c);
  for (int n = 0; n < f.nodes(); ++n) {
    if (f.pixel_count(n) == 0) continue;
    std::vector<int> v;
    double sum = 0;
    for (int k = 0; k < f.pixel_count(n); ++k) v.push_back(u8.data[f.pixels(n)[k]]), sum += v.back();
    std::sort(v.begin(), v.end());
    const float want = float(v[(v.size() - 1) / 2]);
    EXPECT_EQ(a.intensity[size_t(n)], want) << n;
    EXPECT_EQ(b.intensity[size_t(n)], want) << n;
    EXPECT_EQ(c.intensity[size_t(n)], want) << n;
    EXPECT_EQ(a.intensity_sum[size_t(n)], sum) << n;
    EXPECT_EQ(c.intensity_sum[size_t(n)], sum) << n;
  }
}

TEST(Foveation, SameNodesForOneAndTwoThreads) {
  const auto fr = detect_test::box_frame({{0.3, 0.1, 4, 1, 1, 190}});
  const Foveation f(fr.image.size(), FoveationOptions{});
  FoveatedNodes a, b;
  run_with_threads(1, [&] { f.foveate(fr.image, fr.disparity, a); });
  run_with_threads(2, [&] { f.foveate(fr.image, fr.disparity, b); });
  ASSERT_EQ(a.intensity.size(), b.intensity.size());
  EXPECT_EQ(std::memcmp(a.intensity.data(), b.intensity.data(), a.intensity.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.disparity.data(), b.disparity.data(), a.disparity.size() * sizeof(float)), 0);
  EXPECT_EQ(a.valid, b.valid);
}

TEST(Foveation, BadOptionsAndInputsNameKeyAndValue) {
  FoveationOptions o;
  o.rings = 0, o.min_valid_fraction = 1.5;
  try {
    Foveation f(cv::Size(64, 48), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("fovea.rings = 0"), std::string::npos) << s;
    EXPECT_NE(s.find("fovea.min_valid_fraction = 1.5"), std::string::npos) << s;
  }
  FoveationOptions h;
  h.centre_x = 100, h.centre_y = 10;
  try {
    Foveation f(cv::Size(64, 48), h);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fovea.centre_x = 100"), std::string::npos) << e.what();
  }
  const Foveation f(cv::Size(64, 48), FoveationOptions{});
  FoveatedNodes out;
  EXPECT_THROW(f.foveate(cv::Mat(48, 64, CV_8UC3), cv::Mat(48, 64, CV_32FC1), out), Error);
  EXPECT_THROW(f.foveate(cv::Mat(48, 64, CV_8UC1), cv::Mat(48, 64, CV_16UC1), out), Error);
  EXPECT_THROW(f.foveate(cv::Mat(40, 64, CV_8UC1), cv::Mat(40, 64, CV_32FC1), out), Error);
}

}  // namespace
}  // namespace noctua::detect
