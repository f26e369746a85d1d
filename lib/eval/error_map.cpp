#include "eval/error_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "eval/disparity_metrics.hpp"

namespace noctua::eval {

namespace {

const char* const kErrorMapStage = "error_map";
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.4;
constexpr int kThickness = 1;
constexpr int kLineHeight = 18;
constexpr int kMargin = 4;
constexpr int kSwatch = 10;
constexpr int kSwatchGap = 4;
constexpr int kEntryGap = 12;

struct LegendEntry {
  cv::Vec3b colour;
  std::string text;
  cv::Point origin;  // top-left of the swatch, filled by layout()
};

std::vector<LegendEntry> legend_entries(double t) {
  const std::string ts = threshold_key(t);
  return {{cv::Vec3b(0, 255, 0), "|err| <= " + ts + " px", {}},
          {kErrorMapBad, "bad > " + ts + " px", {}},
          {kErrorMapInvalid, "no estimate", {}},
          {kErrorMapNotEvaluated, "not evaluated", {}}};
}

// Flow layout shared by the height query and the renderer, so the two always
// agree. Returns the number of lines.
int layout(std::vector<LegendEntry>& entries, int width) {
  int x = kMargin;
  int line = 0;
  for (LegendEntry& e : entries) {
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(e.text, kFont, kFontScale, kThickness, &baseline);
    const int w = kSwatch + kSwatchGap + ts.width;
    if (x > kMargin && x + w > width - kMargin) {
      ++line;
      x = kMargin;
    }
    e.origin = cv::Point(x, kMargin + line * kLineHeight);
    x += w + kEntryGap;
  }
  return line + 1;
}

void check_threshold(double t) {
  if (!std::isfinite(t) || t <= 0.0) {
    throw_usage(kErrorMapStage, "", "bad_threshold", std::to_string(t), "must be finite and > 0");
  }
}

}  // namespace

int error_map_legend_height(int width, double bad_threshold) {
  check_threshold(bad_threshold);
  std::vector<LegendEntry> entries = legend_entries(bad_threshold);
  return layout(entries, width) * kLineHeight + kMargin;
}

cv::Mat render_error_map(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask,
                         double bad_threshold) {
  check_disparity_inputs(kErrorMapStage, est, gt, mask);
  check_threshold(bad_threshold);
  std::vector<LegendEntry> entries = legend_entries(bad_threshold);
  const int legend_h = layout(entries, est.cols) * kLineHeight + kMargin;

  cv::Mat out(est.rows + legend_h, est.cols, CV_8UC3, cv::Scalar::all(0));
  for (int y = 0; y < est.rows; ++y) {
    const float* e_row = est.ptr<float>(y);
    const float* g_row = gt.ptr<float>(y);
    const unsigned char* m_row = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    cv::Vec3b* o_row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < est.cols; ++x) {
      const double g = g_row[x];
      if (!std::isfinite(g) || (m_row && m_row[x] == 0)) continue;  // stays black
      const double e = e_row[x];
      if (!std::isfinite(e)) {
        o_row[x] = kErrorMapInvalid;
        continue;
      }
      const double err = std::fabs(e - g);
      if (err > bad_threshold) {
        o_row[x] = kErrorMapBad;
      } else {
        const double v = std::round(255.0 - 155.0 * err / bad_threshold);
        o_row[x] = cv::Vec3b(0, static_cast<unsigned char>(v), 0);
      }
    }
  }

  cv::Mat legend = out.rowRange(est.rows, out.rows);
  legend.setTo(cv::Scalar(kErrorMapLegendBackground[0], kErrorMapLegendBackground[1],
                          kErrorMapLegendBackground[2]));
  const cv::Scalar white(255, 255, 255);
  for (const LegendEntry& e : entries) {
    const cv::Rect swatch(e.origin.x, e.origin.y + (kLineHeight - kSwatch) / 2 - 1, kSwatch,
                          kSwatch);
    cv::rectangle(legend, swatch, cv::Scalar(e.colour[0], e.colour[1], e.colour[2]),
                  cv::FILLED);
    // A grey outline keeps the black "not evaluated" swatch visible.
    cv::rectangle(legend, swatch, cv::Scalar(160, 160, 160), 1);
    const cv::Point text_origin(e.origin.x + kSwatch + kSwatchGap,
                                e.origin.y + kLineHeight - 6);
    cv::putText(legend, e.text, text_origin, kFont, kFontScale, white, kThickness, cv::LINE_AA);
  }
  return out;
}

}  // namespace noctua::eval
