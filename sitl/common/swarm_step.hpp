// SwarmStep: the plant side of one lockstep step, written once and used by the plant
// process (sitl/plantd) and the single-process batch runner (sitl/batch):
//   plant state of step k  -> sensors_t of each UAV, target_t       (double -> float, here only)
//   command_t of each UAV  -> the plant's commands                  (float -> double, exact)
//   UavTruth of step k     -> truth_t                               (double, copied)
//   Scenario               -> node_config_t of each UAV, run_info_t (START / END)
// Every utime is simulated time, sim_utime(k, dt) = round(k dt 1e6); nothing here reads
// a clock, so the same scenario gives the same bytes in both modes.
#ifndef FCSWARM_SWARM_STEP_HPP
#define FCSWARM_SWARM_STEP_HPP

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fc_msgmap.h"
#include "fc_netmodel.h"
#include "fcswarm/plant.hpp"
#include "fcswarm/scenario.hpp"
#include "fcswarm_run_info_t.h"
#include "fcswarm_shutdown_t.h"
#include "fcswarm_truth_t.h"
#include "fcswarm_uav_truth_t.h"

namespace fcswarm {

// Simulated time of step k in microseconds.
std::int64_t sim_utime(std::int64_t step, double dt);

// The scenario's [network] in steps (the one conversion of its seconds: round(t / dt)
// for outages and crashes, t / dt for latencies and burst lengths).
fc_netmodel netmodel_of(const Scenario& sc);

// A truth_t and the storage of its UAV records.
class TruthMsg {
public:
    std::vector<fcswarm_uav_truth_t> uav;
    fcswarm_truth_t head{};
    // The message, pointing into this object (valid until it changes).
    const fcswarm_truth_t* msg();
};

// A run_info_t and the storage of its arrays and strings.
class RunInfoMsg {
public:
    std::vector<std::int32_t> ids, edge_receiver, edge_sender;
    std::vector<std::int8_t> roles;
    std::vector<double> edge_weight;
    std::string status, name, toml;
    fcswarm_run_info_t head{};
    const fcswarm_run_info_t* msg();
};

class SwarmStep {
public:
    // Keeps a reference to sc, which must outlive this object.
    explicit SwarmStep(const Scenario& sc);

    std::size_t size() const { return sc_.size(); }
    int id(std::size_t i) const { return sc_.plant.uavs[i].id; }
    bool hears_target(std::size_t i) const { return sc_.controllers[i].hears_target; }
    bool any_hears_target() const;
    // Indices of the UAVs whose neighbour list names UAV i (they receive its messages).
    const std::vector<std::size_t>& receivers(std::size_t i) const { return receivers_[i]; }
    // Ids in UAV i's neighbour list (the groups it joins).
    std::vector<int> neighbour_ids(std::size_t i) const;

    // node_config_t of UAV i: its controller parameters, initial state (E8), the [bus]
    // policy, the network model and the step it starts at (0, or a restart step). The
    // message points into out and into this object.
    void config(std::size_t i, fc_config_msg& out, std::int64_t start_step = 0, bool realtime = false) const;
    // The network model every node is configured with.
    const fc_netmodel& net() const { return net_; }
    // UAV i is crashed at step k ([[network.crash]]).
    bool down(std::size_t i, std::int64_t k) const { return fc_net_down(&net_, id(i), k) != 0; }
    // sensors(k) of UAV i and target(k), k = plant.step_index().
    void sensors(const Plant& plant, std::size_t i, fcswarm_sensors_t& out) const;
    void target(const Plant& plant, fcswarm_target_t& out) const;
    // The plant's command of a command_t: [T, alpha, phi], float -> double.
    static Eigen::Vector3d command(const fcswarm_command_t& c);
    // truth(k) from the records Plant::step returned; held[i]: UAV i's command was held.
    void truth(const std::vector<UavTruth>& rec, const std::vector<bool>& held, TruthMsg& out) const;
    // run_info_t: phase FCSWARM_RUN_INFO_T_PHASE_START or _END.
    void run_info(std::int8_t phase, const std::string& status, std::int64_t utime,
                  RunInfoMsg& out) const;
    // shutdown_t (status string must outlive the message).
    static fcswarm_shutdown_t shutdown(std::int64_t utime, std::int64_t steps, const std::string& status);

private:
    const Scenario& sc_;
    std::vector<std::vector<std::size_t>> receivers_;
    fc_netmodel net_;
};

}  // namespace fcswarm

#endif
