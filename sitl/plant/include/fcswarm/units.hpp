// Angle constants. Inside the plant every angle is in radians (SPEC sec 1); degrees
// exist only in scenario files, and deg() converts them when a config is filled.
#ifndef FCSWARM_UNITS_HPP
#define FCSWARM_UNITS_HPP

namespace fcswarm {

constexpr double kPi = 3.141592653589793238462643383279502884;
constexpr double kDegToRad = kPi / 180.0;

constexpr double deg(double degrees) { return degrees * kDegToRad; }

}  // namespace fcswarm

#endif
