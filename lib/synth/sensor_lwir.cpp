#include "synth/sensor_lwir.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "synth/noise.hpp"
#include "synth/texture.hpp"

namespace noctua::synth {

namespace {
constexpr double kT0 = 150, kT1 = 700, kStep = 0.05, kKelvin = 273.15;

// Planck spectral radiance (W m^-2 sr^-1 m^-1) at wavelength lambda (m).
double planck(double lambda, double t) {
  constexpr double h = 6.62607015e-34, c = 2.99792458e8, k = 1.380649e-23;
  return 2 * h * c * c / std::pow(lambda, 5) / std::expm1(h * c / (lambda * k * t));
}
}  // namespace

PlanckBand::PlanckBand() {
  size_t n = static_cast<size_t>((kT1 - kT0) / kStep) + 1;
  table_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    double t = kT0 + i * kStep, sum = 0;
    // Simpson's rule over 8-14 um in 120 intervals: far below the sensor's quantisation.
    const int m = 120;
    const double a = 8e-6, b = 14e-6, dl = (b - a) / m;
    for (int j = 0; j <= m; ++j) sum += (j == 0 || j == m ? 1 : j % 2 ? 4 : 2) * planck(a + j * dl, t);
    table_[i] = sum * dl / 3;
  }
}

double PlanckBand::radiance(double kelvin) const {
  double x = (std::clamp(kelvin, kT0, kT1) - kT0) / kStep;
  size_t i = std::min(static_cast<size_t>(x), table_.size() - 2);
  double f = x - i;
  return table_[i] + f * (table_[i + 1] - table_[i]);
}

double PlanckBand::slope(double kelvin) const { return (radiance(kelvin + 0.5) - radiance(kelvin - 0.5)); }

double LwirShader::shade(const Hit* hit, const Vec3& dir, double footprint_m) const {
  double sky = planck_.radiance(scene_.sky.temperature_c + kKelvin);
  if (!hit) return sky;
  const Material& m = scene_.materials[hit->material];
  double t = m.temperature_c + m.temperature_variation_c * texture_value(m.texture, hit->texture_point, footprint_m);
  double e = m.emissivity;
  if (hit->board) {
    // A heated board: its own temperature field (non-uniform heating stays in the
    // material's texture variation); the print changes the emissivity.
    const BoardSpec& b = *hit->board_spec;
    if (b.heated) t += board_temperature_c(b, hit->board_uv) - m.temperature_c;
    e = board_mix(*hit->board, hit->board_uv, footprint_m, b.dark_emissivity, b.light_emissivity);
  }
  return e * planck_.radiance(t + kKelvin) + (1 - e) * sky;
}

cv::Mat lwir_sensor(const cv::Mat& radiance, const Sensor& s, const PlanckBand& planck, bool noise,
                    uint64_t fixed_seed, uint64_t frame_seed) {
  cv::Mat blurred = radiance;
  if (s.blur_sigma_px > 0) cv::GaussianBlur(radiance, blurred, cv::Size(), s.blur_sigma_px, s.blur_sigma_px, cv::BORDER_REPLICATE);
  const double ref_t = s.reference_c + kKelvin;
  const double l_ref = planck.radiance(ref_t), counts_per_radiance = s.counts_per_k / planck.slope(ref_t);
  cv::Mat out(radiance.size(), CV_16U);
  for (int y = 0; y < radiance.rows; ++y)
    for (int x = 0; x < radiance.cols; ++x) {
      double c = s.reference_counts + counts_per_radiance * (blurred.at<float>(y, x) - l_ref);
      if (noise) {
        uint64_t hf = hash4(fixed_seed, static_cast<uint64_t>(y), static_cast<uint64_t>(x), 0);
        uint64_t hc = hash4(fixed_seed, 0xc01u, static_cast<uint64_t>(x), 0);
        uint64_t ht = hash4(frame_seed, static_cast<uint64_t>(y), static_cast<uint64_t>(x), 1);
        double gain = 1 + s.fpn_gain * gaussian_from_hash(mix64(hf));
        double offset = s.fpn_offset_counts * gaussian_from_hash(mix64(hf + 1)) + s.fpn_column_counts * gaussian_from_hash(hc);
        // The gain non-uniformity scales the scene's deviation from the reference, not
        // the absolute level: a bolometer's offset is calibrated out at the reference.
        c = s.reference_counts + gain * (c - s.reference_counts) + offset + s.temporal_noise_counts * gaussian_from_hash(ht);
      }
      out.at<uint16_t>(y, x) = static_cast<uint16_t>(std::clamp(std::round(c), 0.0, 16383.0));
    }
  return out;
}

}  // namespace noctua::synth
