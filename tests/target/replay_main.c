/*
 * replay: feeds the recorded controller inputs (tests/target/fcvec.h) through
 * fc_controller_step and compares every output with the host build's reference.
 * One program for both platforms (the platform glue is firmware/port/):
 *
 *   host (firmware/port/host/):  vector and reference are files; the host build
 *       must reproduce its own reference bit for bit (FCV_TOL_ULP = 0);
 *   target (firmware/port/cortex-m/): both are linked into the image.
 *
 * The comparison (gated) runs every recorded step from the host's state of that
 * step: given the same state and inputs, every float output must lie within
 * FCV_TOL_ULP ulp *of the field's full scale* (the ulp of the largest magnitude
 * that output takes in the recording), every integer (status, saturation flags,
 * counters, step numbers) must be equal. Full scale, not the value's own ulp: many
 * outputs are small differences of large terms (u_eq, u, e_p, phi near 0), where one
 * ulp of a term is thousands of ulp of the result; both figures are printed.
 * Then each window is replayed free-running from its first state and the drift is
 * reported, not gated: without the plant the open-loop controller is not
 * contracting (d^ and the switching integrals drift with any last-bit difference).
 *
 * The tape build (-DFCV_TAPE, linked with tests/target/libm_tape.c and --wrap) makes
 * every libm call of the module return the host's taped glibc result: the outputs
 * must then be bit-identical (tolerance 0), every call must have the host's
 * arguments, and newlib's own results are compared with glibc's on them.
 *
 * On the target it also measures, per step, the instructions (SysTick under
 * QEMU -icount shift=0) and the stack (painting) of fc_controller_step, and the
 * stack of each libm function the module calls (for the static stack bound).
 * Output: lines starting "fcvec: ", parsed by the scripts of tests/target; integers
 * only, so no double-precision printf code is linked. Exit status 0 = pass.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fc_controller.h"
#include "fc_port.h"
#include "fcvec.h"
#ifdef FCV_TAPE
#include "libm_tape.h"
#endif

/* Tolerance of the native comparison, in ulp of each output's full scale. The tape
 * build (FCV_TAPE: glibc's libm results substituted) and the host build must be exact. */
#ifdef FCV_TAPE
#undef FCV_TOL_ULP
#define FCV_TOL_ULP 0u
#endif
#ifndef FCV_TOL_ULP
#define FCV_TOL_ULP 512u
#endif
#define FCV_MAX_SAMPLES 8192
#define ULP_MAX 0xffffffffu

static const char *const role_names[FCV_ROLES] = {"leader_target", "leader", "follower"};

enum {
    F_CMD, F_TEL_CMD, F_S, F_L1, F_L2, F_DHAT, F_UEQ, F_USW, F_U, F_UACH, F_TEL_PEST,
    F_TEL_QEST, F_TEL_H, F_MSG_PEST, F_MSG_QEST, F_MSG_H, F_MSG_HDOT, F_MSG_EP, F_MSG_EQ,
    F_COUNT
};
static const char *const field_names[F_COUNT] = {
    "command", "tel.cmd", "tel.s", "tel.l1", "tel.l2", "tel.d_hat", "tel.u_eq", "tel.u_sw",
    "tel.u", "tel.u_ach", "tel.p_est", "tel.q_est", "tel.h", "msg.p_est", "msg.q_est",
    "msg.h", "msg.h_dot", "msg.e_p", "msg.e_q"};

typedef struct {
    uint32_t ulp, step; /* worst difference and where */
    int uav, comp;
    float got, want;
} worst_at;

typedef struct {
    worst_at fs;      /* in ulp of the full scale (gated) */
    worst_at val;     /* in ulp of the value itself (reported) */
    uint32_t n_diff;  /* values not bit-identical */
} field_stat;

enum { PASS_SCAN, PASS_STEP, PASS_FREE };

static field_stat fields[F_COUNT];
static float scale[F_COUNT][3]; /* full scale: max |reference value| per component */
static uint32_t n_values, n_int_mismatch, n_over_tol, first_over_step;
static char first_int_mismatch[160];
static int pass_mode;

