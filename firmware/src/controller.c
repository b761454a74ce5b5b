/* controller: composition of the blocks into the per-UAV two-layer controller (sec 3). */
#include "fc_controller.h"
#include "fc_params.h"

static bool positive(float x) { return fc_isfinite(x) && x > 0.0f; }

/* A row's preset value: FC_PARAM_REF(p) = def. */
#define SET_DEFAULT(p, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                    choices)                                                                  \
    FC_PARAM_REF(p, block, field) = def;
/* The literal preset differs from the default in a few rows (SPEC E20): the comparison of
 * two constants folds, so only those rows cost code. */
#define SET_LITERAL(p, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                    choices)                                                                  \
    if ((def) != (lit)) {                                                                     \
        FC_PARAM_REF(p, block, field) = lit;                                                  \
    }

/* The identity and topology fields (not in fc_param_table.h): a leader alone, to be set
 * by the caller. */
static void default_topology(fc_controller_params *p)
{
    int j;
    p->id = 1u;
    p->role = FC_ROLE_LEADER;
    p->hears_target = false;
    p->target_weight = 1.0f;
    p->n_neighbours = 0;
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        p->neighbour_ids[j] = 0u;
        p->neighbour_weights[j] = 1.0f;
    }
}

void fc_controller_default_params(fc_controller_params *p)
{
    default_topology(p);
    FC_PARAM_TABLE(SET_DEFAULT, p)
}

void fc_controller_literal_params(fc_controller_params *p)
{
    fc_controller_default_params(p);
    FC_PARAM_TABLE(SET_LITERAL, p)
}

static fc_status validate_topology(const fc_controller_params *p)
{
    int j, k;
    fc_status st = fc_params_check_ctl(p); /* dt, max_neighbour_age: fc_param_table.h */
    if (st != FC_OK) {
        return st;
    }
    if (p->role != FC_ROLE_LEADER && p->role != FC_ROLE_FOLLOWER) {
        return FC_ERR_ROLE;
    }
    if (p->id == 0u) {
        return FC_ERR_NEIGHBOUR_ID; /* 0 is the target */
    }
    if (p->hears_target && p->role != FC_ROLE_LEADER) {
        return FC_ERR_TARGET_ACCESS; /* only leaders hear the target (eq (14)) */
    }
    if (p->hears_target && !positive(p->target_weight)) {
        return FC_ERR_TARGET_WEIGHT;
    }
    if (p->n_neighbours < 0 || p->n_neighbours > FC_MAX_NEIGHBOURS ||
        (p->n_neighbours == 0 && !p->hears_target)) {
        return FC_ERR_N_NEIGHBOURS; /* with nothing to hear, the estimator is open loop */
    }
    for (j = 0; j < p->n_neighbours; ++j) {
        if (p->neighbour_ids[j] == 0u || p->neighbour_ids[j] == p->id) {
            return FC_ERR_NEIGHBOUR_ID;
        }
        for (k = 0; k < j; ++k) {
            if (p->neighbour_ids[k] == p->neighbour_ids[j]) {
                return FC_ERR_NEIGHBOUR_ID;
            }
        }
        if (!positive(p->neighbour_weights[j])) {
            return FC_ERR_NEIGHBOUR_WEIGHT;
        }
    }
    if (p->role == FC_ROLE_FOLLOWER &&
        (p->formation.radius != 0.0f || p->formation.height != 0.0f)) {
        return FC_ERR_FORM_RADIUS; /* followers have no formation offset */
    }
    return FC_OK;
}

