// Wind shear of eq (5) (E10), the seeded gust, and the generator's determinism.
#include <cmath>

#include "plant_test.hpp"

using namespace fcswarm;

START_TEST(test_shear_values)
{
    const WindConfig w;
    ck_assert_double_eq_tol(wind_shear(w, 80.0), 0.215 * 4.0 * std::log10(80.0) + 0.285 * 4.0, 1e-14);
    ck_assert_double_eq_tol(wind_shear(w, 80.0), 2.776657, 1e-6);
    // y <= 1 m uses lg(1) = 0 (E10).
    ck_assert_double_eq_tol(wind_shear(w, 1.0), 1.14, 1e-14);
    ck_assert_double_eq_tol(wind_shear(w, 0.5), 1.14, 1e-14);
    ck_assert_double_eq_tol(wind_shear(w, -20.0), 1.14, 1e-14);
    WindConfig off = w;
    off.shear_enabled = false;
    ck_assert(wind_shear(off, 80.0) == 0.0);
}
END_TEST

START_TEST(test_gust_statistics)
{
    const WindConfig w;
    ck_assert_double_eq_tol(gust_std(w), 0.36, 1e-15);
    const int n = 200000;
    for (int id = 1; id <= 3; ++id) {
        GustSource g(w, 12345, id);
        double sum = 0.0, sum2 = 0.0;
        for (int k = 0; k < n; ++k) {
            const double v = g.draw();
            sum += v;
            sum2 += v * v;
        }
        const double mean = sum / n;
        const double sd = std::sqrt(sum2 / n - mean * mean);
        ck_assert_msg(std::fabs(sd - 0.36) < 0.05 * 0.36, "uav %d: gust std %g", id, sd);
        ck_assert_msg(std::fabs(mean) < 0.01, "uav %d: gust mean %g", id, mean);
    }
    WindConfig off = w;
    off.gust_enabled = false;
    GustSource g(off, 1, 1);
    ck_assert(g.draw() == 0.0 && g.draw() == 0.0);
}
END_TEST

START_TEST(test_gust_determinism)
{
    const WindConfig w;
    GustSource a(w, 7, 3), b(w, 7, 3), other_uav(w, 7, 4), other_seed(w, 8, 3);
    int same_uav_diff = 0, other_uav_same = 0, other_seed_same = 0;
    for (int k = 0; k < 1000; ++k) {
        const double va = a.draw();
        same_uav_diff += va != b.draw();
        other_uav_same += va == other_uav.draw();
        other_seed_same += va == other_seed.draw();
    }
    ck_assert_int_eq(same_uav_diff, 0);
    ck_assert_int_eq(other_uav_same, 0);
    ck_assert_int_eq(other_seed_same, 0);
}
END_TEST

START_TEST(test_rng_uniform_and_normal)
{
    Rng r(1, 2, 3);
    double lo = 1.0, hi = 0.0, sum = 0.0;
    for (int k = 0; k < 100000; ++k) {
        const double u = r.uniform();
        ck_assert(u >= 0.0 && u < 1.0);
        lo = std::min(lo, u);
        hi = std::max(hi, u);
        sum += u;
    }
    ck_assert(lo < 1e-3 && hi > 1.0 - 1e-3);
    ck_assert_double_eq_tol(sum / 100000.0, 0.5, 0.005);
    // Box-Muller tails: about 0.27 % beyond 3 sigma.
    Rng n(9, 9, 9);
    int tail = 0;
    for (int k = 0; k < 100000; ++k) tail += std::fabs(n.normal()) > 3.0;
    ck_assert_msg(tail > 180 && tail < 370, "tail count %d", tail);
}
END_TEST

// E19: the airspeed sensor sees V - V_w of the current step, gust included; the gust of
// step k is drawn when step k begins and is the one in truth(k).
START_TEST(test_airspeed_sensor_includes_gust)
{
    PlantConfig cfg = quiet_single_uav(80.0);
    cfg.wind.shear_enabled = true;
    cfg.wind.gust_enabled = true;
    const Trim tr = trim(cfg.uavs[0].airframe, 20.0, 80.0, cfg.wind);
    Plant plant(cfg);
    GustSource replay(cfg.wind, cfg.seed, cfg.uavs[0].id);
    int distinct = 0;
    double prev = 0.0;
    for (int k = 0; k < 50; ++k) {
        const double g = replay.draw();
        ck_assert(plant.gust(0) == g);
        const UavState x = plant.state(0);
        const Sensors s = plant.sensors(0);
        ck_assert_double_eq_tol(s.airspeed, x.V - (wind_shear(cfg.wind, x.p[1]) + g), 1e-13);
        const UavTruth r = plant.step({Eigen::Vector3d(tr.thrust, tr.alpha, 0.0)})[0];
        ck_assert(r.wind_gust == g);
        ck_assert_double_eq_tol(r.airspeed, s.airspeed, 1e-13);
        ck_assert_double_eq_tol(r.wind_norm, wind_shear(cfg.wind, x.p[1]), 1e-14);
        distinct += (k > 0 && g != prev);
        prev = g;
    }
    ck_assert_int_eq(distinct, 49);
}
END_TEST

Suite* wind_suite()
{
    Suite* s = suite_create("wind");
    TCase* tc = tcase_create("wind");
    tcase_add_test(tc, test_shear_values);
    tcase_add_test(tc, test_gust_statistics);
    tcase_add_test(tc, test_gust_determinism);
    tcase_add_test(tc, test_rng_uniform_and_normal);
    tcase_add_test(tc, test_airspeed_sensor_includes_gust);
    suite_add_tcase(s, tc);
    return s;
}
