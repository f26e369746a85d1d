#include "detect/avoidance_windows.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "detect/disparity_validity.hpp"

namespace noctua::detect {

namespace {

bool reaches(double value, double rate) { return value >= rate - kRateTolerance; }

// Candidate order: nearer the centre first, then left.
bool better_tie(int a, int b, int centre) {
  const int da = std::abs(a - centre), db = std::abs(b - centre);
  return da != db ? da < db : a < b;
}

// The index in `candidates` with the smallest key; ties by better_tie; -1 if none.
template <class Key>
int argmin(const std::vector<int>& candidates, int centre, Key key) {
  int best = -1;
  for (int i : candidates) {
    if (best < 0 || key(i) < key(best) || (key(i) == key(best) && better_tie(i, best, centre))) best = i;
  }
  return best;
}

}  // namespace

std::vector<std::string> AvoidanceOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  if (method != "mean" && method != "threshold" && method != "multi_threshold")
    v.push_back(p + "method = " + method + ": must be one of mean|threshold|multi_threshold");
  if (windows != 3 && windows != 5) v.push_back(violation(p + "windows", windows, "must be 3 or 5"));
  if (!(centre_ratio >= 0.25 && centre_ratio <= 8))
    v.push_back(violation(p + "centre_ratio", centre_ratio, "must be in [0.25, 8]"));
  if (!(band_top >= 0 && band_bottom <= 1 && band_top < band_bottom))
    v.push_back(violation(p + "band_bottom", band_bottom, "must be greater than band_top and at most 1"));
  if (!(std::isfinite(threshold_px) && threshold_px >= 0))
    v.push_back(violation(p + "threshold_px", threshold_px, "must be finite and >= 0"));
  if (!(rate > 0 && rate <= 1)) v.push_back(violation(p + "rate", rate, "must be in (0, 1]"));
  if (!(missing_weight >= 0 && missing_weight <= 1))
    v.push_back(violation(p + "missing_weight", missing_weight, "must be in [0, 1]"));
  if (!(min_valid_fraction > 0 && min_valid_fraction <= 1))
    v.push_back(violation(p + "min_valid_fraction", min_valid_fraction, "must be in (0, 1]"));
  return v;
}

const char* decision_name(Decision d) {
  switch (d) {
    case Decision::forward: return "forward";
    case Decision::left: return "left";
    case Decision::right: return "right";
    case Decision::turn_around: return "turn_around";
  }
  return "?";
}

std::vector<cv::Rect> window_layout(cv::Size size, const AvoidanceOptions& o, const std::string& source) {
  throw_violations("avoid", o.violations());
  const int y0 = int(std::lround(o.band_top * size.height)), y1 = int(std::lround(o.band_bottom * size.height));
  if (y1 - y0 < 1)
    throw_usage("avoid", source, "avoid.band_bottom", std::to_string(o.band_bottom),
                "the row band is empty on a " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                    " disparity");
  const int n = o.windows, centre = n / 2;
  const double total = (n - 1) + o.centre_ratio;
  std::vector<cv::Rect> out;
  double cum = 0;
  int x0 = 0;
  for (int k = 0; k < n; ++k) {
    cum += k == centre ? o.centre_ratio : 1.0;
    const int x1 = k == n - 1 ? size.width : int(std::lround(size.width * cum / total));
    if (x1 - x0 < 1)
      throw_usage("avoid", source, k == centre ? "avoid.centre_ratio" : "avoid.windows",
                  k == centre ? std::to_string(o.centre_ratio) : std::to_string(n),
                  "window " + std::to_string(k) + " would be less than 1 px wide on a " + std::to_string(size.width) +
                      " px wide disparity");
    out.emplace_back(x0, y0, x1 - x0, y1 - y0);
    x0 = x1;
  }
  return out;
}

