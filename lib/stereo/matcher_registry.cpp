#include "stereo/matcher.hpp"
#include "stereo/local_matcher.hpp"
#include "stereo/opencv_matchers.hpp"
#include "stereo/sgm_matcher.hpp"

namespace noctua::stereo {

const std::vector<MatcherInfo>& matcher_registry() {
  static const std::vector<MatcherInfo> registry = {
      opencv_bm_info(),
      opencv_sgbm_info(),
      sad_info(),
      sad5_info(),
      sgm_info(),
  };
  return registry;
}

const MatcherInfo* find_matcher(const std::string& name) {
  for (const auto& m : matcher_registry())
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> matcher_names() {
  std::vector<std::string> n;
  for (const auto& m : matcher_registry()) n.push_back(m.name);
  return n;
}

}  // namespace noctua::stereo