static fc_controller ctl[FCV_MAX_UAV];
static fc_controller scratch;
static fc_controller_params params[FCV_MAX_UAV];
static uint8_t role_of[FCV_MAX_UAV];
static uint16_t sender_id[FCV_MAX_SENDERS];
static fc_neighbour_msg sender_msg[FCV_MAX_SENDERS];
static uint32_t ticks[FCV_ROLES][FCV_MAX_SAMPLES];
static uint32_t n_ticks[FCV_ROLES];
static uint32_t stack_max[FCV_ROLES];

void fcv_probe_libm(void); /* libm_probe.c */

static int fail(const char *what)
{
    printf("fcvec: FAIL: %s\n", what);
    return 1;
}

/* ---- integer-only number formatting ---- */
static const char *fmt_float(char *b, float x)
{
    /* sign, integer part, 6 decimals, computed in float (no double, no %f) */
    uint32_t u, ip, fr;
    float ax = x < 0.0f ? -x : x;
    memcpy(&u, &x, 4);
    if (x != x || ax >= 4.0e9f) {
        sprintf(b, "(bits 0x%08lx)", (unsigned long)u);
        return b;
    }
    ip = (uint32_t)ax;
    fr = (uint32_t)((ax - (float)ip) * 1.0e6f + 0.5f);
    if (fr >= 1000000u) {
        ++ip;
        fr -= 1000000u;
    }
    sprintf(b, "%s%lu.%06lu (0x%08lx)", x < 0.0f ? "-" : "", (unsigned long)ip,
            (unsigned long)fr, (unsigned long)u);
    return b;
}

/* ulp of |x|: 2^(exponent(x) - 23), the spacing of floats at x */
static float ulp_of(float x)
{
    uint32_t u, e;
    float r;
    memcpy(&u, &x, 4);
    e = (u >> 23) & 0xffu;
    if (e > 23u) {
        u = (e - 23u) << 23;
    } else {
        u = e > 0u ? 1u << (e - 1u) : 1u; /* subnormal spacing */
    }
    memcpy(&r, &u, 4);
    return r;
}

/* |a - b| in ulp of the full scale s (rounded up) */
static uint32_t fs_ulp_diff(float a, float b, float s)
{
    float d, r;
    uint32_t q;
    if (a != a || b != b) {
        return (a != a && b != b) ? 0u : ULP_MAX;
    }
    d = a > b ? a - b : b - a;
    r = d / ulp_of(s > 0.0f ? s : 1.0e-30f);
    if (!(r < 4.0e9f)) {
        return ULP_MAX;
    }
    q = (uint32_t)r;
    return (float)q < r ? q + 1u : q;
}

static void note(worst_at *w, uint32_t d, uint32_t step, int uav, int comp, float got, float want)
{
    if (d > w->ulp) {
        w->ulp = d;
        w->step = step;
        w->uav = uav;
        w->comp = comp;
        w->got = got;
        w->want = want;
    }
}

static void cmp_f(int f, int comp, float got, float want, uint32_t step, int uav)
{
    field_stat *s = &fields[f];
    uint32_t dv, dfs;
    if (pass_mode == PASS_SCAN) {
        float a = want < 0.0f ? -want : want;
        if (a > scale[f][comp]) {
            scale[f][comp] = a;
        }
        return;
    }
    ++n_values;
    dv = fcv_ulp_diff(got, want);
    if (dv == 0u) {
        return;
    }
    ++s->n_diff;
    dfs = fs_ulp_diff(got, want, scale[f][comp]);
    if (dfs > FCV_TOL_ULP && n_over_tol++ == 0u) {
        first_over_step = step;
    }
    note(&s->fs, dfs, step, uav, comp, got, want);
    note(&s->val, dv, step, uav, comp, got, want);
}

static void cmp_v(int f, fc_vec3 got, fc_vec3 want, uint32_t step, int uav)
{
    int i;
    for (i = 0; i < 3; ++i) {
        cmp_f(f, i, got.v[i], want.v[i], step, uav);
    }
}

static void cmp_u(const char *what, uint32_t got, uint32_t want, uint32_t step, int uav)
{
    if (got == want || pass_mode == PASS_SCAN) {
        return;
    }
    if (n_int_mismatch++ == 0u) {
        sprintf(first_int_mismatch, "%s: got %lu, want %lu (step %lu, UAV %u)", what,
                (unsigned long)got, (unsigned long)want, (unsigned long)step,
                (unsigned)params[uav].id);
    }
}

