/* Test-only helpers: canonical topology (SPEC sec 3), dense solves, hull distance,
 * a double-precision reference of the point-mass model. */
#include <math.h>
#include <string.h>

#include "fc_test.h"

const double canon_p0[CANON_N][3] = {
    {-151, 11, 1747}, {-1271, 11, 1677}, {-1216, 24, 830}, {-509, 27, 957},
    {-371, 24, 1485}, {-920, 29, 1482}, {-1148, 29, 865}, {-478, 30, 1184},
    {-915, 23, 1329}, {-528, 11, 1141}, {-628, 22, 1498}, {-923, 17, 1359},
};

static void edge(double a[CANON_N + 1][CANON_N + 1], int rx, int tx) { a[rx][tx] = 1.0; }

void canon_adjacency(double a[CANON_N + 1][CANON_N + 1])
{
    int i;
    memset(a, 0, sizeof(double) * (CANON_N + 1) * (CANON_N + 1));
    edge(a, 1, 0); /* leaders 1 and 5 hear the target */
    edge(a, 5, 0);
    for (i = 1; i <= 8; ++i) { /* undirected leader ring 1-2-...-8-1 */
        int nxt = i % 8 + 1;
        edge(a, i, nxt);
        edge(a, nxt, i);
    }
    for (i = 0; i < 4; ++i) { /* follower 9+i hears leaders 2i+1, 2i+2 */
        edge(a, 9 + i, 2 * i + 1);
        edge(a, 9 + i, 2 * i + 2);
    }
    for (i = 9; i <= 12; ++i) { /* undirected follower ring 9-10-11-12-9 */
        int nxt = i == 12 ? 9 : i + 1;
        edge(a, i, nxt);
        edge(a, nxt, i);
    }
}

void canon_topology_params(int id, fc_controller_params *p)
{
    double a[CANON_N + 1][CANON_N + 1];
    int j, n = 0;
    canon_adjacency(a);
    p->id = (uint16_t)id;
    p->role = id <= CANON_LEADERS ? FC_ROLE_LEADER : FC_ROLE_FOLLOWER;
    p->hears_target = a[id][0] > 0.0;
    p->target_weight = 1.0f;
    for (j = 1; j <= CANON_N; ++j) {
        if (a[id][j] > 0.0) {
            p->neighbour_ids[n] = (uint16_t)j;
            p->neighbour_weights[n] = (float)a[id][j];
            ++n;
        }
    }
    p->n_neighbours = n;
}

void canon_cubic_formation(int id, fc_formation_params *f)
{
    if (id > CANON_LEADERS) {
        /* followers have no offset: every formation row at its default (all zero) */
#define FOLLOWER_ROW(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                     choices)                                                                  \
    f->field = def;
        FC_PARAMS_FORMATION(FOLLOWER_ROW, 0)
#undef FOLLOWER_ROW
        return;
    }
    f->radius = 500.0f;
    f->rate = 0.02f;
    f->phase = (float)((2 * id - 1) * M_PI / 4.0);
    f->height = id <= 4 ? 25.0f : -25.0f;
}

fc_controller_params canon_params(int id)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    canon_topology_params(id, &p);
    canon_cubic_formation(id, &p.formation);
    return p;
}

fc_sensors canon_sensors(uint32_t step, int id)
{
    fc_sensors s;
    memset(&s, 0, sizeof s);
    s.step = step;
    s.p = fc_v3((float)canon_p0[id - 1][0], (float)canon_p0[id - 1][1], (float)canon_p0[id - 1][2]);
    s.q = fc_v3(20.0f, 0.0f, 0.0f);
    s.airspeed = 18.0f;
    s.target_valid = true;
    s.target_p = fc_v3(-750.0f, 50.0f, 1299.0f);
    s.target_q = fc_v3(26.0f, 1.0f, 15.0f);
    return s;
}

fc_neighbour_msg canon_message(int id, uint32_t step)
{
    fc_neighbour_msg m;
    memset(&m, 0, sizeof m);
    m.id = (uint16_t)id;
    m.step = step;
    m.valid = true;
    m.p_est = fc_v3((float)canon_p0[id - 1][0], (float)canon_p0[id - 1][1],
                    (float)canon_p0[id - 1][2]);
    m.q_est = fc_v3(20.0f, 0.0f, 0.0f);
    m.e_p = fc_v3(1.0f, 0.5f, -0.5f);
    return m;
}

int solve_dense(int n, int m, double *a, double *b)
{
    int col, row, k;
    for (col = 0; col < n; ++col) {
        int piv = col;
        for (row = col + 1; row < n; ++row) {
            if (fabs(a[row * n + col]) > fabs(a[piv * n + col])) {
                piv = row;
            }
        }
        if (fabs(a[piv * n + col]) < 1e-12) {
            return 0;
        }
        if (piv != col) {
            for (k = 0; k < n; ++k) {
                double t = a[col * n + k];
                a[col * n + k] = a[piv * n + k];
                a[piv * n + k] = t;
            }
            for (k = 0; k < m; ++k) {
                double t = b[col * m + k];
                b[col * m + k] = b[piv * m + k];
                b[piv * m + k] = t;
            }
        }
        for (row = 0; row < n; ++row) {
            double f;
            if (row == col) {
                continue;
            }
            f = a[row * n + col] / a[col * n + col];
            for (k = 0; k < n; ++k) {
                a[row * n + k] -= f * a[col * n + k];
            }
            for (k = 0; k < m; ++k) {
                b[row * m + k] -= f * b[col * m + k];
            }
        }
    }
    for (row = 0; row < n; ++row) {
        for (k = 0; k < m; ++k) {
            b[row * m + k] /= a[row * n + row];
        }
    }
    return 1;
}

