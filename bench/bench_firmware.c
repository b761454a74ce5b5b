/* Host benchmark of fc_controller_step: wall time per step for the three roles
 * (a figure to read, never a test: machines here are shared and noisy). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "fc_controller.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double bench_role(const char *name, int hears_target, fc_role role, int n_nb, int steps)
{
    static fc_controller c;
    fc_controller_params p;
    fc_neighbour_msg m[FC_MAX_NEIGHBOURS];
    fc_sensors s;
    fc_telemetry t;
    double t0, dt_s;
    volatile float sink = 0.0f; /* keeps the loop from being optimised away */
    int k, j;
    fc_controller_default_params(&p);
    p.id = 20;
    p.role = role;
    p.hears_target = hears_target;
    p.n_neighbours = n_nb;
    for (j = 0; j < n_nb; ++j) {
        p.neighbour_ids[j] = (uint16_t)(j + 1);
    }
    if (role == FC_ROLE_LEADER) {
        p.formation.radius = 500.0f;
        p.formation.rate = 0.02f;
        p.formation.height = 25.0f;
    }
    memset(&s, 0, sizeof s);
    s.p = fc_v3(-500.0f, 30.0f, 1200.0f);
    s.q = fc_v3(20.0f, 0.0f, 0.0f);
    s.airspeed = 18.0f;
    s.target_valid = true;
    s.target_p = fc_v3(-750.0f, 50.0f, 1299.0f);
    s.target_q = fc_v3(26.0f, 1.0f, 15.0f);
    if (fc_controller_init(&c, &p, s.p, s.q) != FC_OK) {
        fprintf(stderr, "bench: init failed\n");
        return -1.0;
    }
    memset(m, 0, sizeof m);
    t0 = now_s();
    for (k = 0; k < steps; ++k) {
        fc_command cmd;
        s.step = (uint32_t)k;
        s.p.v[0] += 0.2f;
        s.target_p.v[0] += 0.26f;
        for (j = 0; j < n_nb; ++j) {
            m[j].id = (uint16_t)(j + 1);
            m[j].step = (uint32_t)(k - 1);
            m[j].valid = true;
            m[j].p_est = fc_v3(-500.0f + 0.2f * (float)k + 10.0f * (float)j, 30.0f, 1200.0f);
            m[j].q_est = fc_v3(20.0f, 0.0f, 0.0f);
        }
        cmd = fc_controller_step(&c, &s, k ? m : 0, k ? n_nb : 0, &t);
        sink += cmd.thrust;
    }
    dt_s = now_s() - t0;
    printf("bench firmware: %-28s %7.3f us/step (%d steps, %d neighbours)\n", name,
           1e6 * dt_s / steps, steps, n_nb);
    return dt_s / steps;
}

int main(void)
{
    printf("bench firmware: sizeof(fc_controller) = %zu bytes (FC_MAX_NEIGHBOURS = %d)\n",
           sizeof(fc_controller), FC_MAX_NEIGHBOURS);
    bench_role("leader hearing the target", 1, FC_ROLE_LEADER, 2, 200000);
    bench_role("leader", 0, FC_ROLE_LEADER, 2, 200000);
    bench_role("follower", 0, FC_ROLE_FOLLOWER, 4, 200000);
    bench_role("follower, 8 neighbours", 0, FC_ROLE_FOLLOWER, 8, 200000);
    return 0;
}
