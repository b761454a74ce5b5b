// Flight mechanics: trim, energy and pitch responses, the q' identity of SPEC sec 1,
// and the RK4 convergence order.
#include <cmath>

#include "plant_test.hpp"

using namespace fcswarm;

namespace {

std::vector<Eigen::Vector3d> trim_command(const PlantConfig& cfg)
{
    const UavConfig& u = cfg.uavs[0];
    const Trim tr = trim(u.airframe, u.initial.V, u.initial.p[1], cfg.wind);
    return {Eigen::Vector3d(tr.thrust, tr.alpha, 0.0)};
}

}  // namespace

// SPEC sec 1's check: level flight at 20 m/s needs C_L ~ 1, alpha ~ 2.35 deg.
START_TEST(test_trim_values)
{
    const Airframe af;
    const Trim tr = trim(af, 20.0);
    ck_assert_double_eq_tol(tr.alpha / kDegToRad, 2.35, 0.05);
    ck_assert(tr.thrust > 1.0 && tr.thrust < 3.0);
    // Both balances hold to rounding.
    const AeroForces f = aero_forces(af, 20.0, tr.alpha);
    ck_assert_double_eq_tol(f.lift + tr.thrust * std::sin(tr.alpha), af.mass * af.g, 1e-12);
    ck_assert_double_eq_tol(tr.thrust * std::cos(tr.alpha), f.drag, 1e-12);
    // Far too slow to trim within |alpha| <= 0.5 rad.
    bool threw = false;
    try {
        (void)trim(af, 3.0);
    } catch (const std::domain_error&) {
        threw = true;
    }
    ck_assert(threw);
}
END_TEST

START_TEST(test_trim_level_flight_holds)
{
    // Everything off: the trim is an exact equilibrium of eq (2).
    PlantConfig cfg = quiet_single_uav(100.0);
    Plant plant(cfg);
    run_steps(plant, trim_command(cfg), 2000);  // 20 s
    const UavState& x = plant.state(0);
    ck_assert_double_eq_tol(plant.time(), 20.0, 1e-9);
    ck_assert_double_eq_tol(x.p[1], 100.0, 1e-6);
    ck_assert_double_eq_tol(x.V, 20.0, 1e-9);
    ck_assert_double_eq_tol(x.theta, 0.0, 1e-10);
    ck_assert_double_eq_tol(x.psi, 0.0, 1e-12);
    ck_assert_double_eq_tol(x.p[0], 400.0, 1e-6);  // flew 20 s at 20 m/s along +x (psi = 0)
    ck_assert_double_eq_tol(x.p[2], 0.0, 1e-9);
}
END_TEST

START_TEST(test_trim_level_flight_with_shear)
{
    // The shear is constant at constant altitude, so the wind-aware trim holds too.
    PlantConfig cfg = quiet_single_uav(80.0);
    cfg.wind.shear_enabled = true;
    Plant plant(cfg);
    run_steps(plant, trim_command(cfg), 2000);
    ck_assert_double_eq_tol(plant.state(0).p[1], 80.0, 1e-6);
    ck_assert_double_eq_tol(plant.state(0).V, 20.0, 1e-9);
}
END_TEST

START_TEST(test_thrust_step_changes_energy)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    const Eigen::Vector3d trim_cmd = trim_command(cfg)[0];
    const double g = cfg.uavs[0].airframe.g;
    const double e0 = energy(cfg.uavs[0].initial, g);
    for (int sign = -1; sign <= 1; sign += 2) {
        Plant plant(cfg);
        // Up: +3 N; down: thrust to 0.
        const Eigen::Vector3d cmd(sign > 0 ? trim_cmd[0] + 3.0 : 0.0, trim_cmd[1], 0.0);
        const std::vector<UavTruth> first = plant.step({cmd});
        // dE/dt = q . q' + g q_y at step 0, from the recorded truth.
        const double rate = first[0].q.dot(first[0].q_dot) + g * first[0].q[1];
        ck_assert_msg(sign * rate > 0.1, "sign %d: dE/dt = %g", sign, rate);
        run_steps(plant, {cmd}, 499);  // 5 s
        const double e1 = energy(plant.state(0), g);
        ck_assert_msg(sign * (e1 - e0) > 5.0, "sign %d: E %g -> %g", sign, e0, e1);
    }
}
END_TEST

