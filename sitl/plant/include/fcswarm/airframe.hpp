// Airframe parameters (Table 2), aerodynamics (eq 4) and physical input limits.
#ifndef FCSWARM_AIRFRAME_HPP
#define FCSWARM_AIRFRAME_HPP

#include <Eigen/Core>

#include "fcswarm/units.hpp"

namespace fcswarm {

// One UAV's model parameters, SI units, defaults = Table 2. Every UAV carries its own
// copy (Monte Carlo perturbs cd0, cl0, cl_alpha per UAV); g and rho are here because
// Table 2 lists them per UAV and it keeps the model functions self-contained.
struct Airframe {
    double mass = 1.5;                   // m [kg]
    double g = 9.81;                     // gravitational acceleration [m/s^2]
    double rho = 1.225;                  // air density [kg/m^3]
    double cd0 = 0.05;                   // C_D0
    double cl0 = 0.06;                   // C_L0
    double cl_alpha = 0.4 / kDegToRad;   // C_L^alpha [1/rad]: 0.4 per degree (SPEC sec 1)
    double wing_area = 0.06;             // S [m^2]
    double span = 0.6;                   // l_b [m]
    double chord = 0.15;                 // l_c [m]
};

// Physical limits of the applied inputs mu = [T, alpha, phi] (sec 4.1); [N], [rad].
struct InputLimits {
    double thrust_min = 0.0;
    double thrust_max = 25.0;
    double alpha_min = -deg(12.0);
    double alpha_max = deg(12.0);
    double phi_min = -deg(60.0);
    double phi_max = deg(60.0);

    Eigen::Vector3d lower() const { return {thrust_min, alpha_min, phi_min}; }
    Eigen::Vector3d upper() const { return {thrust_max, alpha_max, phi_max}; }
};

// mu clamped channel-wise into [lower, upper] (SPEC E13). NaN stays NaN.
Eigen::Vector3d clamp_inputs(const Eigen::Vector3d& mu, const InputLimits& limits);

struct AeroForces {
    double qbar;  // dynamic pressure 1/2 rho (V - V_w)^2 [Pa]
    double cl;    // C_L0 + C_L^alpha alpha
    double lift;  // L [N]
    double drag;  // D [N]
};

// Eq (4): L = C_L qbar S, D = (C_D0 + k C_L^2) qbar S with k = l_c / (pi l_b).
AeroForces aero_forces(const Airframe& af, double airspeed, double alpha);

// k = l_c / (pi l_b) of eq (4).
double induced_drag_factor(const Airframe& af);

}  // namespace fcswarm

#endif
