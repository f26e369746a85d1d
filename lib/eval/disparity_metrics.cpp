#include "eval/disparity_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>

#include "core/error.hpp"
#include "eval/kitti_interpolation.hpp"

namespace noctua::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kEvalStage = "eval";

std::string size_string(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

std::string number_string(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double ratio_percent(std::int64_t num, std::int64_t den) {
  return den == 0 ? kNaN : 100.0 * static_cast<double>(num) / static_cast<double>(den);
}

// Nearest rank on integer percent: k = ceil(q * n / 100) in integer arithmetic, so
// that e.g. q = 95, n = 20 gives exactly k = 19 with no floating-point rounding.
double nearest_rank(const std::vector<double>& sorted, int q) {
  if (sorted.empty()) return kNaN;
  const std::int64_t n = static_cast<std::int64_t>(sorted.size());
  std::int64_t k = (q * n + 99) / 100;
  k = std::clamp<std::int64_t>(k, 1, n);
  return sorted[static_cast<size_t>(k - 1)];
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

const nlohmann::json& require_key(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) throw_runtime(kEvalStage, "", "metrics JSON is not an object");
  auto it = j.find(key);
  if (it == j.end()) throw_runtime(kEvalStage, "", "metrics JSON has no key '" + key + "'");
  return *it;
}

double read_double(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json& v = require_key(j, key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) throw_runtime(kEvalStage, "", "metrics JSON key '" + key + "' is not a number");
  return v.get<double>();
}

std::int64_t read_count(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json& v = require_key(j, key);
  if (!v.is_number_integer()) {
    throw_runtime(kEvalStage, "", "metrics JSON key '" + key + "' is not an integer count");
  }
  return v.get<std::int64_t>();
}

void write_bad(nlohmann::json& j, const std::vector<BadPixelMetrics>& bad,
               const std::string& prefix, bool with_counts) {
  for (const BadPixelMetrics& b : bad) {
    const std::string t = threshold_key(b.threshold);
    j[prefix + "bad_" + t] = number_or_null(b.bad);
    j[prefix + "totbad_" + t] = number_or_null(b.totbad);
    if (with_counts) j["n_bad_" + t] = b.n_bad;
  }
}

}  // namespace

void MetricsOptions::validate() const {
  std::vector<std::string> violations;
  std::set<std::string> keys;
  for (size_t i = 0; i < bad_thresholds.size(); ++i) {
    const double t = bad_thresholds[i];
    const std::string name =
        "MetricsOptions::bad_thresholds[" + std::to_string(i) + "] = " + number_string(t);
    if (!std::isfinite(t) || t <= 0.0) {
      violations.push_back(name + ": Violated constraint: finite and > 0");
    } else if (!keys.insert(threshold_key(t)).second) {
      violations.push_back(name + ": Violated constraint: thresholds are distinct");
    }
  }
  if (!std::isfinite(kitti_abs) || kitti_abs < 0.0) {
    violations.push_back("MetricsOptions::kitti_abs = " + number_string(kitti_abs) +
                         ": Violated constraint: finite and >= 0");
  }
  if (!std::isfinite(kitti_rel) || kitti_rel < 0.0) {
    violations.push_back("MetricsOptions::kitti_rel = " + number_string(kitti_rel) +
                         ": Violated constraint: finite and >= 0");
  }
  throw_violations(kEvalStage, violations);
}

std::string threshold_key(double threshold) {
  // Fewest decimals (at least one) that read back to the same double, in fixed
  // notation so that 10 is "10.0", not "1e+01".
  char buf[512];
  for (int decimals = 1; decimals <= 17; ++decimals) {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, threshold);
    if (std::strtod(buf, nullptr) == threshold) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", threshold);  // tiny values: no short form
  return buf;
}

void check_disparity_inputs(const std::string& stage, const cv::Mat& est, const cv::Mat& gt,
                            const cv::Mat& mask) {
  if (est.empty()) throw_usage(stage, "", "est", "empty", "estimated disparity is empty");
  if (gt.empty()) throw_usage(stage, "", "gt", "empty", "ground-truth disparity is empty");
  if (est.type() != CV_32FC1) {
    throw_usage(stage, "", "est.type", std::to_string(est.type()),
                "estimated disparity must be CV_32FC1");
  }
  if (gt.type() != CV_32FC1) {
    throw_usage(stage, "", "gt.type", std::to_string(gt.type()),
                "ground-truth disparity must be CV_32FC1");
  }
  if (est.size() != gt.size()) {
    throw_usage(stage, "", "est.size", size_string(est),
                "estimate is " + size_string(est) + " but ground truth is " + size_string(gt));
  }
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1) {
    throw_usage(stage, "", "mask.type", std::to_string(mask.type()), "mask must be CV_8UC1");
  }
  if (mask.size() != gt.size()) {
    throw_usage(stage, "", "mask.size", size_string(mask),
                "mask is " + size_string(mask) + " but ground truth is " + size_string(gt));
  }
}

