/* fc_math: scalar/vector helpers and the single libm shim of the module. */
#include "fc_math.h"

#include <math.h>

float fc_powf(float x, float y) { return powf(x, y); }
float fc_sqrtf(float x) { return sqrtf(x); }
float fc_sinf(float x) { return sinf(x); }
float fc_cosf(float x) { return cosf(x); }
float fc_atanf(float x) { return atanf(x); }
float fc_atan2f(float y, float x) { return atan2f(y, x); }
float fc_expf(float x) { return expf(x); }

bool fc_isfinite(float x)
{
    /* x - x is 0 for finite x and NaN for inf/NaN; no libm call, no 64-bit float. */
    float d = x - x;
    return d == d;
}

float fc_absf(float x) { return x < 0.0f ? -x : x; }
float fc_minf(float a, float b) { return a < b ? a : b; }
float fc_maxf(float a, float b) { return a > b ? a : b; }

float fc_satf(float x, float lo, float hi)
{
    if (!(x >= lo)) { /* also catches NaN */
        return lo;
    }
    return x > hi ? hi : x;
}

float fc_sgnf(float x)
{
    if (x > 0.0f) {
        return 1.0f;
    }
    if (x < 0.0f) {
        return -1.0f;
    }
    return 0.0f;
}

float fc_sigf(float x, float a)
{
    float ax;
    if (a == 0.0f) {
        return fc_sgnf(x);
    }
    if (a == 1.0f) {
        return x;
    }
    ax = fc_absf(x);
    if (ax == 0.0f) {
        return 0.0f;
    }
    return x > 0.0f ? fc_powf(ax, a) : -fc_powf(ax, a);
}

fc_vec3 fc_v3(float x, float y, float z)
{
    fc_vec3 r;
    r.v[0] = x;
    r.v[1] = y;
    r.v[2] = z;
    return r;
}

fc_vec3 fc_v3_zero(void) { return fc_v3(0.0f, 0.0f, 0.0f); }

fc_vec3 fc_v3_add(fc_vec3 a, fc_vec3 b)
{
    int i;
    for (i = 0; i < 3; ++i) {
        a.v[i] += b.v[i];
    }
    return a;
}

fc_vec3 fc_v3_sub(fc_vec3 a, fc_vec3 b)
{
    int i;
    for (i = 0; i < 3; ++i) {
        a.v[i] -= b.v[i];
    }
    return a;
}

fc_vec3 fc_v3_scale(fc_vec3 a, float k)
{
    int i;
    for (i = 0; i < 3; ++i) {
        a.v[i] *= k;
    }
    return a;
}

fc_vec3 fc_v3_axpy(fc_vec3 a, float k, fc_vec3 b)
{
    int i;
    for (i = 0; i < 3; ++i) {
        a.v[i] += k * b.v[i];
    }
    return a;
}

float fc_v3_dot(fc_vec3 a, fc_vec3 b)
{
    return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2];
}

float fc_v3_norm(fc_vec3 a) { return fc_sqrtf(fc_v3_dot(a, a)); }

fc_vec3 fc_v3_sig(fc_vec3 x, float a)
{
    int i;
    for (i = 0; i < 3; ++i) {
        x.v[i] = fc_sigf(x.v[i], a);
    }
    return x;
}

bool fc_v3_isfinite(fc_vec3 a)
{
    return fc_isfinite(a.v[0]) && fc_isfinite(a.v[1]) && fc_isfinite(a.v[2]);
}

fc_mat3 fc_path_rotation(float theta, float psi)
{
    /* eq (12) */
    fc_mat3 r;
    float ct = fc_cosf(theta), st = fc_sinf(theta);
    float cp = fc_cosf(psi), sp = fc_sinf(psi);
    r.m[0][0] = ct * cp;
    r.m[0][1] = -st * cp;
    r.m[0][2] = sp;
    r.m[1][0] = st;
    r.m[1][1] = ct;
    r.m[1][2] = 0.0f;
    r.m[2][0] = -ct * sp;
    r.m[2][1] = st * sp;
    r.m[2][2] = cp;
    return r;
}

fc_vec3 fc_m3_mul(const fc_mat3 *r, fc_vec3 x)
{
    fc_vec3 y;
    int i;
    for (i = 0; i < 3; ++i) {
        y.v[i] = r->m[i][0] * x.v[0] + r->m[i][1] * x.v[1] + r->m[i][2] * x.v[2];
    }
    return y;
}

fc_vec3 fc_m3_tmul(const fc_mat3 *r, fc_vec3 x)
{
    fc_vec3 y;
    int i;
    for (i = 0; i < 3; ++i) {
        y.v[i] = r->m[0][i] * x.v[0] + r->m[1][i] * x.v[1] + r->m[2][i] * x.v[2];
    }
    return y;
}