static void cmp_counts(const char *what, const fc_neighbour_counts *a,
                       const fc_neighbour_counts *b, uint32_t step, int uav)
{
    cmp_u(what, a->used, b->used, step, uav);
    cmp_u(what, a->missing, b->missing, step, uav);
    cmp_u(what, a->stale, b->stale, step, uav);
    cmp_u(what, a->unknown, b->unknown, step, uav);
    cmp_u(what, a->nonfinite, b->nonfinite, step, uav);
}

static void compare(const fcv_output *got, const fcv_output *want, uint32_t k, int u)
{
    const fc_telemetry *a = &got->tel, *b = &want->tel;
    cmp_f(F_CMD, 0, got->cmd.thrust, want->cmd.thrust, k, u);
    cmp_f(F_CMD, 1, got->cmd.alpha, want->cmd.alpha, k, u);
    cmp_f(F_CMD, 2, got->cmd.phi, want->cmd.phi, k, u);
    cmp_f(F_TEL_CMD, 0, a->cmd.thrust, b->cmd.thrust, k, u);
    cmp_f(F_TEL_CMD, 1, a->cmd.alpha, b->cmd.alpha, k, u);
    cmp_f(F_TEL_CMD, 2, a->cmd.phi, b->cmd.phi, k, u);
    cmp_v(F_S, a->s, b->s, k, u);
    cmp_v(F_L1, a->l1, b->l1, k, u);
    cmp_v(F_L2, a->l2, b->l2, k, u);
    cmp_v(F_DHAT, a->d_hat, b->d_hat, k, u);
    cmp_v(F_UEQ, a->u_eq, b->u_eq, k, u);
    cmp_v(F_USW, a->u_sw, b->u_sw, k, u);
    cmp_v(F_U, a->u, b->u, k, u);
    cmp_v(F_UACH, a->u_ach, b->u_ach, k, u);
    cmp_v(F_TEL_PEST, a->p_est, b->p_est, k, u);
    cmp_v(F_TEL_QEST, a->q_est, b->q_est, k, u);
    cmp_v(F_TEL_H, a->h, b->h, k, u);
    cmp_u("tel.step", a->step, b->step, k, u);
    cmp_u("tel.status", (uint32_t)a->status, (uint32_t)b->status, k, u);
    cmp_u("tel.saturated", a->saturated, b->saturated, k, u);
    {
        int j;
        for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
            cmp_u("tel.neighbour_age", a->neighbour_age[j], b->neighbour_age[j], k, u);
        }
    }
    cmp_counts("tel.step_counts", &a->step_counts, &b->step_counts, k, u);
    cmp_counts("tel.total_counts", &a->total_counts, &b->total_counts, k, u);
    cmp_u("msg.id", got->msg.id, want->msg.id, k, u);
    cmp_u("msg.step", got->msg.step, want->msg.step, k, u);
    cmp_v(F_MSG_PEST, got->msg.p_est, want->msg.p_est, k, u);
    cmp_v(F_MSG_QEST, got->msg.q_est, want->msg.q_est, k, u);
    cmp_v(F_MSG_H, got->msg.h, want->msg.h, k, u);
    cmp_v(F_MSG_HDOT, got->msg.h_dot, want->msg.h_dot, k, u);
    cmp_v(F_MSG_EP, got->msg.e_p, want->msg.e_p, k, u);
    cmp_v(F_MSG_EQ, got->msg.e_q, want->msg.e_q, k, u);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

typedef struct {
    const uint8_t *in_buf, *ref_buf, *tape_buf;
    size_t in_len, ref_len, tape_len;
    uint8_t n_uav, n_senders, n_windows;
    size_t body_in, body_ref; /* offsets of the first window */
    uint32_t n_records;
} vector_info;

