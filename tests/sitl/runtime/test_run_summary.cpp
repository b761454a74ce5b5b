// hull_distance (sitl/common/run_summary.hpp) on hulls with known answers: a cube
// (interior, face, edge, corner regions), a flat square (the triangle-interior case with
// the tetrahedra all degenerate), a segment and a single vertex. The Monte Carlo summary
// as a whole is compared with the Python definitions in tests/tools/test_run_summary.py.
#include <cmath>
#include <vector>

#include "run_summary.hpp"
#include "runtime_test.h"

using fcswarm::hull_distance;
using fcswarm::Point3;

START_TEST(hull_distance_of_a_cube)
{
    std::vector<Point3> cube;
    for (int x = 0; x < 2; ++x)
        for (int y = 0; y < 2; ++y)
            for (int z = 0; z < 2; ++z) cube.push_back({100.0 * x + 5.0, 100.0 * y - 7.0, 100.0 * z + 1e3});
    const auto at = [](double x, double y, double z) { return Point3{x + 5.0, y - 7.0, z + 1e3}; };
    ck_assert_double_eq(hull_distance(at(50, 50, 50), cube), 0.0);
    ck_assert_double_eq(hull_distance(at(99.9, 0.1, 50), cube), 0.0);
    ck_assert_double_eq_tol(hull_distance(at(130, 50, 50), cube), 30.0, 1e-9);     // face
    ck_assert_double_eq_tol(hull_distance(at(130, 140, 50), cube), 50.0, 1e-9);    // edge: (30, 40)
    ck_assert_double_eq_tol(hull_distance(at(-10, -10, -10), cube), std::sqrt(300.0), 1e-9);  // corner
}
END_TEST

START_TEST(hull_distance_of_flat_and_thin_hulls)
{
    const std::vector<Point3> square = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10}};
    ck_assert_double_eq_tol(hull_distance({5, 3, 5}, square), 3.0, 1e-12);     // above the interior
    ck_assert_double_eq_tol(hull_distance({5, 0, 5}, square), 0.0, 1e-12);     // in the plane, inside
    ck_assert_double_eq_tol(hull_distance({13, 4, 5}, square), 5.0, 1e-12);    // beside an edge
    const std::vector<Point3> segment = {{0, 0, 0}, {0, 10, 0}, {0, 5, 0}};
    ck_assert_double_eq_tol(hull_distance({3, 4, 4}, segment), 5.0, 1e-12);
    ck_assert_double_eq_tol(hull_distance({0, 13, 4}, segment), 5.0, 1e-12);
    ck_assert_double_eq_tol(hull_distance({3, 4, 0}, {{0, 0, 0}}), 5.0, 1e-12);
}
END_TEST

START_TEST(hull_distance_of_invalid_input_is_nan)
{
    const std::vector<Point3> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    ck_assert(std::isnan(hull_distance({NAN, 0, 0}, tri)));
    ck_assert(std::isnan(hull_distance({0, 0, 0}, {{0, 0, 0}, {INFINITY, 0, 0}})));
    ck_assert(std::isnan(hull_distance({0, 0, 0}, {})));
}
END_TEST

Suite* run_summary_suite(void)
{
    Suite* s = suite_create("run_summary");
    TCase* tc = tcase_create("hull");
    tcase_add_test(tc, hull_distance_of_a_cube);
    tcase_add_test(tc, hull_distance_of_flat_and_thin_hulls);
    tcase_add_test(tc, hull_distance_of_invalid_input_is_nan);
    suite_add_tcase(s, tc);
    return s;
}