void canon_containment_weights(double w[CANON_N - CANON_LEADERS][CANON_LEADERS])
{
    enum { NF = CANON_N - CANON_LEADERS, NL = CANON_LEADERS };
    double adj[CANON_N + 1][CANON_N + 1];
    double lff[NF * NF], rhs[NF * NL];
    int i, j;
    canon_adjacency(adj);
    /* in-degree Laplacian (14): L = D - A; rows of followers 9..12 */
    for (i = 0; i < NF; ++i) {
        int r = NL + 1 + i;
        double deg = 0.0;
        for (j = 0; j <= CANON_N; ++j) {
            deg += adj[r][j];
        }
        for (j = 0; j < NF; ++j) {
            int c = NL + 1 + j;
            lff[i * NF + j] = (r == c ? deg : 0.0) - adj[r][c];
        }
        for (j = 0; j < NL; ++j) {
            rhs[i * NL + j] = adj[r][1 + j]; /* -L_lf */
        }
    }
    solve_dense(NF, NL, lff, rhs);
    for (i = 0; i < NF; ++i) {
        for (j = 0; j < NL; ++j) {
            w[i][j] = rhs[i * NL + j];
        }
    }
}

static void project_simplex(double *v, int n)
{
    /* Euclidean projection onto {b >= 0, sum b = 1} (sort-free O(n^2), n small) */
    double u[16], css = 0.0, theta = 0.0;
    int i, j;
    for (i = 0; i < n; ++i) {
        u[i] = v[i];
    }
    for (i = 0; i < n; ++i) { /* selection sort, descending */
        for (j = i + 1; j < n; ++j) {
            if (u[j] > u[i]) {
                double t = u[i];
                u[i] = u[j];
                u[j] = t;
            }
        }
    }
    for (i = 0; i < n; ++i) {
        css += u[i];
        if (u[i] - (css - 1.0) / (i + 1) > 0.0) {
            theta = (css - 1.0) / (i + 1);
        }
    }
    for (i = 0; i < n; ++i) {
        v[i] = v[i] - theta > 0.0 ? v[i] - theta : 0.0;
    }
}

double hull_distance(const double pts[][3], int n, const double x[3])
{
    double b[16], y[16], bprev[16], lip = 0.0, t = 1.0, best = 1e300;
    int i, k, it;
    for (i = 0; i < n; ++i) {
        b[i] = y[i] = 1.0 / n;
        for (k = 0; k < 3; ++k) {
            lip += pts[i][k] * pts[i][k];
        }
    }
    lip = lip > 0.0 ? lip : 1.0; /* trace bound of the Gram matrix */
    for (it = 0; it < 4000 && best > 1e-7; ++it) {
        double r[3] = {-x[0], -x[1], -x[2]}, tn, d2 = 0.0;
        for (i = 0; i < n; ++i) {
            for (k = 0; k < 3; ++k) {
                r[k] += y[i] * pts[i][k];
            }
        }
        for (i = 0; i < n; ++i) {
            double g = 0.0;
            for (k = 0; k < 3; ++k) {
                g += pts[i][k] * r[k];
            }
            bprev[i] = b[i];
            b[i] = y[i] - g / lip;
        }
        project_simplex(b, n);
        tn = 0.5 * (1.0 + sqrt(1.0 + 4.0 * t * t));
        for (i = 0; i < n; ++i) {
            y[i] = b[i] + (t - 1.0) / tn * (b[i] - bprev[i]);
        }
        t = tn;
        for (k = 0; k < 3; ++k) {
            double c = -x[k];
            for (i = 0; i < n; ++i) {
                c += b[i] * pts[i][k];
            }
            d2 += c * c;
        }
        if (sqrt(d2) < best) {
            best = sqrt(d2);
        }
    }
    return best;
}

void ref_accel(const fc_alloc_params *p, double theta, double psi, double va, double thrust,
               double alpha, double phi, int exact, double out[3])
{
    double k = p->chord / (M_PI * p->span);
    double qs = 0.5 * p->rho * va * va * p->wing_area;
    double cl = p->cl0 + p->cl_alpha * alpha;
    double lift = cl * qs, drag = (p->cd0 + k * cl * cl) * qs;
    double axial = exact ? thrust * cos(alpha) - drag : thrust - drag;
    double normal = exact ? lift + thrust * sin(alpha) : lift;
    double um[3], ct = cos(theta), st = sin(theta), cp = cos(psi), sp = sin(psi);
    um[0] = axial / p->mass;
    um[1] = normal * cos(phi) / p->mass;
    um[2] = normal * sin(phi) / p->mass;
    /* q' = R u_m + g_y, R of eq (12) */
    out[0] = ct * cp * um[0] - st * cp * um[1] + sp * um[2];
    out[1] = st * um[0] + ct * um[1] - p->gravity;
    out[2] = -ct * sp * um[0] + st * sp * um[1] + cp * um[2];
}

double test_uniform(unsigned long long *state, double lo, double hi)
{
    /* splitmix64 */
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return lo + (hi - lo) * (double)(z >> 11) / 9007199254740992.0;
}
