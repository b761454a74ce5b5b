/* alloc: virtual control -> (T, alpha, phi), eq (13) in the form of SPEC E4, with saturation. */
#include "fc_alloc.h"
#include "fc_params.h"

/* airspeeds above this are sensor faults for any airframe this module is for:
 * clamping keeps q S finite for any finite input */
#define ALLOC_MAX_AIRSPEED 200.0f

fc_status fc_alloc_init(fc_alloc_state *st, const fc_alloc_params *p)
{
    float qs, alpha;
    if (st == 0 || p == 0) {
        return FC_ERR_NULL;
    }
    {
        fc_status range = fc_params_check_alloc(p); /* fc_param_table.h */
        if (range != FC_OK) {
            return range;
        }
    }
    if (p->thrust_max <= p->thrust_min) {
        return FC_ERR_AL_THRUST_MAX;
    }
    st->p = *p;
    st->induced_k = p->chord / (FC_PI * p->span);
    /* safe command: wings level, lift = weight, thrust = drag at trim airspeed */
    qs = 0.5f * p->rho * p->trim_airspeed * p->trim_airspeed * p->wing_area;
    alpha = fc_satf((p->mass * p->gravity / qs - p->cl0) / p->cl_alpha, -p->alpha_max,
                    p->alpha_max);
    st->last.alpha = alpha;
    st->last.phi = 0.0f;
    st->last.thrust = fc_satf(fc_alloc_drag(st, alpha, qs), p->thrust_min, p->thrust_max);
    return FC_OK;
}

float fc_alloc_drag(const fc_alloc_state *st, float alpha, float qs)
{
    /* eq (4): D = (CD0 + l_c/(pi l_b) (CL0 + CLa a)^2) q S */
    float cl = st->p.cl0 + st->p.cl_alpha * alpha;
    return (st->p.cd0 + st->induced_k * cl * cl) * qs;
}

static float linear_drag(const fc_alloc_state *st, float alpha, float qs)
{
    /* eq (11)/(13): the drag linearised in alpha */
    const fc_alloc_params *p = &st->p;
    return (p->cd0 + st->induced_k * p->cl0 * p->cl0 +
            2.0f * st->induced_k * p->cl0 * p->cl_alpha * alpha) * qs;
}

static float dynamic_pressure_area(const fc_alloc_state *st, float airspeed)
{
    float va = fc_satf(fc_absf(airspeed), st->p.min_airspeed, ALLOC_MAX_AIRSPEED);
    return 0.5f * st->p.rho * va * va * st->p.wing_area;
}

static bool exact_model(const fc_alloc_state *st)
{
    return st->p.mode != FC_ALLOC_EQ13 && st->p.iterations > 0;
}

fc_vec3 fc_alloc_forward(const fc_alloc_state *st, fc_command c, float theta_m, float psi_m,
                         float airspeed)
{
    const fc_alloc_params *p = &st->p;
    float qs = dynamic_pressure_area(st, airspeed);
    float lift = (p->cl0 + p->cl_alpha * c.alpha) * qs;
    float axial, normal;
    fc_mat3 r = fc_path_rotation(theta_m, psi_m);
    fc_vec3 um, u;
    if (exact_model(st)) {
        axial = c.thrust * fc_cosf(c.alpha) - fc_alloc_drag(st, c.alpha, qs);
        normal = lift + c.thrust * fc_sinf(c.alpha);
    } else if (p->mode == FC_ALLOC_EQ13) {
        axial = c.thrust - linear_drag(st, c.alpha, qs);
        normal = lift;
    } else {
        axial = c.thrust - fc_alloc_drag(st, c.alpha, qs);
        normal = lift;
    }
    um = fc_v3(axial / p->mass, normal * fc_cosf(c.phi) / p->mass,
               normal * fc_sinf(c.phi) / p->mass);
    u = fc_m3_mul(&r, um);
    u.v[1] -= p->gravity; /* + g_y */
    return u;
}

static fc_command saturate(const fc_alloc_params *p, fc_command c, uint32_t *flags)
{
    fc_command s;
    s.thrust = fc_satf(c.thrust, p->thrust_min, p->thrust_max);
    s.alpha = fc_satf(c.alpha, -p->alpha_max, p->alpha_max);
    s.phi = fc_satf(c.phi, -p->phi_max, p->phi_max);
    if (s.thrust != c.thrust) {
        *flags |= FC_SAT_THRUST;
    }
    if (s.alpha != c.alpha) {
        *flags |= FC_SAT_ALPHA;
    }
    if (s.phi != c.phi) {
        *flags |= FC_SAT_PHI;
    }
    return s;
}

