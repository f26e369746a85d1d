#pragma once
// Log-odds occupancy and the stereo inverse sensor model.
//
// A voxel stores L = log(p / (1 - p)); an observation adds the sensor model's
// log-odds and the sum is clamped to [logit(clamp_min), logit(clamp_max)] so a
// voxel that was free for a long time can become occupied within a few frames
// (OctoMap's scheme and defaults: hit 0.7, miss 0.4, clamp 0.12 / 0.97).
//
// Inverse sensor model of one stereo ray with measured range r along the ray and
// range standard deviation s (from sigma_z = Z^2 sigma_d / (f B), scaled from
// depth to range along the ray): for a voxel the ray crosses over [t_enter,
// t_exit], let dist = the distance from r to that interval (0 when the interval
// holds r) and g = exp(-dist^2 / (2 s^2)).
//   - in front of r by more than k s (k = hit_sigmas):  L_miss (free space)
//   - within k s in front of r:  L_miss + (L_hit - L_miss) g  (rises to L_hit)
//   - the voxel holding r:       L_hit
//   - within k s behind r:       L_hit g (decays to "no information", never free:
//                                 the ray never saw through the surface)
//   - beyond r + k s:            no update
// With s = 0 this is exactly OctoMap's ray model (free to the end point, the end
// point's voxel occupied). Testing the interval's nearest point rather than its
// centre keeps the end point's voxel at L_hit however small s is.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace noctua::grid {

inline double logit(double p) { return std::log(p / (1 - p)); }
inline double probability(double l) { return 1 / (1 + std::exp(-l)); }

// sigma_z = Z^2 sigma_d / (f B): depth standard deviation of a stereo point at
// depth Z (m) for a disparity standard deviation sigma_d (px), focal f (px) and
// baseline B (m).
inline double depth_sigma(double z, double sigma_d, double f, double baseline) {
  return z * z * sigma_d / (f * baseline);
}

struct SensorModel {
  double prob_hit = 0.7;    // occupancy probability of the voxel holding a measurement
  double prob_miss = 0.4;   // occupancy probability of a voxel a ray passes through
  double clamp_min = 0.12;  // lower probability bound of a voxel
  double clamp_max = 0.97;  // upper probability bound of a voxel
  double hit_sigmas = 2.0;  // half-width of the hit region, in range standard deviations

  // Every violation "<prefix><key> = <value>: <why>": 0.5 < prob_hit < 1,
  // 0 < prob_miss < 0.5, 0 < clamp_min < prob_miss, prob_hit < clamp_max < 1,
  // hit_sigmas in [0, 10].
  std::vector<std::string> violations(const std::string& prefix) const;

  // The model above: the log-odds update of a voxel crossed over [t_enter, t_exit]
  // by a ray measuring range r with standard deviation s (s = 0: point model).
  double update(double t_enter, double t_exit, double r, double s) const {
    return update(t_enter, t_exit, r, s, logit(prob_hit), logit(prob_miss));
  }
  // The same with L_hit and L_miss given (the logarithms are hoisted out of ray loops).
  double update(double t_enter, double t_exit, double r, double s, double l_hit, double l_miss) const;
};

// Per-frame voxel updates are stored as one byte: 0 = none, 1..255 = L_miss ..
// L_hit in 254 equal steps. Taking the maximum code over all rays of a frame
// keeps "occupied beats free" (OctoMap's rule for one scan) and makes the result
// independent of ray order and thread count. Code 1 is exactly L_miss and 255
// exactly L_hit, so with s = 0 the updates equal OctoMap's.
class UpdateCodec {
 public:
  explicit UpdateCodec(const SensorModel& m);
  uint8_t encode(double l) const;
  float decode(uint8_t code) const { return table_[code]; }
  float clamp_lo() const { return lo_; }
  float clamp_hi() const { return hi_; }

 private:
  double l_miss_, l_hit_;
  float lo_, hi_;
  float table_[256];
};

}  // namespace noctua::grid
