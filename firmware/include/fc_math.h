/*
 * fc_math: the module's only numerical shim.
 *
 * Every transcendental call of the controller goes through the fc_* wrappers
 * below (fc_powf, fc_sqrtf, fc_sinf, fc_cosf, fc_atanf, fc_atan2f, fc_expf), so a
 * fixed-point or CMSIS-DSP back end replaces them in this one place
 * (firmware/src/fc_math.c). Everything is single precision (float), nothing 64-bit.
 *
 * Value ranges (seen in the canonical runs; see docs/firmware.md for the full table):
 * positions |p| < 1e4 m, velocities |q| < 60 m/s, accelerations |u| < 100 m/s^2;
 * sig^a is only ever called with a in [0, 1] on such values.
 */
#ifndef FC_MATH_H
#define FC_MATH_H

#include <stdbool.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A 3-vector of the earth frame [x, y(up), z] or of a channel triple. */
typedef struct {
    float v[3];
} fc_vec3;

#define FC_PI 3.14159265358979323846f
#define FC_DEG2RAD (FC_PI / 180.0f)

/* --- transcendental shim (the only libm calls of the module) --- */
float fc_powf(float x, float y);
float fc_sqrtf(float x);
float fc_sinf(float x);
float fc_cosf(float x);
float fc_atanf(float x);
float fc_atan2f(float y, float x);
float fc_expf(float x);

/* --- scalar helpers --- */
bool fc_isfinite(float x);
float fc_absf(float x);
float fc_minf(float a, float b);
float fc_maxf(float a, float b);
/* Clamp x to [lo, hi]; a NaN x gives lo (so a NaN never leaves a saturation). */
float fc_satf(float x, float lo, float hi);
/* sign(x) with sign(0) = 0. */
float fc_sgnf(float x);
/* sig^a(x) = sgn(x)|x|^a (Table 1); a = 0 gives sgn(x). Odd, continuous for a > 0. */
float fc_sigf(float x, float a);

/* --- vec3 helpers --- */
fc_vec3 fc_v3(float x, float y, float z);
fc_vec3 fc_v3_zero(void);
fc_vec3 fc_v3_add(fc_vec3 a, fc_vec3 b);
fc_vec3 fc_v3_sub(fc_vec3 a, fc_vec3 b);
fc_vec3 fc_v3_scale(fc_vec3 a, float k);
/* a + k*b */
fc_vec3 fc_v3_axpy(fc_vec3 a, float k, fc_vec3 b);
float fc_v3_dot(fc_vec3 a, fc_vec3 b);
float fc_v3_norm(fc_vec3 a);
/* Element-wise sig^a. */
fc_vec3 fc_v3_sig(fc_vec3 x, float a);
bool fc_v3_isfinite(fc_vec3 a);

/* Path-frame rotation R(theta, psi) of eq (12): columns are the flight-path
 * direction, the path normal in the vertical plane and the horizontal normal. */
typedef struct {
    float m[3][3];
} fc_mat3;

fc_mat3 fc_path_rotation(float theta, float psi);
fc_vec3 fc_m3_mul(const fc_mat3 *r, fc_vec3 x);   /* R x   */
fc_vec3 fc_m3_tmul(const fc_mat3 *r, fc_vec3 x);  /* R^T x */

#ifdef __cplusplus
}
#endif

#endif /* FC_MATH_H */
