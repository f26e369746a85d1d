#include "synth/sensor_visible.hpp"

#include <algorithm>
#include <cmath>

#include "synth/noise.hpp"
#include "synth/texture.hpp"

namespace noctua::synth {

double VisibleShader::shade(const Hit* hit, const Vec3& dir, double footprint_m) const {
  if (!hit) return scene_.sky.visible;
  const Material& m = scene_.materials[hit->material];
  double rho = hit->board ? board_mix(*hit->board, hit->board_uv, footprint_m, hit->board_spec->dark_albedo,
                                      hit->board_spec->light_albedo)
                         : textured_reflectance(m.albedo, m, *hit, footprint_m);
  double e = scene_.light.ambient + scene_.light.sun * std::max(0.0, hit->normal.dot(scene_.light.direction));
  return rho * e;
}

cv::Mat visible_sensor(const cv::Mat& radiance, const Sensor& s, bool noise, uint64_t seed) {
  cv::Mat out(radiance.size(), CV_8U);
  for (int y = 0; y < radiance.rows; ++y)
    for (int x = 0; x < radiance.cols; ++x) {
      double e = std::clamp(s.gain * radiance.at<float>(y, x), 0.0, 1.0) * s.full_well_e;
      if (noise) {
        uint64_t h = hash4(seed, static_cast<uint64_t>(y), static_cast<uint64_t>(x), 0);
        e += std::sqrt(e) * gaussian_from_hash(mix64(h)) + s.read_noise_e * gaussian_from_hash(mix64(h + 1));
      }
      double v = std::pow(std::clamp(e / s.full_well_e, 0.0, 1.0), 1.0 / s.gamma);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255.0 * v));
    }
  return out;
}

}  // namespace noctua::synth
