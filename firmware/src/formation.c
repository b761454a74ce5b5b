/* formation: rotating-ring formation offset h_i(t) and its derivatives (Table 4, SPEC E3). */
#include "fc_formation.h"
#include "fc_params.h"

fc_status fc_formation_init(fc_formation_state *st, const fc_formation_params *p)
{
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_formation(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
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
