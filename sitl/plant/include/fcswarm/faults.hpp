// Actuator (eq 6) and sensor (eq 7) faults with the time profile of Table 3.
#ifndef FCSWARM_FAULTS_HPP
#define FCSWARM_FAULTS_HPP

#include <Eigen/Core>

#include "fcswarm/airframe.hpp"

namespace fcswarm {

// One channel's fault: for t < onset (or when disabled) eta = 1, b = 0; for t >= onset
//   eta(t) = (1 - eta_min) exp(-rate (t - onset)) + eta_min
//   b(t)   = bias (1 - exp(-rate (t - onset)))
// bias in the channel's SI unit: N for thrust, rad for alpha, phi, theta, psi.
struct FaultSchedule {
    bool enabled = false;
    double onset = 0.0;    // t0 [s]
    double eta_min = 1.0;  // floor of the effectiveness, in [0, 1]
    double bias = 0.0;     // final bias [N] or [rad]
    double rate = 0.0;     // lambda [1/s], >= 0
};

struct FaultValue {
    double eta;
    double bias;
};

// The schedule's (eta, b) at time t.
FaultValue fault_at(const FaultSchedule& s, double t);

// Channel order of the schedules: actuator [T, alpha, phi], sensor [theta, psi].
enum ActuatorChannel { kThrust = 0, kAlpha = 1, kPhi = 2 };
enum SensorChannel { kTheta = 0, kPsi = 1 };

// Eq (6) then the physical clamp (SPEC E13): mu = clamp(eta_a .* mu0 + b_a).
Eigen::Vector3d apply_actuator_faults(const Eigen::Vector3d& mu0, const Eigen::Vector3d& eta_a,
                                      const Eigen::Vector3d& b_a, const InputLimits& limits);

// Angle wrapped to (-pi, pi].
double wrap_pi(double angle);

// Eq (7) on the wrapped heading (SPEC E18): theta' = eta1 theta + b1,
// psi' = eta2 wrap(psi) + b2 (psi' itself is not wrapped again).
Eigen::Vector2d apply_sensor_faults(double theta, double psi, const Eigen::Vector2d& eta_m,
                                    const Eigen::Vector2d& b_m);

}  // namespace fcswarm

#endif
