// fattening's chunked row scan against the plain per-pixel scan it replaced
// (kept here as the reference), on random rows with NaN, inf, small and large
// steps, for both guides and several images depths; and 1 vs 2 threads.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/parallel.hpp"
#include "filter/fattening.hpp"
#include "filter_test_util.hpp"

namespace noctua::filter {
namespace {

using test::kNan;

void reference(cv::Mat& disp, const cv::Mat& image, const FatteningOptions& o) {
  cv::Mat im;
  if (!image.empty()) image.convertTo(im, CV_32F);
  const int W = disp.cols;
  for (int y = 0; y < disp.rows; ++y) {
    float* d = disp.ptr<float>(y);
    const std::vector<float> in(d, d + W);
    auto step_at = [&](int x) { return x > 0 && x < W ? std::abs(im.at<float>(y, x) - im.at<float>(y, x - 1)) : -1.f; };
    auto drop = [&](int from, int to) {
      for (int x = std::max(from, 0); x < std::min(to, W); ++x)
        if (in[x] == in[x]) d[x] = kNan;
    };
    int a = -1;
    for (int b = 0; b < W; ++b) {
      if (!std::isfinite(in[b])) continue;
      if (a >= 0 && b - a - 1 <= o.max_gap_px && std::abs(in[a] - in[b]) > o.min_step_px) {
        const bool guided = o.guide == "image";
        if (in[a] > in[b]) {
          int e = guided ? a + 1 : a - o.width_px + 1;
          if (guided)
            for (int x = a; x > a - o.width_px; --x) e = step_at(x) > step_at(e) ? x : e;
          drop(e, a + 1);
        } else {
          int e = guided ? b : b + o.width_px;
          if (guided)
            for (int x = b + 1; x <= b + o.width_px; ++x) e = step_at(x) > step_at(e) ? x : e;
          drop(b, e);
        }
      }
      a = b;
    }
  }
}

TEST(FatteningScan, SameAsThePerPixelScan) {
  cv::RNG rng(9);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 1 + rng.uniform(0, 30), cols = 1 + rng.uniform(0, 150);
    cv::Mat d(rows, cols, CV_32FC1), img(rows, cols, trial % 3 == 0 ? CV_16UC1 : CV_8UC1);
    rng.fill(img, cv::RNG::UNIFORM, 0, 200);
    for (int y = 0; y < rows; ++y) {
      float v = 10.f;
      for (int x = 0; x < cols; ++x) {
        const int u = rng.uniform(0, 60);
        v += u < 3 ? float(rng.uniform(-15, 16)) : 0.3f * float(rng.uniform(-1, 2));  // rare edges, small steps
        d.at<float>(y, x) = u == 3 ? kNan : u == 4 ? std::numeric_limits<float>::infinity()
                                    : (u >= 5 && u < 9 && x % 40 < 20) ? kNan : v;   // runs of holes
      }
    }
    FatteningOptions o;
    o.guide = trial % 2 ? "image" : "width";
    o.min_step_px = trial % 4 < 2 ? 2.0 : 1.3;
    o.max_gap_px = trial % 5;
    o.width_px = 1 + trial % 6;
    cv::Mat want = d.clone(), one = d.clone(), two = d.clone();
    reference(want, o.guide == "image" ? img : cv::Mat(), o);
    run_with_threads(1, [&] { trim_fattening(one, img, o); });
    run_with_threads(2, [&] { trim_fattening(two, img, o); });
    ASSERT_EQ(std::memcmp(one.data, want.data, want.total() * 4), 0) << "trial " << trial;
    ASSERT_EQ(std::memcmp(two.data, want.data, want.total() * 4), 0) << "trial " << trial;
  }
}

}  // namespace
}  // namespace noctua::filter
