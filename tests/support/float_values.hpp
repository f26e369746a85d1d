// The special float values the tests put into disparity and error images.
#pragma once

#include <limits>

namespace noctua::test {
inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
inline constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace noctua::test
