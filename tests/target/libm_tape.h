/*
 * libm_tape: the libm boundary of the module, taped. Linked only into builds made with
 *   -Wl,--wrap=powf,--wrap=sqrtf,--wrap=sinf,--wrap=cosf,--wrap=atanf,--wrap=atan2f,--wrap=expf,
 *   --wrap=sincosf
 * so that every call of firmware/src/fc_math.c into libm goes through the __wrap_*
 * functions here (GNU ld; the module's sources are untouched).
 *
 *   record (host generator): during the recorded steps, every distinct call (function
 *       and argument bits, as a key: the function in the top 3 bits, 29 bits of an
 *       FNV-1a hash of both) and its result (glibc) is taped;
 *   substitute (target image "tape", host check): each call still computes the
 *       local libm's result (newlib on the target) and compares it with the taped
 *       glibc result (the libm difference, per function, on the very same arguments),
 *       then returns the taped result. The rest of fc_controller_step is then the
 *       module's own arithmetic: it must reproduce the host bit for bit; every call
 *       must find its (function, arguments) on the tape and every taped call must be
 *       made, which proves the module called libm with the host's arguments.
 *
 * Tape (magic "FCVT", little-endian, one record per replayed UAV-step, in the order
 * of the reference): u32 magic, u32 version, u32 n_records; per record: u8 n_entries,
 * then per distinct call: u32 key, f32 result.
 */
#ifndef LIBM_TAPE_H
#define LIBM_TAPE_H

#include <stdint.h>

#include "fcvec.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FCV_MAGIC_TAPE 0x54564346u /* "FCVT" */
#define FCV_TAPE_MAX_CALLS 255

enum {
    FCV_FN_POWF, FCV_FN_SQRTF, FCV_FN_SINF, FCV_FN_COSF, FCV_FN_ATANF, FCV_FN_ATAN2F,
    FCV_FN_EXPF, FCV_FN_COUNT
};
extern const char *const fcv_fn_names[FCV_FN_COUNT];

/* --- record --- */
void fcv_tape_record_begin(void);
/* Ends the record of one step; writes it to out; 0 if it fitted. */
int fcv_tape_record_end(fcv_io *out);

/* --- substitute --- */
/* Reads the record of the next step from the tape; 0 on success. */
int fcv_tape_subst_begin(fcv_io *tape);
/* 0 when the step's calls were exactly the taped (function, arguments), in any order. */
int fcv_tape_subst_end(void);

typedef struct {
    uint32_t calls;    /* calls substituted */
    uint32_t n_diff;   /* local result != taped result */
    uint32_t worst;    /* ulp */
    float x, y;        /* arguments of the worst */
    float local, taped;
} fcv_tape_fn_stat;
extern fcv_tape_fn_stat fcv_tape_stats[FCV_FN_COUNT];

#ifdef __cplusplus
}
#endif

#endif /* LIBM_TAPE_H */