static int read_header(vector_info *v)
{
    fcv_io in, ref;
    uint32_t magic = 0, version = 0, max_nb = 0;
    int u;
    fcv_io_reader(&in, v->in_buf, v->in_len);
    fcv_io_reader(&ref, v->ref_buf, v->ref_len);
    fcv_u32(&in, &magic);
    fcv_u32(&in, &version);
    fcv_u32(&in, &max_nb);
    if (in.error || magic != FCV_MAGIC_IN || version != FCV_VERSION) {
        return fail("input vector: bad magic or version (regenerate it)");
    }
    if (max_nb != (uint32_t)FC_MAX_NEIGHBOURS) {
        return fail("input vector recorded with another FC_MAX_NEIGHBOURS");
    }
    fcv_u32(&ref, &magic);
    fcv_u32(&ref, &version);
    fcv_u32(&ref, &v->n_records);
    if (ref.error || magic != FCV_MAGIC_REF || version != FCV_VERSION) {
        return fail("reference: bad magic or version (regenerate it)");
    }
    fcv_u8(&in, &v->n_uav);
    if (v->n_uav == 0u || v->n_uav > FCV_MAX_UAV) {
        return fail("input vector: bad UAV count");
    }
    for (u = 0; u < v->n_uav; ++u) {
        fcv_u8(&in, &role_of[u]);
        fcv_params(&in, &params[u]);
        if (role_of[u] >= FCV_ROLES) {
            return fail("input vector: bad role");
        }
    }
    fcv_u8(&in, &v->n_senders);
    if (v->n_senders > FCV_MAX_SENDERS) {
        return fail("input vector: too many senders");
    }
    for (u = 0; u < v->n_senders; ++u) {
        fcv_u16(&in, &sender_id[u]);
    }
    fcv_u8(&in, &v->n_windows);
    if (in.error) {
        return fail("input vector: truncated header");
    }
    v->body_in = in.pos;
    v->body_ref = ref.pos;
    return 0;
}

/* One pass over every window: PASS_SCAN finds the full scales (no step), PASS_STEP
 * runs every step from the host's state (the gated comparison and the measurements),
 * PASS_FREE runs each window free from its first state (drift report). */
#ifdef FCV_TAPE
static uint32_t n_tape_mismatch, first_tape_mismatch;
#endif

