#pragma once
// Scores an estimated disparity map against ground truth with the Middlebury
// (bad-T, totbad, invalid, avgerr, rms, error quantiles) and KITTI 2015 (D1, EPE,
// density) conventions, so that the numbers can be compared with published ones.
//
// Conventions shared by every function in this area:
//   - Disparity images (estimate and ground truth) are CV_32FC1, in pixels at the
//     image's own resolution. A pixel is invalid when its value is not finite
//     (NaN, +inf or -inf); every finite value, including 0 and negative values,
//     is a valid disparity.
//   - A mask is CV_8UC1 of the same size; nonzero means "evaluate this pixel".
//     An empty cv::Mat means "evaluate every pixel with ground truth".
//   - The evaluated set is E = {p : gt(p) finite and (mask empty or mask(p) != 0)}.
//   - Error at p is err(p) = |est(p) - gt(p)|, computed in double precision.
//   - Rates are reported in percent (0..100), errors in pixels.
//   - A value that is undefined (e.g. bad-T when no pixel of E has an estimate) is
//     NaN in the structs and null in JSON.
//
// Every function is pure: no file I/O, no logging. Bad input (wrong type, size
// mismatch, empty evaluated set, bad options) throws noctua::Error with
// ExitCode::kUsage; nothing asserts or aborts on user data.
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace noctua::eval {

// Default Middlebury thresholds, pixels.
inline constexpr double kDefaultBadThresholds[] = {0.5, 1.0, 2.0, 4.0};

struct MetricsOptions {
  // Middlebury bad-pixel thresholds, in pixels; default {0.5, 1, 2, 4}. Each must
  // be finite and > 0, and no two may format to the same JSON key (see
  // threshold_key()). May be empty.
  // (Built from an array rather than a braced list: GCC 12 at -O3 emits a false
  // -Wdangling-pointer for a braced-list default member.)
  std::vector<double> bad_thresholds{std::begin(kDefaultBadThresholds),
                                     std::end(kDefaultBadThresholds)};
  // KITTI D1 absolute threshold, in pixels (devkit ABS_THRESH). Finite, >= 0.
  double kitti_abs = 3.0;
  // KITTI D1 relative threshold, as a fraction of |gt| (devkit REL_THRESH, 5%).
  // Finite, >= 0.
  double kitti_rel = 0.05;

  // Throws noctua::Error (kUsage) listing every violated constraint, e.g.
  // "eval: MetricsOptions::bad_thresholds[1] = -1: Violated constraint: > 0".
  void validate() const;
};

// The JSON key suffix for a threshold: fixed notation with the fewest decimals
// (at least one, at most 17) that read back to the same double: 2 -> "2.0",
// 10 -> "10.0", 0.5 -> "0.5", 0.25 -> "0.25". Used for "bad_<t>", "totbad_<t>",
// "n_bad_<t>" and in the error-map legend.
std::string threshold_key(double threshold);

// Middlebury bad-pixel figures for one threshold T.
struct BadPixelMetrics {
  double threshold = 0.0;  // T, pixels.
  // 100 * |{p in E: est valid, err > T}| / |{p in E: est valid}|
  // ("bad over valid estimates"). NaN when n_valid == 0.
  double bad = 0.0;
  // 100 * (|{p in E: est valid, err > T}| + |{p in E: est invalid}|) / |E|.
  double totbad = 0.0;
  // |{p in E: est valid, err > T}|, the numerator of `bad`.
  std::int64_t n_bad = 0;
};

// Scores of one frame. JSON keys (to_json / from_json) in brackets.
struct FrameMetrics {
  std::int64_t n_evaluated = 0;  // |E|                              ["n_evaluated"]
  std::int64_t n_valid = 0;      // |{p in E: est valid}|             ["n_valid"]

  // One entry per MetricsOptions::bad_thresholds, in the same order.
  // ["bad_<t>", "totbad_<t>", "n_bad_<t>"] with <t> = threshold_key(T).
  std::vector<BadPixelMetrics> bad;

  double invalid = 0.0;  // 100 * |{p in E: est invalid}| / |E|           ["invalid"]
  double avgerr = 0.0;   // mean err over valid estimates in E, px; NaN if none ["avgerr"]
  double rms = 0.0;      // sqrt(mean err^2) over the same pixels; NaN if none   ["rms"]
  // Error quantiles over the valid estimates in E, nearest-rank definition: with
  // the n errors sorted ascending e_1 <= ... <= e_n, A_q = e_k where
  // k = max(1, ceil(q/100 * n)). NaN if n == 0.          ["A50", "A90", "A95", "A99"]
  double a50 = 0.0;
  double a90 = 0.0;
  double a95 = 0.0;
  double a99 = 0.0;

  // KITTI 2015. A pixel is a D1 outlier when err > kitti_abs AND
  // err > kitti_rel * |gt| (the devkit's err/|gt| > 5%, written so that gt = 0
  // needs no division).
  // 100 * outliers / n_valid over valid estimates in E; NaN if none ["d1_est"]
  double d1_est = 0.0;
  // 100 * outliers / n_evaluated after filling the estimate with
  // kitti_interpolate_background() (whole image, as the devkit does). A pixel the
  // interpolation cannot fill keeps the devkit's invalid value, disparity -1.
  //                                                                      ["d1_all"]
  double d1_all = 0.0;
  double epe_est = 0.0;  // mean err over valid estimates in E; NaN if none ["epe_est"]
  double epe_all = 0.0;  // mean err over E after interpolation (as d1_all) ["epe_all"]
  double density = 0.0;  // 100 * n_valid / n_evaluated                    ["density"]
  std::int64_t n_d1_est = 0;  // D1 outliers among valid estimates in E  ["n_d1_est"]
  std::int64_t n_d1_all = 0;  // D1 outliers in E after interpolation    ["n_d1_all"]
};

// Checks the common input contract and throws noctua::Error (kUsage, stage
// `stage`) naming the offending image: est and gt non-empty CV_32FC1 of equal
// size; mask empty or CV_8UC1 of that size. Size messages give both sizes as WxH.
void check_disparity_inputs(const std::string& stage, const cv::Mat& est, const cv::Mat& gt,
                            const cv::Mat& mask);

// Scores `est` against `gt` on E (see top of file). Throws noctua::Error (kUsage)
// on bad input (check_disparity_inputs), on invalid options, and when E is empty.
// Note: avgerr and epe_est are the same quantity under the two benchmarks' names.
FrameMetrics compute_metrics(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask,
                             const MetricsOptions& options);

// Flat JSON object with the keys listed above; NaN is written as null.
void to_json(nlohmann::json& j, const FrameMetrics& m);
// Inverse of to_json. Thresholds are recovered from the "bad_<t>" keys and sorted
// ascending. null reads as NaN. Throws noctua::Error (kRuntime) naming the key
// when a key is missing or has the wrong type.
void from_json(const nlohmann::json& j, FrameMetrics& m);

// Pixel-weighted totals of the counting metrics over several frames: each rate
// is recomputed from the summed counts instead of averaging per-frame rates.
struct WeightedMetrics {
  // bad = 100 * sum n_bad / sum n_valid; totbad = 100 * sum(n_bad + n_invalid) /
  // sum n_evaluated; n_bad = sum n_bad.
  std::vector<BadPixelMetrics> bad;
  double invalid = 0.0;  // 100 * sum(n_evaluated - n_valid) / sum n_evaluated
  double d1_est = 0.0;   // 100 * sum n_d1_est / sum n_valid (NaN if that is 0)
  double d1_all = 0.0;   // 100 * sum n_d1_all / sum n_evaluated
  double density = 0.0;  // 100 * sum n_valid / sum n_evaluated
};

struct AggregateMetrics {
  std::int64_t n_frames = 0;
  // Unweighted mean over frames of every rate and error field (this is how the
  // published reference numbers are averaged). A NaN in any frame makes that
  // mean NaN. The count fields (n_evaluated, n_valid, n_bad, n_d1_est,
  // n_d1_all) hold sums over frames, not means.
  FrameMetrics mean;
  WeightedMetrics weighted;
};

// Aggregates frames scored with the same thresholds. Throws noctua::Error (kUsage)
// when `frames` is empty or the frames' thresholds differ.
AggregateMetrics aggregate(const std::vector<FrameMetrics>& frames);

// Flat JSON object: "n_frames", every FrameMetrics key of `mean` (means; counts
// are sums), and "weighted_bad_<t>", "weighted_totbad_<t>", "weighted_invalid",
// "weighted_d1_est", "weighted_d1_all", "weighted_density". NaN -> null.
void to_json(nlohmann::json& j, const AggregateMetrics& a);

// Direction of a metric key as written by to_json: false for "density",
// "weighted_density" and "n_valid" (more is better), true for every other key.
bool lower_is_better(const std::string& metric);

// True for the keys that are counts rather than scores ("n_frames",
// "n_evaluated", "n_valid", "n_bad_<t>", "n_d1_est", "n_d1_all").
bool is_count_metric(const std::string& metric);

}  // namespace noctua::eval
