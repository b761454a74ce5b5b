/* dfte: distributed finite-time estimator, eqs (16) (leaders) and (22) (followers). */
#include "fc_dfte.h"
#include "fc_params.h"

fc_status fc_dfte_init(fc_dfte_state *st, const fc_dfte_params *p, fc_vec3 p0, fc_vec3 q0)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_dfte(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    if (!fc_v3_isfinite(p0) || !fc_v3_isfinite(q0)) {
        return FC_ERR_INITIAL_STATE;
    }
    st->p = *p;
    st->p_est = p0; /* SPEC E8 */
    st->q_est = q0;
    return FC_OK;
}

void fc_dfte_sums_begin(const fc_dfte_state *st, const fc_formation_ref *ref, fc_dfte_sums *s)
{
    s->own_p = st->p_est;
    s->own_q = st->q_est;
    if (st->p.use_offsets) { /* (16): compare p~ - h, q~ - h' */
        s->own_p = fc_v3_sub(s->own_p, ref->h);
        s->own_q = fc_v3_sub(s->own_q, ref->h_dot);
    }
    s->sum_p = fc_v3_zero();
    s->sum_q = fc_v3_zero();
}

fc_dfte_rates fc_dfte_rates_of(const fc_dfte_state *st, const fc_dfte_sums *s)
{
    fc_dfte_rates r;
    r.p_dot = fc_v3_axpy(st->q_est, -st->p.kp, fc_v3_sig(s->sum_p, st->p.sigma0));
    r.q_dot = fc_v3_scale(fc_v3_sig(s->sum_q, st->p.sigma0), -st->p.kv);
    return r;
}

fc_dfte_rates fc_dfte_step_sums(fc_dfte_state *st, const fc_dfte_sums *s, float dt)
{
    fc_dfte_rates r = fc_dfte_rates_of(st, s);
    st->p_est = fc_v3_axpy(st->p_est, dt, r.p_dot);
    st->q_est = fc_v3_axpy(st->q_est, dt, r.q_dot);
    return r;
}

static void sums_of(const fc_dfte_state *st, const fc_formation_ref *ref,
                    const fc_dfte_neighbour *nb, int n, fc_dfte_sums *s)
{
    int j;
    fc_dfte_sums_begin(st, ref, s);
    for (j = 0; j < n; ++j) {
        fc_dfte_sums_add(st, s, nb[j].p_est, nb[j].q_est, nb[j].h, nb[j].h_dot, nb[j].weight);
    }
}

fc_dfte_rates fc_dfte_rates_at(const fc_dfte_state *st, const fc_formation_ref *ref,
                               const fc_dfte_neighbour *nb, int n)
{
    fc_dfte_sums s;
    sums_of(st, ref, nb, n, &s);
    return fc_dfte_rates_of(st, &s);
}

fc_dfte_rates fc_dfte_step(fc_dfte_state *st, const fc_formation_ref *ref,
                           const fc_dfte_neighbour *nb, int n, float dt)
{
    fc_dfte_sums s;
    sums_of(st, ref, nb, n, &s);
    return fc_dfte_step_sums(st, &s, dt);
}
