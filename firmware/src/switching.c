/* switching: AESTW (27)-(29) with the adaptive laws (28) / SPEC E21, and STA / FSTA (E16). */
#include "fc_switching.h"
#include "fc_params.h"

static float l2_of_l1(const fc_switching_params *p, float l1)
{
    /* (29) */
    return 0.5f * p->sigma1 * p->epsilon * (l1 + p->epsilon) + p->chi;
}

float fc_switching_l1_bound(float delta_s, float sigma1, float dt)
{
    return 0.6f * 2.0f * fc_powf(delta_s, 1.0f - sigma1) / dt;
}

static bool positive(float x) { return fc_isfinite(x) && x > 0.0f; }

fc_status fc_switching_init(fc_switching_state *st, const fc_switching_params *p, float dt)
{
    int j;
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    if (!positive(dt)) {
        return FC_ERR_DT;
    }
    {
        fc_status range = fc_params_check_switching(p); /* fc_param_table.h, every law */
        if (range != FC_OK) {
            return range;
        }
    }
    if (p->law == FC_SW_AESTW) {
        if (fc_absf(p->sigma2 - (2.0f * p->sigma1 - 1.0f)) > 1.0e-3f) {
            return FC_ERR_SW_SIGMA2; /* (27) */
        }
        if (p->epsilon * p->sigma1 <= 1.0f) {
            return FC_ERR_SW_EPSILON; /* eps > 1/sigma1, (35) */
        }
        if (p->adaptation == FC_ADAPT_DEADZONE_LEAK) {
            if (p->leak_rate * dt >= 1.0f) {
                return FC_ERR_SW_LEAK; /* the leak may not overshoot l1(0) in one step */
            }
            if (p->l1_max < p->l1_init ||
                p->l1_max > fc_switching_l1_bound(p->delta_s, p->sigma1, dt)) {
                return FC_ERR_SW_L1_MAX;
            }
        }
    }
    st->p = *p;
    st->integral = fc_v3_zero();
    if (p->law == FC_SW_AESTW) {
        float s1 = p->sigma1, s2 = p->sigma2;
        /* (28): w1 v1 ((s1 - s2)/(2 s1 v1))^((s1 + s2)/(2 s1)) */
        st->growth_rate = p->w1 * p->v1 *
                          fc_powf((s1 - s2) / (2.0f * s1 * p->v1), (s1 + s2) / (2.0f * s1));
        for (j = 0; j < 3; ++j) {
            st->l1.v[j] = p->l1_init; /* E8: l1(0) = 5 */
            st->l2.v[j] = l2_of_l1(p, p->l1_init);
        }
    } else {
        st->growth_rate = 0.0f;
        for (j = 0; j < 3; ++j) {
            st->l1.v[j] = p->sta_k[0];
            st->l2.v[j] = p->sta_k[1];
        }
    }
    return FC_OK;
}

static void adapt(fc_switching_state *st, fc_vec3 s, float dt)
{
    const fc_switching_params *p = &st->p;
    bool all_inside = true;
    int j;
    for (j = 0; j < 3; ++j) {
        if (fc_absf(s.v[j]) >= p->delta_s) {
            all_inside = false;
        }
    }
    for (j = 0; j < 3; ++j) {
        float l1 = st->l1.v[j];
        if (fc_absf(s.v[j]) >= p->delta_s) {
            l1 += dt * st->growth_rate; /* (28), outside the band */
        } else if (p->adaptation == FC_ADAPT_DEADZONE_LEAK && all_inside) {
            l1 -= dt * p->leak_rate * (l1 - p->l1_init); /* E21 leakage */
        }
        if (p->adaptation == FC_ADAPT_DEADZONE_LEAK) {
            l1 = fc_minf(l1, p->l1_max); /* E21 clamp */
        }
        st->l1.v[j] = l1;
        st->l2.v[j] = l2_of_l1(p, l1);
    }
}

fc_vec3 fc_switching_step(fc_switching_state *st, fc_vec3 s, float dt)
{
    const fc_switching_params *p = &st->p;
    fc_vec3 u;
    int j;
    for (j = 0; j < 3; ++j) {
        float sj = s.v[j];
        switch (p->law) {
        case FC_SW_STA:
            u.v[j] = -p->sta_k[0] * fc_sigf(sj, 0.5f) + st->integral.v[j];
            st->integral.v[j] -= dt * p->sta_k[1] * fc_sgnf(sj);
            break;
        case FC_SW_FSTA:
            u.v[j] = -p->sta_k[0] * fc_sigf(sj, 0.5f) - p->sta_k[1] * sj + st->integral.v[j];
            st->integral.v[j] -= dt * (p->sta_k[2] * fc_sgnf(sj) + p->sta_k[3] * sj);
            break;
        case FC_SW_AESTW:
        default: {
            /* (27): the integral uses the gain l2 of the current step; sig^sigma1(s) and
             * sig^sigma2(s) share one logarithm of |s| */
            float s_sigma1, s_sigma2;
            fc_sig2f(sj, p->sigma1, p->sigma2, &s_sigma1, &s_sigma2);
            u.v[j] = -st->l1.v[j] * s_sigma1 + st->integral.v[j];
            st->integral.v[j] -= dt * st->l2.v[j] * s_sigma2;
            break;
        }
        }
    }
    if (p->law == FC_SW_AESTW) {
        adapt(st, s, dt);
    }
    return u;
}
