// The Plant as a whole: divergence reports, validation messages, command checks, step
// order, determinism, target and formation kinematics, canonical configurations.
#include <cmath>
#include <functional>
#include <cstring>
#include <string>

#include "plant_test.hpp"

using namespace fcswarm;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Message of the std::invalid_argument that building a Plant from cfg throws ("" if none).
std::string construction_error(const PlantConfig& cfg)
{
    try {
        Plant p(cfg);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

void expect_error(const PlantConfig& cfg, const std::string& expected)
{
    const std::string got = construction_error(cfg);
    ck_assert_msg(got == expected, "expected \"%s\", got \"%s\"", expected.c_str(), got.c_str());
}

// UAV 4 trimmed at 20 m/s, and after it one UAV per id in steep with no thrust and full
// negative angle of attack: negative lift noses them over past -85 deg. The commands in
// cmd, in config order.
PlantConfig nose_over(const std::vector<int>& steep_ids, std::vector<Eigen::Vector3d>& cmd)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    cfg.uavs[0].id = 4;
    const Trim tr = trim(cfg.uavs[0].airframe, 20.0);
    cmd = {Eigen::Vector3d(tr.thrust, tr.alpha, 0.0)};
    for (int id : steep_ids) {
        UavConfig steep = cfg.uavs[0];
        steep.id = id;
        cfg.uavs.push_back(steep);
        cmd.emplace_back(0.0, -deg(12.0), 0.0);
    }
    return cfg;
}

}  // namespace

START_TEST(test_divergence_reports_uav_and_time)
{
    std::vector<Eigen::Vector3d> cmd;
    const PlantConfig cfg = nose_over({7}, cmd);
    Plant plant(cfg);
    bool caught = false;
    std::int64_t k_before = 0;
    try {
        for (int k = 0; k < 1000; ++k) {
            k_before = plant.step_index();
            plant.step(cmd);
        }
    } catch (const PlantDiverged& e) {
        caught = true;
        ck_assert_int_eq(e.uav_id, 7);
        ck_assert_msg(e.time > 0.2 && e.time < 2.0, "diverged at %g s", e.time);
        ck_assert_int_eq(e.step, k_before + 1);
        ck_assert_double_eq_tol(e.time, static_cast<double>(e.step) * cfg.dt, 1e-12);
        ck_assert_str_eq(e.quantity.c_str(), "theta");
        ck_assert(e.value < -deg(85.0));
        const std::string msg = e.what();
        ck_assert_msg(contains(msg, "uav 7") && contains(msg, "t = "), "message: %s", msg.c_str());
    }
    ck_assert(caught);
    // The plant stayed at the last valid step; truth of that step is readable; it stays stopped.
    ck_assert_int_eq(plant.step_index(), k_before);
    ck_assert(plant.divergence().has_value());
    ck_assert_int_eq(plant.truth(1).step, k_before);
    ck_assert(std::isfinite(plant.state(1).V) && plant.state(1).V > 1.0);
    bool again = false;
    try {
        plant.step(cmd);
    } catch (const PlantDiverged& e) {
        again = e.uav_id == 7;
    }
    ck_assert(again);
}
END_TEST

// begin_step / step_uav / end_step (the batch's threads) are step(): UAVs stepped in any
// order give the same bits, and the divergence reported is the first UAV's in config
// order, not the first one stepped.
START_TEST(test_step_by_uav_in_any_order_is_step)
{
    std::vector<Eigen::Vector3d> cmd;
    const PlantConfig cfg = nose_over({7, 9}, cmd);  // 7 and 9 diverge at the same step
    Plant whole(cfg), parts(cfg);
    int steps = 0, caught = 0;
    for (; steps < 1000 && caught == 0; ++steps) {
        std::vector<UavTruth> a, b;
        int id_a = 0, id_b = 0;
        try {
            a = whole.step(cmd);
        } catch (const PlantDiverged& e) {
            id_a = e.uav_id;
        }
        try {
            parts.begin_step(cmd);
            for (std::size_t i = cfg.uavs.size(); i-- > 0;) parts.step_uav(i);
            b = parts.end_step();
        } catch (const PlantDiverged& e) {
            id_b = e.uav_id;
        }
        ck_assert_int_eq(id_a, id_b);
        caught = id_a;
        if (caught) break;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const double fa[] = {a[i].p[0], a[i].p[2], a[i].V, a[i].theta, a[i].q_dot[0], a[i].q_dot[2], a[i].lift};
            const double fb[] = {b[i].p[0], b[i].p[2], b[i].V, b[i].theta, b[i].q_dot[0], b[i].q_dot[2], b[i].lift};
            ck_assert_msg(std::memcmp(fa, fb, sizeof fa) == 0, "step %d uav %zu differs", steps, i);
            ck_assert(std::memcmp(&whole.state(i).V, &parts.state(i).V, sizeof(double)) == 0);
        }
    }
    ck_assert_int_eq(caught, 7);
    ck_assert_int_eq(whole.step_index(), parts.step_index());
    ck_assert(steps > 10);
}
END_TEST

