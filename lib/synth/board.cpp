#include "synth/board.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "calib/charuco.hpp"

namespace noctua::synth {

namespace {

// Exact-ish coverage of a dark disc in a texel: 4x4 sub-samples per texel.
void draw_dots(cv::Mat& img, const BoardSpec& b, double texel) {
  const double r = b.circle_diameter_m / 2;
  const Vec2 o = pattern_origin(b);
  for (const auto& p : b.target.object_points()) {
    const double cu = o.x() + p.x, cv_ = o.y() + p.y;
    int x0 = std::max(0, static_cast<int>(std::floor((cu - r) / texel)) - 1);
    int x1 = std::min(img.cols - 1, static_cast<int>(std::ceil((cu + r) / texel)) + 1);
    int y0 = std::max(0, static_cast<int>(std::floor((cv_ - r) / texel)) - 1);
    int y1 = std::min(img.rows - 1, static_cast<int>(std::ceil((cv_ + r) / texel)) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        int inside = 0;
        for (int k = 0; k < 16; ++k) {
          double u = (x + (k % 4 + 0.5) / 4) * texel - cu, v = (y + (k / 4 + 0.5) / 4) * texel - cv_;
          inside += u * u + v * v <= r * r;
        }
        img.at<float>(y, x) = std::min(img.at<float>(y, x), 1.0f - inside / 16.0f);
      }
  }
}

}  // namespace

double BoardSpec::width_m() const {
  const double s = target.square_m;
  if (target.type == "charuco") return (target.cols + 2) * s;
  if (target.type == "chessboard") return (target.cols + 1) * s + 2 * margin_m;
  if (target.type == "circles") return target.cols * s + 2 * margin_m;
  return (target.cols + 0.5) * s + 2 * margin_m;  // acircles: odd rows shifted by s / 2
}

double BoardSpec::height_m() const {
  const double s = target.square_m;
  if (target.type == "charuco") return (target.rows + 2) * s;
  if (target.type == "chessboard") return (target.rows + 1) * s + 2 * margin_m;
  if (target.type == "circles") return target.rows * s + 2 * margin_m;
  return ((target.rows - 1) / 2.0 + 1) * s + 2 * margin_m;  // acircles: rows s / 2 apart
}

Vec2 pattern_origin(const BoardSpec& b) {
  const double s = b.target.square_m;
  // charuco: TargetSpec's corners start one square in from the pattern's corner,
  // and the drawn board has a one-square margin, so its origin is the face's corner.
  if (b.target.type == "charuco") return {s, s};
  if (b.target.type == "chessboard") return {b.margin_m + s, b.margin_m + s};
  return {b.margin_m + s / 2, b.margin_m + s / 2};
}

BoardTexture::BoardTexture(const BoardSpec& b) {
  const int P = kTexelsPerSquare;
  texel_m_ = b.target.square_m / P;
  // Padded to a multiple of 2^levels so that every level's texels tile the level-0 ones exactly.
  const int levels = 7;
  auto padded = [&](double m) { return ((static_cast<int>(std::lround(m / texel_m_)) + 63) / 64) * 64; };
  cv::Mat img(padded(b.height_m()), padded(b.width_m()), CV_32F, cv::Scalar(1.0));
  if (b.target.type == "charuco") {
    cv::Mat drawn = calib::draw_charuco_board(b.target, P), f;
    drawn.convertTo(f, CV_32F, 1.0 / 255);
    f.copyTo(img(cv::Rect(0, 0, f.cols, f.rows)));
  } else if (b.target.type == "chessboard") {
    const int m = static_cast<int>(std::lround(b.margin_m / texel_m_));
    for (int r = 0; r <= b.target.rows; ++r)
      for (int c = 0; c <= b.target.cols; ++c)
        if ((r + c) % 2 == 0) img(cv::Rect(m + c * P, m + r * P, P, P)).setTo(0.0);
  } else {
    draw_dots(img, b, texel_m_);
  }
  levels_.push_back(img);
  for (int l = 1; l < levels; ++l) {
    cv::Mat half;
    cv::resize(levels_.back(), half, levels_.back().size() / 2, 0, 0, cv::INTER_AREA);
    levels_.push_back(half);
  }
}

double BoardTexture::bilinear(int level, double u, double v) const {
  const cv::Mat& m = levels_[static_cast<size_t>(level)];
  const double t = texel_m_ * (1 << level);
  double x = std::clamp(u / t - 0.5, 0.0, m.cols - 1.0), y = std::clamp(v / t - 0.5, 0.0, m.rows - 1.0);
  int x0 = std::min(static_cast<int>(x), m.cols - 2), y0 = std::min(static_cast<int>(y), m.rows - 2);
  double fx = x - x0, fy = y - y0;
  const float* a = m.ptr<float>(y0);
  const float* b = m.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * a[x0] + fx * a[x0 + 1]) + fy * ((1 - fx) * b[x0] + fx * b[x0 + 1]);
}

double BoardTexture::value(double u, double v, double footprint_m) const {
  double l = std::log2(std::max(footprint_m / texel_m_, 1.0));
  l = std::min(l, static_cast<double>(levels_.size() - 1));
  int l0 = static_cast<int>(l);
  if (l0 >= static_cast<int>(levels_.size()) - 1) return bilinear(l0, u, v);
  double f = l - l0;
  return (1 - f) * bilinear(l0, u, v) + f * bilinear(l0 + 1, u, v);
}

double board_temperature_c(const BoardSpec& b, const Vec2& uv) {
  Vec2 c = Vec2(b.width_m() / 2, b.height_m() / 2) + b.hot_offset_m;
  double r2 = (uv - c).squaredNorm();
  return b.edge_c + (b.centre_c - b.edge_c) * std::exp(-r2 / (2 * b.radius_m * b.radius_m));
}

BoardTextures board_textures(const Scene& scene) {
  BoardTextures out;
  for (const auto& o : scene.objects) out.push_back(o.board ? std::make_shared<const BoardTexture>(*o.board) : nullptr);
  return out;
}

}  // namespace noctua::synth
