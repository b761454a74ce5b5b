// swarm: a scenario's swarm wired exactly as the SITL wires it, for the host tools of
// tests/target (gen_vector, state_ranges), in one process:
//   - the scenario file (sitl/scenarios/*.toml, loaded by the SITL's own scenario library)
//     gives the plant and every UAV's fc_controller_params (topology, formation ring);
//     each controller starts from controller_initial_state (SPEC E8), as fcswarm-node does;
//   - step k: every UAV's fc_sensors from plant.sensors(i) with the float casts of
//     sitl/common/swarm_step.cpp (the target for a UAV that hears it), and, in the order of
//     its neighbour list, its neighbours' messages of step k - 1 (sitl/common/fc_node.c).
#ifndef FCSWARM_TESTS_TARGET_SWARM_HPP
#define FCSWARM_TESTS_TARGET_SWARM_HPP

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "fc_controller.h"
#include "fcswarm/plant.hpp"
#include "fcswarm/scenario.hpp"
#include "fcswarm/target.hpp"

namespace fcswarm_target {

inline fc_vec3 v3(const Eigen::Vector3d& x)
{
    return fc_v3(static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]));
}

// The sensors of UAV i at the plant's current step k.
inline fc_sensors sensors_of(const fcswarm::Plant& plant, std::size_t i, std::uint32_t k,
                             bool with_target, const fcswarm::Kinematics& tgt)
{
    const fcswarm::Sensors s = plant.sensors(i);
    fc_sensors f;
    std::memset(&f, 0, sizeof f);
    f.step = k;
    f.p = v3(s.p);
    f.q = v3(s.q);
    f.airspeed = static_cast<float>(s.airspeed);
    f.theta = static_cast<float>(s.theta_meas);
    f.psi = static_cast<float>(s.psi_meas);
    f.target_valid = with_target;
    if (with_target) {
        f.target_p = v3(tgt.p);
        f.target_q = v3(tgt.v);
    }
    return f;
}

// The controllers of one run, initialised as the SITL's nodes are.
struct Swarm {
    std::vector<fc_controller_params> params;
    std::vector<fc_controller> ctl;
    std::vector<fc_neighbour_msg> prev;  // messages of step k - 1
    std::vector<std::size_t> index_of;   // UAV id -> index

    explicit Swarm(const fcswarm::Scenario& sc)
        : params(sc.controllers), ctl(sc.size()), prev(sc.size()), index_of(65536, sc.size())
    {
        for (std::size_t i = 0; i < sc.size(); ++i) {
            index_of[static_cast<std::size_t>(sc.plant.uavs[i].id)] = i;
            fc_vec3 p0, q0;
            fcswarm::controller_initial_state(sc.plant.uavs[i], p0, q0);
            std::memset(&ctl[i], 0, sizeof ctl[i]);
            const fc_status st = fc_controller_init(&ctl[i], &params[i], p0, q0);
            if (st != FC_OK)
                throw std::runtime_error(std::string("fc_controller_init: ") + fc_status_name(st));
        }
    }

    // The messages UAV i receives at step k (those of step k - 1 of its neighbours).
    std::vector<fc_neighbour_msg> inbox(std::size_t i, std::uint32_t k) const
    {
        std::vector<fc_neighbour_msg> m;
        if (k == 0) return m;
        for (int j = 0; j < params[i].n_neighbours; ++j)
            m.push_back(prev[index_of[params[i].neighbour_ids[j]]]);
        return m;
    }
};

}  // namespace fcswarm_target

#endif