fc_status fc_controller_init(fc_controller *c, const fc_controller_params *p, fc_vec3 p0,
                             fc_vec3 q0)
{
    fc_status st;
    fc_dfte_params dp;
    if (c == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    c->initialised = false;
    st = validate_topology(p);
    if (st != FC_OK) {
        return st;
    }
    if (!fc_v3_isfinite(p0) || !fc_v3_isfinite(q0)) {
        return FC_ERR_INITIAL_STATE;
    }
    st = fc_formation_init(&c->formation, &p->formation);
    if (st != FC_OK) {
        return st;
    }
    dp = p->dfte;
    dp.use_offsets = p->role == FC_ROLE_LEADER;
    st = fc_dfte_init(&c->dfte, &dp, p0, q0);
    if (st != FC_OK) {
        return st;
    }
    st = fc_fteso_init(&c->fteso, &p->fteso, p0, q0);
    if (st != FC_OK) {
        return st;
    }
    st = fc_nitsm_init(&c->nitsm, &p->nitsm, q0);
    if (st != FC_OK) {
        return st;
    }
    st = fc_switching_init(&c->switching, &p->switching, p->dt);
    if (st != FC_OK) {
        return st;
    }
    st = fc_alloc_init(&c->alloc, &p->alloc);
    if (st != FC_OK) {
        return st;
    }
    c->p = *p;
    c->p.dfte.use_offsets = dp.use_offsets;
    c->next_step = 0u;
    c->out.id = p->id;
    c->out.step = 0u;
    c->out.p_est = p0;
    c->out.q_est = q0;
    c->out.h = fc_v3_zero();
    c->out.h_dot = fc_v3_zero();
    c->out.e_p = fc_v3_zero();
    c->out.e_q = fc_v3_zero();
    c->pending_valid = false;
    c->pending_u_eq = fc_v3_zero();
    c->pending_u = fc_v3_zero();
    c->pending_p = p0;
    c->total_counts.used = 0u;
    c->total_counts.missing = 0u;
    c->total_counts.stale = 0u;
    c->total_counts.unknown = 0u;
    c->total_counts.nonfinite = 0u;
    c->initialised = true;
    return FC_OK;
}

static bool msg_finite(const fc_neighbour_msg *m)
{
    return fc_v3_isfinite(m->p_est) && fc_v3_isfinite(m->q_est) && fc_v3_isfinite(m->h) &&
           fc_v3_isfinite(m->h_dot) && fc_v3_isfinite(m->e_p) && fc_v3_isfinite(m->e_q);
}

static bool sensors_finite(const fc_sensors *s)
{
    return fc_v3_isfinite(s->p) && fc_v3_isfinite(s->q) && fc_isfinite(s->airspeed) &&
           fc_isfinite(s->theta) && fc_isfinite(s->psi);
}

/* Picks, for each configured neighbour, the newest usable message of
 * steps k-1 .. k-max_age; returns the chosen index per neighbour (-1: none). */
static void select_neighbours(const fc_controller *c, uint32_t k, const fc_neighbour_msg *nbrs,
                              int n, int chosen[FC_MAX_NEIGHBOURS], fc_neighbour_counts *cnt)
{
    const fc_controller_params *p = &c->p;
    int i, j;
    for (j = 0; j < p->n_neighbours; ++j) {
        chosen[j] = -1;
    }
    for (i = 0; i < n && nbrs != 0; ++i) {
        const fc_neighbour_msg *m = &nbrs[i];
        int slot = -1;
        for (j = 0; j < p->n_neighbours; ++j) {
            if (p->neighbour_ids[j] == m->id) {
                slot = j;
            }
        }
        if (slot < 0) {
            cnt->unknown++;
            continue;
        }
        if (m->step >= k || k - m->step > p->max_neighbour_age) {
            cnt->stale++;
            continue;
        }
        if (!msg_finite(m)) {
            cnt->nonfinite++;
            continue;
        }
        if (chosen[slot] < 0 || nbrs[chosen[slot]].step < m->step) {
            chosen[slot] = i;
        }
    }
    for (j = 0; j < p->n_neighbours; ++j) {
        if (chosen[j] < 0) {
            cnt->missing++;
        } else {
            cnt->used++;
        }
    }
}

static void add_counts(fc_neighbour_counts *a, const fc_neighbour_counts *b)
{
    a->used += b->used;
    a->missing += b->missing;
    a->stale += b->stale;
    a->unknown += b->unknown;
    a->nonfinite += b->nonfinite;
}

static void fill_gain_telemetry(const fc_controller *c, fc_telemetry *tel)
{
    tel->l1 = c->switching.l1;
    tel->l2 = c->switching.l2;
    tel->d_hat = c->fteso.d_hat;
    tel->p_est = c->dfte.p_est;
    tel->q_est = c->dfte.q_est;
    tel->total_counts = c->total_counts;
}

fc_vec3 fc_controller_law(fc_controller *c, const fc_sensors *s, const fc_neighbour_msg *nbrs,
                          int n, fc_telemetry *tel)
{
    const fc_controller_params *p = &c->p;
    fc_dfte_neighbour dn[FC_MAX_NEIGHBOURS + 1];
    fc_nitsm_neighbour nn[FC_MAX_NEIGHBOURS + 1];
    int chosen[FC_MAX_NEIGHBOURS];
    fc_neighbour_counts cnt = {0u, 0u, 0u, 0u, 0u};
    fc_formation_ref ref;
    fc_dfte_rates rates;
    fc_vec3 e_p, e_q, u_eq, u_sw, u, sv;
    uint32_t k;
    int j, m = 0;
    fc_status status = FC_OK;

    c->pending_valid = false;
    if (!sensors_finite(s)) {
        /* nothing is advanced; the caller holds the last command */
        if (tel != 0) {
            for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
                tel->neighbour_age[j] = 0u;
            }
            tel->status = FC_WARN_SENSOR_NONFINITE;
            tel->step = s->step;
            tel->step_counts = cnt;
            tel->s = fc_v3_zero();
            tel->u_eq = fc_v3_zero();
            tel->u_sw = fc_v3_zero();
            tel->u = fc_v3_zero();
            tel->h = fc_v3_zero();
            fill_gain_telemetry(c, tel);
        }
        return fc_v3_zero();
    }
    k = s->step;
    if (k != c->next_step) {
        status = FC_WARN_STEP_ORDER;
    }
    c->next_step = k + 1u;

    ref = fc_formation_eval(&c->formation, (float)k * p->dt);
    select_neighbours(c, k, nbrs, n, chosen, &cnt);
    for (j = 0; j < FC_MAX_NEIGHBOURS && tel != 0; ++j) {
        tel->neighbour_age[j] = 0u;
    }
    for (j = 0; j < p->n_neighbours; ++j) {
        const fc_neighbour_msg *msg;
        if (chosen[j] < 0) {
            continue;
        }
        msg = &nbrs[chosen[j]];
        if (tel != 0) {
            tel->neighbour_age[j] = (uint16_t)(k - msg->step); /* <= max age <= 1000 */
        }
        dn[m].p_est = msg->p_est;
        dn[m].q_est = msg->q_est;
        dn[m].h = msg->h;
        dn[m].h_dot = msg->h_dot;
        dn[m].weight = p->neighbour_weights[j];
        nn[m].e_p = msg->e_p;
        nn[m].e_q = msg->e_q;
        if (p->predict_neighbours) {
            /* D1: bring the neighbour's step k - a values to step k (first order) */
            float lead = (float)(k - msg->step) * p->dt;
            dn[m].p_est = fc_v3_axpy(dn[m].p_est, lead, msg->q_est);
            dn[m].h = fc_v3_axpy(dn[m].h, lead, msg->h_dot);
            nn[m].e_p = fc_v3_axpy(nn[m].e_p, lead, msg->e_q);
        }
        nn[m].weight = p->neighbour_weights[j];
        ++m;
    }
    if (p->hears_target) {
        if (s->target_valid && fc_v3_isfinite(s->target_p) && fc_v3_isfinite(s->target_q)) {
            /* the target: p~_0 = p0, q~_0 = q0, h_0 = 0 (16); its tracking error is 0 */
            dn[m].p_est = s->target_p;
            dn[m].q_est = s->target_q;
            dn[m].h = fc_v3_zero();
            dn[m].h_dot = fc_v3_zero();
            dn[m].weight = p->target_weight;
            nn[m].e_p = fc_v3_zero();
            nn[m].e_q = fc_v3_zero();
            nn[m].weight = p->target_weight;
            ++m;
        } else if (status == FC_OK) {
            status = FC_WARN_TARGET_MISSING;
        }
    }
    add_counts(&c->total_counts, &cnt);

    /* step k's reference and errors: the outgoing message */
    e_p = fc_v3_sub(s->p, c->dfte.p_est);
    e_q = fc_v3_sub(s->q, c->dfte.q_est);
    c->out.id = p->id;
    c->out.step = k;
    c->out.p_est = c->dfte.p_est;
    c->out.q_est = c->dfte.q_est;
    c->out.h = ref.h;
    c->out.h_dot = ref.h_dot;
    c->out.e_p = e_p;
    c->out.e_q = e_q;

    if (tel != 0) {
        tel->p_est = c->dfte.p_est;
        tel->q_est = c->dfte.q_est;
        tel->h = ref.h;
    }
    /* upper layer: (16)/(22); q~' is exact from its right-hand side (E7) */
    rates = fc_dfte_step(&c->dfte, &ref, dn, m, p->dt);

    /* lower layer: (26), (25), (27)-(29), (30) */
    u_eq = fc_nitsm_equivalent(&c->nitsm, e_p, e_q, nn, m, rates.q_dot);
    sv = fc_nitsm_surface(&c->nitsm, s->q);
    if (tel != 0) {
        tel->l1 = c->switching.l1; /* gains in force at this step */
        tel->l2 = c->switching.l2;
        tel->d_hat = c->fteso.d_hat;
    }
    u_sw = fc_switching_step(&c->switching, sv, p->dt);
    u = fc_v3_sub(fc_v3_add(u_eq, u_sw), c->fteso.d_hat);

    c->pending_u_eq = u_eq;
    c->pending_u = u;
    c->pending_p = s->p;
    c->pending_valid = true;
    if (tel != 0) {
        tel->step = k;
        tel->status = status;
        tel->s = sv;
        tel->u_eq = u_eq;
        tel->u_sw = u_sw;
        tel->u = u;
        tel->step_counts = cnt;
        tel->total_counts = c->total_counts;
    }
    return u;
}

