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

fc_dfte_rates fc_dfte_rates_at(const fc_dfte_state *st, const fc_formation_ref *ref,
                               const fc_dfte_neighbour *nb, int n)
{
    const fc_dfte_params *p = &st->p;
    fc_vec3 sum_p = fc_v3_zero(), sum_q = fc_v3_zero();
    fc_vec3 own_p = st->p_est, own_q = st->q_est;
    fc_dfte_rates r;
    int j;

    if (p->use_offsets) { /* (16): compare p~ - h, q~ - h' */
        own_p = fc_v3_sub(own_p, ref->h);
        own_q = fc_v3_sub(own_q, ref->h_dot);
    }
    for (j = 0; j < n; ++j) {
        fc_vec3 pj = nb[j].p_est, qj = nb[j].q_est;
        if (p->use_offsets) {
            pj = fc_v3_sub(pj, nb[j].h);
            qj = fc_v3_sub(qj, nb[j].h_dot);
        }
        sum_p = fc_v3_axpy(sum_p, nb[j].weight, fc_v3_sub(own_p, pj));
        sum_q = fc_v3_axpy(sum_q, nb[j].weight, fc_v3_sub(own_q, qj));
    }
    r.p_dot = fc_v3_axpy(st->q_est, -p->kp, fc_v3_sig(sum_p, p->sigma0));
    r.q_dot = fc_v3_scale(fc_v3_sig(sum_q, p->sigma0), -p->kv);
    return r;
}

fc_dfte_rates fc_dfte_step(fc_dfte_state *st, const fc_formation_ref *ref,
                           const fc_dfte_neighbour *nb, int n, float dt)
{
    fc_dfte_rates r = fc_dfte_rates_at(st, ref, nb, n);
    st->p_est = fc_v3_axpy(st->p_est, dt, r.p_dot);
    st->q_est = fc_v3_axpy(st->q_est, dt, r.q_dot);
    return r;
}
