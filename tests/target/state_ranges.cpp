// state_ranges: the value ranges of every state and signal of the module, as seen in the
// canonical runs (cubic and planar, 200 s, all faults on) and in a Monte Carlo campaign
// (SPEC sec 4.4 on the cubic scenario), for docs/firmware.md's fixed-point table.
// The scenarios are the SITL's files (sitl/scenarios/cubic.toml, planar.toml: default
// controller), the swarm wired as the SITL wires it (tests/target/swarm.hpp).
//
// Monte Carlo draw of run r (seed = base seed + r, also the plant's gust seed): the
// distributions of the project's campaign (tools/fcswarm/campaign.py, draw_montecarlo),
// with this program's own generator; per UAV: C_D0, C_L0, C_L^alpha of the plant each
// x U(0.7, 1.3) (the controller keeps the nominal airframe); an actuator fault at onset
// U(0.05, 0.75) x duration with losses U(0, 30 / 25 / 25 %) and biases -U(0, 5) N /
// U(-2, 2) deg / U(-5, 5) deg; a sensor fault at its own onset U(0.05, 0.75) x duration
// with losses U(0, 20 %) and biases U(-5, 5) deg; fault rates as in the scenario file.
//
// usage: state_ranges CUBIC.toml PLANAR.toml [--runs N] [--seed S] [--threads T]
//        (markdown on stdout)
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fcswarm/plant.hpp"
#include "fcswarm/scenario.hpp"
#include "swarm.hpp"

using namespace fcswarm;