START_TEST(test_alpha_step_pitches)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    const Eigen::Vector3d trim_cmd = trim_command(cfg)[0];
    for (int sign = -1; sign <= 1; sign += 2) {
        Plant plant(cfg);
        const Eigen::Vector3d cmd(trim_cmd[0], trim_cmd[1] + sign * deg(1.0), 0.0);
        run_steps(plant, {cmd}, 50);  // 0.5 s
        const double theta = plant.state(0).theta;
        ck_assert_msg(sign * theta > 1e-3, "alpha step %+d deg: theta = %g rad", sign, theta);
    }
}
END_TEST

START_TEST(test_bank_turns)
{
    // psi' = -(L + T sin a) sin(phi) / (m V cos theta): positive bank lowers psi.
    PlantConfig cfg = quiet_single_uav(100.0);
    const Eigen::Vector3d trim_cmd = trim_command(cfg)[0];
    Plant plant(cfg);
    run_steps(plant, {Eigen::Vector3d(trim_cmd[0], trim_cmd[1], deg(20.0))}, 100);
    ck_assert(plant.state(0).psi < -0.05);
}
END_TEST

// SPEC sec 1: q' = R [(T cos a - D)/m - g sin th, (L + T sin a) cos phi/m - g cos th,
// (L + T sin a) sin phi/m] (+ R d_w for the E11 disturbance), checked against the
// recorded q' and against a finite difference of q over a tiny step.
START_TEST(test_q_dot_identity)
{
    for (int with_disturbance = 0; with_disturbance <= 1; ++with_disturbance) {
        PlantConfig cfg = quiet_single_uav(150.0);
        cfg.wind.shear_enabled = true;
        cfg.wind.gust_enabled = true;
        cfg.disturbance.enabled = with_disturbance != 0;
        UavConfig& u = cfg.uavs[0];
        u.id = 5;
        u.initial.V = 23.0;
        u.initial.theta = 0.15;
        u.initial.psi = 2.0;
        u.actuator_faults = table3_actuator_faults();
        for (FaultSchedule& f : u.actuator_faults) f.onset = -0.7;  // faults active from t = 0
        cfg.dt = 1e-6;
        Plant plant(cfg);
        const Eigen::Vector3d cmd(6.0, 0.05, 0.4);
        const UavTruth r = plant.step({cmd})[0];

        const Airframe& af = u.airframe;
        const double T = r.mu[0], a = r.mu[1], phi = r.mu[2];
        const double qbar = 0.5 * af.rho * r.airspeed * r.airspeed;
        const double cl = af.cl0 + af.cl_alpha * a;
        const double L = cl * qbar * af.wing_area;
        const double D = (af.cd0 + af.chord / (kPi * af.span) * cl * cl) * qbar * af.wing_area;
        const double th = r.theta, ps = r.psi;
        Eigen::Matrix3d R;  // eq (12)
        R << std::cos(th) * std::cos(ps), -std::sin(th) * std::cos(ps), std::sin(ps),
             std::sin(th), std::cos(th), 0.0,
             -std::cos(th) * std::sin(ps), std::sin(th) * std::sin(ps), std::cos(ps);
        const Eigen::Vector3d f((T * std::cos(a) - D) / af.mass - af.g * std::sin(th),
                                (L + T * std::sin(a)) * std::cos(phi) / af.mass - af.g * std::cos(th),
                                (L + T * std::sin(a)) * std::sin(phi) / af.mass);
        const Eigen::Vector3d identity = R * f + R * r.d_w;
        ck_assert_msg(r.q_dot.norm() > 1.0, "degenerate case");
        ck_assert_msg(max_abs_diff(r.q_dot, identity) < 1e-12, "identity off by %g",
                      max_abs_diff(r.q_dot, identity));
        // The applied input really is the faulty one.
        ck_assert(std::fabs(r.mu[0] - cmd[0]) > 0.1);

        const Eigen::Vector3d q1 = earth_velocity(plant.state(0).V, plant.state(0).theta, plant.state(0).psi);
        const Eigen::Vector3d fd = (q1 - r.q) / cfg.dt;
        ck_assert_msg(max_abs_diff(fd, r.q_dot) < 1e-4, "finite difference off by %g", max_abs_diff(fd, r.q_dot));
        // And p' = q over the same step.
        const Eigen::Vector3d pd = (plant.state(0).p - r.p) / cfg.dt;
        ck_assert(max_abs_diff(pd, r.q) < 1e-4);
    }
}
END_TEST

