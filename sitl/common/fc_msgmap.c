/* fc_msgmap: firmware structs <-> LCM messages (fc_msgmap.h). */
#include "fc_msgmap.h"

#include <stdio.h>
#include <string.h>

#include "fc_error.h"

/* telemetry_t carries neighbour_ids[8], neighbour_age[8] */
#if FC_MAX_NEIGHBOURS > 8
#error "FC_MAX_NEIGHBOURS > 8: grow telemetry_t.neighbour_ids / neighbour_age"
#endif

/* Every row of fc_param_table.h, both directions: F rows to/from msg->reals, the others
 * to/from msg->integers, each in table order (nr, ni count along). */
#define TO_MSG(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key,       \
               choices)                                                                       \
    TO_MSG_##kind(FC_PARAM_REF(prm, block, field))
#define TO_MSG_F(x) out->reals[nr++] = (x);
#define TO_MSG_I(x) out->integers[ni++] = (int64_t)(x);
#define TO_MSG_U(x) TO_MSG_I(x)
#define TO_MSG_E(x) TO_MSG_I((int)(x)) /* enums are int-sized, their bits carried as int */
#define TO_MSG_B(x) out->integers[ni++] = (x) ? 1 : 0;

/* The integer rows: the range the field's C type holds (int and enums are int-sized). */
#define FROM_MSG(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key,     \
                 choices)                                                                     \
    FROM_MSG_##kind(FC_PARAM_REF(prm, block, field), name)
#define FROM_MSG_F(x, name) (x) = msg->reals[nr++];
#define FROM_MSG_INT(x, name, lo, hi, type)                                                   \
    if (msg->integers[ni] < (lo) || msg->integers[ni] > (hi)) {                               \
        return fail(err, errlen, "config of UAV %d: %s = %lld outside %lld..%lld", (int)msg->id, \
                    #name, (long long)msg->integers[ni], (long long)(lo), (long long)(hi));   \
    }                                                                                         \
    (x) = (type)msg->integers[ni++];
#define FROM_MSG_I(x, name) FROM_MSG_INT(x, name, INT32_MIN, INT32_MAX, int)
#define FROM_MSG_U(x, name) FROM_MSG_INT(x, name, 0, (int64_t)UINT32_MAX, uint32_t)
#define FROM_MSG_E(x, name) FROM_MSG_INT(x, name, INT32_MIN, INT32_MAX, int)
#define FROM_MSG_B(x, name) FROM_MSG_INT(x, name, 0, 1, bool)

#define fail fc_fail /* fc_error.h */

void fc_params_to_msg(const fc_controller_params *prm, fc_vec3 p0, fc_vec3 q0,
                      const fc_bus_policy *bus, fc_config_msg *out)
{
    fcswarm_node_config_t *msg = &out->msg;
    int j, nr = 0, ni = 0;
    memset(out, 0, sizeof *out);
    msg->utime = 0;
    msg->id = (int32_t)prm->id;
    msg->role = (int32_t)prm->role;
    msg->hears_target = prm->hears_target ? 1 : 0;
    msg->target_weight = prm->target_weight;
    msg->n_neighbours = (int32_t)prm->n_neighbours;
    msg->n_slots = FC_MAX_NEIGHBOURS;
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        out->ids[j] = (int32_t)prm->neighbour_ids[j];
        out->weights[j] = prm->neighbour_weights[j];
    }
    msg->neighbour_ids = out->ids;
    msg->neighbour_weights = out->weights;
    FC_PARAM_TABLE(TO_MSG, 0)
    msg->n_reals = nr;
    msg->reals = out->reals;
    msg->n_integers = ni;
    msg->integers = out->integers;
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
    int j, nr = 0, ni = 0;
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
    if (msg->n_reals != FC_MSGMAP_N_REALS || msg->n_integers != FC_MSGMAP_N_INTEGERS) {
        return fail(err, errlen,
                    "config of UAV %d: %d real and %d integer parameters, this build's "
                    "fc_param_table.h has %d and %d",
                    (int)msg->id, (int)msg->n_reals, (int)msg->n_integers, FC_MSGMAP_N_REALS,
                    FC_MSGMAP_N_INTEGERS);
    }
    memset(prm, 0, sizeof *prm);
    prm->id = (uint16_t)msg->id;
    prm->role = (fc_role)msg->role;
    prm->hears_target = msg->hears_target != 0;
    prm->target_weight = msg->target_weight;
    prm->n_neighbours = (int)msg->n_neighbours;
    for (j = 0; j < msg->n_slots && j < FC_MAX_NEIGHBOURS; ++j) {
        prm->neighbour_ids[j] = (uint16_t)msg->neighbour_ids[j];
        prm->neighbour_weights[j] = msg->neighbour_weights[j];
    }
    FC_PARAM_TABLE(FROM_MSG, 0)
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
    v3_to(out->q_est_dot, m->q_est_dot);
    v3_to(out->h_ddot, m->h_ddot);
    v3_to(out->e_q_dot, m->e_q_dot);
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
    v3_from(&out->q_est_dot, m->q_est_dot);
    v3_from(&out->h_ddot, m->h_ddot);
    v3_from(&out->e_q_dot, m->e_q_dot);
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

void fc_command_from_telemetry_msg(const fcswarm_telemetry_t *m, fcswarm_command_t *out)
{
    memset(out, 0, sizeof *out);
    out->utime = m->utime;
    out->id = m->id;
    out->step = m->step;
    out->thrust = m->thrust;
    out->alpha = m->alpha;
    out->phi = m->phi;
    out->status = m->status;
    out->saturated = m->saturated;
}

/* The counters are uint32 (saturating); the int32 fields saturate (fc_msgmap.h). */
int32_t fc_count_to_i32(uint32_t n)
{
    return n > (uint32_t)INT32_MAX ? INT32_MAX : (int32_t)n;
}

static void counts_to(const fc_neighbour_counts *c, int32_t *used, int32_t *missing, int32_t *stale,
                      int32_t *unknown, int32_t *nonfinite)
{
    *used = fc_count_to_i32(c->used);
    *missing = fc_count_to_i32(c->missing);
    *stale = fc_count_to_i32(c->stale);
    *unknown = fc_count_to_i32(c->unknown);
    *nonfinite = fc_count_to_i32(c->nonfinite);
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