// The parts out of order are refused, and nothing is committed: a UAV not stepped would
// otherwise take the state an earlier step left in the staging area.
START_TEST(test_step_by_uav_misuse_is_refused)
{
    std::vector<Eigen::Vector3d> cmd;
    const PlantConfig cfg = nose_over({7}, cmd);
    Plant plant(cfg);
    auto refused = [](const std::function<void()>& f, const char* part) {
        try {
            f();
        } catch (const std::logic_error& e) {
            return std::string(e.what()).find(part) != std::string::npos;
        }
        return false;
    };
    ck_assert(refused([&] { plant.step_uav(0); }, "no step begun"));
    ck_assert(refused([&] { plant.end_step(); }, "no step begun"));
    plant.step(cmd);  // a whole step: the staging area now holds every UAV's step 1
    plant.begin_step(cmd);
    plant.step_uav(0);
    ck_assert(refused([&] { plant.step_uav(0); }, "stepped twice"));
    ck_assert(refused([&] { plant.step_uav(2); }, "no such UAV index"));
    ck_assert(refused([&] { plant.end_step(); }, "uav 7 not stepped"));
    ck_assert_int_eq(plant.step_index(), 1);  // nothing committed
    plant.step_uav(1);
    plant.end_step();
    ck_assert_int_eq(plant.step_index(), 2);
}
END_TEST

START_TEST(test_divergence_altitude_bound)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    cfg.uavs[0].initial.theta = deg(30.0);
    cfg.divergence.max_abs_altitude = 120.0;
    const Trim tr = trim(cfg.uavs[0].airframe, 20.0);
    Plant plant(cfg);
    try {
        run_steps(plant, {Eigen::Vector3d(25.0, tr.alpha, 0.0)}, 1000);
        ck_abort_msg("no divergence reported");
    } catch (const PlantDiverged& e) {
        ck_assert_str_eq(e.quantity.c_str(), "altitude");
        ck_assert_int_eq(e.uav_id, 1);
        ck_assert_msg(e.time > 0.8 && e.time < 3.0, "t = %g", e.time);
        ck_assert(e.value > 120.0);
    }
}
END_TEST

START_TEST(test_command_checks)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    Plant plant(cfg);
    const UavState before = plant.state(0);
    bool size_err = false, nan_err = false;
    try {
        plant.step({});
    } catch (const std::invalid_argument&) {
        size_err = true;
    }
    try {
        plant.step({Eigen::Vector3d(2.0, std::nan(""), 0.0)});
    } catch (const std::invalid_argument& e) {
        nan_err = contains(e.what(), "uav 1") && contains(e.what(), "alpha");
    }
    ck_assert(size_err && nan_err);
    ck_assert_int_eq(plant.step_index(), 0);
    ck_assert(plant.state(0).p == before.p && !plant.has_truth());
    bool logic = false;
    try {
        (void)plant.truth(0);
    } catch (const std::logic_error&) {
        logic = true;
    }
    ck_assert(logic);
}
END_TEST

