/*
 * fcvec: the recorded test vector of the target comparison (host <-> Cortex-M).
 *
 * Two little-endian byte streams, written field by field (never a struct image:
 * enum sizes and struct layout differ between x86-64 and arm-none-eabi, where
 * enums are 1 byte), so one file means the same on both sides:
 *
 * input vector (magic "FCVI"): what the controllers of a few UAVs received in a
 * SITL run of the canonical cubic scenario, in windows of consecutive steps;
 *   u32 magic, u32 version, u32 FC_MAX_NEIGHBOURS of the writer
 *   u8 n_uav;     per UAV: u8 role class (FCV_ROLE_*), controller params
 *   u8 n_senders; per sender: u16 id        (the UAVs whose messages are heard)
 *   u8 n_windows; per window:
 *     u32 first_step, u32 n_steps, u8 from_init
 *     per UAV: from_init ? (vec3 p0, vec3 q0 for fc_controller_init)
 *                        : the whole fc_controller state before first_step
 *     per step: per sender: u8 present [, neighbour message of step k-1]
 *               per UAV:    sensors, u8 n_msgs, u8 sender index[n_msgs],
 *                           the dynamic part of its state before the step
 *
 * reference (magic "FCVR"): what the host build computed for those inputs,
 *   u32 magic, u32 version, u32 n_records;
 *   per window: per UAV: u8 init status (from_init windows only)
 *               per step, per UAV: command, telemetry, outgoing message
 *
 * The io functions below serialise (io.write = 1) or deserialise (io.write = 0)
 * with one description of every field, so the two directions cannot drift apart.
 * C99, no heap, no I/O: used by the host generator, the host replay and the target.
 */
#ifndef FCVEC_H
#define FCVEC_H

#include <stddef.h>
#include <stdint.h>

#include "fc_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FCV_MAGIC_IN 0x49564346u  /* "FCVI" */
#define FCV_MAGIC_REF 0x52564346u /* "FCVR" */
#define FCV_VERSION 4u
#define FCV_MAX_UAV 4
#define FCV_MAX_SENDERS 16
#define FCV_MAX_WINDOWS 8

/* What a recorded UAV is, for the per-role figures. */
enum { FCV_ROLE_LEADER_TARGET = 0, FCV_ROLE_LEADER = 1, FCV_ROLE_FOLLOWER = 2, FCV_ROLES = 3 };

typedef struct {
    uint8_t *buf;     /* write: output buffer; read: input (cast from const) */
    size_t cap;       /* bytes available */
    size_t pos;       /* cursor */
    int write;        /* 1: serialise, 0: deserialise */
    int error;        /* set on overflow / underrun; every later call is a no-op */
} fcv_io;

void fcv_io_writer(fcv_io *io, uint8_t *buf, size_t cap);
void fcv_io_reader(fcv_io *io, const uint8_t *buf, size_t len);

void fcv_u8(fcv_io *io, uint8_t *v);
void fcv_u16(fcv_io *io, uint16_t *v);
void fcv_u32(fcv_io *io, uint32_t *v);
void fcv_i32(fcv_io *io, int32_t *v);
void fcv_f32(fcv_io *io, float *v);
void fcv_bool(fcv_io *io, bool *v);
void fcv_vec3(fcv_io *io, fc_vec3 *v);

/* Every field of the module's public structs (fc_controller: the full state). */
void fcv_params(fcv_io *io, fc_controller_params *p);
void fcv_controller(fcv_io *io, fc_controller *c);       /* = const, then dyn */
void fcv_controller_const(fcv_io *io, fc_controller *c); /* set by init, never changes */
void fcv_controller_dyn(fcv_io *io, fc_controller *c);   /* what a step changes */
void fcv_sensors(fcv_io *io, fc_sensors *s);
void fcv_message(fcv_io *io, fc_neighbour_msg *m);
void fcv_command(fcv_io *io, fc_command *c);
void fcv_counts(fcv_io *io, fc_neighbour_counts *c);
void fcv_telemetry(fcv_io *io, fc_telemetry *t);

/* The outputs of one controller step, as compared. */
typedef struct {
    fc_command cmd;
    fc_telemetry tel;
    fc_neighbour_msg msg;
} fcv_output;
void fcv_output_io(fcv_io *io, fcv_output *o);

/* Distance in units in the last place between two floats (0 when equal or both
 * NaN, 0xffffffff when exactly one is NaN); +0 and -0 are equal (0 ulp). */
uint32_t fcv_ulp_diff(float a, float b);

#ifdef __cplusplus
}
#endif

#endif /* FCVEC_H */
