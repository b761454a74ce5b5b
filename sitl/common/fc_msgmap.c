/* fc_msgmap: firmware structs <-> LCM messages (fc_msgmap.h). */
#include "fc_msgmap.h"

#include <stdio.h>
#include <string.h>

#include "fc_error.h"

/* telemetry_t carries neighbour_ids[8], neighbour_age[8] */
#if FC_MAX_NEIGHBOURS > 8
#error "FC_MAX_NEIGHBOURS > 8: grow telemetry_t.neighbour_ids / neighbour_age"
#endif

/* The fields of fc_controller_params, one list for both directions:
 * X(message field, params field). */
#define FC_PARAM_FLOATS(X)                                                                  \
    X(target_weight, target_weight)                                                        \
    X(dt, dt)                                                                              \
    X(formation_radius, formation.radius)                                                  \
    X(formation_rate, formation.rate)                                                      \
    X(formation_phase, formation.phase)                                                    \
    X(formation_height, formation.height)                                                  \
    X(dfte_sigma0, dfte.sigma0)                                                            \
    X(dfte_kp, dfte.kp)                                                                    \
    X(dfte_kv, dfte.kv)                                                                    \
    X(fteso_kappa, fteso.kappa)                                                            \
    X(fteso_k1, fteso.k1)                                                                  \
    X(fteso_k2, fteso.k2)                                                                  \
    X(fteso_k3, fteso.k3)                                                                  \
    X(nitsm_beta1, nitsm.beta1)                                                            \
    X(nitsm_beta2, nitsm.beta2)                                                            \
    X(nitsm_l3, nitsm.l3)                                                                  \
    X(nitsm_l4, nitsm.l4)                                                                  \
    X(switching_sigma1, switching.sigma1)                                                  \
    X(switching_sigma2, switching.sigma2)                                                  \
    X(switching_l1_init, switching.l1_init)                                                \
    X(switching_w1, switching.w1)                                                          \
    X(switching_v1, switching.v1)                                                          \
    X(switching_chi, switching.chi)                                                        \
    X(switching_epsilon, switching.epsilon)                                                \
    X(switching_delta_s, switching.delta_s)                                                \
    X(switching_leak_rate, switching.leak_rate)                                            \
    X(switching_l1_max, switching.l1_max)                                                  \
    X(switching_sta_k[0], switching.sta_k[0])                                              \
    X(switching_sta_k[1], switching.sta_k[1])                                              \
    X(switching_sta_k[2], switching.sta_k[2])                                              \
    X(switching_sta_k[3], switching.sta_k[3])                                              \
    X(alloc_mass, alloc.mass)                                                              \
    X(alloc_gravity, alloc.gravity)                                                        \
    X(alloc_rho, alloc.rho)                                                                \
    X(alloc_wing_area, alloc.wing_area)                                                    \
    X(alloc_cl0, alloc.cl0)                                                                \
    X(alloc_cl_alpha, alloc.cl_alpha)                                                      \
    X(alloc_cd0, alloc.cd0)                                                                \
    X(alloc_chord, alloc.chord)                                                            \
    X(alloc_span, alloc.span)                                                              \
    X(alloc_thrust_min, alloc.thrust_min)                                                  \
    X(alloc_thrust_max, alloc.thrust_max)                                                  \
    X(alloc_alpha_max, alloc.alpha_max)                                                    \
    X(alloc_phi_max, alloc.phi_max)                                                        \
    X(alloc_min_airspeed, alloc.min_airspeed)                                              \
    X(alloc_trim_airspeed, alloc.trim_airspeed)

/* X(message field, params field) of the bools */
#define FC_PARAM_BOOLS(X)                                                                   \
    X(hears_target, hears_target)                                                          \
    X(predict_neighbours, predict_neighbours)                                              \
    X(dfte_use_offsets, dfte.use_offsets)

/* X(message field, params field, C type) of the enums and ints carried as int32 */
#define FC_PARAM_INTS(X)                                                                    \
    X(role, role, fc_role)                                                                 \
    X(fteso_input, fteso.input, fc_fteso_input)                                            \
    X(nitsm_integral, nitsm.integral, fc_nitsm_integral)                                   \
    X(switching_law, switching.law, fc_switching_law)                                      \
    X(switching_adaptation, switching.adaptation, fc_adaptation)                           \
    X(alloc_mode, alloc.mode, fc_alloc_mode)                                               \
    X(alloc_iterations, alloc.iterations, int)

#define fail fc_fail /* fc_error.h */

