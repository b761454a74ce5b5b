// Aerodynamics of eq (4) and the input clamp of SPEC E13.
#include "fcswarm/airframe.hpp"

#include <algorithm>

namespace fcswarm {

Eigen::Vector3d clamp_inputs(const Eigen::Vector3d& mu, const InputLimits& limits)
{
    const Eigen::Vector3d lo = limits.lower();
    const Eigen::Vector3d hi = limits.upper();
    Eigen::Vector3d out;
    for (int j = 0; j < 3; ++j) out[j] = std::min(std::max(mu[j], lo[j]), hi[j]);
    return out;
}

double induced_drag_factor(const Airframe& af) { return af.chord / (kPi * af.span); }

AeroForces aero_forces(const Airframe& af, double airspeed, double alpha)
{
    AeroForces f;
    f.qbar = 0.5 * af.rho * airspeed * airspeed;
    f.cl = af.cl0 + af.cl_alpha * alpha;
    f.lift = f.cl * f.qbar * af.wing_area;
    f.drag = (af.cd0 + induced_drag_factor(af) * f.cl * f.cl) * f.qbar * af.wing_area;
    return f;
}

}  // namespace fcswarm
