// Parametric target of Table 4 (E2) and ring formation of Table 4 (E3).
#include "fcswarm/target.hpp"

#include <cmath>

namespace fcswarm {

Kinematics target_at(const TargetConfig& c, double t)
{
    Kinematics k;
    for (int j = 0; j < 3; ++j) {
        const TargetAxis& ax = c.axis[static_cast<std::size_t>(j)];
        const double arg = ax.omega * t + ax.phase;
        const double s = std::sin(arg);
        const double co = std::cos(arg);
        const double w = ax.omega;
        k.p[j] = ax.offset + ax.rate * t + ax.sin_amp * s + ax.cos_amp * co;
        k.v[j] = ax.rate + w * (ax.sin_amp * co - ax.cos_amp * s);
        k.a[j] = -w * w * (ax.sin_amp * s + ax.cos_amp * co);
    }
    return k;
}

Kinematics formation_at(const FormationRing& r, bool is_leader, double t)
{
    Kinematics k{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    if (!is_leader) return k;
    const double arg = r.omega * t + r.phase;
    const double c = std::cos(arg);
    const double s = std::sin(arg);
    const double w = r.omega;
    k.p = {r.radius * c, r.height, r.radius * s};
    k.v = {-r.radius * w * s, 0.0, r.radius * w * c};
    k.a = {-r.radius * w * w * c, 0.0, -r.radius * w * w * s};
    return k;
}

}  // namespace fcswarm
