// RunSummary (run_summary.hpp): montecarlo._summarise computed in the batch.
#include "run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace fcswarm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kConvergenceThreshold = 5.0;  // m, metrics.convergence_time's default (SPEC sec 6)
constexpr std::size_t kMaxHullVertices = 16;   // beyond: C(16, 4) = 1820 tetrahedra per point

Point3 sub(const Point3& a, const Point3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Point3& a, const Point3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point3 cross(const Point3& a, const Point3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Point3 scale(const Point3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
bool finite(const Point3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

// max ignoring NaN; NaN when every value is NaN (numpy.nanmax)
void nanmax_into(double& acc, double v)
{
    if (std::isnan(v)) return;
    if (std::isnan(acc) || v > acc) acc = v;
}

void put_number(std::string& out, const char* key, double v, bool last = false)
{
    char buf[64];
    if (std::isfinite(v))
        std::snprintf(buf, sizeof buf, "%.17g", v);
    else
        std::snprintf(buf, sizeof buf, "null");
    out += "\"";
    out += key;
    out += "\": ";
    out += buf;
    out += last ? "" : ", ";
}

}  // namespace

double hull_distance(const Point3& p_in, const std::vector<Point3>& vertices)
{
    const std::size_t n = vertices.size();
    if (n == 0 || n > kMaxHullVertices || !finite(p_in)) return kNaN;
    for (const Point3& v : vertices)
        if (!finite(v)) return kNaN;
    // centre on the vertices' mean (conditioning, as hull.py does)
    Point3 c{0.0, 0.0, 0.0};
    for (const Point3& v : vertices)
        for (int j = 0; j < 3; ++j) c[j] += v[j];
    c = scale(c, 1.0 / static_cast<double>(n));
    std::vector<Point3> x(n);
    double s = 1e-300;
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = sub(vertices[i], c);
        for (int j = 0; j < 3; ++j) s = std::max(s, std::fabs(x[i][j]));
    }
    const Point3 p = sub(p_in, c);

    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {  // vertices
        const Point3 w = sub(p, x[i]);
        d2 = std::min(d2, dot(w, w));
    }
    for (std::size_t i = 0; i < n; ++i)  // edges
        for (std::size_t j = i + 1; j < n; ++j) {
            const Point3 ab = sub(x[j], x[i]), w = sub(p, x[i]);
            const double ll = dot(ab, ab);
            const double t = ll > 0.0 ? std::clamp(dot(w, ab) / ll, 0.0, 1.0) : 0.0;
            const Point3 r = sub(w, scale(ab, t));
            d2 = std::min(d2, dot(r, r));
        }
    for (std::size_t i = 0; i < n; ++i)  // triangle interiors: p projects inside
        for (std::size_t j = i + 1; j < n; ++j)
            for (std::size_t k = j + 1; k < n; ++k) {
                const Point3 ab = sub(x[j], x[i]), ac = sub(x[k], x[i]), w = sub(p, x[i]);
                const Point3 nrm = cross(ab, ac);
                const double nn = dot(nrm, nrm);
                if (!(std::sqrt(nn) > 1e-10 * s * s)) continue;  // degenerate
                // w = beta ab + gamma ac + h n^: beta = w.(ac x n)/|n|^2, gamma = w.(n x ab)/|n|^2
                const double beta = dot(w, cross(ac, nrm)) / nn, gamma = dot(w, cross(nrm, ab)) / nn;
                const double h = dot(w, nrm) / std::sqrt(nn);
                if (beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0) d2 = std::min(d2, h * h);
            }
    for (std::size_t i = 0; i < n; ++i)  // inside a tetrahedron: 0
        for (std::size_t j = i + 1; j < n; ++j)
            for (std::size_t k = j + 1; k < n; ++k)
                for (std::size_t l = k + 1; l < n; ++l) {
                    const Point3 e1 = sub(x[j], x[i]), e2 = sub(x[k], x[i]), e3 = sub(x[l], x[i]);
                    const Point3 g1 = cross(e2, e3);
                    const double vol = dot(e1, g1);
                    if (!(std::fabs(vol) > 1e-10 * s * s * s)) continue;
                    const Point3 w = sub(p, x[i]);
                    const double l1 = dot(w, g1) / vol, l2 = dot(w, cross(e3, e1)) / vol,
                                 l3 = dot(w, cross(e1, e2)) / vol;
                    if (l1 >= 0.0 && l2 >= 0.0 && l3 >= 0.0 && l1 + l2 + l3 <= 1.0) return 0.0;
                }
    return std::sqrt(d2);
}

RunSummary::RunSummary(std::vector<int> ids, std::vector<bool> is_leader)
    : ids_(std::move(ids)), is_leader_(std::move(is_leader)), l1_max_(kNaN)
{
    // UAV 1 (the paper's Fig. 15), else the first leader
    bool found = false;
    for (std::size_t i = 0; i < ids_.size(); ++i)
        if (ids_[i] == 1) {
            uav1_ = i;
            found = true;
        }
    for (std::size_t i = 0; !found && i < ids_.size(); ++i)
        if (is_leader_[i]) {
            uav1_ = i;
            found = true;
        }
}

void RunSummary::add(const fcswarm_truth_t& truth, const fcswarm_telemetry_t* tel, std::size_t n_tel)
{
    const std::size_t n = ids_.size();
    std::vector<Point3> p(n, Point3{kNaN, kNaN, kNaN}), h(n, Point3{kNaN, kNaN, kNaN});
    for (int r = 0; r < truth.n; ++r) {
        const fcswarm_uav_truth_t& u = truth.uav[r];
        const std::size_t at = static_cast<std::size_t>(r);
        std::size_t i = at < n && ids_[at] == u.id ? at : n;  // the batch writes them in order
        for (std::size_t j = 0; i == n && j < n; ++j)
            if (ids_[j] == u.id) i = j;
        if (i == n) continue;  // not a UAV of this run
        p[i] = {u.p[0], u.p[1], u.p[2]};
        h[i] = {u.h[0], u.h[1], u.h[2]};
    }
    const Point3 p0{truth.p0[0], truth.p0[1], truth.p0[2]};
    std::vector<double> form;
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite(p[i])) ++nonfinite_;
        if (is_leader_[i]) {
            const Point3 e = sub(sub(p[i], p0), h[i]);
            form.push_back(std::sqrt(dot(e, e)));
        }
    }
    double thrust = kNaN;
    for (std::size_t j = 0; j < n_tel; ++j) {
        if (tel[j].step != truth.step) continue;
        for (int c = 0; c < 3; ++c) nanmax_into(l1_max_, static_cast<double>(tel[j].l1[c]));
        if (tel[j].id == ids_[uav1_]) thrust = static_cast<double>(tel[j].thrust);
    }
    const Point3 e1 = sub(sub(p[uav1_], p0), h[uav1_]);
    double V = kNaN;
    for (int r = 0; r < truth.n; ++r)
        if (truth.uav[r].id == ids_[uav1_]) {
            V = truth.uav[r].V;
            break;
        }
    series_.push_back({truth.t, e1[0], e1[1], e1[2], p[uav1_][0], p[uav1_][1], p[uav1_][2], V, thrust});
    t_.push_back(truth.t);
    p_.push_back(std::move(p));
    form_.push_back(std::move(form));
}