static int run_pass(const vector_info *v, int mode, int print_windows)
{
    fcv_io in, ref;
    uint32_t w, n_steps_total = 0;
    int u;
#ifdef FCV_TAPE
    fcv_io tape;
    uint32_t magic = 0, version = 0, n_tape = 0;
    fcv_io_reader(&tape, v->tape_buf, v->tape_len);
    fcv_u32(&tape, &magic);
    fcv_u32(&tape, &version);
    fcv_u32(&tape, &n_tape);
    if (mode == PASS_STEP && (tape.error || magic != FCV_MAGIC_TAPE ||
                              version != FCV_VERSION || n_tape != v->n_records)) {
        return fail("libm tape: bad magic, version or length (regenerate it)");
    }
#endif
    pass_mode = mode;
    fcv_io_reader(&in, v->in_buf, v->in_len);
    fcv_io_reader(&ref, v->ref_buf, v->ref_len);
    in.pos = v->body_in;
    ref.pos = v->body_ref;
    for (w = 0; w < v->n_windows && !in.error && !ref.error; ++w) {
        uint32_t first = 0, n = 0, j;
        uint8_t from_init = 0;
        fcv_u32(&in, &first);
        fcv_u32(&in, &n);
        fcv_u8(&in, &from_init);
        if (print_windows) {
            printf(" [%lu, %lu)", (unsigned long)first, (unsigned long)(first + n));
        }
        for (u = 0; u < v->n_uav; ++u) {
            if (from_init) {
                fc_vec3 p0, q0;
                uint8_t want = 0;
                fc_status st;
                fcv_vec3(&in, &p0);
                fcv_vec3(&in, &q0);
                fcv_u8(&ref, &want);
                st = fc_controller_init(&ctl[u], &params[u], p0, q0);
                cmp_u("fc_controller_init status", (uint32_t)st, want, first, u);
            } else {
                fcv_controller(&in, &ctl[u]);
            }
        }
        for (j = 0; j < n && !in.error && !ref.error; ++j) {
            int s;
            for (s = 0; s < v->n_senders; ++s) {
                uint8_t present = 0;
                fcv_u8(&in, &present);
                if (present) {
                    fcv_message(&in, &sender_msg[s]);
                }
            }
            for (u = 0; u < v->n_uav; ++u) {
                fc_sensors sens;
                fc_neighbour_msg msgs[FCV_MAX_SENDERS];
                uint8_t n_msgs = 0, idx = 0, m;
                fcv_output got, want;
                uint32_t t0, t1;
                uintptr_t sp;
                fcv_sensors(&in, &sens);
                fcv_u8(&in, &n_msgs);
                if (n_msgs > FCV_MAX_SENDERS) {
                    return fail("input vector: too many messages");
                }
                for (m = 0; m < n_msgs; ++m) {
                    fcv_u8(&in, &idx);
                    msgs[m] = sender_msg[idx < v->n_senders ? idx : 0];
                }
                /* the host's state before this step */
                fcv_controller_dyn(&in, mode == PASS_STEP ? &ctl[u] : &scratch);
                fcv_output_io(&ref, &want);
                ++n_steps_total;
                if (mode == PASS_SCAN) {
                    compare(&want, &want, sens.step, u);
                    continue;
                }
#ifdef FCV_TAPE
                if (mode == PASS_STEP && fcv_tape_subst_begin(&tape) != 0) {
                    return fail("libm tape: truncated");
                }
#endif
                memset(&got, 0, sizeof got); /* as the SITL's fc_node_compute */
                sp = fc_port_sp();
                fc_port_stack_paint(sp);
                t0 = fc_port_ticks();
                got.cmd = fc_controller_step(&ctl[u], &sens, msgs, (int)n_msgs, &got.tel);
                t1 = fc_port_ticks();
#ifdef FCV_TAPE
                if (mode == PASS_STEP && fcv_tape_subst_end() != 0 && n_tape_mismatch++ == 0u) {
                    first_tape_mismatch = sens.step;
                }
#endif
                if (mode == PASS_STEP) {
                    if (fc_port_stack_window() != 0u) {
                        uint32_t used = fc_port_stack_used(sp);
                        if (used > stack_max[role_of[u]]) {
                            stack_max[role_of[u]] = used;
                        }
                    }
                    if (n_ticks[role_of[u]] < FCV_MAX_SAMPLES) {
                        ticks[role_of[u]][n_ticks[role_of[u]]++] = fc_port_ticks_between(t0, t1);
                    }
                }
                fc_controller_message(&ctl[u], &got.msg);
                compare(&got, &want, sens.step, u);
            }
        }
    }
    if (in.error || ref.error || in.pos != in.cap || ref.pos != ref.cap ||
        n_steps_total != v->n_records) {
        return fail("vector and reference do not match in length (regenerate both)");
    }
#ifdef FCV_TAPE
    if (mode == PASS_STEP && (tape.error || tape.pos != tape.cap)) {
        return fail("libm tape and reference do not match in length (regenerate both)");
    }
#endif
    return 0;
}

static void reset_stats(void)
{
    memset(fields, 0, sizeof fields);
    n_values = 0u;
    n_int_mismatch = 0u;
    n_over_tol = 0u;
    first_over_step = 0u;
    first_int_mismatch[0] = '\0';
}

/* Per field: worst in full-scale ulp and in value ulp; returns the overall worst in
 * full-scale ulp (*worst_val: in value ulp). */
static uint32_t report_fields(const char *pass, uint32_t *worst_val)
{
    char b1[48], b2[48], b3[48];
    uint32_t worst = 0, wv = 0;
    int f, wf = -1, wfv = -1;
    for (f = 0; f < F_COUNT; ++f) {
        const field_stat *s = &fields[f];
        printf("fcvec: %s field %-10s %lu ulp of full scale, %lu ulp of the value, %lu values "
               "not bit-identical",
               pass, field_names[f], (unsigned long)s->fs.ulp, (unsigned long)s->val.ulp,
               (unsigned long)s->n_diff);
        if (s->fs.ulp != 0u) {
            printf(" (full scale of [%d]: %s; worst at step %lu UAV %u)", s->fs.comp,
                   fmt_float(b1, scale[f][s->fs.comp]), (unsigned long)s->fs.step,
                   (unsigned)params[s->fs.uav].id);
        }
        printf("\n");
        if (s->fs.ulp > worst) {
            worst = s->fs.ulp;
            wf = f;
        }
        if (s->val.ulp > wv) {
            wv = s->val.ulp;
            wfv = f;
        }
    }
    if (wf >= 0) {
        const worst_at *w = &fields[wf].fs;
        printf("fcvec: %s worst difference: %lu ulp of full scale %s in %s[%d], step %lu, UAV %u: "
               "target %s, host %s\n",
               pass, (unsigned long)w->ulp, fmt_float(b3, scale[wf][w->comp]), field_names[wf],
               w->comp, (unsigned long)w->step, (unsigned)params[w->uav].id,
               fmt_float(b1, w->got), fmt_float(b2, w->want));
    } else {
        printf("fcvec: %s worst difference: 0 ulp (bit-identical)\n", pass);
    }
    if (wfv >= 0) {
        const worst_at *w = &fields[wfv].val;
        printf("fcvec: %s worst difference in ulp of the value: %lu in %s[%d], step %lu, UAV %u: "
               "target %s, host %s\n",
               pass, (unsigned long)w->ulp, field_names[wfv], w->comp, (unsigned long)w->step,
               (unsigned)params[w->uav].id, fmt_float(b1, w->got), fmt_float(b2, w->want));
    }
    *worst_val = wv;
    return worst;
}