fc_alloc_result fc_alloc_hold(const fc_alloc_state *st)
{
    /* the last valid command is inside the limits by construction */
    fc_alloc_result res;
    res.saturated = FC_SAT_INVALID;
    res.cmd = st->last;
    res.unsat = st->last;
    res.u_ach = fc_alloc_forward(st, st->last, 0.0f, 0.0f, st->p.trim_airspeed);
    return res;
}

fc_alloc_result fc_alloc_step(fc_alloc_state *st, fc_vec3 u, float theta_m, float psi_m,
                              float airspeed)
{
    const fc_alloc_params *p = &st->p;
    fc_alloc_result res;
    fc_command c;
    fc_vec3 um;
    float qs, normal, cphi, sphi;
    int k;

    res.saturated = 0u;
    if (!fc_v3_isfinite(u) || !fc_isfinite(theta_m) || !fc_isfinite(psi_m) ||
        !fc_isfinite(airspeed)) {
        res = fc_alloc_hold(st);
        if (fc_isfinite(theta_m) && fc_isfinite(psi_m) && fc_isfinite(airspeed)) {
            res.u_ach = fc_alloc_forward(st, st->last, theta_m, psi_m, airspeed);
        }
        return res;
    }

    qs = dynamic_pressure_area(st, airspeed);
    {
        fc_mat3 r = fc_path_rotation(theta_m, psi_m);
        fc_vec3 ug = u;
        ug.v[1] += p->gravity; /* u - g_y */
        um = fc_m3_tmul(&r, ug); /* u_m = R'^T (u - g_y) */
    }

    if (p->mode == FC_ALLOC_ATAN2) {
        c.phi = fc_atan2f(um.v[2], um.v[1]);
    } else if (um.v[1] != 0.0f) {
        c.phi = fc_atanf(um.v[2] / um.v[1]); /* arctan branch, |phi| < 90 deg */
    } else {
        c.phi = um.v[2] > 0.0f ? 0.5f * FC_PI : (um.v[2] < 0.0f ? -0.5f * FC_PI : 0.0f);
    }
    cphi = fc_cosf(c.phi);
    sphi = fc_sinf(c.phi);
    /* signed normal force F = L + T sin a (SPEC E4) */
    normal = p->mass * (um.v[1] * cphi + um.v[2] * sphi);
    if (p->mode == FC_ALLOC_EQ13 && fc_absf(sphi) > 1.0e-6f) {
        normal = p->mass * um.v[2] / sphi; /* eq (13) as printed */
    }
    c.alpha = (normal / qs - p->cl0) / p->cl_alpha;
    if (p->mode == FC_ALLOC_EQ13) {
        c.thrust = p->mass * um.v[0] + linear_drag(st, c.alpha, qs);
    } else {
        c.thrust = p->mass * um.v[0] + fc_alloc_drag(st, c.alpha, qs);
    }
    if (exact_model(st)) {
        /* Newton refinement on the exact model: with T = (m u_m1 + D(a))/cos a,
         * g(a) = L(a) + (m u_m1 + D(a)) tan a - F = 0 (eq (2) with T cos a, T sin a).
         * Starts from the E4 closed form; converges quadratically (g' ~ CLa qS). */
        float axial = p->mass * um.v[0];
        for (k = 0; k < p->iterations; ++k) {
            float ca = fc_cosf(c.alpha), sa = fc_sinf(c.alpha), ta = sa / ca;
            float cl = p->cl0 + p->cl_alpha * c.alpha;
            float drag = (p->cd0 + st->induced_k * cl * cl) * qs;
            float g = cl * qs + (axial + drag) * ta - normal;
            float dg = p->cl_alpha * qs + 2.0f * st->induced_k * cl * p->cl_alpha * qs * ta +
                       (axial + drag) / (ca * ca);
            if (!(dg > 0.5f * p->cl_alpha * qs)) {
                dg = p->cl_alpha * qs; /* keep the step well posed far from trim */
            }
            /* stay in the branch |a| < 69 deg (saturation clips to alpha_max later) */
            c.alpha = fc_satf(c.alpha - g / dg, -1.2f, 1.2f);
        }
        c.thrust = (axial + fc_alloc_drag(st, c.alpha, qs)) / fc_cosf(c.alpha);
    }
    res.unsat = c;
    res.cmd = saturate(p, c, &res.saturated);
    if (!fc_isfinite(res.cmd.thrust) || !fc_isfinite(res.cmd.alpha) ||
        !fc_isfinite(res.cmd.phi)) {
        /* unreachable with finite inputs (fc_satf maps NaN to the lower limit); kept as a guard */
        res.cmd = st->last;
        res.saturated |= FC_SAT_INVALID;
    }
    st->last = res.cmd;
    res.u_ach = res.saturated == 0u ? u : fc_alloc_forward(st, res.cmd, theta_m, psi_m, airspeed);
    return res;
}
