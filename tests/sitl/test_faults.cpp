// Fault schedules of Table 3, eq (6) with the clamp (E13), eq (7) on the wrapped heading (E18).
#include <cmath>

#include "plant_test.hpp"

using namespace fcswarm;

START_TEST(test_actuator_schedule_table3)
{
    const std::array<FaultSchedule, 3> a = table3_actuator_faults();
    // Bias units: N for thrust, radians (from Table 3's degrees) for alpha and phi.
    ck_assert_double_eq_tol(a[0].bias, -5.0, 1e-15);
    ck_assert_double_eq_tol(a[1].bias, 0.5 * kPi / 180.0, 1e-15);
    ck_assert_double_eq_tol(a[2].bias, 5.0 * kPi / 180.0, 1e-15);
    const double eta_min[3] = {0.7, 0.75, 0.75};
    const double bias[3] = {-5.0, deg(0.5), deg(5.0)};
    for (int j = 0; j < 3; ++j) {
        const FaultSchedule& s = a[static_cast<std::size_t>(j)];
        const FaultValue before = fault_at(s, 59.9);
        ck_assert(before.eta == 1.0 && before.bias == 0.0);
        const FaultValue onset = fault_at(s, 60.0);
        ck_assert_double_eq_tol(onset.eta, 1.0, 1e-15);
        ck_assert_double_eq_tol(onset.bias, 0.0, 1e-15);
        const double e = std::exp(-1.5);  // t = 61 s
        const FaultValue one = fault_at(s, 61.0);
        ck_assert_double_eq_tol(one.eta, (1.0 - eta_min[j]) * e + eta_min[j], 1e-14);
        ck_assert_double_eq_tol(one.bias, bias[j] * (1.0 - e), 1e-14);
        const FaultValue late = fault_at(s, 200.0);
        ck_assert_double_eq_tol(late.eta, eta_min[j], 1e-14);
        ck_assert_double_eq_tol(late.bias, bias[j], 1e-14);
    }
    // Table 3 in numbers: eta_a1(61) = 0.3 e^-1.5 + 0.7 = 0.76694, b_a2(61) = 0.38843 deg.
    ck_assert_double_eq_tol(fault_at(a[0], 61.0).eta, 0.766939, 1e-6);
    ck_assert_double_eq_tol(fault_at(a[1], 61.0).bias / kDegToRad, 0.388435, 1e-6);
}
END_TEST

START_TEST(test_sensor_schedule_table3)
{
    const std::array<FaultSchedule, 2> m = table3_sensor_faults();
    for (const FaultSchedule& s : m) {
        ck_assert_double_eq_tol(s.bias, 5.0 * kPi / 180.0, 1e-15);
        ck_assert(fault_at(s, 119.9).eta == 1.0 && fault_at(s, 119.9).bias == 0.0);
        ck_assert_double_eq_tol(fault_at(s, 120.0).eta, 1.0, 1e-15);
        ck_assert_double_eq_tol(fault_at(s, 120.0).bias, 0.0, 1e-15);
        const double e = std::exp(-1.0);
        ck_assert_double_eq_tol(fault_at(s, 121.0).eta, 0.2 * e + 0.8, 1e-14);
        ck_assert_double_eq_tol(fault_at(s, 121.0).bias, deg(5.0) * (1.0 - e), 1e-14);
        // Actuator faults' window: sensors still healthy at 60-120 s.
        ck_assert(fault_at(s, 90.0).eta == 1.0);
    }
    FaultSchedule off = m[0];
    off.enabled = false;
    ck_assert(fault_at(off, 150.0).eta == 1.0 && fault_at(off, 150.0).bias == 0.0);
}
END_TEST

// The schedules reach the plant's truth and sensors at t_k (start of the step).
START_TEST(test_faults_in_plant)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    UavConfig& u = cfg.uavs[0];
    u.actuator_faults = table3_actuator_faults();
    u.sensor_faults = table3_sensor_faults();
    for (FaultSchedule& f : u.actuator_faults) f.onset = 0.5;
    for (FaultSchedule& f : u.sensor_faults) f.onset = 0.5;
    u.initial.theta = 0.05;
    const Trim tr = trim(u.airframe, 20.0);
    const std::vector<Eigen::Vector3d> cmd = {Eigen::Vector3d(tr.thrust + 8.0, tr.alpha, deg(10.0))};
    Plant plant(cfg);
    run_steps(plant, cmd, 100);  // now at t = 1.0 s
    const double t = plant.time();
    const Sensors s = plant.sensors(0);
    const UavState x = plant.state(0);
    const FaultValue m0 = fault_at(u.sensor_faults[0], t), m1 = fault_at(u.sensor_faults[1], t);
    ck_assert_double_eq_tol(s.theta_meas, m0.eta * x.theta + m0.bias, 1e-15);
    ck_assert_double_eq_tol(s.psi_meas, m1.eta * wrap_pi(x.psi) + m1.bias, 1e-15);
    ck_assert(std::fabs(s.theta_meas - x.theta) > 1e-3);

    const UavTruth r = plant.step(cmd)[0];
    ck_assert_double_eq_tol(r.t, 1.0, 1e-12);
    for (int j = 0; j < 3; ++j) {
        const FaultValue f = fault_at(u.actuator_faults[static_cast<std::size_t>(j)], r.t);
        ck_assert_double_eq_tol(r.eta_a[j], f.eta, 1e-15);
        ck_assert_double_eq_tol(r.b_a[j], f.bias, 1e-15);
        ck_assert_double_eq_tol(r.mu[j], f.eta * cmd[0][j] + f.bias, 1e-15);  // inside the limits here
    }
    ck_assert_double_eq_tol(r.eta_m[0], m0.eta, 1e-15);
    ck_assert_double_eq_tol(r.b_m[1], m1.bias, 1e-15);
    ck_assert(std::fabs(r.mu[0] - cmd[0][0]) > 1.0);
}
END_TEST