#ifdef FCV_TAPE
static void report_tape(void)
{
    char b1[48], b2[48], b3[48], b4[48];
    int f;
    for (f = 0; f < FCV_FN_COUNT; ++f) {
        const fcv_tape_fn_stat *t = &fcv_tape_stats[f];
        printf("fcvec: libm %-6s %7lu calls, %6lu results differ from the host's, worst %lu ulp",
               fcv_fn_names[f], (unsigned long)t->calls, (unsigned long)t->n_diff,
               (unsigned long)t->worst);
        if (t->worst != 0u) {
            printf(" (args %s, %s: here %s, host %s)", fmt_float(b1, t->x), fmt_float(b2, t->y),
                   fmt_float(b3, t->local), fmt_float(b4, t->taped));
        }
        printf("\n");
    }
}
#endif

int main(int argc, char **argv)
{
    vector_info v;
    uint32_t per_tick, worst, worst_val, step_int_mismatch, step_over_tol, n_compared;
    int r;

    fc_port_init();
    printf("fcvec: platform %s\n", fc_port_name());
#ifdef FCV_TAPE
    printf("fcvec: build: tape (every libm call of the module returns the host's taped result; "
           "outputs must be bit-identical)\n");
#else
    printf("fcvec: build: native (the module with this platform's libm)\n");
#endif
    printf("fcvec: sizeof(fc_controller) = %lu bytes (FC_MAX_NEIGHBOURS = %d); tolerance %lu ulp "
           "of each output's full scale\n",
           (unsigned long)sizeof(fc_controller), FC_MAX_NEIGHBOURS, (unsigned long)FCV_TOL_ULP);
    memset(&v, 0, sizeof v);
    if (fc_port_vector(argc, argv, &v.in_buf, &v.in_len, &v.ref_buf, &v.ref_len, &v.tape_buf,
                       &v.tape_len) != 0) {
        return fail("no test vector");
    }
#ifdef FCV_TAPE
    if (v.tape_buf == NULL) {
        return fail("no libm tape");
    }
    per_tick = 0u; /* the wrappers would be counted: measurements come from the native build */
#else
    per_tick = fc_port_insns_per_tick();
    if (per_tick != 0u) {
        uint32_t t = fc_port_calibrate(1000000u);
        printf("fcvec: counter: a loop of 1000000 instructions took %lu ticks x %lu = %lu "
               "instructions%s\n",
               (unsigned long)t, (unsigned long)per_tick, (unsigned long)(t * per_tick),
               t * per_tick > 1000000u - 2u * per_tick && t * per_tick < 1000000u + 2u * per_tick
                   ? " (icount shift=0: counts are instructions)"
                   : " (NOT instruction-accurate: run QEMU with -icount shift=0)");
    }
    if (fc_port_stack_window() != 0u) {
        fcv_probe_libm();
    }
#endif
    if (read_header(&v) != 0) {
        return 1;
    }
    printf("fcvec: vector: %lu + %lu + %lu bytes, %u UAVs (", (unsigned long)v.in_len,
           (unsigned long)v.ref_len, (unsigned long)v.tape_len, (unsigned)v.n_uav);
    for (r = 0; r < v.n_uav; ++r) {
        printf("%s%u %s", r ? ", " : "", (unsigned)params[r].id, role_names[role_of[r]]);
    }
    printf("), %u windows:", (unsigned)v.n_windows);
    if (run_pass(&v, PASS_SCAN, 1) != 0) {
        return 1;
    }
    printf("\n");

    /* 1. every step from the host's state: the gated comparison and the measurements */
    reset_stats();
    if (run_pass(&v, PASS_STEP, 0) != 0) {
        return 1;
    }
    n_compared = n_values;
    printf("fcvec: step by step: %lu controller steps, each from the host's state; %lu floats "
           "and every integer compared\n",
           (unsigned long)v.n_records, (unsigned long)n_compared);
    worst = report_fields("step", &worst_val);
    printf("fcvec: worst-ulp-full-scale %lu\n", (unsigned long)worst);
    printf("fcvec: worst-ulp-value %lu\n", (unsigned long)worst_val);
    if (n_int_mismatch != 0u) {
        printf("fcvec: step: %lu integer outputs differ; first: %s\n",
               (unsigned long)n_int_mismatch, first_int_mismatch);
    }
    step_int_mismatch = n_int_mismatch;
    step_over_tol = n_over_tol;
#ifdef FCV_TAPE
    report_tape();
    if (n_tape_mismatch != 0u) {
        printf("fcvec: FAIL: in %lu steps (first: step %lu) the module called libm with other "
               "arguments than on the host\n",
               (unsigned long)n_tape_mismatch, (unsigned long)first_tape_mismatch);
        return 1;
    }
    printf("fcvec: libm arguments: every call of every step identical to the host's\n");
#endif

    if (per_tick != 0u) {
        for (r = 0; r < FCV_ROLES; ++r) {
            uint32_t nr = n_ticks[r];
            if (nr == 0u) {
                continue;
            }
            qsort(ticks[r], nr, sizeof ticks[r][0], cmp_u32);
            printf("fcvec: insns role=%s steps=%lu median=%lu worst=%lu min=%lu "
                   "(instructions, not cycles; +-%lu)\n",
                   role_names[r], (unsigned long)nr, (unsigned long)(ticks[r][nr / 2u] * per_tick),
                   (unsigned long)(ticks[r][nr - 1u] * per_tick),
                   (unsigned long)(ticks[r][0] * per_tick), (unsigned long)per_tick);
        }
    }
#ifndef FCV_TAPE
    if (fc_port_stack_window() != 0u) {
        for (r = 0; r < FCV_ROLES; ++r) {
            if (n_ticks[r] != 0u) {
                printf("fcvec: stack-step role=%s painted=%lu bytes\n", role_names[r],
                       (unsigned long)stack_max[r]);
            }
            if (stack_max[r] >= fc_port_stack_window()) {
                return fail("fc_controller_step used the whole stack window");
            }
        }
    }

    /* 2. free-running windows: how far the open-loop replays drift (reported, not gated;
     * FCV_STEP_ONLY set in the environment skips it: the host benchmark's callgrind run) */
    reset_stats();
    if (getenv("FCV_STEP_ONLY") == NULL && run_pass(&v, PASS_FREE, 0) != 0) {
        return 1;
    }
    if (getenv("FCV_STEP_ONLY") == NULL) {
        uint32_t wv;
        uint32_t wfs = report_fields("free", &wv);
        printf("fcvec: free running (not gated): worst %lu ulp of full scale; first step beyond "
               "%lu ulp: %s%lu\n",
               (unsigned long)wfs, (unsigned long)FCV_TOL_ULP, n_over_tol ? "" : "none ",
               (unsigned long)(n_over_tol ? first_over_step : 0u));
    }
#endif

    if (step_int_mismatch != 0u || step_over_tol != 0u) {
        printf("fcvec: FAIL: step by step, %lu floats beyond %lu ulp of full scale, %lu integers "
               "differ\n",
               (unsigned long)step_over_tol, (unsigned long)FCV_TOL_ULP,
               (unsigned long)step_int_mismatch);
        return 1;
    }
    printf("fcvec: PASS: %lu outputs of %lu steps within %lu ulp of full scale of the host "
           "reference (worst %lu), every integer equal\n",
           (unsigned long)n_compared, (unsigned long)v.n_records, (unsigned long)FCV_TOL_ULP,
           (unsigned long)worst);
    return 0;
}
