// Eq (1), eq (2) (full form, SPEC E11 disturbance), eq (12), and the trim solver.
#include "fcswarm/dynamics.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fcswarm {

PathTrig::PathTrig(const UavState& x)
    : st(std::sin(x.theta)), ct(std::cos(x.theta)), sp(std::sin(x.psi)), cp(std::cos(x.psi))
{
}

Eigen::Vector3d earth_velocity(double V, double theta, double psi)
{
    const double ct = std::cos(theta);
    return {V * ct * std::cos(psi), V * std::sin(theta), -V * ct * std::sin(psi)};
}

Eigen::Vector3d earth_velocity(double V, const PathTrig& tr)
{
    return {V * tr.ct * tr.cp, V * tr.st, -V * tr.ct * tr.sp};
}

Eigen::Matrix3d path_rotation(double theta, double psi)
{
    const double ct = std::cos(theta), st = std::sin(theta);
    const double cp = std::cos(psi), sp = std::sin(psi);
    Eigen::Matrix3d r;
    r << ct * cp, -st * cp, sp,
         st, ct, 0.0,
         -ct * sp, st * sp, cp;
    return r;
}

HeldInputs::HeldInputs(const Eigen::Vector3d& mu)
    : thrust(mu[0]),
      alpha(mu[1]),
      sin_alpha(std::sin(mu[1])),
      cos_alpha(std::cos(mu[1])),
      sin_phi(std::sin(mu[2])),
      cos_phi(std::cos(mu[2]))
{
}

StateRate state_rate(const Airframe& af, const UavState& x, const HeldInputs& in, double wind_speed,
                     const Eigen::Vector3d& d_w)
{
    return state_rate(af, x, PathTrig(x), in, wind_speed, d_w);
}

StateRate state_rate(const Airframe& af, const UavState& x, const PathTrig& tr, const HeldInputs& in,
                     double wind_speed, const Eigen::Vector3d& d_w)
{
    const AeroForces f = aero_forces(af, x.V - wind_speed, in.alpha);  // eq (4)
    const double ct = tr.ct, st = tr.st;
    const double normal = f.lift + in.thrust * in.sin_alpha;          // L + T sin a
    StateRate r;
    r.p_dot = earth_velocity(x.V, tr);                                 // eq (1)
    r.V_dot = (in.thrust * in.cos_alpha - f.drag) / af.mass - af.g * st + d_w[0];
    r.theta_dot = (normal * in.cos_phi) / (af.mass * x.V) - af.g * ct / x.V + d_w[1] / x.V;
    r.psi_dot = -(normal * in.sin_phi) / (af.mass * x.V * ct) - d_w[2] / (x.V * ct);
    return r;
}

StateRate state_rate(const Airframe& af, const UavState& x, const Eigen::Vector3d& mu, double wind_speed,
                     const Eigen::Vector3d& d_w)
{
    return state_rate(af, x, HeldInputs(mu), wind_speed, d_w);
}

Eigen::Vector3d earth_acceleration(const UavState& x, const StateRate& r)
{
    return earth_acceleration(x, PathTrig(x), r);
}

Eigen::Vector3d earth_acceleration(const UavState& x, const PathTrig& tr, const StateRate& r)
{
    const double ct = tr.ct, st = tr.st, cp = tr.cp, sp = tr.sp;
    const Eigen::Vector3d dq_dV(ct * cp, st, -ct * sp);
    const Eigen::Vector3d dq_dtheta(-x.V * st * cp, x.V * ct, x.V * st * sp);
    const Eigen::Vector3d dq_dpsi(-x.V * ct * sp, 0.0, -x.V * ct * cp);
    return r.V_dot * dq_dV + r.theta_dot * dq_dtheta + r.psi_dot * dq_dpsi;
}

namespace {

// f(alpha) = L + D tan(alpha) - m g, i.e. the normal-force balance with T = D / cos(alpha).
// Strictly increasing on (-pi/2, pi/2): f' = L' + D' tan(a) + D / cos^2(a) > 0.
double trim_residual(const Airframe& af, double airspeed, double alpha)
{
    const AeroForces f = aero_forces(af, airspeed, alpha);
    return f.lift + f.drag * std::tan(alpha) - af.mass * af.g;
}

}  // namespace

Trim trim(const Airframe& af, double V, double altitude, const WindConfig& wind)
{
    const double airspeed = V - wind_shear(wind, altitude);
    double lo = -0.5, hi = 0.5;
    if (!(trim_residual(af, airspeed, lo) < 0.0 && trim_residual(af, airspeed, hi) > 0.0)) {
        std::ostringstream msg;
        msg << "trim: no angle of attack in [-0.5, 0.5] rad holds level flight at airspeed "
            << airspeed << " m/s";
        throw std::domain_error(msg.str());
    }
    // Bisection to the resolution of double.
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (trim_residual(af, airspeed, mid) < 0.0 ? lo : hi) = mid;
    }
    const double alpha = std::fabs(trim_residual(af, airspeed, lo)) <= std::fabs(trim_residual(af, airspeed, hi))
                             ? lo
                             : hi;
    const AeroForces f = aero_forces(af, airspeed, alpha);
    return {f.drag / std::cos(alpha), alpha};
}

Trim trim(const Airframe& af, double V)
{
    WindConfig off;
    off.shear_enabled = false;
    off.gust_enabled = false;
    return trim(af, V, 0.0, off);
}

}  // namespace fcswarm
