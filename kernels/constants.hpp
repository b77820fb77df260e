#pragma once
// Mathematical constants, for host and device code alike (plain C++).

namespace talus {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace talus
