#pragma once
// Unit conversions. SI everywhere inside gripkit; wire units only in hal/protocol.

namespace gk::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kMmToM = 1e-3;
inline constexpr double kMToMm = 1e3;
inline constexpr double kGravity = 9.80665;  // m/s^2, standard gravity

constexpr double deg_to_rad(double d) {
  return d * kDegToRad;
}
constexpr double rad_to_deg(double r) {
  return r * kRadToDeg;
}

}  // namespace gk::units