void fc_params_to_msg(const fc_controller_params *prm, fc_vec3 p0, fc_vec3 q0,
                      const fc_bus_policy *bus, fc_config_msg *out)
{
    fcswarm_node_config_t *msg = &out->msg;
    int j;
    memset(out, 0, sizeof *out);
    msg->utime = 0;
    msg->id = (int32_t)prm->id;
#define FC_TO_F(mf, pf) msg->mf = prm->pf;
#define FC_TO_B(mf, pf) msg->mf = prm->pf ? 1 : 0;
#define FC_TO_I(mf, pf, type) msg->mf = (int32_t)prm->pf;
    FC_PARAM_FLOATS(FC_TO_F)
    FC_PARAM_BOOLS(FC_TO_B)
    FC_PARAM_INTS(FC_TO_I)
#undef FC_TO_F
#undef FC_TO_B
#undef FC_TO_I
    msg->n_neighbours = (int32_t)prm->n_neighbours;
    msg->n_slots = FC_MAX_NEIGHBOURS;
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        out->ids[j] = (int32_t)prm->neighbour_ids[j];
        out->weights[j] = prm->neighbour_weights[j];
    }
    msg->neighbour_ids = out->ids;
    msg->neighbour_weights = out->weights;
    msg->max_neighbour_age = (int64_t)prm->max_neighbour_age;
    for (j = 0; j < 3; ++j) {
        msg->p0[j] = p0.v[j];
        msg->q0[j] = q0.v[j];
    }
    msg->timeout_s = bus != NULL ? bus->timeout_s : 0.0;
    msg->on_timeout = bus != NULL ? bus->on_timeout : FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_STOP;
}

int fc_params_from_msg(const fcswarm_node_config_t *msg, fc_controller_params *prm, fc_vec3 *p0,
                       fc_vec3 *q0, fc_bus_policy *bus, char *err, size_t errlen)
{
    int j;
    if (msg->id < 0 || msg->id > 65535) {
        return fail(err, errlen, "config: id %d outside 0..65535", (int)msg->id);
    }
    if (msg->n_neighbours < 0 || msg->n_neighbours > FC_MAX_NEIGHBOURS) {
        return fail(err, errlen, "config of UAV %d: n_neighbours %d outside 0..%d (FC_MAX_NEIGHBOURS)",
                    (int)msg->id, (int)msg->n_neighbours, FC_MAX_NEIGHBOURS);
    }
    if (msg->n_slots < msg->n_neighbours || msg->n_slots < 0) {
        return fail(err, errlen, "config of UAV %d: n_slots %d < n_neighbours %d", (int)msg->id,
                    (int)msg->n_slots, (int)msg->n_neighbours);
    }
    for (j = 0; j < msg->n_slots && j < FC_MAX_NEIGHBOURS; ++j) {
        if (msg->neighbour_ids[j] < 0 || msg->neighbour_ids[j] > 65535) {
            return fail(err, errlen, "config of UAV %d: neighbour_ids[%d] = %d outside 0..65535",
                        (int)msg->id, j, (int)msg->neighbour_ids[j]);
        }
    }
    if (msg->max_neighbour_age < 0 || msg->max_neighbour_age > (int64_t)UINT32_MAX) {
        return fail(err, errlen, "config of UAV %d: max_neighbour_age %lld outside uint32",
                    (int)msg->id, (long long)msg->max_neighbour_age);
    }
    memset(prm, 0, sizeof *prm);
    prm->id = (uint16_t)msg->id;
#define FC_FROM_F(mf, pf) prm->pf = msg->mf;
#define FC_FROM_B(mf, pf) prm->pf = msg->mf != 0;
#define FC_FROM_I(mf, pf, type) prm->pf = (type)msg->mf;
    FC_PARAM_FLOATS(FC_FROM_F)
    FC_PARAM_BOOLS(FC_FROM_B)
    FC_PARAM_INTS(FC_FROM_I)
#undef FC_FROM_F
#undef FC_FROM_B
#undef FC_FROM_I
    prm->n_neighbours = (int)msg->n_neighbours;
    for (j = 0; j < msg->n_slots && j < FC_MAX_NEIGHBOURS; ++j) {
        prm->neighbour_ids[j] = (uint16_t)msg->neighbour_ids[j];
        prm->neighbour_weights[j] = msg->neighbour_weights[j];
    }
    prm->max_neighbour_age = (uint32_t)msg->max_neighbour_age;
    if (p0 != NULL && q0 != NULL) {
        for (j = 0; j < 3; ++j) {
            p0->v[j] = msg->p0[j];
            q0->v[j] = msg->q0[j];
        }
    }
    if (bus != NULL) {
        bus->timeout_s = msg->timeout_s;
        bus->on_timeout = msg->on_timeout;
    }
    return 0;
}

static void v3_from(fc_vec3 *out, const float in[3])
{
    out->v[0] = in[0];
    out->v[1] = in[1];
    out->v[2] = in[2];
}

static void v3_to(float out[3], fc_vec3 in)
{
    out[0] = in.v[0];
    out[1] = in.v[1];
    out[2] = in.v[2];
}

