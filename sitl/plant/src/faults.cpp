// Fault profiles of Table 3, eq (6) with the clamp of SPEC E13, eq (7) with SPEC E18.
#include "fcswarm/faults.hpp"

#include <cmath>

namespace fcswarm {

FaultValue fault_at(const FaultSchedule& s, double t)
{
    if (!s.enabled || t < s.onset) return {1.0, 0.0};
    const double e = std::exp(-s.rate * (t - s.onset));
    return {(1.0 - s.eta_min) * e + s.eta_min, s.bias * (1.0 - e)};
}

Eigen::Vector3d apply_actuator_faults(const Eigen::Vector3d& mu0, const Eigen::Vector3d& eta_a,
                                      const Eigen::Vector3d& b_a, const InputLimits& limits)
{
    const Eigen::Vector3d mu = eta_a.cwiseProduct(mu0) + b_a;  // eq (6)
    return clamp_inputs(mu, limits);                             // E13
}

double wrap_pi(double angle)
{
    // std::remainder is exact: the result lies in [-pi, pi]; move -pi to +pi.
    const double w = std::remainder(angle, 2.0 * kPi);
    return w <= -kPi ? w + 2.0 * kPi : w;
}

Eigen::Vector2d apply_sensor_faults(double theta, double psi, const Eigen::Vector2d& eta_m,
                                    const Eigen::Vector2d& b_m)
{
    return {eta_m[0] * theta + b_m[0], eta_m[1] * wrap_pi(psi) + b_m[1]};
}

}  // namespace fcswarm