START_TEST(test_validation_messages)
{
    const PlantConfig good = canonical_cubic_config();
    expect_error(good, "");

    PlantConfig c = good;
    c.uavs[2].limits.thrust_max = c.uavs[2].limits.thrust_min;
    expect_error(c, "uav 3: limits.thrust_max must be > thrust_min");
    c = good;
    c.dt = 0.0;
    expect_error(c, "dt must be > 0");
    c = good;
    c.substeps = 0;
    expect_error(c, "substeps must be >= 1");
    c = good;
    c.uavs[1].actuator_faults[0].eta_min = 1.5;
    expect_error(c, "uav 2: actuator_faults[0].eta_min must be in [0, 1]");
    c = good;
    c.uavs[4].airframe.mass = -1.0;
    expect_error(c, "uav 5: airframe.mass must be > 0");
    c = good;
    c.uavs[5].id = 3;
    ck_assert(contains(construction_error(c), "uavs[5]: id duplicates"));
    c = good;
    c.uavs[9].formation.radius = 10.0;  // uav 10 is a follower
    ck_assert(contains(construction_error(c), "uav 10: formation must be zero for a follower"));
    c = good;
    c.uavs[0].limits.phi_max = deg(95.0);
    expect_error(c, "uav 1: limits.phi_max must be < pi/2");
    c = good;
    c.uavs[6].initial.V = 0.5;
    ck_assert(contains(construction_error(c), "uav 7: initial state invalid: V = 0.5"));
    c = good;
    c.wind.min_altitude = 0.0;
    expect_error(c, "wind.min_altitude must be > 0");
    c = good;
    c.uavs.clear();
    expect_error(c, "uavs must not be empty");
}
END_TEST

// Order within a step: truth(k) holds the state at t_k and sensors(k) agree with it.
START_TEST(test_step_order)
{
    PlantConfig cfg = canonical_cubic_config();
    Plant plant(cfg);
    std::vector<Eigen::Vector3d> cmd;
    for (const UavConfig& u : cfg.uavs) {
        const Trim tr = trim(u.airframe, u.initial.V, u.initial.p[1], cfg.wind);
        cmd.emplace_back(tr.thrust, tr.alpha, 0.0);
    }
    for (int k = 0; k < 5; ++k) {
        std::vector<Sensors> s;
        std::vector<UavState> x;
        for (std::size_t i = 0; i < plant.size(); ++i) {
            s.push_back(plant.sensors(i));
            x.push_back(plant.state(i));
        }
        const double t = plant.time();
        const std::vector<UavTruth>& rec = plant.step(cmd);
        ck_assert_int_eq(plant.step_index(), k + 1);
        for (std::size_t i = 0; i < plant.size(); ++i) {
            ck_assert_int_eq(rec[i].step, k);
            ck_assert(rec[i].t == t && rec[i].id == cfg.uavs[i].id);
            ck_assert(rec[i].p == x[i].p && rec[i].V == x[i].V && rec[i].psi == x[i].psi);
            ck_assert(rec[i].q == s[i].q && rec[i].airspeed == s[i].airspeed);
            ck_assert(rec[i].mu_cmd == cmd[i]);
            ck_assert(!(plant.state(i).p == x[i].p));
        }
    }
}
END_TEST

namespace {

std::vector<UavTruth> run_canonical(std::uint64_t seed, int steps)
{
    PlantConfig cfg = canonical_planar_config();
    cfg.seed = seed;
    Plant plant(cfg);
    std::vector<Eigen::Vector3d> cmd;
    for (const UavConfig& u : cfg.uavs) {
        const Trim tr = trim(u.airframe, u.initial.V, u.initial.p[1], cfg.wind);
        cmd.emplace_back(tr.thrust, tr.alpha, deg(5.0) * (u.id % 3 - 1));
    }
    return run_steps(plant, cmd, steps);
}

}  // namespace

START_TEST(test_determinism)
{
    const std::vector<UavTruth> a = run_canonical(42, 300);
    const std::vector<UavTruth> b = run_canonical(42, 300);
    const std::vector<UavTruth> c = run_canonical(43, 300);
    ck_assert_int_eq(static_cast<int>(a.size()), 12);
    int differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        // Bit-identical: compare the bytes of every double.
        const double fa[] = {a[i].p[0], a[i].p[1], a[i].p[2], a[i].V, a[i].theta, a[i].psi, a[i].q_dot[0],
                             a[i].q_dot[1], a[i].q_dot[2], a[i].wind_gust, a[i].airspeed};
        const double fb[] = {b[i].p[0], b[i].p[1], b[i].p[2], b[i].V, b[i].theta, b[i].psi, b[i].q_dot[0],
                             b[i].q_dot[1], b[i].q_dot[2], b[i].wind_gust, b[i].airspeed};
        ck_assert(std::memcmp(fa, fb, sizeof fa) == 0);
        differ += a[i].p != c[i].p;
    }
    ck_assert_int_eq(differ, 12);  // another seed, other gusts
}
END_TEST

