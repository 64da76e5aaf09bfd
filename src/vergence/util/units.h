// Angle units. Every π in the project is std::numbers::pi.
#pragma once

#include <numbers>

namespace vergence::util {

inline constexpr double kDegToRad = std::numbers::pi / 180;  // multiply degrees by this
inline constexpr double kRadToDeg = 180 / std::numbers::pi;  // multiply radians by this

}  // namespace vergence::util
