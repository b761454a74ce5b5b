/*
 * libm_probe: the stack each external function of the module uses on the target,
 * measured by painting (newlib is linked as a binary: -fstack-usage cannot see it).
 * Every function is called over arguments that reach its slow paths (zero,
 * denormals, huge values: sinf/cosf's Payne-Hanek reduction, negative bases for
 * powf, inf, NaN); the deepest use of each is printed as
 *   fcvec: stack-callee NAME BYTES
 * and tests/target/stack_report.py adds it to the static frames of its callers.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fc_port.h"

void fcv_probe_libm(void);

static volatile float sink;

static const float args[] = {
    0.0f, -0.0f, 1.0e-45f, -1.0e-45f, 1.0e-38f, 1.0e-20f, 1.0e-7f, 1.0e-3f, 0.1f, 0.5f,
    0.6f, 0.7f, 0.75f, 0.7853982f, 1.0f, -1.0f, 1.4285715f, 1.5707964f, 2.0f, 2.3561945f,
    3.1415927f, -3.1415927f, 4.0f, 10.0f, -10.0f, 88.7f, 89.0f, -103.0f, 100.0f, 1.0e3f,
    1.0e4f, -1.0e4f, 1.0e5f, 1.0e6f, 1.0e9f, 1.0e10f, 1.0e20f, -1.0e20f, 1.0e30f, 3.4e38f,
    -3.4e38f, HUGE_VALF, -HUGE_VALF, NAN, -0.5f, -0.7f, -2.0f, 25.0f, 1.0e-10f, 9.81f};
#define N_ARGS ((int)(sizeof args / sizeof args[0]))

typedef struct {
    const char *name;
    unsigned worst;
} probe;

static volatile float va, vb;

#define MEASURE(p, call)                              \
    do {                                              \
        uintptr_t sp_ = fc_port_sp();                 \
        unsigned used_;                               \
        fc_port_stack_paint(sp_);                     \
        sink = (call);                                \
        used_ = (unsigned)fc_port_stack_used(sp_);    \
        if (used_ > (p)->worst) {                     \
            (p)->worst = used_;                       \
        }                                             \
    } while (0)

static unsigned char bytes_a[1024], bytes_b[1024];

void fcv_probe_libm(void)
{
    probe p_pow = {"powf", 0}, p_sqrt = {"sqrtf", 0}, p_sin = {"sinf", 0}, p_cos = {"cosf", 0};
    probe p_atan = {"atanf", 0}, p_atan2 = {"atan2f", 0}, p_exp = {"expf", 0};
    probe p_memcpy = {"memcpy", 0}, p_memset = {"memset", 0};
    const probe *all[9];
    int i, j;
    static const unsigned sizes[] = {0, 1, 2, 3, 4, 7, 8, 15, 16, 31, 33, 64, 100, 255, 760, 1000};
    for (i = 0; i < N_ARGS; ++i) {
        va = args[i];
        MEASURE(&p_sqrt, sqrtf(va));
        MEASURE(&p_sin, sinf(va));
        MEASURE(&p_cos, cosf(va));
        MEASURE(&p_atan, atanf(va));
        MEASURE(&p_exp, expf(va));
        for (j = 0; j < N_ARGS; ++j) {
            vb = args[j];
            MEASURE(&p_pow, powf(va, vb));
            MEASURE(&p_atan2, atan2f(va, vb));
        }
    }
    for (i = 0; i < (int)(sizeof sizes / sizeof sizes[0]); ++i) {
        for (j = 0; j < 4; ++j) {
            uintptr_t sp = fc_port_sp();
            unsigned used;
            fc_port_stack_paint(sp);
            memcpy(bytes_a + j, bytes_b + (3 - j), sizes[i]);
            used = (unsigned)fc_port_stack_used(sp);
            p_memcpy.worst = used > p_memcpy.worst ? used : p_memcpy.worst;
            sp = fc_port_sp();
            fc_port_stack_paint(sp);
            memset(bytes_a + j, j, sizes[i]);
            used = (unsigned)fc_port_stack_used(sp);
            p_memset.worst = used > p_memset.worst ? used : p_memset.worst;
        }
    }
    all[0] = &p_pow;
    all[1] = &p_sqrt;
    all[2] = &p_sin;
    all[3] = &p_cos;
    all[4] = &p_atan;
    all[5] = &p_atan2;
    all[6] = &p_exp;
    all[7] = &p_memcpy;
    all[8] = &p_memset;
    for (i = 0; i < 9; ++i) {
        printf("fcvec: stack-callee %s %u\n", all[i]->name, all[i]->worst);
    }
}
