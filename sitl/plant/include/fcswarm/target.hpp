// Target motion (Table 4 with SPEC E2) and the leaders' formation function h_i (Table 4, E3).
#ifndef FCSWARM_TARGET_HPP
#define FCSWARM_TARGET_HPP

#include <array>

#include <Eigen/Core>

namespace fcswarm {

// One axis of the target: p(t) = offset + rate t + sin_amp sin(w t + phase) + cos_amp cos(w t + phase).
struct TargetAxis {
    double offset = 0.0;   // c [m]
    double rate = 0.0;     // v [m/s]
    double sin_amp = 0.0;  // a [m]
    double cos_amp = 0.0;  // b [m]
    double omega = 0.0;    // w [rad/s]
    double phase = 0.0;    // [rad]
};

// Axes in earth order x, y (altitude), z.
struct TargetConfig {
    std::array<TargetAxis, 3> axis{};
};

struct Kinematics {
    Eigen::Vector3d p;  // position [m]
    Eigen::Vector3d v;  // velocity [m/s]
    Eigen::Vector3d a;  // acceleration [m/s^2]
};

// p0, q0 = p0', a0 = p0'' at time t (analytic derivatives).
Kinematics target_at(const TargetConfig& c, double t);

// A leader's ring: h(t) = [radius cos(w t + phase), height, radius sin(w t + phase)].
struct FormationRing {
    double radius = 0.0;  // [m]
    double omega = 0.0;   // w [rad/s]
    double phase = 0.0;   // [rad]
    double height = 0.0;  // [m], relative to the target
};

// h, h', h'' at time t: the ring for a leader, zero for a follower.
Kinematics formation_at(const FormationRing& r, bool is_leader, double t);

}  // namespace fcswarm

#endif
