/* nitsm: sliding surface (25), equivalent control (26), back-calculation of SPEC E17. */
#include "fc_nitsm.h"
#include "fc_params.h"

fc_status fc_nitsm_init(fc_nitsm_state *st, const fc_nitsm_params *p, fc_vec3 q0)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_nitsm(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    if (fc_absf(p->beta2 - 2.0f * p->beta1 / (p->beta1 + 1.0f)) > 1.0e-3f) {
        return FC_ERR_NITSM_BETA2; /* (25): beta2 = 2 beta1 / (beta1 + 1) */
    }
    if (!fc_v3_isfinite(q0)) {
        return FC_ERR_INITIAL_STATE;
    }
    st->p = *p;
    st->q_initial = q0;
    st->integral = fc_v3_zero();
    return FC_OK;
}

fc_vec3 fc_nitsm_equivalent(const fc_nitsm_state *st, fc_vec3 e_p, fc_vec3 e_q,
                            const fc_nitsm_neighbour *nb, int n, fc_vec3 q_est_dot)
{
    fc_vec3 sum_p = fc_v3_zero(), sum_q = fc_v3_zero();
    int j;
    for (j = 0; j < n; ++j) {
        sum_p = fc_v3_axpy(sum_p, nb[j].weight, fc_v3_sub(e_p, nb[j].e_p));
        sum_q = fc_v3_axpy(sum_q, nb[j].weight, fc_v3_sub(e_q, nb[j].e_q));
    }
    return fc_nitsm_equivalent_sums(st, sum_p, sum_q, q_est_dot);
}

fc_vec3 fc_nitsm_equivalent_sums(const fc_nitsm_state *st, fc_vec3 sum_p, fc_vec3 sum_q,
                                 fc_vec3 q_est_dot)
{
    const fc_nitsm_params *p = &st->p;
    fc_vec3 u = fc_v3_axpy(q_est_dot, -p->l3, fc_v3_sig(sum_p, p->beta1));
    return fc_v3_axpy(u, -p->l4, fc_v3_sig(sum_q, p->beta2));
}

fc_vec3 fc_nitsm_surface(const fc_nitsm_state *st, fc_vec3 q)
{
    return fc_v3_sub(fc_v3_sub(q, st->q_initial), st->integral);
}

void fc_nitsm_step(fc_nitsm_state *st, fc_vec3 u_eq, fc_vec3 u_cmd, fc_vec3 u_ach, float dt)
{
    fc_vec3 rate = u_eq;
    if (st->p.integral == FC_NITSM_BACK_CALCULATION) {
        rate = fc_v3_add(rate, fc_v3_sub(u_ach, u_cmd));
    }
    st->integral = fc_v3_axpy(st->integral, dt, rate);
}