namespace {

// A 10 s manoeuvre (climbing turn, shear and disturbance on, gust off).
UavState manoeuvre(double dt, int substeps)
{
    PlantConfig cfg = quiet_single_uav(60.0);
    cfg.wind.shear_enabled = true;
    cfg.disturbance.enabled = true;
    cfg.dt = dt;
    cfg.substeps = substeps;
    const Trim tr = trim(cfg.uavs[0].airframe, 20.0, 60.0, cfg.wind);
    Plant plant(cfg);
    const Eigen::Vector3d cmd(tr.thrust + 1.5, tr.alpha + deg(0.5), deg(25.0));
    const int steps = static_cast<int>(std::lround(10.0 / dt));
    run_steps(plant, {cmd}, steps);
    ck_assert_double_eq_tol(plant.time(), 10.0, 1e-9);
    return plant.state(0);
}

double state_diff(const UavState& a, const UavState& b)
{
    return std::max({(a.p - b.p).norm(), std::fabs(a.V - b.V), 100.0 * std::fabs(a.theta - b.theta),
                     100.0 * std::fabs(a.psi - b.psi)});
}

}  // namespace

// Stated tolerance: 1e-6 m (and 1e-6 m/s, 1e-8 rad) over 10 s at dt = 0.01 s; the
// differences between h, h/2, h/4 must shrink by ~2^4 (RK4).
START_TEST(test_rk4_order)
{
    const UavState x1 = manoeuvre(0.01, 1);
    const UavState x2 = manoeuvre(0.01, 2);
    const UavState x4 = manoeuvre(0.01, 4);
    const double e12 = state_diff(x1, x2);
    const double e24 = state_diff(x2, x4);
    const double ratio = e12 / e24;
    ck_assert_msg(e12 < 1e-6, "h vs h/2: %g", e12);
    ck_assert_msg(ratio > 12.0 && ratio < 20.0, "ratio %g (e12 %g, e24 %g)", ratio, e12, e24);
    // The manoeuvre is not trivial: it turned and climbed.
    ck_assert(std::fabs(x1.psi) > 1.0 && x1.p[1] > 61.0);
    // Halving dt itself (commands constant) agrees the same way.
    const UavState y2 = manoeuvre(0.02, 1);
    ck_assert_msg(state_diff(y2, x1) < 16e-6, "dt 0.02 vs 0.01: %g", state_diff(y2, x1));
}
END_TEST

Suite* flight_suite()
{
    Suite* s = suite_create("flight");
    TCase* tc = tcase_create("dynamics");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_trim_values);
    tcase_add_test(tc, test_trim_level_flight_holds);
    tcase_add_test(tc, test_trim_level_flight_with_shear);
    tcase_add_test(tc, test_thrust_step_changes_energy);
    tcase_add_test(tc, test_alpha_step_pitches);
    tcase_add_test(tc, test_bank_turns);
    tcase_add_test(tc, test_q_dot_identity);
    tcase_add_test(tc, test_rk4_order);
    suite_add_tcase(s, tc);
    return s;
}