namespace {

struct Field {
    const char* name;
    const char* unit;
};

// Order of the fields in Ranges::max_abs (each the largest |component| of a 3-vector or a scalar).
const Field kFields[] = {
    {"sensors p (GNSS position)", "m"},
    {"sensors q (GNSS velocity)", "m/s"},
    {"sensors airspeed", "m/s"},
    {"sensors theta', psi'", "rad"},
    {"target p0", "m"},
    {"target q0", "m/s"},
    {"p~ (DFTE position estimate)", "m"},
    {"q~ (DFTE velocity estimate)", "m/s"},
    {"p^ (FTESO position)", "m"},
    {"q^ (FTESO velocity)", "m/s"},
    {"d^ (FTESO disturbance)", "m/s^2"},
    {"NITSM integral", "m/s"},
    {"s (sliding variable)", "m/s"},
    {"AESTW integral", "m/s^2"},
    {"l1 (adaptive gain)", "1"},
    {"l2", "1"},
    {"h (formation offset)", "m"},
    {"h' ", "m/s"},
    {"e_p = p - p~ (message)", "m"},
    {"e_q = q - q~ (message)", "m/s"},
    {"u_eq (equivalent control)", "m/s^2"},
    {"u_sw (switching control)", "m/s^2"},
    {"u (virtual control)", "m/s^2"},
    {"u_ach (achieved control)", "m/s^2"},
    {"T (thrust command)", "N"},
    {"alpha, phi (commands)", "rad"},
};
constexpr int kN = static_cast<int>(sizeof kFields / sizeof kFields[0]);

struct Ranges {
    double max_abs[kN] = {};
    long steps = 0;
    bool ok = true;
    void merge(const Ranges& o)
    {
        for (int f = 0; f < kN; ++f) max_abs[f] = std::max(max_abs[f], o.max_abs[f]);
        steps += o.steps;
    }
};

void note(Ranges& r, int f, float x) { r.max_abs[f] = std::max(r.max_abs[f], static_cast<double>(std::fabs(x))); }
void note3(Ranges& r, int f, const fc_vec3& v)
{
    for (float x : v.v) note(r, f, x);
}

// One run; false if the plant diverged (its ranges up to then are kept).
bool run(const Scenario& sc, Ranges& r, double duration_s)
{
    const PlantConfig& cfg = sc.plant;
    Plant plant(cfg);
    fcswarm_target::Swarm swarm(sc);
    const std::size_t n = plant.size();
    const auto steps = static_cast<std::uint32_t>(std::lround(duration_s / cfg.dt));
    std::vector<Eigen::Vector3d> commands(n);
    std::vector<fc_neighbour_msg> out(n);
    for (std::uint32_t k = 0; k < steps; ++k) {
        const Kinematics tgt = target_at(cfg.target, plant.time());
        for (std::size_t i = 0; i < n; ++i) {
            const fc_sensors s = fcswarm_target::sensors_of(plant, i, k, swarm.params[i].hears_target, tgt);
            const std::vector<fc_neighbour_msg> in = swarm.inbox(i, k);
            fc_telemetry t;
            std::memset(&t, 0, sizeof t);
            const fc_command c = fc_controller_step(&swarm.ctl[i], &s, in.data(), static_cast<int>(in.size()), &t);
            fc_controller_message(&swarm.ctl[i], &out[i]);
            commands[i] = Eigen::Vector3d(c.thrust, c.alpha, c.phi);
            const fc_controller& x = swarm.ctl[i];
            int f = 0;
            note3(r, f++, s.p);
            note3(r, f++, s.q);
            note(r, f++, s.airspeed);
            note(r, f, s.theta);
            note(r, f++, s.psi);
            if (s.target_valid) {
                note3(r, f, s.target_p);
                note3(r, f + 1, s.target_q);
            }
            f += 2;
            note3(r, f++, x.dfte.p_est);
            note3(r, f++, x.dfte.q_est);
            note3(r, f++, x.fteso.p_hat);
            note3(r, f++, x.fteso.q_hat);
            note3(r, f++, x.fteso.d_hat);
            note3(r, f++, x.nitsm.integral);
            note3(r, f++, t.s);
            note3(r, f++, x.switching.integral);
            note3(r, f++, x.switching.l1);
            note3(r, f++, x.switching.l2);
            note3(r, f++, out[i].h);
            note3(r, f++, out[i].h_dot);
            note3(r, f++, out[i].e_p);
            note3(r, f++, out[i].e_q);
            note3(r, f++, t.u_eq);
            note3(r, f++, t.u_sw);
            note3(r, f++, t.u);
            note3(r, f++, t.u_ach);
            note(r, f++, c.thrust);
            note(r, f, c.alpha);
            note(r, f++, c.phi);
        }
        swarm.prev = out;
        ++r.steps;
        try {
            plant.step(commands);
        } catch (const PlantDiverged&) {
            return false;
        }
    }
    return true;
}

Scenario monte_carlo(const Scenario& base, std::uint64_t seed)
{
    Scenario sc = base;
    PlantConfig& cfg = sc.plant;
    cfg.seed = seed;
    std::mt19937_64 g(seed);
    auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
    const double T = base.duration_s;
    for (UavConfig& c : cfg.uavs) {
        c.airframe.cd0 *= u(0.7, 1.3);
        c.airframe.cl0 *= u(0.7, 1.3);
        c.airframe.cl_alpha *= u(0.7, 1.3);
        const double ta = u(0.05, 0.75) * T, ts = u(0.05, 0.75) * T;
        const double act_loss[3] = {0.30, 0.25, 0.25};
        const double act_bias[3] = {-u(0.0, 5.0), deg(u(-2.0, 2.0)), deg(u(-5.0, 5.0))};
        for (int j = 0; j < 3; ++j) {
            FaultSchedule& f = c.actuator_faults[static_cast<std::size_t>(j)];
            f.enabled = true;
            f.onset = ta;
            f.eta_min = 1.0 - u(0.0, act_loss[j]);
            f.bias = act_bias[j];
        }
        for (int j = 0; j < 2; ++j) {
            FaultSchedule& f = c.sensor_faults[static_cast<std::size_t>(j)];
            f.enabled = true;
            f.onset = ts;
            f.eta_min = 1.0 - u(0.0, 0.20);
            f.bias = deg(u(-5.0, 5.0));
        }
    }
    return sc;
}

std::string qformat(double max_abs)
{
    // signed 32-bit Qm.n covering twice the largest magnitude seen
    int m = 0;
    while (std::ldexp(1.0, m) < 2.0 * max_abs && m < 31) ++m;
    char b[64];
    std::snprintf(b, sizeof b, "Q%d.%d (lsb %.1e)", m, 31 - m, std::ldexp(1.0, -(31 - m)));
    return b;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: state_ranges CUBIC.toml PLANAR.toml [--runs N] [--seed S] [--threads T]\n");
        return 2;
    }
    int runs = 500, threads = 2;
    std::uint64_t seed = 1000;
    const Scenario cubic_sc = load_scenario(argv[1]), planar_sc = load_scenario(argv[2]);
    for (int a = 3; a + 1 < argc; a += 2) {
        if (!std::strcmp(argv[a], "--runs")) runs = std::atoi(argv[a + 1]);
        else if (!std::strcmp(argv[a], "--seed")) seed = std::strtoull(argv[a + 1], nullptr, 10);
        else if (!std::strcmp(argv[a], "--threads")) threads = std::max(1, std::atoi(argv[a + 1]));
    }
    Ranges cubic, planar, mc;
    std::vector<Ranges> per_run(static_cast<std::size_t>(std::max(runs, 0)));
    const bool cubic_ok = run(cubic_sc, cubic, cubic_sc.duration_s);
    const bool planar_ok = run(planar_sc, planar, planar_sc.duration_s);
    std::atomic<int> next{0}, diverged{0};
    std::mutex mu;
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&] {
            for (int r; (r = next++) < runs;) {
                Ranges one;
                const bool ok = run(monte_carlo(cubic_sc, seed + static_cast<std::uint64_t>(r)), one,
                                    cubic_sc.duration_s);
                std::lock_guard<std::mutex> lock(mu);
                one.ok = ok;
                if (ok) mc.merge(one);
                per_run[static_cast<std::size_t>(r)] = one;
                if (!ok) ++diverged;
            }
        });
    }
    for (std::thread& t : pool) t.join();

    std::printf("Largest |value| of any component, any UAV, any step (default controller, dt = 0.01 s, "
                "200 s, all faults on): cubic%s, planar%s, Monte Carlo %d runs on the cubic "
                "scenario (seeds %llu..%llu), over the %d runs whose plant did not diverge.\n",
                cubic_ok ? "" : " (diverged)", planar_ok ? "" : " (diverged)", runs,
                static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + static_cast<std::uint64_t>(runs) - 1),
                runs - diverged.load());
    std::printf("Diverged (PlantDiverged): %d runs", diverged.load());
    {
        int shown = 0;
        for (std::size_t r = 0; r < per_run.size(); ++r)
            if (!per_run[r].ok && shown++ < 10)
                std::printf("%s%llu", shown == 1 ? ", seeds " : " ", static_cast<unsigned long long>(seed + r));
        if (shown > 10) std::printf(" ...");
    }
    std::printf(".\n\n");
    std::printf("| state / signal | unit | cubic | planar | Monte Carlo: median run / worst run "
                "| 32-bit Q format (2x the worst) |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (int f = 0; f < kN; ++f) {
        const double worst = std::max({cubic.max_abs[f], planar.max_abs[f], mc.max_abs[f]});
        std::vector<double> xs;
        for (const Ranges& one : per_run)
            if (one.ok) xs.push_back(one.max_abs[f]);
        std::sort(xs.begin(), xs.end());
        const double median = xs.empty() ? 0.0 : xs[xs.size() / 2];
        std::printf("| %s | %s | %.4g | %.4g | %.4g / %.4g | %s |\n", kFields[f].name, kFields[f].unit,
                    cubic.max_abs[f], planar.max_abs[f], median, mc.max_abs[f], qformat(worst).c_str());
    }
    return 0;
}
