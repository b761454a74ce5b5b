// RunSummary: the per-run figures of a Monte Carlo campaign (tools/fcswarm/montecarlo.py,
// SPEC sec 4), computed inside fcswarm-batch from the records the log would hold, so a
// campaign needs no log written and decoded again. Same definitions as the Python
// (montecarlo._summarise, metrics.formation_error / convergence_time, hull.hull_distances);
// tests/tools/test_run_summary.py checks the two agree on the same run.
#ifndef FCSWARM_RUN_SUMMARY_HPP
#define FCSWARM_RUN_SUMMARY_HPP

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"

namespace fcswarm {

using Point3 = std::array<double, 3>;

// Distance of p to the convex hull of the vertices (exact: the least distance over the
// vertices, the edges, the triangle interiors, and 0 inside a tetrahedron; degenerate
// simplices skipped, so flat hulls are exact too).
double hull_distance(const Point3& p, const std::vector<Point3>& vertices);

class RunSummary {
public:
    // ids and roles in the order of the truth records (run_info's order).
    RunSummary(std::vector<int> ids, std::vector<bool> is_leader);

    // One sampled step: its truth record and the telemetry of that step (any order,
    // n_tel of them; none for a step whose telemetry is not recorded).
    void add(const fcswarm_truth_t& truth, const fcswarm_telemetry_t* tel, std::size_t n_tel);

    // {"t_end_s": ..., "final_leader_formation_err_max_m": ..., ...}: montecarlo's keys,
    // null where undefined.
    std::string json() const;
    // UAV 1's series (or the first leader's), one row per sample:
    // t, e_x, e_y, e_z, p_x, p_y, p_z, V, thrust (NaN where no telemetry).
    std::string series_csv() const;

private:
    std::vector<int> ids_;
    std::vector<bool> is_leader_;
    std::size_t uav1_ = 0;
    std::vector<double> t_;
    std::vector<std::vector<Point3>> p_;    // per sample, per UAV
    std::vector<std::vector<double>> form_;  // per sample, per leader
    std::vector<std::array<double, 9>> series_;
    double l1_max_;
    long nonfinite_ = 0;
};

}  // namespace fcswarm

#endif
