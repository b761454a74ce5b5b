// The 3-DOF point-mass model: kinematics eq (1), dynamics eq (2) in full (T cos alpha,
// T sin alpha kept), path rotation R of eq (12), and wings-level trim.
#ifndef FCSWARM_DYNAMICS_HPP
#define FCSWARM_DYNAMICS_HPP

#include <Eigen/Core>

#include "fcswarm/airframe.hpp"
#include "fcswarm/wind.hpp"

namespace fcswarm {

// x = [p, V, theta, psi]; p = [x, y (altitude, up), z] [m], V the earth-frame speed of
// eq (1) [m/s], theta the path angle, psi the unwrapped integrated heading [rad].
struct UavState {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double V = 20.0;
    double theta = 0.0;
    double psi = 0.0;
};

struct StateRate {
    Eigen::Vector3d p_dot;  // = q, eq (1)
    double V_dot;
    double theta_dot;
    double psi_dot;
};

// The sines and cosines of a state's path angle and heading, taken once and shared by
// the functions below that evaluate the same state (same calls, same bits).
struct PathTrig {
    explicit PathTrig(const UavState& x);
    double st, ct, sp, cp;  // sin/cos theta, sin/cos psi
};

// Eq (1): q = V [cos(theta) cos(psi), sin(theta), -cos(theta) sin(psi)].
Eigen::Vector3d earth_velocity(double V, double theta, double psi);
Eigen::Vector3d earth_velocity(double V, const PathTrig& tr);

// R of eq (12); its columns are dq/dV, dq/dtheta / V and -dq/dpsi / (V cos theta).
Eigen::Matrix3d path_rotation(double theta, double psi);

// Eq (2) with eq (4) aerodynamics, applied inputs mu = [T, alpha, phi] (after faults and
// clamp), along-path wind speed V_w (shear + gust) and path-frame disturbance d_w (E11):
//   V'     = (T cos a - D)/m - g sin(theta) + d_wx
//   theta' = (L + T sin a) cos(phi) / (m V) - g cos(theta) / V + d_wy / V
//   psi'   = -(L + T sin a) sin(phi) / (m V cos theta) - d_wz / (V cos theta)
StateRate state_rate(const Airframe& af, const UavState& x, const Eigen::Vector3d& mu, double wind_speed,
                     const Eigen::Vector3d& d_w);

// The inputs mu with the sines and cosines of alpha and phi, which are held over a step
// (zero-order hold): the RK4 stages of one step share them instead of recomputing them.
struct HeldInputs {
    explicit HeldInputs(const Eigen::Vector3d& mu);
    double thrust, alpha, sin_alpha, cos_alpha, sin_phi, cos_phi;
};
// state_rate with the held inputs: the same operations in the same order, so the same
// bits as state_rate(af, x, mu, wind_speed, d_w).
StateRate state_rate(const Airframe& af, const UavState& x, const HeldInputs& in, double wind_speed,
                     const Eigen::Vector3d& d_w);
StateRate state_rate(const Airframe& af, const UavState& x, const PathTrig& tr, const HeldInputs& in,
                     double wind_speed, const Eigen::Vector3d& d_w);

// q' by the chain rule of eq (1): V' dq/dV + theta' dq/dtheta + psi' dq/dpsi.
// (It equals R [V', V theta', -V cos(theta) psi'], the identity of SPEC sec 1.)
Eigen::Vector3d earth_acceleration(const UavState& x, const StateRate& r);
Eigen::Vector3d earth_acceleration(const UavState& x, const PathTrig& tr, const StateRate& r);

// Wings-level constant-speed trim: (T, alpha) with L + T sin a = m g and T cos a = D
// at airspeed V - V_w,norm(altitude) (no gust); throws std::domain_error when no alpha
// in [-0.5, 0.5] rad trims.
struct Trim {
    double thrust;  // [N]
    double alpha;   // [rad]
};
Trim trim(const Airframe& af, double V);  // wind off
Trim trim(const Airframe& af, double V, double altitude, const WindConfig& wind);

}  // namespace fcswarm

#endif
