#pragma once
// The printed face of a calibration board (scene.hpp, BoardSpec) as a texture:
// the pattern is drawn once per scene at kTexelsPerSquare texels per square
// (chessboard squares and ChArUco cells fall exactly on texel borders; circle
// texels hold their exact coverage), then box-filtered into a 2x2 mip chain.
// value() looks it up trilinearly at the level whose texel matches the sample's
// footprint, so a corner seen through one ray per pixel is already area-averaged
// and symmetric (an unbiased edge) instead of aliased.
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "synth/scene.hpp"

namespace noctua::synth {

inline constexpr int kTexelsPerSquare = 64;

class BoardTexture {
 public:
  explicit BoardTexture(const BoardSpec& spec);
  // Pattern value in [0, 1] (1 = light) at face coordinates u (right) and v (down),
  // metres from the board's top-left corner, averaged over `footprint_m`.
  double value(double u, double v, double footprint_m) const;
  // The texture itself (level 0, CV_32F), for tests and previews.
  const cv::Mat& image() const { return levels_.front(); }
  double texel_m() const { return texel_m_; }

 private:
  double bilinear(int level, double u, double v) const;
  std::vector<cv::Mat> levels_;
  double texel_m_ = 0;
};

// One texture per scene object (null for objects that are not boards).
using BoardTextures = std::vector<std::shared_ptr<const BoardTexture>>;
BoardTextures board_textures(const Scene& scene);

// Where the pattern's features (calib::TargetSpec::object_points order) lie on the
// face, in the same u, v metres: the board frame the synth uses.
Vec2 pattern_origin(const BoardSpec& spec);

// A board property at a point of the face: dark + (light - dark) * value().
inline double board_mix(const BoardTexture& t, const Vec2& uv, double footprint_m, double dark, double light) {
  return dark + (light - dark) * t.value(uv.x(), uv.y(), footprint_m);
}
// Temperature (degrees C) of a heated board at face point uv: a Gaussian hot spot.
double board_temperature_c(const BoardSpec& b, const Vec2& uv);

}  // namespace noctua::synth