START_TEST(test_wrap_pi)
{
    ck_assert_double_eq_tol(wrap_pi(1.5 * kPi), -0.5 * kPi, 1e-15);
    ck_assert_double_eq_tol(wrap_pi(-1.5 * kPi), 0.5 * kPi, 1e-15);
    ck_assert_double_eq_tol(wrap_pi(kPi), kPi, 1e-15);
    ck_assert_double_eq_tol(wrap_pi(-kPi), kPi, 1e-15);  // (-pi, pi]
    ck_assert_double_eq_tol(wrap_pi(0.3 + 6.0 * kPi), 0.3, 1e-13);
    ck_assert(wrap_pi(0.3) == 0.3);
}
END_TEST

// E18: psi = 3 pi / 2 (unwrapped) reads as eta (-pi/2) + b, not eta (3 pi/2) + b.
START_TEST(test_sensor_fault_on_wrapped_heading)
{
    PlantConfig cfg = quiet_single_uav(100.0);
    UavConfig& u = cfg.uavs[0];
    u.initial.psi = 1.5 * kPi;
    u.sensor_faults = table3_sensor_faults();
    for (FaultSchedule& f : u.sensor_faults) f.onset = -100.0;  // settled: eta = 0.8, b = 5 deg
    Plant plant(cfg);
    const Sensors s = plant.sensors(0);
    const double expected = 0.8 * (-0.5 * kPi) + deg(5.0);
    ck_assert_double_eq_tol(s.psi_meas, expected, 1e-12);
    ck_assert(std::fabs(s.psi_meas - (0.8 * 1.5 * kPi + deg(5.0))) > 1.0);
    const Eigen::Vector2d direct = apply_sensor_faults(0.1, 1.5 * kPi, Eigen::Vector2d(0.8, 0.8),
                                                       Eigen::Vector2d(deg(5.0), deg(5.0)));
    ck_assert_double_eq_tol(direct[0], 0.08 + deg(5.0), 1e-15);
    ck_assert_double_eq_tol(direct[1], expected, 1e-12);
}
END_TEST

// Applied inputs stay inside the physical limits whatever eta, b and mu0 do.
START_TEST(test_applied_inputs_within_limits)
{
    const InputLimits lim;
    const Eigen::Vector3d lo = lim.lower(), hi = lim.upper();
    const double mu_vals[] = {-1e9, -25.0, -deg(60.0), -deg(12.0), 0.0, deg(12.0), deg(60.0), 25.0, 1e9};
    const double eta_vals[] = {0.0, 0.7, 1.0};
    const double b_vals[] = {-50.0, -5.0, -deg(5.0), 0.0, deg(5.0), 5.0, 50.0};
    int at_limit = 0;
    for (double m : mu_vals)
        for (double e : eta_vals)
            for (double b : b_vals) {
                const Eigen::Vector3d mu = apply_actuator_faults(Eigen::Vector3d::Constant(m),
                                                                 Eigen::Vector3d::Constant(e),
                                                                 Eigen::Vector3d::Constant(b), lim);
                for (int j = 0; j < 3; ++j) {
                    ck_assert_msg(mu[j] >= lo[j] && mu[j] <= hi[j], "mu0 %g eta %g b %g: mu[%d] = %g", m, e,
                                  b, j, mu[j]);
                    at_limit += (mu[j] == lo[j] || mu[j] == hi[j]);
                }
            }
    ck_assert(at_limit > 100);

    // Through the plant: biases far outside the limits, commands huge or at the limits.
    PlantConfig cfg = quiet_single_uav(500.0);
    UavConfig& u = cfg.uavs[0];
    const double big_bias[3] = {30.0, deg(20.0), -deg(80.0)};
    for (int j = 0; j < 3; ++j) {
        FaultSchedule& f = u.actuator_faults[static_cast<std::size_t>(j)];
        f.enabled = true;
        f.onset = 0.0;
        f.rate = 50.0;
        f.eta_min = 0.7;
        f.bias = big_bias[j];
    }
    Plant plant(cfg);
    const Eigen::Vector3d cmds[4] = {Eigen::Vector3d(1e6, 1e3, 1e3), Eigen::Vector3d(-1e6, -1e3, -1e3),
                                     hi, lo};
    for (int k = 0; k < 40; ++k) {
        const UavTruth r = plant.step({cmds[k % 4]})[0];
        for (int j = 0; j < 3; ++j) ck_assert(r.mu[j] >= lo[j] && r.mu[j] <= hi[j]);
        if (k >= 20) {  // bias settled (rate 50/s)
            ck_assert(r.mu[0] == (k % 4 == 1 ? lo[0] : hi[0]));  // +30 N bias pins T up unless mu0 = -1e6
            if (k % 4 == 0) ck_assert(r.mu[1] == hi[1] && r.mu[2] == hi[2]);
            if (k % 4 == 1) ck_assert(r.mu[1] == lo[1] && r.mu[2] == lo[2]);
        }
    }
}
END_TEST

Suite* faults_suite()
{
    Suite* s = suite_create("faults");
    TCase* tc = tcase_create("faults");
    tcase_add_test(tc, test_actuator_schedule_table3);
    tcase_add_test(tc, test_sensor_schedule_table3);
    tcase_add_test(tc, test_faults_in_plant);
    tcase_add_test(tc, test_wrap_pi);
    tcase_add_test(tc, test_sensor_fault_on_wrapped_heading);
    tcase_add_test(tc, test_applied_inputs_within_limits);
    suite_add_tcase(s, tc);
    return s;
}
