/*
 * fc_msgmap: the one mapping between the firmware's structs (fc_controller.h) and the
 * LCM messages of the SITL (lcmtypes/). Used by the node (C), the plant process and
 * the batch runner (C++), so both modes feed the controller the same floats.
 *
 * Every conversion here is exact: float fields are copied, integers are widened
 * (uint16/uint32 -> int32/int64) and narrowed back after a range check, enums are
 * carried as their int value. fc_params_from_msg(fc_params_to_msg(p)) == p for
 * every fc_controller_params whose bools are 0/1 (tests/sitl/runtime).
 */
#ifndef FC_MSGMAP_H
#define FC_MSGMAP_H

#include <stddef.h>
#include <stdint.h>

#include "fc_controller.h"

#include "fcswarm_command_t.h"
#include "fcswarm_neighbour_t.h"
#include "fcswarm_node_config_t.h"
#include "fcswarm_sensors_t.h"
#include "fcswarm_target_t.h"
#include "fcswarm_telemetry_t.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The [bus] policy a node is told about. */
typedef struct {
    double timeout_s;   /* wall-clock limit of every lockstep wait */
    int8_t on_timeout;  /* FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_STOP / _HOLD */
} fc_bus_policy;

/* How many rows of fc_param_table.h node_config_t carries in reals (F rows) and in
 * integers (every other kind). */
#define FC_MSGMAP_REAL_F 1
#define FC_MSGMAP_REAL_I 0
#define FC_MSGMAP_REAL_U 0
#define FC_MSGMAP_REAL_E 0
#define FC_MSGMAP_REAL_B 0
#define FC_MSGMAP_COUNT_REAL(A, block, field, name, kind, def, lit, lo, hi, range, status,   \
                             load, key, choices)                                             \
    +FC_MSGMAP_REAL_##kind
#define FC_MSGMAP_COUNT_ROW(A, block, field, name, kind, def, lit, lo, hi, range, status,    \
                            load, key, choices)                                              \
    +1
enum {
    FC_MSGMAP_N_REALS = 0 FC_PARAM_TABLE(FC_MSGMAP_COUNT_REAL, 0),
    FC_MSGMAP_N_INTEGERS = 0 FC_PARAM_TABLE(FC_MSGMAP_COUNT_ROW, 0) - FC_MSGMAP_N_REALS
};

/* A node_config_t together with the storage its variable arrays point into. */
typedef struct {
    fcswarm_node_config_t msg;
    int32_t ids[FC_MAX_NEIGHBOURS];
    float weights[FC_MAX_NEIGHBOURS];
    float reals[FC_MSGMAP_N_REALS];
    int64_t integers[FC_MSGMAP_N_INTEGERS];
} fc_config_msg;

/* params + initial state + bus policy -> out->msg (every neighbour slot is sent,
 * used or not; out->msg points into out). */
void fc_params_to_msg(const fc_controller_params *p, fc_vec3 p0, fc_vec3 q0,
                      const fc_bus_policy *bus, fc_config_msg *out);

/* The inverse. p is zeroed first (padding included), so that two equal parameter
 * sets compare equal with memcmp. Returns 0, or -1 with a one-line reason in err
 * (n_neighbours or n_slots out of range, an id outside 0..65535, parameter counts
 * other than this build's table, an integer parameter its field cannot hold). The values themselves are fc_controller_init's to check. */
int fc_params_from_msg(const fcswarm_node_config_t *m, fc_controller_params *p, fc_vec3 *p0,
                       fc_vec3 *q0, fc_bus_policy *bus, char *err, size_t errlen);

/* Sensors of step k and, for a UAV that hears it, the target of step k (t may be
 * NULL; a target of another step counts as absent) -> fc_sensors. */
void fc_sensors_from_msgs(const fcswarm_sensors_t *s, const fcswarm_target_t *t, fc_sensors *out);

void fc_neighbour_to_msg(const fc_neighbour_msg *m, int64_t utime, fcswarm_neighbour_t *out);
void fc_neighbour_from_msg(const fcswarm_neighbour_t *m, fc_neighbour_msg *out);

/* A uint32 counter as an int32 field: saturates at INT32_MAX instead of showing a negative
 * count after 2^31 (31 days of 8 neighbours at 100 Hz). */
int32_t fc_count_to_i32(uint32_t n);

/* The command and the telemetry of a step, from the step's fc_telemetry. p (the
 * controller's parameters, may be NULL: no neighbours) gives the telemetry's
 * n_neighbours and neighbour_ids; neighbour_age is tel's, in the same order. */
void fc_command_to_msg(const fc_telemetry *tel, int32_t id, int64_t utime, fcswarm_command_t *out);
void fc_telemetry_to_msg(const fc_telemetry *tel, const fc_controller_params *p, int32_t id,
                         int64_t utime, fcswarm_telemetry_t *out);
/* The command a telemetry_t carries (its utime, id, step, thrust, alpha, phi, status,
 * saturated): the same message fc_command_to_msg makes of the fc_telemetry that
 * fc_telemetry_to_msg made m of. A node sends only the telemetry; the plant takes the
 * command from it (one datagram per UAV and step). */
void fc_command_from_telemetry_msg(const fcswarm_telemetry_t *m, fcswarm_command_t *out);

#ifdef __cplusplus
}
#endif

#endif /* FC_MSGMAP_H */
