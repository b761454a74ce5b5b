// SwarmStep: the plant side of one lockstep step (swarm_step.hpp).
#include "swarm_step.hpp"

#include <cmath>
#include <stdexcept>

#include "fcswarm/target.hpp"

namespace fcswarm {

std::int64_t sim_utime(std::int64_t step, double dt)
{
    return static_cast<std::int64_t>(std::llround(static_cast<double>(step) * dt * 1e6));
}

static_assert(kMaxLatencySteps == FC_NET_MAX_LATENCY_STEPS, "network.hpp and fc_netmodel.h disagree");
static_assert(kMaxNetworkEvents <= FC_NET_MAX_OUTAGES && kMaxNetworkEvents <= FC_NET_MAX_CRASHES,
              "network.hpp allows more events than fc_netmodel.h stores");

fc_netmodel netmodel_of(const Scenario& sc)
{
    const NetworkSettings& n = sc.network;
    const double dt = sc.dt_s;
    auto step_of = [dt](double t) { return static_cast<std::int64_t>(std::llround(t / dt)); };
    fc_netmodel m;
    fc_netmodel_ideal(&m);
    m.seed = n.seed;
    m.loss_prob = n.loss_prob;
    m.burst_steps = n.burst_len_s / dt;
    m.delay_steps = n.delay_s / dt;
    m.jitter_steps = n.jitter_s / dt;
    for (const NetworkOutage& o : n.outages) {
        m.outage_uav[m.n_outages] = o.uav;
        m.outage_peer[m.n_outages] = o.peer;
        m.outage_from[m.n_outages] = step_of(o.from_s);
        m.outage_to[m.n_outages] = step_of(o.to_s);
        ++m.n_outages;
    }
    for (const NetworkCrash& c : n.crashes) {
        m.crash_uav[m.n_crashes] = c.uav;
        m.crash_at[m.n_crashes] = step_of(c.at_s);
        m.crash_restart[m.n_crashes] = step_of(c.restart_s);
        ++m.n_crashes;
    }
    return m;
}

const fcswarm_truth_t* TruthMsg::msg()
{
    head.n = static_cast<std::int32_t>(uav.size());
    head.uav = uav.empty() ? nullptr : uav.data();
    return &head;
}

const fcswarm_run_info_t* RunInfoMsg::msg()
{
    head.status = const_cast<char*>(status.c_str());
    head.scenario = const_cast<char*>(name.c_str());
    head.scenario_toml = const_cast<char*>(toml.c_str());
    head.n_uavs = static_cast<std::int32_t>(ids.size());
    head.ids = ids.data();
    head.roles = roles.data();
    head.n_edges = static_cast<std::int32_t>(edge_receiver.size());
    head.edge_receiver = edge_receiver.data();
    head.edge_sender = edge_sender.data();
    head.edge_weight = edge_weight.data();
    return &head;
}

SwarmStep::SwarmStep(const Scenario& sc) : sc_(sc), receivers_(sc.size()), net_(netmodel_of(sc))
{
    if (sc.controllers.size() != sc.size())
        throw std::invalid_argument("SwarmStep: one controller per UAV expected");
    for (std::size_t r = 0; r < sc.size(); ++r) {
        const fc_controller_params& p = sc.controllers[r];
        for (int j = 0; j < p.n_neighbours; ++j)
            receivers_[sc.index_of(p.neighbour_ids[j])].push_back(r);
    }
}

bool SwarmStep::any_hears_target() const
{
    for (std::size_t i = 0; i < size(); ++i)
        if (hears_target(i)) return true;
    return false;
}

std::vector<int> SwarmStep::neighbour_ids(std::size_t i) const
{
    const fc_controller_params& p = sc_.controllers[i];
    return std::vector<int>(p.neighbour_ids, p.neighbour_ids + p.n_neighbours);
}

void SwarmStep::config(std::size_t i, fc_config_msg& out, std::int64_t start_step, bool realtime) const
{
    fc_vec3 p0, q0;
    controller_initial_state(sc_.plant.uavs[i], p0, q0);
    fc_bus_policy bus;
    bus.timeout_s = sc_.bus.timeout_s;
    bus.on_timeout = sc_.bus.on_timeout == OnTimeout::Hold ? FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_HOLD
                                                           : FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_STOP;
    fc_params_to_msg(&sc_.controllers[i], p0, q0, &bus, &out);
    out.msg.start_step = start_step;
    out.msg.realtime = realtime ? 1 : 0;
    fc_netmodel_to_msg(&net_, &out.msg);
}

namespace {
// The one double -> float conversion of the controller's inputs.
inline float f32(double v) { return static_cast<float>(v); }
}  // namespace

void SwarmStep::sensors(const Plant& plant, std::size_t i, fcswarm_sensors_t& out) const
{
    const Sensors s = plant.sensors(i);
    out = fcswarm_sensors_t{};
    out.utime = sim_utime(plant.step_index(), plant.dt());
    out.id = id(i);
    out.step = static_cast<std::int32_t>(plant.step_index());
    out.t = plant.time();
    for (int j = 0; j < 3; ++j) {
        out.p[j] = f32(s.p[j]);
        out.q[j] = f32(s.q[j]);
    }
    out.airspeed = f32(s.airspeed);
    out.theta = f32(s.theta_meas);
    out.psi = f32(s.psi_meas);
}

void SwarmStep::target(const Plant& plant, fcswarm_target_t& out) const
{
    const Kinematics k = target_at(plant.config().target, plant.time());
    out = fcswarm_target_t{};
    out.utime = sim_utime(plant.step_index(), plant.dt());
    out.step = static_cast<std::int32_t>(plant.step_index());
    out.t = plant.time();
    for (int j = 0; j < 3; ++j) {
        out.p[j] = f32(k.p[j]);
        out.q[j] = f32(k.v[j]);
    }
}

Eigen::Vector3d SwarmStep::command(const fcswarm_command_t& c)
{
    return Eigen::Vector3d(static_cast<double>(c.thrust), static_cast<double>(c.alpha),
                           static_cast<double>(c.phi));
}

namespace {
void put3(double out[3], const Eigen::Vector3d& v)
{
    for (int j = 0; j < 3; ++j) out[j] = v[j];
}
void put2(double out[2], const Eigen::Vector2d& v)
{
    out[0] = v[0];
    out[1] = v[1];
}
}  // namespace

void SwarmStep::truth(const std::vector<UavTruth>& rec, const std::vector<bool>& held, TruthMsg& out) const
{
    out.uav.assign(rec.size(), fcswarm_uav_truth_t{});
    out.head = fcswarm_truth_t{};
    if (!rec.empty()) {
        out.head.step = static_cast<std::int32_t>(rec[0].step);
        out.head.t = rec[0].t;
        out.head.utime = sim_utime(rec[0].step, sc_.plant.dt);
        put3(out.head.p0, rec[0].p0);
        put3(out.head.q0, rec[0].q0);
        put3(out.head.a0, rec[0].a0);
    }
    for (std::size_t i = 0; i < rec.size(); ++i) {
        const UavTruth& r = rec[i];
        fcswarm_uav_truth_t& u = out.uav[i];
        u.id = r.id;
        put3(u.p, r.p);
        put3(u.q, r.q);
        u.V = r.V;
        u.theta = r.theta;
        u.psi = r.psi;
        put3(u.qdot, r.q_dot);
        put3(u.mu_cmd, r.mu_cmd);
        put3(u.mu_applied, r.mu);
        put3(u.eta_a, r.eta_a);
        put3(u.b_a, r.b_a);
        put2(u.eta_m, r.eta_m);
        put2(u.b_m, r.b_m);
        u.wind_norm = r.wind_norm;
        u.wind_gust = r.wind_gust;
        u.airspeed = r.airspeed;
        u.lift = r.lift;
        u.drag = r.drag;
        put3(u.d_w, r.d_w);
        put3(u.h, r.h);
        put3(u.h_dot, r.h_dot);
        put3(u.h_ddot, r.h_ddot);
        u.is_leader = sc_.plant.uavs[i].is_leader ? 1 : 0;
        u.cmd_held = i < held.size() && held[i] ? 1 : 0;
    }
    out.msg();
}

void SwarmStep::run_info(std::int8_t phase, const std::string& status, std::int64_t utime,
                         RunInfoMsg& out) const
{
    out.head = fcswarm_run_info_t{};
    out.head.utime = utime;
    out.head.phase = phase;
    out.status = status;
    out.name = sc_.name;
    out.toml = sc_.toml_text;
    out.head.seed = static_cast<std::int64_t>(sc_.seed);
    out.head.dt = sc_.dt_s;
    out.head.duration = sc_.duration_s;
    out.ids.clear();
    out.roles.clear();
    for (std::size_t i = 0; i < size(); ++i) {
        out.ids.push_back(id(i));
        out.roles.push_back(sc_.plant.uavs[i].is_leader ? FCSWARM_RUN_INFO_T_ROLE_LEADER
                                                        : FCSWARM_RUN_INFO_T_ROLE_FOLLOWER);
    }
    out.edge_receiver.clear();
    out.edge_sender.clear();
    out.edge_weight.clear();
    for (const Edge& e : sc_.edges) {
        out.edge_receiver.push_back(e.receiver);
        out.edge_sender.push_back(e.sender);
        out.edge_weight.push_back(e.weight);
    }
    // the controller's command limits (every UAV's; the first one's are reported)
    if (!sc_.controllers.empty()) {
        const fc_alloc_params& a = sc_.controllers[0].alloc;
        out.head.mu_min[0] = static_cast<double>(a.thrust_min);
        out.head.mu_min[1] = -static_cast<double>(a.alpha_max);
        out.head.mu_min[2] = -static_cast<double>(a.phi_max);
        out.head.mu_max[0] = static_cast<double>(a.thrust_max);
        out.head.mu_max[1] = static_cast<double>(a.alpha_max);
        out.head.mu_max[2] = static_cast<double>(a.phi_max);
        out.head.fteso_input = sc_.controllers[0].fteso.input == FC_FTESO_INPUT_COMMANDED
                                   ? FCSWARM_RUN_INFO_T_FTESO_COMMANDED
                                   : FCSWARM_RUN_INFO_T_FTESO_ACHIEVED;
    }
    out.msg();
}

fcswarm_shutdown_t SwarmStep::shutdown(std::int64_t utime, std::int64_t steps, const std::string& status)
{
    fcswarm_shutdown_t s{};
    s.utime = utime;
    s.steps = static_cast<std::int32_t>(steps);
    s.status = const_cast<char*>(status.c_str());
    return s;
}

}  // namespace fcswarm