void fc_sensors_from_msgs(const fcswarm_sensors_t *s, const fcswarm_target_t *t, fc_sensors *out)
{
    memset(out, 0, sizeof *out);
    out->step = (uint32_t)s->step;
    v3_from(&out->p, s->p);
    v3_from(&out->q, s->q);
    out->airspeed = s->airspeed;
    out->theta = s->theta;
    out->psi = s->psi;
    out->target_valid = t != NULL && t->step == s->step;
    if (out->target_valid) {
        v3_from(&out->target_p, t->p);
        v3_from(&out->target_q, t->q);
    }
}

void fc_neighbour_to_msg(const fc_neighbour_msg *m, int64_t utime, fcswarm_neighbour_t *out)
{
    memset(out, 0, sizeof *out);
    out->utime = utime;
    out->id = (int32_t)m->id;
    out->step = (int32_t)m->step;
    out->valid = m->valid ? 1 : 0;
    v3_to(out->p_est, m->p_est);
    v3_to(out->q_est, m->q_est);
    v3_to(out->h, m->h);
    v3_to(out->h_dot, m->h_dot);
    v3_to(out->e_p, m->e_p);
    v3_to(out->e_q, m->e_q);
}

void fc_neighbour_from_msg(const fcswarm_neighbour_t *m, fc_neighbour_msg *out)
{
    memset(out, 0, sizeof *out);
    out->id = (uint16_t)m->id;
    out->step = (uint32_t)m->step;
    out->valid = m->valid != 0;
    v3_from(&out->p_est, m->p_est);
    v3_from(&out->q_est, m->q_est);
    v3_from(&out->h, m->h);
    v3_from(&out->h_dot, m->h_dot);
    v3_from(&out->e_p, m->e_p);
    v3_from(&out->e_q, m->e_q);
}

void fc_command_to_msg(const fc_telemetry *tel, int32_t id, int64_t utime, fcswarm_command_t *out)
{
    memset(out, 0, sizeof *out);
    out->utime = utime;
    out->id = id;
    out->step = (int32_t)tel->step;
    out->thrust = tel->cmd.thrust;
    out->alpha = tel->cmd.alpha;
    out->phi = tel->cmd.phi;
    out->status = (int32_t)tel->status;
    out->saturated = (int32_t)tel->saturated;
}

/* The counters are uint32 (saturating); the int32 fields saturate at INT32_MAX instead
 * of showing a negative count after 2^31 (31 days of 8 neighbours at 100 Hz). */
static int32_t count_to(uint32_t n)
{
    return n > (uint32_t)INT32_MAX ? INT32_MAX : (int32_t)n;
}

static void counts_to(const fc_neighbour_counts *c, int32_t *used, int32_t *missing, int32_t *stale,
                      int32_t *unknown, int32_t *nonfinite)
{
    *used = count_to(c->used);
    *missing = count_to(c->missing);
    *stale = count_to(c->stale);
    *unknown = count_to(c->unknown);
    *nonfinite = count_to(c->nonfinite);
}

void fc_telemetry_to_msg(const fc_telemetry *tel, const fc_controller_params *p, int32_t id,
                         int64_t utime, fcswarm_telemetry_t *out)
{
    int j, n;
    memset(out, 0, sizeof *out);
    out->utime = utime;
    out->id = id;
    out->step = (int32_t)tel->step;
    out->status = (int32_t)tel->status;
    out->saturated = (int32_t)tel->saturated;
    v3_to(out->s, tel->s);
    v3_to(out->l1, tel->l1);
    v3_to(out->l2, tel->l2);
    v3_to(out->d_hat, tel->d_hat);
    v3_to(out->u_eq, tel->u_eq);
    v3_to(out->u_sw, tel->u_sw);
    v3_to(out->u, tel->u);
    v3_to(out->u_ach, tel->u_ach);
    v3_to(out->p_est, tel->p_est);
    v3_to(out->q_est, tel->q_est);
    v3_to(out->h, tel->h);
    out->thrust = tel->cmd.thrust;
    out->alpha = tel->cmd.alpha;
    out->phi = tel->cmd.phi;
    counts_to(&tel->step_counts, &out->step_used, &out->step_missing, &out->step_stale,
              &out->step_unknown, &out->step_nonfinite);
    counts_to(&tel->total_counts, &out->total_used, &out->total_missing, &out->total_stale,
              &out->total_unknown, &out->total_nonfinite);
    n = p != NULL ? p->n_neighbours : 0;
    n = n < 0 ? 0 : (n > FC_MAX_NEIGHBOURS ? FC_MAX_NEIGHBOURS : n);
    out->n_neighbours = (int16_t)n;
    for (j = 0; j < n; ++j) {
        out->neighbour_ids[j] = (int32_t)p->neighbour_ids[j];
        /* <= max_neighbour_age <= 1000 (fc_controller_init), fits int16 */
        out->neighbour_age[j] = (int16_t)tel->neighbour_age[j];
    }
}
