#include "synth/sensor_nir.hpp"

#include <algorithm>
#include <cmath>

#include "synth/noise.hpp"
#include "synth/texture.hpp"

namespace noctua::synth {

std::vector<Led> leds_in_world(const Rig& rig, const Pose& world_from_rig) {
  std::vector<Led> out;
  for (const auto& l : rig.illuminators) {
    // Exponent m of the cos^m beam with half intensity at half the beam angle.
    double m = std::log(0.5) / std::log(std::cos(l.beam_fov / 2));
    Vec3 axis = world_from_rig.linear() * (rotation_rpy(0, l.pitch, l.yaw) * Vec3::UnitX());
    out.push_back({world_from_rig * l.position, axis.normalized(), l.power_w * (m + 1) / (2 * M_PI), m});
  }
  return out;
}

double NirShader::shade(const Hit* hit, const Vec3& dir, double footprint_m) const {
  if (!hit) return scene_.sky.nir;
  const Material& m = scene_.materials[hit->material];
  double rho = hit->board ? board_mix(*hit->board, hit->board_uv, footprint_m, hit->board_spec->dark_nir_reflectance,
                                      hit->board_spec->light_nir_reflectance)
                         : textured_reflectance(m.nir_reflectance, m, *hit, footprint_m);
  double e = 0;
  for (const auto& led : leds_) {
    Vec3 to_p = hit->point - led.position;
    double r2 = to_p.squaredNorm();
    if (r2 < 1e-12) continue;
    Vec3 l = to_p / std::sqrt(r2);
    double cos_theta = l.dot(led.axis), cos_i = -l.dot(hit->normal);
    if (cos_theta <= 0 || cos_i <= 0) continue;
    e += led.i0 * std::pow(cos_theta, led.m) * cos_i / r2;
  }
  return rho / M_PI * e + rho * scene_.light.nir_ambient;
}

cv::Mat nir_sensor(const cv::Mat& radiance, const Sensor& s, bool noise, uint64_t seed) {
  const double max_dn = std::pow(2.0, s.bits) - 1;
  cv::Mat out(radiance.size(), s.bits == 8 ? CV_8U : CV_16U);
  for (int y = 0; y < radiance.rows; ++y)
    for (int x = 0; x < radiance.cols; ++x) {
      double e = std::min(radiance.at<float>(y, x) * s.exposure_s / s.saturation, 1.0) * s.full_well_e;
      if (noise) {
        uint64_t h = hash4(seed, static_cast<uint64_t>(y), static_cast<uint64_t>(x), 0);
        e += std::sqrt(std::max(e, 0.0)) * gaussian_from_hash(mix64(h)) + s.read_noise_e * gaussian_from_hash(mix64(h + 1));
      }
      double dn = std::clamp(std::round(e / s.full_well_e * max_dn), 0.0, max_dn);
      if (s.bits == 8) out.at<uint8_t>(y, x) = static_cast<uint8_t>(dn);
      else out.at<uint16_t>(y, x) = static_cast<uint16_t>(dn);
    }
  return out;
}

}  // namespace noctua::synth
