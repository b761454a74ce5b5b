/* formation: rotating-ring formation offset h_i(t) and its derivatives (Table 4, SPEC E3). */
#include "fc_formation.h"
#include "fc_params.h"

#include <string.h>

/* 2^128 / (2 pi), the turns per radian in 2^-128 units, as four words (high first). */
static const uint32_t turns_per_rad_q128[4] = {0x28be60dbu, 0x9391054au, 0x7f09d5f4u,
                                               0x7d4d3770u};

/* Sign, 24-bit integer mantissa and exponent of a finite float: x = sign * m 2^e. */
static uint32_t float_parts(float x, int *e, int *negative)
{
    uint32_t bits, m;
    int biased;
    memcpy(&bits, &x, sizeof bits);
    *negative = (bits >> 31) != 0u;
    biased = (int)((bits >> 23) & 0xffu);
    m = bits & 0x7fffffu;
    if (biased == 0) { /* subnormal */
        *e = -149;
        return m;
    }
    *e = biased - 150;
    return m | 0x800000u;
}

/* The phase increment w dt / 2pi per step in 2^-64 turn, modulo one turn: the 48-bit
 * exact product of the mantissas of w and dt times 2^128/2pi, shifted to 2^-64 units.
 * Truncated: at most 2^-64 turn per step below the exact value of the float w dt. */
static void turn_increment(float rate, float dt, uint32_t *hi, uint32_t *lo)
{
    int er, ed, nr, nd, shift, i;
    uint64_t m = (uint64_t)float_parts(rate, &er, &nr) * (uint64_t)float_parts(dt, &ed, &nd);
    uint32_t prod[6] = {0u, 0u, 0u, 0u, 0u, 0u}; /* 192 bits, little-endian words */
    uint32_t m_w[2];
    uint64_t inc = 0u;
    int a, b;
    m_w[0] = (uint32_t)m;
    m_w[1] = (uint32_t)(m >> 32);
    for (a = 0; a < 2; ++a) {
        uint64_t carry = 0u;
        for (b = 0; b < 4; ++b) {
            uint64_t t = (uint64_t)m_w[a] * turns_per_rad_q128[3 - b] + prod[a + b] + carry;
            prod[a + b] = (uint32_t)t;
            carry = t >> 32;
        }
        for (i = a + 4; i < 6 && carry != 0u; ++i) {
            uint64_t t = (uint64_t)prod[i] + carry;
            prod[i] = (uint32_t)t;
            carry = t >> 32;
        }
    }
    /* value = prod 2^(er + ed - 128) turn; in 2^-64 units: prod >> (64 - er - ed) */
    shift = 64 - er - ed;
    if (shift >= 0 && shift < 192) {
        for (i = 0; i < 64; ++i) {
            int bit = shift + i;
            if (bit < 192 && ((prod[bit / 32] >> (bit % 32)) & 1u) != 0u) {
                inc |= (uint64_t)1u << i;
            }
        }
    } /* shift < 0 cannot occur for |w| <= 10, dt <= 1; shift >= 192: below 2^-64 turn */
    if (nr != nd) {
        inc = ~inc + 1u;
    }
    *hi = (uint32_t)(inc >> 32);
    *lo = (uint32_t)inc;
}

fc_status fc_formation_init(fc_formation_state *st, const fc_formation_params *p, float dt)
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
    if (!fc_isfinite(dt) || dt <= 0.0f) {
        return FC_ERR_DT;
    }
    st->p = *p;
    st->dt = dt;
    turn_increment(p->rate, dt, &st->turn_hi, &st->turn_lo);
    return FC_OK;
}

/* The ring at angle a = w t + phase (rad). */
static fc_formation_ref ring_at(const fc_formation_params *p, float a)
{
    fc_formation_ref r;
    float c, s, rw, rw2;
    if (p->radius == 0.0f) {
        /* no ring (every follower): h = (0, height, 0), constant; no sin/cos to pay for */
        r.h = fc_v3(0.0f, p->height, 0.0f);
        r.h_dot = fc_v3_zero();
        r.h_ddot = fc_v3_zero();
        return r;
    }
    fc_sincosf(a, &s, &c);
    rw = p->radius * p->rate;
    rw2 = rw * p->rate;
    r.h = fc_v3(p->radius * c, p->height, p->radius * s);
    r.h_dot = fc_v3(-rw * s, 0.0f, rw * c);
    r.h_ddot = fc_v3(-rw2 * c, 0.0f, -rw2 * s);
    return r;
}

fc_formation_ref fc_formation_at_step(const fc_formation_state *st, uint32_t k)
{
    /* top 32 bits of k * increment modulo 2^64: the angle in 2^-32 turn, wrapped */
    uint32_t turn = k * st->turn_hi + (uint32_t)(((uint64_t)k * st->turn_lo) >> 32);
    /* as a signed turn fraction in [-1/2, 1/2), so the float angle is within +-pi */
    int32_t centred = turn < 0x80000000u ? (int32_t)turn : -(int32_t)(~turn) - 1;
    float a = (float)centred * (2.0f * FC_PI / 4294967296.0f);
    return ring_at(&st->p, a + st->p.phase);
}

fc_formation_ref fc_formation_eval(const fc_formation_state *st, float t)
{
    return ring_at(&st->p, st->p.rate * t + st->p.phase);
}