void fc_controller_commit(fc_controller *c, fc_vec3 u_ach, fc_telemetry *tel)
{
    fc_vec3 u_obs;
    if (!c->pending_valid) {
        return;
    }
    c->pending_valid = false;
    if (!fc_v3_isfinite(u_ach)) {
        u_ach = c->pending_u;
    }
    /* E15/E17: the FTESO sees the achieved virtual control unless literal */
    u_obs = c->p.fteso.input == FC_FTESO_INPUT_ACHIEVED ? u_ach : c->pending_u;
    fc_fteso_step(&c->fteso, c->pending_p, u_obs, c->p.dt);
    fc_nitsm_step(&c->nitsm, c->pending_u_eq, c->pending_u, u_ach, c->p.dt);
    if (tel != 0) {
        tel->u_ach = u_ach;
    }
}

fc_command fc_controller_step(fc_controller *c, const fc_sensors *s,
                              const fc_neighbour_msg *nbrs, int n, fc_telemetry *tel)
{
    fc_telemetry scratch;
    fc_telemetry *t = tel != 0 ? tel : &scratch;
    fc_alloc_result a;
    fc_vec3 u;

    if (c == 0 || !c->initialised) {
        /* no state and no limits to trust: all-zero is inside any valid limits
         * (T_min >= 0 is not known here; callers must check the init status) */
        fc_command z = {0.0f, 0.0f, 0.0f};
        if (tel != 0) {
            tel->status = FC_ERR_NOT_INITIALISED;
        }
        return z;
    }
    if (s == 0) {
        t->status = FC_ERR_NULL;
        return fc_alloc_hold(&c->alloc).cmd;
    }
    u = fc_controller_law(c, s, nbrs, n, t);
    if (t->status == FC_WARN_SENSOR_NONFINITE) {
        a = fc_alloc_hold(&c->alloc);
        t->saturated = a.saturated;
        t->cmd = a.cmd;
        t->u_ach = a.u_ach;
        return a.cmd;
    }
    a = fc_alloc_step(&c->alloc, u, s->theta, s->psi, s->airspeed);
    fc_controller_commit(c, a.u_ach, t);
    t->saturated = a.saturated;
    t->cmd = a.cmd;
    return a.cmd;
}

void fc_controller_message(const fc_controller *c, fc_neighbour_msg *msg)
{
    *msg = c->out;
}
