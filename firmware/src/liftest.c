/* liftest: lift-coefficient offset from the lumped disturbance (X1, docs/interpretations.md). */
#include "fc_liftest.h"
#include "fc_params.h"

fc_status fc_liftest_init(fc_liftest_state *st, const fc_liftest_params *p)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_liftest(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    fc_liftest_reset(st);
    return FC_OK;
}

void fc_liftest_reset(fc_liftest_state *st)
{
    st->offset = 0.0f;
}

void fc_liftest_step(fc_liftest_state *st, const fc_liftest_params *p, fc_vec3 d_hat,
                     fc_vec3 sensitivity, float dt)
{
    /* X1.2: c^' = gamma (s . d^) / (s . s), |c^'| <= gamma c_max, |c^| <= c_max */
    float ss = fc_v3_dot(sensitivity, sensitivity);
    float rate;
    if (!p->enabled || !(ss >= FC_LIFTEST_MIN_SENSITIVITY * FC_LIFTEST_MIN_SENSITIVITY) ||
        !fc_v3_isfinite(d_hat) || !fc_isfinite(ss)) {
        return;
    }
    rate = fc_satf(fc_v3_dot(sensitivity, d_hat) / ss, -p->max_offset, p->max_offset) * p->rate;
    st->offset = fc_satf(st->offset + dt * rate, -p->max_offset, p->max_offset);
}
