#include "grid/sensor_model.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace noctua::grid {

std::vector<std::string> SensorModel::violations(const std::string& p) const {
  std::vector<std::string> v;
  if (!(prob_hit > 0.5 && prob_hit < 1)) v.push_back(violation(p + "prob_hit", prob_hit, "must be in (0.5, 1)"));
  if (!(prob_miss > 0 && prob_miss < 0.5)) v.push_back(violation(p + "prob_miss", prob_miss, "must be in (0, 0.5)"));
  if (!(clamp_min > 0 && clamp_min < prob_miss))
    v.push_back(violation(p + "clamp_min", clamp_min, "must be in (0, prob_miss)"));
  if (!(clamp_max > prob_hit && clamp_max < 1))
    v.push_back(violation(p + "clamp_max", clamp_max, "must be in (prob_hit, 1)"));
  if (!(hit_sigmas >= 0 && hit_sigmas <= 10)) v.push_back(violation(p + "hit_sigmas", hit_sigmas, "must be in [0, 10]"));
  return v;
}

double SensorModel::update(double t_enter, double t_exit, double r, double s, double l_hit, double l_miss) const {
  if (t_enter <= r && r <= t_exit) return l_hit;
  const double dist = t_exit < r ? r - t_exit : t_enter - r;
  const double reach = hit_sigmas * s;
  if (t_exit < r) {
    if (dist > reach || s <= 0) return l_miss;
    return l_miss + (l_hit - l_miss) * std::exp(-0.5 * (dist / s) * (dist / s));
  }
  if (dist > reach || s <= 0) return 0;
  return l_hit * std::exp(-0.5 * (dist / s) * (dist / s));
}

UpdateCodec::UpdateCodec(const SensorModel& m)
    : l_miss_(logit(m.prob_miss)), l_hit_(logit(m.prob_hit)), lo_(float(logit(m.clamp_min))),
      hi_(float(logit(m.clamp_max))) {
  table_[0] = 0;
  for (int c = 1; c < 256; ++c) table_[c] = float(l_miss_ + (l_hit_ - l_miss_) * (c - 1) / 254.0);
  table_[1] = float(l_miss_);
  table_[255] = float(l_hit_);
}

uint8_t UpdateCodec::encode(double l) const {
  const double q = (l - l_miss_) / (l_hit_ - l_miss_) * 254.0;
  return uint8_t(1 + std::clamp(long(std::lround(q)), 0L, 254L));
}

}  // namespace noctua::grid
