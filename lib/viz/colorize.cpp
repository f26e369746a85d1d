#include "viz/colorize.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace noctua::viz {

int legend_height(int width) { return std::max(36, width / 12); }

cv::Mat colorize_with_legend(const cv::Mat& field, double vmin, double vmax, const std::string& unit) {
  CV_Assert(field.type() == CV_32FC1 && vmax > vmin);
  const int w = field.cols, lh = legend_height(w);
  cv::Mat idx(field.size(), CV_8U), valid(field.size(), CV_8U);
  for (int y = 0; y < field.rows; ++y) {
    const float* f = field.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      bool ok = std::isfinite(f[x]);
      valid.at<uint8_t>(y, x) = ok ? 255 : 0;
      double t = ok ? (f[x] - vmin) / (vmax - vmin) : 0.0;
      idx.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255));
    }
  }
  cv::Mat colored;
  cv::applyColorMap(idx, colored, cv::COLORMAP_TURBO);  // BGR
  colored.setTo(cv::Scalar::all(0), ~valid);

  cv::Mat out(field.rows + lh, w, CV_8UC3, cv::Scalar::all(255));
  colored.copyTo(out(cv::Rect(0, 0, w, field.rows)));
  // Colour bar over the full width, then five ticks with values.
  const int margin = 8, bar_h = lh / 3, bar_y = field.rows + 4;
  const int bar_w = std::max(1, w - 2 * margin);
  cv::Mat ramp(1, bar_w, CV_8U);
  for (int x = 0; x < bar_w; ++x) ramp.at<uint8_t>(0, x) = static_cast<uint8_t>(255 * x / std::max(1, bar_w - 1));
  cv::Mat ramp_c;
  cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_TURBO);
  cv::resize(ramp_c, ramp_c, cv::Size(bar_w, bar_h), 0, 0, cv::INTER_NEAREST);
  ramp_c.copyTo(out(cv::Rect(margin, bar_y, bar_w, bar_h)));
  const double scale = std::clamp(lh / 60.0, 0.3, 1.0);
  for (int k = 0; k <= 4; ++k) {
    int x = margin + (bar_w - 1) * k / 4;
    double v = vmin + (vmax - vmin) * k / 4.0;
    char text[32];
    std::snprintf(text, sizeof text, "%.4g%s", v, k == 4 ? (" " + unit).c_str() : "");
    int base = 0;
    cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
    int tx = std::clamp(x - ts.width / 2, 0, std::max(0, w - ts.width));
    cv::line(out, {x, bar_y + bar_h}, {x, bar_y + bar_h + 3}, cv::Scalar::all(0));
    cv::putText(out, text, {tx, bar_y + bar_h + 5 + ts.height}, cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar::all(0), 1, cv::LINE_AA);
  }
  cv::cvtColor(out, out, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace noctua::viz