FrameMetrics compute_metrics(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask,
                             const MetricsOptions& options) {
  check_disparity_inputs(kEvalStage, est, gt, mask);
  options.validate();

  // The devkit interpolates the whole estimate, not only the evaluated pixels, so
  // values outside E can fill holes inside E.
  const cv::Mat filled = kitti_interpolate_background(est);

  const size_t nt = options.bad_thresholds.size();
  std::vector<std::int64_t> n_bad(nt, 0);
  std::vector<double> errors;
  std::int64_t n_eval = 0, n_d1_est = 0, n_d1_all = 0;
  double sum_err = 0.0, sum_sq = 0.0, sum_err_all = 0.0;
  auto is_d1 = [&options](double err, double g) {
    return err > options.kitti_abs && err > options.kitti_rel * std::fabs(g);
  };

  for (int y = 0; y < gt.rows; ++y) {
    const float* g_row = gt.ptr<float>(y);
    const float* e_row = est.ptr<float>(y);
    const float* f_row = filled.ptr<float>(y);
    const unsigned char* m_row = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    for (int x = 0; x < gt.cols; ++x) {
      const double g = g_row[x];
      if (!std::isfinite(g) || (m_row && m_row[x] == 0)) continue;
      ++n_eval;
      const double e = e_row[x];
      if (std::isfinite(e)) {
        const double err = std::fabs(e - g);
        errors.push_back(err);
        sum_err += err;
        sum_sq += err * err;
        for (size_t i = 0; i < nt; ++i) n_bad[i] += err > options.bad_thresholds[i];
        n_d1_est += is_d1(err, g);
      }
      // -1 is what an unfilled pixel holds in the devkit (its invalid value).
      const double f = std::isfinite(f_row[x]) ? f_row[x] : -1.0;
      const double err_all = std::fabs(f - g);
      sum_err_all += err_all;
      n_d1_all += is_d1(err_all, g);
    }
  }
  if (n_eval == 0) {
    throw_usage(kEvalStage, "", "", "",
                "no pixel to evaluate: the ground truth has no finite value" +
                    std::string(mask.empty() ? "" : " inside the mask"));
  }

  FrameMetrics m;
  const std::int64_t n_valid = static_cast<std::int64_t>(errors.size());
  const std::int64_t n_invalid = n_eval - n_valid;
  m.n_evaluated = n_eval;
  m.n_valid = n_valid;
  for (size_t i = 0; i < nt; ++i) {
    BadPixelMetrics b;
    b.threshold = options.bad_thresholds[i];
    b.n_bad = n_bad[i];
    b.bad = ratio_percent(n_bad[i], n_valid);
    b.totbad = ratio_percent(n_bad[i] + n_invalid, n_eval);
    m.bad.push_back(b);
  }
  m.invalid = ratio_percent(n_invalid, n_eval);
  const double nv = static_cast<double>(n_valid);
  m.avgerr = n_valid ? sum_err / nv : kNaN;
  m.rms = n_valid ? std::sqrt(sum_sq / nv) : kNaN;
  std::sort(errors.begin(), errors.end());
  m.a50 = nearest_rank(errors, 50);
  m.a90 = nearest_rank(errors, 90);
  m.a95 = nearest_rank(errors, 95);
  m.a99 = nearest_rank(errors, 99);
  m.n_d1_est = n_d1_est;
  m.n_d1_all = n_d1_all;
  m.d1_est = ratio_percent(n_d1_est, n_valid);
  m.d1_all = ratio_percent(n_d1_all, n_eval);
  m.epe_est = m.avgerr;
  m.epe_all = sum_err_all / static_cast<double>(n_eval);
  m.density = ratio_percent(n_valid, n_eval);
  return m;
}

