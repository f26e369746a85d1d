#include "stereo/matcher.hpp"
#include "stereo/opencv_matchers.hpp"

namespace noctua::stereo {

const std::vector<MatcherInfo>& matcher_registry() {
  static const std::vector<MatcherInfo> registry = {
      opencv_bm_info(),
      opencv_sgbm_info(),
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
