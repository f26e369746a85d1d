#pragma once
// Pre-filters of the night-time LWIR pipeline, each its own step, selected one by
// one and applied in a fixed order when enabled:
//
//   stretch  -> bandpass -> dob -> gamma
//
//   stretch   per-frame percentile contrast stretch (for 14/16-bit input)
//   bandpass  subtract the local mean over a large box: removes the left/right
//             intensity offset of uncooled microbolometers
//   dob       Laplacian-of-Gaussian enhancement by a difference of boxes
//             (small box mean minus large box mean, times a gain)
//   gamma     gamma correction
//
// Type convention: every step, and so the chain, maps CV_8UC1 -> CV_8UC1 and
// CV_16UC1 -> CV_16UC1 (the SAD and census matchers accept both). The depth's full
// range is [0, M], M = 255 or 65535, and its mid-level is m = 128 or 32768.
//   stretch, gamma      unsigned results on [0, M].
//   bandpass, dob       signed results r stored as m + r, rounded half up and
//                       saturated to [0, M] (8-bit: r in [-128, 127]; 16-bit:
//                       r in [-32768, 32767]). A flat region comes out as m.
// Steps after bandpass / dob see the offset values: gamma acts on the stored code
// values over [0, M] (it is monotonic, so order and ranks are kept); a dob after a
// bandpass is unaffected by the offset, as a difference of means cancels it.
//
// Borders: box means replicate the edge pixels (BORDER_REPLICATE), so any image of
// at least 1x1 is valid and a constant offset cancels exactly everywhere, borders
// included. Box sums are exact integers (no float rounding), so results are
// byte-identical across runs, machines and thread counts.
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"

namespace noctua::stereo {

inline constexpr const char* kPrefilterPrefix = "prefilter.";

// Keys are "prefilter.<step>.<field>"; in JSON {"prefilter": {"bandpass": {...}}}.
// Every step is off by default, so the default chain is the identity.
struct PrefilterOptions {
  bool stretch_enable = false;
  double stretch_low = 1.0;     // %, percentile mapped to 0
  double stretch_high = 99.0;   // %, percentile mapped to M
  bool bandpass_enable = false;
  int bandpass_box = 31;        // px, side of the square box whose mean is subtracted (odd)
  bool dob_enable = false;
  int dob_small = 3;            // px, side of the small box (odd, < dob_large)
  int dob_large = 15;           // px, side of the large box (odd)
  double dob_gain = 1.0;        // response = gain * (small mean - large mean)
  bool gamma_enable = false;
  double gamma_value = 0.5;     // out = M * (in / M)^gamma; < 1 brightens dark scenes

  template <class V>
  void visit(V& v) {
    v("stretch.enable", stretch_enable, Meta("Per-frame percentile contrast stretch (first step)"));
    v("stretch.low", stretch_low, Meta("Percentile mapped to 0").in("%").range(0, 100));
    v("stretch.high", stretch_high, Meta("Percentile mapped to the type maximum (255 or 65535)").in("%").range(0, 100));
    v("bandpass.enable", bandpass_enable,
      Meta("Subtract the local box mean (removes left/right intensity offsets; second step)"));
    v("bandpass.box", bandpass_box, Meta("Band-pass box side (odd)").in("px").range(3, 255));
    v("dob.enable", dob_enable, Meta("Laplacian-of-Gaussian enhancement by a difference of boxes (third step)"));
    v("dob.small", dob_small, Meta("Difference-of-boxes small box side (odd, < dob.large)").in("px").range(1, 253));
    v("dob.large", dob_large, Meta("Difference-of-boxes large box side (odd)").in("px").range(3, 255));
    v("dob.gain", dob_gain, Meta("Difference-of-boxes gain").range(0.001, 1000));
    v("gamma.enable", gamma_enable, Meta("Gamma correction (last step)"));
    v("gamma.value", gamma_value, Meta("Gamma: out = max * (in / max)^gamma").range(0.01, 100));
  }
  // Every violation, each naming its key with `prefix` ("prefilter."): even box
  // sides, dob.small >= dob.large, gamma.value <= 0, dob.gain <= 0, percentiles
  // outside [0, 100] or stretch.low >= stretch.high. Fields of disabled steps are
  // checked too: a bad value in a config is an error whether or not it is used.
  std::vector<std::string> violations(const std::string& prefix = kPrefilterPrefix) const;
};

// A selectable step. The registry lists them in application order.
struct PrefilterStep {
  std::string name;         // "stretch", "bandpass", "dob", "gamma" (key group under prefilter.)
  std::string description;  // one line for --help / --list
  std::function<bool(const PrefilterOptions&)> enabled;
  std::function<cv::Mat(const cv::Mat&, const PrefilterOptions&)> apply;
};
const std::vector<PrefilterStep>& prefilter_steps();

// Names of the enabled steps in application order, for the sidecar.
std::vector<std::string> enabled_steps(const PrefilterOptions& options);

// The enabled steps applied in order to a CV_8UC1 / CV_16UC1 image; same type out.
// Throws a usage Error listing every violation ("prefilter: prefilter.dob.small =
// ...") or naming a wrong input type. With no step enabled, returns `gray` itself.
cv::Mat apply_prefilters(const cv::Mat& gray, const PrefilterOptions& options);

// The steps on their own. Each takes CV_8UC1 or CV_16UC1 (usage Error otherwise, or
// for invalid parameters) and returns a new image of the same type.

// Per frame: the low_pct percentile -> 0, the high_pct percentile -> M, linear in
// between, rounded half up, saturated. The p-th percentile is the value at rank
// floor(p / 100 * (N - 1)) of the N sorted pixels (as input.percentile_* does).
// If both percentiles are the same value v (a nearly flat frame), pixels below v
// become 0, above v become M, and v itself becomes m.
cv::Mat percentile_stretch(const cv::Mat& gray, double low_pct, double high_pct);
// m + (pixel - mean over a box x box window), rounded half up, saturated.
cv::Mat band_pass(const cv::Mat& gray, int box);
// m + gain * (mean over small x small - mean over large x large), rounded half up,
// saturated. A constant image gives exactly m.
cv::Mat dob_log(const cv::Mat& gray, int small_box, int large_box, double gain);
// M * (pixel / M)^gamma, rounded half up: 0 -> 0, M -> M, non-decreasing.
cv::Mat gamma_correct(const cv::Mat& gray, double gamma);

}  // namespace noctua::stereo
