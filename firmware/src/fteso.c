/* fteso: finite-time extended state observer, eq (24). */
#include "fc_fteso.h"
#include "fc_params.h"

fc_status fc_fteso_init(fc_fteso_state *st, const fc_fteso_params *p, fc_vec3 p0, fc_vec3 q0)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_fteso(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    if (!fc_v3_isfinite(p0) || !fc_v3_isfinite(q0)) {
        return FC_ERR_INITIAL_STATE;
    }
    st->p = *p;
    st->p_hat = p0; /* SPEC E8 */
    st->q_hat = q0;
    st->d_hat = fc_v3_zero();
    return FC_OK;
}

void fc_fteso_step(fc_fteso_state *st, fc_vec3 p, fc_vec3 u, float dt)
{
    const fc_fteso_params *k = &st->p;
    float a12 = 0.5f * (k->kappa + 1.0f);
    fc_vec3 e = fc_v3_sub(p, st->p_hat);
    fc_vec3 s12, s3;
    int j;
    for (j = 0; j < 3; ++j) {
        /* sig^a12(e), sig^kappa(e) bit for bit, sharing one root where kappa = 1/2 */
        fc_sig2f(e.v[j], a12, k->kappa, &s12.v[j], &s3.v[j]);
    }
    fc_vec3 p_dot = fc_v3_axpy(st->q_hat, k->k1, s12);
    fc_vec3 q_dot = fc_v3_add(fc_v3_axpy(st->d_hat, k->k2, s12), u);
    fc_vec3 d_dot = fc_v3_scale(s3, k->k3);
    st->p_hat = fc_v3_axpy(st->p_hat, dt, p_dot);
    st->q_hat = fc_v3_axpy(st->q_hat, dt, q_dot);
    st->d_hat = fc_v3_axpy(st->d_hat, dt, d_dot);
}
