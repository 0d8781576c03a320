#pragma once
// Mathematical constants of the whole code base (one definition; header only).
#include <numbers>

namespace rotorsweep::math {

inline constexpr double kPi = std::numbers::pi;  // the double nearest π (3.14159265358979323846)

}  // namespace rotorsweep::math
