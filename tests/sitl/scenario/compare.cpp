// Field-by-field comparison of plant configurations and controller parameters.
#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <utility>

#include "scenario_test.hpp"

using namespace fcswarm;

namespace {

template <typename T>
std::string str(T v)
{
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}
std::string str(bool v) { return v ? "true" : "false"; }

struct Diff {
    std::vector<std::string> out;
    template <typename T>
    void cmp(const std::string& name, const T& a, const T& b)
    {
        if (!(a == b)) out.push_back(name + ": " + str(a) + " != " + str(b));
    }
    void vec(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
    {
        for (int j = 0; j < 3; ++j) cmp(name + "[" + std::to_string(j) + "]", a[j], b[j]);
    }
    void fault(const std::string& n, const FaultSchedule& a, const FaultSchedule& b)
    {
        cmp(n + ".enabled", a.enabled, b.enabled);
        cmp(n + ".onset", a.onset, b.onset);
        cmp(n + ".eta_min", a.eta_min, b.eta_min);
        cmp(n + ".bias", a.bias, b.bias);
        cmp(n + ".rate", a.rate, b.rate);
    }
};

}  // namespace

std::vector<std::string> diff_plant(const PlantConfig& a, const PlantConfig& b)
{
    Diff d;
    d.cmp("dt", a.dt, b.dt);
    d.cmp("substeps", a.substeps, b.substeps);
    d.cmp("seed", a.seed, b.seed);
    d.cmp("wind.shear_enabled", a.wind.shear_enabled, b.wind.shear_enabled);
    d.cmp("wind.gust_enabled", a.wind.gust_enabled, b.wind.gust_enabled);
    d.cmp("wind.mean_speed", a.wind.mean_speed, b.wind.mean_speed);
    d.cmp("wind.shear_log", a.wind.shear_log, b.wind.shear_log);
    d.cmp("wind.shear_offset", a.wind.shear_offset, b.wind.shear_offset);
    d.cmp("wind.min_altitude", a.wind.min_altitude, b.wind.min_altitude);
    d.cmp("wind.gust_std_ratio", a.wind.gust_std_ratio, b.wind.gust_std_ratio);
    d.cmp("disturbance.enabled", a.disturbance.enabled, b.disturbance.enabled);
    d.cmp("disturbance.amplitude_x", a.disturbance.amplitude_x, b.disturbance.amplitude_x);
    d.cmp("disturbance.amplitude_y", a.disturbance.amplitude_y, b.disturbance.amplitude_y);
    d.cmp("disturbance.amplitude_z", a.disturbance.amplitude_z, b.disturbance.amplitude_z);
    d.cmp("disturbance.omega", a.disturbance.omega, b.disturbance.omega);
    d.cmp("disturbance.phase_step", a.disturbance.phase_step, b.disturbance.phase_step);
    for (std::size_t j = 0; j < 3; ++j) {
        const TargetAxis &x = a.target.axis[j], &y = b.target.axis[j];
        const std::string n = "target.axis[" + std::to_string(j) + "].";
        d.cmp(n + "offset", x.offset, y.offset);
        d.cmp(n + "rate", x.rate, y.rate);
        d.cmp(n + "sin_amp", x.sin_amp, y.sin_amp);
        d.cmp(n + "cos_amp", x.cos_amp, y.cos_amp);
        d.cmp(n + "omega", x.omega, y.omega);
        d.cmp(n + "phase", x.phase, y.phase);
    }
    d.cmp("divergence.min_speed", a.divergence.min_speed, b.divergence.min_speed);
    d.cmp("divergence.min_airspeed", a.divergence.min_airspeed, b.divergence.min_airspeed);
    d.cmp("divergence.max_abs_theta", a.divergence.max_abs_theta, b.divergence.max_abs_theta);
    d.cmp("divergence.max_abs_altitude", a.divergence.max_abs_altitude, b.divergence.max_abs_altitude);
    d.cmp("uavs.size", a.uavs.size(), b.uavs.size());
    for (std::size_t i = 0; i < std::min(a.uavs.size(), b.uavs.size()); ++i) {
        const UavConfig &u = a.uavs[i], &v = b.uavs[i];
        const std::string n = "uavs[" + std::to_string(i) + "].";
        d.cmp(n + "id", u.id, v.id);
        d.cmp(n + "is_leader", u.is_leader, v.is_leader);
        d.cmp(n + "airframe.mass", u.airframe.mass, v.airframe.mass);
        d.cmp(n + "airframe.g", u.airframe.g, v.airframe.g);
        d.cmp(n + "airframe.rho", u.airframe.rho, v.airframe.rho);
        d.cmp(n + "airframe.cd0", u.airframe.cd0, v.airframe.cd0);
        d.cmp(n + "airframe.cl0", u.airframe.cl0, v.airframe.cl0);
        d.cmp(n + "airframe.cl_alpha", u.airframe.cl_alpha, v.airframe.cl_alpha);
        d.cmp(n + "airframe.wing_area", u.airframe.wing_area, v.airframe.wing_area);
        d.cmp(n + "airframe.span", u.airframe.span, v.airframe.span);
        d.cmp(n + "airframe.chord", u.airframe.chord, v.airframe.chord);
        d.cmp(n + "limits.thrust_min", u.limits.thrust_min, v.limits.thrust_min);
        d.cmp(n + "limits.thrust_max", u.limits.thrust_max, v.limits.thrust_max);
        d.cmp(n + "limits.alpha_min", u.limits.alpha_min, v.limits.alpha_min);
        d.cmp(n + "limits.alpha_max", u.limits.alpha_max, v.limits.alpha_max);
        d.cmp(n + "limits.phi_min", u.limits.phi_min, v.limits.phi_min);
        d.cmp(n + "limits.phi_max", u.limits.phi_max, v.limits.phi_max);
        d.vec(n + "initial.p", u.initial.p, v.initial.p);
        d.cmp(n + "initial.V", u.initial.V, v.initial.V);
        d.cmp(n + "initial.theta", u.initial.theta, v.initial.theta);
        d.cmp(n + "initial.psi", u.initial.psi, v.initial.psi);
        for (std::size_t j = 0; j < 3; ++j)
            d.fault(n + "actuator_faults[" + std::to_string(j) + "]", u.actuator_faults[j], v.actuator_faults[j]);
        for (std::size_t j = 0; j < 2; ++j)
            d.fault(n + "sensor_faults[" + std::to_string(j) + "]", u.sensor_faults[j], v.sensor_faults[j]);
        d.cmp(n + "formation.radius", u.formation.radius, v.formation.radius);
        d.cmp(n + "formation.omega", u.formation.omega, v.formation.omega);
        d.cmp(n + "formation.phase", u.formation.phase, v.formation.phase);
        d.cmp(n + "formation.height", u.formation.height, v.formation.height);
    }
    return d.out;
}

std::vector<std::string> diff_params(const fc_controller_params& a, const fc_controller_params& b)
{
    Diff d;
    auto names = [](Diff& x) {
        std::vector<std::string> n;
        for (const std::string& s : x.out) n.push_back(s.substr(0, s.find(':')));
        return n;
    };
    d.cmp("id", a.id, b.id);
    d.cmp("role", static_cast<int>(a.role), static_cast<int>(b.role));
    d.cmp("hears_target", a.hears_target, b.hears_target);
    d.cmp("target_weight", a.target_weight, b.target_weight);
    d.cmp("n_neighbours", a.n_neighbours, b.n_neighbours);
    auto nb = [](const fc_controller_params& p) {
        std::vector<std::pair<int, float>> v;
        for (int j = 0; j < p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j)
            v.emplace_back(p.neighbour_ids[j], p.neighbour_weights[j]);
        std::sort(v.begin(), v.end());
        return v;
    };
    if (nb(a) != nb(b)) d.out.push_back("neighbours: differ");
    d.cmp("max_neighbour_age", a.max_neighbour_age, b.max_neighbour_age);
    d.cmp("predict_neighbours", a.predict_neighbours, b.predict_neighbours);
    d.cmp("dt", a.dt, b.dt);
    d.cmp("formation.radius", a.formation.radius, b.formation.radius);
    d.cmp("formation.rate", a.formation.rate, b.formation.rate);
    d.cmp("formation.phase", a.formation.phase, b.formation.phase);
    d.cmp("formation.height", a.formation.height, b.formation.height);
    d.cmp("dfte.sigma0", a.dfte.sigma0, b.dfte.sigma0);
    d.cmp("dfte.kp", a.dfte.kp, b.dfte.kp);
    d.cmp("dfte.kv", a.dfte.kv, b.dfte.kv);
    d.cmp("dfte.use_offsets", a.dfte.use_offsets, b.dfte.use_offsets);
    d.cmp("fteso.kappa", a.fteso.kappa, b.fteso.kappa);
    d.cmp("fteso.k1", a.fteso.k1, b.fteso.k1);
    d.cmp("fteso.k2", a.fteso.k2, b.fteso.k2);
    d.cmp("fteso.k3", a.fteso.k3, b.fteso.k3);
    d.cmp("fteso.input", static_cast<int>(a.fteso.input), static_cast<int>(b.fteso.input));
    d.cmp("nitsm.beta1", a.nitsm.beta1, b.nitsm.beta1);
    d.cmp("nitsm.beta2", a.nitsm.beta2, b.nitsm.beta2);
    d.cmp("nitsm.l3", a.nitsm.l3, b.nitsm.l3);
    d.cmp("nitsm.l4", a.nitsm.l4, b.nitsm.l4);
    d.cmp("nitsm.integral", static_cast<int>(a.nitsm.integral), static_cast<int>(b.nitsm.integral));
    const fc_switching_params &s = a.switching, &t = b.switching;
    d.cmp("switching.law", static_cast<int>(s.law), static_cast<int>(t.law));
    d.cmp("switching.adaptation", static_cast<int>(s.adaptation), static_cast<int>(t.adaptation));
    d.cmp("switching.sigma1", s.sigma1, t.sigma1);
    d.cmp("switching.sigma2", s.sigma2, t.sigma2);
    d.cmp("switching.l1_init", s.l1_init, t.l1_init);
    d.cmp("switching.w1", s.w1, t.w1);
    d.cmp("switching.v1", s.v1, t.v1);
    d.cmp("switching.chi", s.chi, t.chi);
    d.cmp("switching.epsilon", s.epsilon, t.epsilon);
    d.cmp("switching.delta_s", s.delta_s, t.delta_s);
    d.cmp("switching.leak_rate", s.leak_rate, t.leak_rate);
    d.cmp("switching.l1_max", s.l1_max, t.l1_max);
    for (int j = 0; j < 4; ++j) d.cmp("switching.sta_k[" + std::to_string(j) + "]", s.sta_k[j], t.sta_k[j]);
    const fc_alloc_params &x = a.alloc, &y = b.alloc;
    d.cmp("alloc.mass", x.mass, y.mass);
    d.cmp("alloc.gravity", x.gravity, y.gravity);
    d.cmp("alloc.rho", x.rho, y.rho);
    d.cmp("alloc.wing_area", x.wing_area, y.wing_area);
    d.cmp("alloc.cl0", x.cl0, y.cl0);
    d.cmp("alloc.cl_alpha", x.cl_alpha, y.cl_alpha);
    d.cmp("alloc.cd0", x.cd0, y.cd0);
    d.cmp("alloc.chord", x.chord, y.chord);
    d.cmp("alloc.span", x.span, y.span);
    d.cmp("alloc.thrust_min", x.thrust_min, y.thrust_min);
    d.cmp("alloc.thrust_max", x.thrust_max, y.thrust_max);
    d.cmp("alloc.alpha_max", x.alpha_max, y.alpha_max);
    d.cmp("alloc.phi_max", x.phi_max, y.phi_max);
    d.cmp("alloc.mode", static_cast<int>(x.mode), static_cast<int>(y.mode));
    d.cmp("alloc.iterations", x.iterations, y.iterations);
    d.cmp("alloc.min_airspeed", x.min_airspeed, y.min_airspeed);
    d.cmp("alloc.trim_airspeed", x.trim_airspeed, y.trim_airspeed);
    return names(d);
}

std::string read_text(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string joined(const std::vector<std::string>& v)
{
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : "; ") + x;
    return s.empty() ? "(none)" : s;
}
