/* libm_tape: record / substitute the module's libm calls; see libm_tape.h. */
#include "libm_tape.h"

#include <string.h>

float __real_powf(float x, float y);
float __real_sqrtf(float x);
float __real_sinf(float x);
float __real_cosf(float x);
float __real_atanf(float x);
float __real_atan2f(float y, float x);
float __real_expf(float x);
void __real_sincosf(float x, float *s, float *c);
float __wrap_powf(float x, float y);
float __wrap_sqrtf(float x);
float __wrap_sinf(float x);
float __wrap_cosf(float x);
float __wrap_atanf(float x);
float __wrap_atan2f(float y, float x);
float __wrap_expf(float x);
void __wrap_sincosf(float x, float *s, float *c);

const char *const fcv_fn_names[FCV_FN_COUNT] = {"powf", "sqrtf", "sinf", "cosf",
                                                "atanf", "atan2f", "expf"};
fcv_tape_fn_stat fcv_tape_stats[FCV_FN_COUNT];

enum { MODE_OFF, MODE_RECORD, MODE_SUBST };
static int mode;
static uint32_t n_entries, n_unmatched;
static uint8_t ids[FCV_TAPE_MAX_CALLS];
static uint32_t keys[FCV_TAPE_MAX_CALLS];
static float results[FCV_TAPE_MAX_CALLS];
static uint8_t used[FCV_TAPE_MAX_CALLS];
static int overflow;

static uint32_t bits(float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    return u;
}

/* FNV-1a of the function and the argument bits, top 3 bits replaced by the function */
static uint32_t key_of(int id, float x, float y)
{
    uint32_t h = 2166136261u, v[3];
    int i, j;
    v[0] = (uint32_t)id;
    v[1] = bits(x);
    v[2] = bits(y);
    for (j = 0; j < 3; ++j) {
        for (i = 0; i < 4; ++i) {
            h ^= (v[j] >> (8 * i)) & 0xffu;
            h *= 16777619u;
        }
    }
    return (h & 0x1fffffffu) | ((uint32_t)id << 29);
}

static int find(int id, uint32_t key)
{
    uint32_t i;
    for (i = 0; i < n_entries; ++i) {
        if (ids[i] == (uint8_t)id && keys[i] == key) {
            return (int)i;
        }
    }
    return -1;
}

/* The call order is not part of the check: C leaves the order of evaluation of
 * function arguments open, and GCC for x86-64 and for ARM pick different orders for
 * the same source (fc_v3(.., cosf(phi).., sinf(phi)..) in alloc.c), so a step's calls
 * are matched by function and argument bits, each taped call used at least once. */
static float tape(int id, float x, float y, float local)
{
    uint32_t key;
    int e;
    if (mode == MODE_OFF) {
        return local;
    }
    key = key_of(id, x, y);
    e = find(id, key);
    if (mode == MODE_RECORD) {
        if (e < 0) {
            if (n_entries < FCV_TAPE_MAX_CALLS) {
                ids[n_entries] = (uint8_t)id;
                keys[n_entries] = key;
                results[n_entries] = local;
                ++n_entries;
            } else {
                overflow = 1;
            }
        }
        return local;
    }
    if (e < 0) {
        ++n_unmatched;
        return local;
    }
    used[e] = 1u;
    {
        float taped = results[e];
        fcv_tape_fn_stat *s = &fcv_tape_stats[id];
        uint32_t d = fcv_ulp_diff(local, taped);
        ++s->calls;
        if (d != 0u) {
            ++s->n_diff;
            if (d > s->worst) {
                s->worst = d;
                s->x = x;
                s->y = y;
                s->local = local;
                s->taped = taped;
            }
        }
        return taped;
    }
}

float __wrap_powf(float x, float y) { return tape(FCV_FN_POWF, x, y, __real_powf(x, y)); }
float __wrap_sqrtf(float x) { return tape(FCV_FN_SQRTF, x, 0.0f, __real_sqrtf(x)); }
float __wrap_sinf(float x) { return tape(FCV_FN_SINF, x, 0.0f, __real_sinf(x)); }
float __wrap_cosf(float x) { return tape(FCV_FN_COSF, x, 0.0f, __real_cosf(x)); }
float __wrap_atanf(float x) { return tape(FCV_FN_ATANF, x, 0.0f, __real_atanf(x)); }
float __wrap_atan2f(float y, float x) { return tape(FCV_FN_ATAN2F, y, x, __real_atan2f(y, x)); }
float __wrap_expf(float x) { return tape(FCV_FN_EXPF, x, 0.0f, __real_expf(x)); }

/* GCC fuses cosf(x) and sinf(x) into one sincosf(x) where the C library has it (glibc;
 * not newlib): taped as the two calls, cosf first, the order in which the module's
 * sources call them (fc_path_rotation, formation, alloc). Should that order change, the
 * target's tape check fails on the function sequence, not on the numbers. */
void __wrap_sincosf(float x, float *s, float *c)
{
    float ls, lc;
    __real_sincosf(x, &ls, &lc);
    *c = tape(FCV_FN_COSF, x, 0.0f, lc);
    *s = tape(FCV_FN_SINF, x, 0.0f, ls);
}

void fcv_tape_record_begin(void)
{
    mode = MODE_RECORD;
    n_entries = 0u;
    overflow = 0;
}

int fcv_tape_record_end(fcv_io *out)
{
    uint8_t n = (uint8_t)n_entries;
    uint32_t i;
    mode = MODE_OFF;
    if (overflow) {
        return -1;
    }
    fcv_u8(out, &n);
    for (i = 0; i < n_entries; ++i) {
        fcv_u32(out, &keys[i]);
        fcv_f32(out, &results[i]);
    }
    return out->error ? -1 : 0;
}

int fcv_tape_subst_begin(fcv_io *t)
{
    uint8_t n = 0;
    uint32_t i;
    fcv_u8(t, &n);
    for (i = 0; i < n; ++i) {
        fcv_u32(t, &keys[i]);
        fcv_f32(t, &results[i]);
        ids[i] = (uint8_t)(keys[i] >> 29);
        used[i] = 0u;
    }
    n_entries = n;
    n_unmatched = 0u;
    mode = MODE_SUBST;
    return t->error ? -1 : 0;
}

int fcv_tape_subst_end(void)
{
    uint32_t i;
    int ok = n_unmatched == 0u;
    mode = MODE_OFF;
    for (i = 0; i < n_entries; ++i) {
        ok = ok && used[i];
    }
    return ok ? 0 : -1;
}