void to_json(nlohmann::json& j, const FrameMetrics& m) {
  j = nlohmann::json::object();
  j["n_evaluated"] = m.n_evaluated;
  j["n_valid"] = m.n_valid;
  write_bad(j, m.bad, "", true);
  j["invalid"] = number_or_null(m.invalid);
  j["avgerr"] = number_or_null(m.avgerr);
  j["rms"] = number_or_null(m.rms);
  j["A50"] = number_or_null(m.a50);
  j["A90"] = number_or_null(m.a90);
  j["A95"] = number_or_null(m.a95);
  j["A99"] = number_or_null(m.a99);
  j["d1_est"] = number_or_null(m.d1_est);
  j["d1_all"] = number_or_null(m.d1_all);
  j["epe_est"] = number_or_null(m.epe_est);
  j["epe_all"] = number_or_null(m.epe_all);
  j["density"] = number_or_null(m.density);
  j["n_d1_est"] = m.n_d1_est;
  j["n_d1_all"] = m.n_d1_all;
}

void from_json(const nlohmann::json& j, FrameMetrics& m) {
  m = FrameMetrics();
  m.n_evaluated = read_count(j, "n_evaluated");
  m.n_valid = read_count(j, "n_valid");
  // Keep the key text as written, so "bad_2.0" pairs with "totbad_2.0" even if a
  // writer formatted thresholds differently from threshold_key().
  std::vector<std::pair<double, std::string>> thresholds;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key.rfind("bad_", 0) != 0) continue;
    const std::string t = key.substr(4);
    char* end = nullptr;
    const double value = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0') {
      throw_runtime(kEvalStage, "", "metrics JSON key '" + key + "' does not end in a number");
    }
    thresholds.emplace_back(value, t);
  }
  std::sort(thresholds.begin(), thresholds.end());
  for (const auto& [value, t] : thresholds) {
    BadPixelMetrics b;
    b.threshold = value;
    b.bad = read_double(j, "bad_" + t);
    b.totbad = read_double(j, "totbad_" + t);
    b.n_bad = read_count(j, "n_bad_" + t);
    m.bad.push_back(b);
  }
  m.invalid = read_double(j, "invalid");
  m.avgerr = read_double(j, "avgerr");
  m.rms = read_double(j, "rms");
  m.a50 = read_double(j, "A50");
  m.a90 = read_double(j, "A90");
  m.a95 = read_double(j, "A95");
  m.a99 = read_double(j, "A99");
  m.d1_est = read_double(j, "d1_est");
  m.d1_all = read_double(j, "d1_all");
  m.epe_est = read_double(j, "epe_est");
  m.epe_all = read_double(j, "epe_all");
  m.density = read_double(j, "density");
  m.n_d1_est = read_count(j, "n_d1_est");
  m.n_d1_all = read_count(j, "n_d1_all");
}

