// Model-uncertainty disturbance d_w of sec 4.1, as path-frame accelerations (SPEC E11).
#ifndef FCSWARM_DISTURBANCE_HPP
#define FCSWARM_DISTURBANCE_HPP

#include <Eigen/Core>

#include "fcswarm/units.hpp"

namespace fcswarm {

// d_w(t) = g [ax cos(w t + (i-1) s), ay cos(w t + (i-1) s), az sin(w t + (i-1) s)]
// with i the UAV id; amplitudes in units of g. Defaults = sec 4.1.
struct DisturbanceConfig {
    bool enabled = true;
    double amplitude_x = 0.1;       // [g]
    double amplitude_y = 0.15;      // [g]
    double amplitude_z = 0.15;      // [g]
    double omega = 0.1 * kPi;       // w [rad/s]
    double phase_step = kPi / 6.0;  // s [rad] per UAV id
};

// d_w of UAV `uav_id` at time t [s] in m/s^2 (g = that UAV's gravity); 0 when off.
// Enters eq (2) as V' += d_wx, theta' += d_wy / V, psi' += -d_wz / (V cos theta).
Eigen::Vector3d disturbance_accel(const DisturbanceConfig& d, int uav_id, double g, double t);

}  // namespace fcswarm

#endif