std::string RunSummary::json() const
{
    const std::size_t K = t_.size();
    const double T = K ? t_.back() : 0.0;
    double final_max = kNaN, last_max = kNaN, hull_max = kNaN, uav1 = kNaN;
    bool any_follower = false;
    for (bool l : is_leader_) any_follower = any_follower || !l;
    if (K) {
        for (double v : form_.back()) nanmax_into(final_max, v);
        const auto& s = series_.back();
        uav1 = std::sqrt(s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
    }
    bool any_last = false;
    for (std::size_t k = 0; k < K; ++k) {
        if (!(t_[k] >= 0.75 * T - 1e-9)) continue;
        any_last = true;
        for (double v : form_[k]) nanmax_into(last_max, v);
        if (!any_follower) continue;
        std::vector<Point3> leaders;
        for (std::size_t i = 0; i < ids_.size(); ++i)
            if (is_leader_[i]) leaders.push_back(p_[k][i]);
        for (std::size_t i = 0; i < ids_.size(); ++i)
            if (!is_leader_[i]) nanmax_into(hull_max, hull_distance(p_[k][i], leaders));
    }
    if (!any_follower) hull_max = 0.0;
    // convergence: the first sample after which the leaders' max error stays below 5 m
    double conv = kNaN;
    if (K) {
        long last_bad = -1;
        for (std::size_t k = 0; k < K; ++k) {
            double m = kNaN;
            for (double v : form_[k]) nanmax_into(m, v);
            if (!(std::isfinite(m) && m < kConvergenceThreshold)) last_bad = static_cast<long>(k);
        }
        if (last_bad < 0)
            conv = t_.front();
        else if (static_cast<std::size_t>(last_bad) + 1 < K)
            conv = t_[static_cast<std::size_t>(last_bad) + 1];
    }
    std::string out = "{";
    put_number(out, "t_end_s", T);
    put_number(out, "final_leader_formation_err_max_m", final_max);
    put_number(out, "last_quarter_leader_formation_err_max_m", any_last ? last_max : kNaN);
    put_number(out, "last_quarter_follower_hull_dist_max_m", hull_max);
    put_number(out, "final_uav1_formation_err_m", uav1);
    put_number(out, "l1_max", l1_max_);
    put_number(out, "convergence_time_s", conv);
    out += "\"nonfinite\": " + std::to_string(nonfinite_) + ", ";
    out += "\"samples\": " + std::to_string(K) + "}\n";
    return out;
}

std::string RunSummary::series_csv() const
{
    std::string out = "t,uav1_err_x,uav1_err_y,uav1_err_z,uav1_p_x,uav1_p_y,uav1_p_z,uav1_V,uav1_thrust\n";
    char buf[40];
    for (const auto& row : series_) {
        for (std::size_t j = 0; j < row.size(); ++j) {
            std::snprintf(buf, sizeof buf, "%.17g", row[j]);
            out += buf;
            out += j + 1 < row.size() ? "," : "\n";
        }
    }
    return out;
}

}  // namespace fcswarm