AvoidanceResult decide_avoidance(const cv::Mat& disp, const stereo::StereoGeometry& g, const AvoidanceOptions& o,
                                 const std::string& source) {
  if (disp.type() != CV_32FC1) throw_usage("avoid", source, "disparity", "", "must be a one-channel float image");
  AvoidanceResult r;
  const std::vector<cv::Rect> rects = window_layout(disp.size(), o, source);
  const bool multi = o.method == "multi_threshold";
  for (const cv::Rect& rect : rects) {
    WindowStats w;
    w.rect = rect;
    w.centre_u = rect.x + (rect.width - 1) / 2.0;
    double sum = 0;
    for (int y = rect.y; y < rect.y + rect.height; ++y) {
      const float* row = disp.ptr<float>(y);
      for (int x = rect.x; x < rect.x + rect.width; ++x) {
        const float d = row[x];
        if (!valid_disparity(d, disp.cols)) continue;
        ++w.valid;
        sum += d;
        if (d > o.threshold_px) ++w.near;
      }
    }
    w.pixels = size_t(rect.area());
    w.missing = w.pixels - w.valid;
    if (w.valid) w.mean = sum / double(w.valid);
    w.near_rate = double(w.near) / double(w.pixels);
    w.blocked_score = (double(w.near) + o.missing_weight * double(w.missing)) / double(w.pixels);
    // valid > 0 as well: the tolerance must not let an empty window through.
    w.blind = !(w.valid > 0 && reaches(double(w.valid) / double(w.pixels), o.min_valid_fraction));
    w.blocked = w.blind || reaches(multi ? w.blocked_score : w.near_rate, o.rate);
    r.windows.push_back(w);
  }
  const int n = int(r.windows.size()), centre = n / 2;
  auto mean_of = [&](int i) { return *r.windows[size_t(i)].mean; };
  std::vector<int> sighted;  // the only windows that may be chosen
  for (int i = 0; i < n; ++i)
    if (!r.windows[size_t(i)].blind) sighted.push_back(i);
  int chosen = -1;
  if (o.method == "mean") {
    chosen = argmin(sighted, centre, mean_of);
  } else if (o.method == "threshold") {
    if (!r.windows[size_t(centre)].blocked) {
      chosen = centre;
    } else {
      // Pooled mean of each side's sighted windows: a side is as far as their pixels say.
      auto side_mean = [&](int from, int to) -> std::optional<double> {
        double s = 0;
        size_t v = 0;
        for (int i = from; i < to; ++i)
          if (const auto& w = r.windows[size_t(i)]; !w.blind) s += *w.mean * double(w.valid), v += w.valid;
        return v ? std::optional<double>(s / double(v)) : std::nullopt;
      };
      const auto lm = side_mean(0, centre), rm = side_mean(centre + 1, n);
      std::vector<int> side;
      const bool go_left = lm && (!rm || *lm <= *rm);
      for (int i : sighted)
        if (go_left ? i < centre : i > centre) side.push_back(i);
      chosen = argmin(side, centre, mean_of);
    }
  } else {
    if (!r.windows[size_t(centre)].blocked) {
      chosen = centre;
    } else {
      std::vector<int> free;
      for (int i = 0; i < n; ++i)
        if (!r.windows[size_t(i)].blocked) free.push_back(i);
      chosen = argmin(free, centre, [&](int i) { return r.windows[size_t(i)].blocked_score; });
    }
  }
  r.window = chosen;
  if (chosen < 0) return r;  // turn_around
  r.decision = chosen < centre ? Decision::left : chosen > centre ? Decision::right : Decision::forward;
  r.steer_angle_rad = std::atan((r.windows[size_t(chosen)].centre_u - g.cx) / g.fx);
  return r;
}

void draw_avoidance(cv::Mat& rgb, const AvoidanceResult& r) {
  const cv::Scalar red(230, 40, 40), green(40, 210, 60), white(255, 255, 255), black(0, 0, 0);
  for (size_t i = 0; i < r.windows.size(); ++i) {
    const auto& w = r.windows[i];
    const bool chosen = int(i) == r.window;
    cv::rectangle(rgb, w.rect, w.blocked ? red : green, chosen ? 3 : 1);
  }
  if (r.windows.empty()) return;
  const cv::Rect band = r.windows.front().rect;
  const int cx = rgb.cols / 2, base_y = band.y + band.height - 8, len = std::max(20, band.height / 3);
  if (r.decision == Decision::turn_around) {
    cv::circle(rgb, {cx, base_y - len / 2}, len / 2, red, 3, cv::LINE_AA);
  } else {
    // From the image's bottom centre towards the chosen window.
    const cv::Point tip{int(std::lround(r.windows[size_t(r.window)].centre_u)), base_y - len};
    cv::arrowedLine(rgb, {cx, base_y}, tip, white, 5, cv::LINE_AA, 0, 0.3);
    cv::arrowedLine(rgb, {cx, base_y}, tip, black, 2, cv::LINE_AA, 0, 0.3);
  }
  std::string text = decision_name(r.decision);
  if (r.steer_angle_rad) {
    std::ostringstream s;
    s.precision(1);
    s << std::fixed << " " << *r.steer_angle_rad * 180 / CV_PI << " deg";
    text += s.str();
  }
  // Text sized to the image: readable at 640 px, still inside a 160 px one.
  const double scale = std::clamp(rgb.cols / 1000.0, 0.3, 1.0);
  const cv::Point at{band.x + 4, band.y + 4 + int(22 * scale)};
  cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, black, 3, cv::LINE_AA);
  cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, white, 1, cv::LINE_AA);
}

}  // namespace noctua::detect
