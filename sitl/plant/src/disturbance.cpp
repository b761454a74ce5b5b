// Sec 4.1 model-uncertainty disturbance (SPEC E11).
#include "fcswarm/disturbance.hpp"

#include <cmath>

namespace fcswarm {

Eigen::Vector3d disturbance_accel(const DisturbanceConfig& d, int uav_id, double g, double t)
{
    if (!d.enabled) return Eigen::Vector3d::Zero();
    const double arg = d.omega * t + static_cast<double>(uav_id - 1) * d.phase_step;
    const double c = std::cos(arg);
    const double s = std::sin(arg);
    return {d.amplitude_x * c * g, d.amplitude_y * c * g, d.amplitude_z * s * g};
}

}  // namespace fcswarm
