/* accest: the reference's acceleration from the DFTE's own correction (X2, docs/interpretations.md). */
#include "fc_accest.h"
#include "fc_params.h"

fc_status fc_accest_init(fc_accest_state *st, const fc_accest_params *p)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_accest(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    fc_accest_reset(st);
    return FC_OK;
}

void fc_accest_reset(fc_accest_state *st)
{
    st->accel = fc_v3_zero();
}

fc_vec3 fc_accest_step(fc_accest_state *st, const fc_accest_params *p, fc_vec3 correction,
                       float dt)
{
    fc_vec3 used = st->accel;
    int k;
    if (!p->enabled || !fc_v3_isfinite(correction)) {
        return used;
    }
    /* X2: a^' = lambda (-kv sig^s0(sum_q)), |a^_k| <= a_max */
    for (k = 0; k < 3; ++k) {
        st->accel.v[k] =
            fc_satf(st->accel.v[k] + dt * p->rate * correction.v[k], -p->max_accel, p->max_accel);
    }
    return used;
}
