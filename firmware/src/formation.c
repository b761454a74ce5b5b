/* formation: rotating-ring formation offset h_i(t) and its derivatives (Table 4, SPEC E3). */
#include "fc_formation.h"

fc_status fc_formation_init(fc_formation_state *st, const fc_formation_params *p)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    if (!fc_isfinite(p->radius) || p->radius < 0.0f || p->radius > 1.0e5f) {
        return FC_ERR_FORM_RADIUS;
    }
    if (!fc_isfinite(p->rate) || fc_absf(p->rate) > 10.0f) {
        return FC_ERR_FORM_RATE;
    }
    if (!fc_isfinite(p->phase)) {
        return FC_ERR_FORM_PHASE;
    }
    if (!fc_isfinite(p->height) || fc_absf(p->height) > 1.0e5f) {
        return FC_ERR_FORM_HEIGHT;
    }
    st->p = *p;
    return FC_OK;
}

fc_formation_ref fc_formation_eval(const fc_formation_state *st, float t)
{
    fc_formation_ref r;
    const fc_formation_params *p = &st->p;
    float a = p->rate * t + p->phase;
    float c = fc_cosf(a), s = fc_sinf(a);
    float rw = p->radius * p->rate;
    float rw2 = rw * p->rate;
    r.h = fc_v3(p->radius * c, p->height, p->radius * s);
    r.h_dot = fc_v3(-rw * s, 0.0f, rw * c);
    r.h_ddot = fc_v3(-rw2 * c, 0.0f, -rw2 * s);
    return r;
}