START_TEST(test_target_and_formation_derivatives)
{
    const PlantConfig cfgs[2] = {canonical_cubic_config(), canonical_planar_config()};
    const double h = 1e-3;
    for (const PlantConfig& cfg : cfgs)
        for (double t : {0.0, 37.3, 150.0}) {
            const Kinematics k = target_at(cfg.target, t);
            const Kinematics kp = target_at(cfg.target, t + h), km = target_at(cfg.target, t - h);
            ck_assert(max_abs_diff(k.v, (kp.p - km.p) / (2 * h)) < 1e-4);
            ck_assert(max_abs_diff(k.a, (kp.v - km.v) / (2 * h)) < 1e-6);
            for (const UavConfig& u : cfg.uavs) {
                const Kinematics f = formation_at(u.formation, u.is_leader, t);
                const Kinematics fp = formation_at(u.formation, u.is_leader, t + h);
                const Kinematics fm = formation_at(u.formation, u.is_leader, t - h);
                ck_assert(max_abs_diff(f.v, (fp.p - fm.p) / (2 * h)) < 1e-4);
                ck_assert(max_abs_diff(f.a, (fp.v - fm.v) / (2 * h)) < 1e-6);
            }
        }
}
END_TEST

START_TEST(test_canonical_configs)
{
    static const double p0[12][3] = {
        {-151, 11, 1747}, {-1271, 11, 1677}, {-1216, 24, 830}, {-509, 27, 957},
        {-371, 24, 1485}, {-920, 29, 1482},  {-1148, 29, 865}, {-478, 30, 1184},
        {-915, 23, 1329}, {-528, 11, 1141},  {-628, 22, 1498}, {-923, 17, 1359},
    };
    const PlantConfig cubic = canonical_cubic_config();
    const PlantConfig planar = canonical_planar_config();
    for (const PlantConfig* cfg : {&cubic, &planar}) {
        ck_assert_int_eq(static_cast<int>(cfg->uavs.size()), 12);
        ck_assert(cfg->dt == 0.01 && cfg->substeps == 1);
        ck_assert(cfg->wind.shear_enabled && cfg->wind.gust_enabled && cfg->disturbance.enabled);
        for (int i = 0; i < 12; ++i) {
            const UavConfig& u = cfg->uavs[static_cast<std::size_t>(i)];
            ck_assert_int_eq(u.id, i + 1);
            ck_assert(u.is_leader == (i < 8));
            for (int j = 0; j < 3; ++j) ck_assert(u.initial.p[j] == p0[i][j]);
            ck_assert(u.initial.V == 20.0 && u.initial.theta == 0.0 && u.initial.psi == 0.0);
            ck_assert(u.limits.thrust_min == 0.0 && u.limits.thrust_max == 25.0);
            ck_assert_double_eq_tol(u.limits.alpha_max, deg(12.0), 1e-15);
            ck_assert_double_eq_tol(u.limits.phi_min, -deg(60.0), 1e-15);
            ck_assert_double_eq_tol(u.airframe.cl_alpha, 0.4 * 180.0 / kPi, 1e-12);  // 22.918 / rad
            ck_assert(u.actuator_faults[0].enabled && u.actuator_faults[0].onset == 60.0);
            ck_assert(u.sensor_faults[1].enabled && u.sensor_faults[1].onset == 120.0);
        }
    }
    // Table 4 at t = 0.
    Kinematics k = target_at(cubic.target, 0.0);
    ck_assert(max_abs_diff(k.p, Eigen::Vector3d(1500 * std::sin(-kPi / 6), 50, 1500 * std::cos(-kPi / 6))) < 1e-12);
    ck_assert(max_abs_diff(k.v, Eigen::Vector3d(30 * std::cos(-kPi / 6), 1, -30 * std::sin(-kPi / 6))) < 1e-12);
    k = target_at(cubic.target, 100.0);  // E2: v_z0 = -30 sin(0.02 t - pi/6)
    ck_assert_double_eq_tol(k.v[2], -30 * std::sin(0.02 * 100.0 - kPi / 6), 1e-12);
    ck_assert_double_eq_tol(k.p[1], 150.0, 1e-12);
    k = target_at(planar.target, 0.0);
    ck_assert(max_abs_diff(k.p, Eigen::Vector3d(-600, 0, 1500)) < 1e-12);
    ck_assert(max_abs_diff(k.v, Eigen::Vector3d(8, 0, 22)) < 1e-12);
    k = target_at(planar.target, 40.0);
    ck_assert_double_eq_tol(k.p[0], 600 * std::sin(2.0 - kPi / 2) + 320, 1e-10);
    ck_assert_double_eq_tol(k.p[2], 600 * std::cos(2.0 - kPi / 2) - 320 + 1500, 1e-10);

    // Formation rings at t = 10 s.
    const double t = 10.0;
    for (int i = 1; i <= 12; ++i) {
        const UavConfig& uc = cubic.uavs[static_cast<std::size_t>(i - 1)];
        const UavConfig& up = planar.uavs[static_cast<std::size_t>(i - 1)];
        const Kinematics hc = formation_at(uc.formation, uc.is_leader, t);
        const Kinematics hp = formation_at(up.formation, up.is_leader, t);
        if (i <= 8) {
            const double ac = 0.02 * t + (2 * i - 1) * kPi / 4;
            ck_assert(max_abs_diff(hc.p, Eigen::Vector3d(500 * std::cos(ac), i <= 4 ? 25 : -25, 500 * std::sin(ac))) <
                      1e-12);
            const double ap = 0.02 * t + kPi / 2 + (i - 1) * kPi / 4;  // E3 octagon
            ck_assert(max_abs_diff(hp.p, Eigen::Vector3d(400 * std::cos(ap), 50, 400 * std::sin(ap))) < 1e-12);
        } else {
            ck_assert(hc.p.isZero(0.0) && hc.v.isZero(0.0) && hp.p.isZero(0.0) && hp.a.isZero(0.0));
        }
    }

    // The plant's truth at step 0 carries them.
    Plant plant(cubic);
    const std::vector<Eigen::Vector3d> cmd(12, Eigen::Vector3d(2.0, deg(2.4), 0.0));
    const std::vector<UavTruth>& r = plant.step(cmd);
    ck_assert(max_abs_diff(r[0].p0, Eigen::Vector3d(-750, 50, 1500 * std::cos(kPi / 6))) < 1e-9);
    ck_assert(max_abs_diff(r[0].h, Eigen::Vector3d(500 * std::cos(kPi / 4), 25, 500 * std::sin(kPi / 4))) < 1e-9);
    ck_assert(r[11].h.isZero(0.0));
    ck_assert(max_abs_diff(r[11].p, Eigen::Vector3d(-923, 17, 1359)) == 0.0);
    // d_w of sec 4.1 at t = 0 for UAV i: g [0.1 cos((i-1)pi/6), 0.15 cos(.), 0.15 sin(.)].
    for (int i = 1; i <= 12; ++i) {
        const double ph = (i - 1) * kPi / 6;
        const Eigen::Vector3d dw = 9.81 * Eigen::Vector3d(0.1 * std::cos(ph), 0.15 * std::cos(ph), 0.15 * std::sin(ph));
        ck_assert(max_abs_diff(r[static_cast<std::size_t>(i - 1)].d_w, dw) < 1e-12);
    }
}
END_TEST

Suite* plant_suite()
{
    Suite* s = suite_create("plant");
    TCase* tc = tcase_create("plant");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_divergence_reports_uav_and_time);
    tcase_add_test(tc, test_divergence_altitude_bound);
    tcase_add_test(tc, test_command_checks);
    tcase_add_test(tc, test_validation_messages);
    tcase_add_test(tc, test_step_order);
    tcase_add_test(tc, test_determinism);
    tcase_add_test(tc, test_step_by_uav_in_any_order_is_step);
    tcase_add_test(tc, test_step_by_uav_misuse_is_refused);
    tcase_add_test(tc, test_target_and_formation_derivatives);
    tcase_add_test(tc, test_canonical_configs);
    suite_add_tcase(s, tc);
    return s;
}