AggregateMetrics aggregate(const std::vector<FrameMetrics>& frames) {
  if (frames.empty()) throw_usage(kEvalStage, "", "", "", "cannot aggregate zero frames");
  const FrameMetrics& first = frames.front();
  for (size_t f = 1; f < frames.size(); ++f) {
    bool same = frames[f].bad.size() == first.bad.size();
    for (size_t i = 0; same && i < first.bad.size(); ++i) {
      same = frames[f].bad[i].threshold == first.bad[i].threshold;
    }
    if (!same) {
      throw_usage(kEvalStage, "", "frame", std::to_string(f),
                  "bad-pixel thresholds differ from those of frame 0; score every frame "
                  "with the same MetricsOptions");
    }
  }

  AggregateMetrics a;
  a.n_frames = static_cast<std::int64_t>(frames.size());
  FrameMetrics& s = a.mean;  // sums first, divided below
  s.bad = first.bad;
  for (BadPixelMetrics& b : s.bad) {
    b.bad = 0.0;
    b.totbad = 0.0;
    b.n_bad = 0;
  }
  s.invalid = s.avgerr = s.rms = s.a50 = s.a90 = s.a95 = s.a99 = 0.0;
  s.d1_est = s.d1_all = s.epe_est = s.epe_all = s.density = 0.0;
  for (const FrameMetrics& f : frames) {
    s.n_evaluated += f.n_evaluated;
    s.n_valid += f.n_valid;
    s.n_d1_est += f.n_d1_est;
    s.n_d1_all += f.n_d1_all;
    for (size_t i = 0; i < s.bad.size(); ++i) {
      s.bad[i].bad += f.bad[i].bad;
      s.bad[i].totbad += f.bad[i].totbad;
      s.bad[i].n_bad += f.bad[i].n_bad;
    }
    s.invalid += f.invalid;
    s.avgerr += f.avgerr;
    s.rms += f.rms;
    s.a50 += f.a50;
    s.a90 += f.a90;
    s.a95 += f.a95;
    s.a99 += f.a99;
    s.d1_est += f.d1_est;
    s.d1_all += f.d1_all;
    s.epe_est += f.epe_est;
    s.epe_all += f.epe_all;
    s.density += f.density;
  }
  const double n = static_cast<double>(frames.size());
  for (BadPixelMetrics& b : s.bad) {
    b.bad /= n;
    b.totbad /= n;
  }
  for (double* v : {&s.invalid, &s.avgerr, &s.rms, &s.a50, &s.a90, &s.a95, &s.a99, &s.d1_est,
                    &s.d1_all, &s.epe_est, &s.epe_all, &s.density}) {
    *v /= n;
  }

  WeightedMetrics& w = a.weighted;
  const std::int64_t n_invalid = s.n_evaluated - s.n_valid;
  for (const BadPixelMetrics& sb : s.bad) {
    BadPixelMetrics b;
    b.threshold = sb.threshold;
    b.n_bad = sb.n_bad;
    b.bad = ratio_percent(sb.n_bad, s.n_valid);
    b.totbad = ratio_percent(sb.n_bad + n_invalid, s.n_evaluated);
    w.bad.push_back(b);
  }
  w.invalid = ratio_percent(n_invalid, s.n_evaluated);
  w.d1_est = ratio_percent(s.n_d1_est, s.n_valid);
  w.d1_all = ratio_percent(s.n_d1_all, s.n_evaluated);
  w.density = ratio_percent(s.n_valid, s.n_evaluated);
  return a;
}

void to_json(nlohmann::json& j, const AggregateMetrics& a) {
  to_json(j, a.mean);
  j["n_frames"] = a.n_frames;
  write_bad(j, a.weighted.bad, "weighted_", false);
  j["weighted_invalid"] = number_or_null(a.weighted.invalid);
  j["weighted_d1_est"] = number_or_null(a.weighted.d1_est);
  j["weighted_d1_all"] = number_or_null(a.weighted.d1_all);
  j["weighted_density"] = number_or_null(a.weighted.density);
}

bool lower_is_better(const std::string& metric) {
  const std::string prefix = "weighted_";
  const std::string base =
      metric.rfind(prefix, 0) == 0 ? metric.substr(prefix.size()) : metric;
  return !(base == "density" || base == "n_valid");
}

bool is_count_metric(const std::string& metric) { return metric.rfind("n_", 0) == 0; }

}  // namespace noctua::eval
