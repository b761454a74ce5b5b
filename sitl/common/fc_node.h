/*
 * fc_node: one UAV's controller step between LCM messages, shared by the node process
 * (sitl/node) and the single-process batch runner (sitl/batch), so that both modes
 * call fc_controller_step with exactly the same inputs.
 *
 * Step k: fc_node_compute takes sensors(k), target(k) (NULL if the UAV does not hear
 * the target) and, for each configured neighbour, the newest stored neighbour message
 * of a step before k (in the lockstep: that of step k - 1, none at step 0), and
 * produces neighbour(k), telemetry(k) and command(k). Messages of step k or later that
 * arrive early (a neighbour may be one step ahead) are kept for the next step.
 */
#ifndef FC_NODE_H
#define FC_NODE_H

#include <stdbool.h>
#include <stdint.h>

#include "fc_controller.h"
#include "fc_msgmap.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_NODE_HISTORY 4 /* stored messages per neighbour, indexed by step mod 4 */

typedef struct {
    fc_controller ctl;
    int32_t id;
    fc_neighbour_msg hist[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY];
    bool have[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY];
} fc_node;

/* fc_controller_init with these parameters; the node's id is p->id. */
fc_status fc_node_init(fc_node *n, const fc_controller_params *p, fc_vec3 p0, fc_vec3 q0);

/* Slot (index in the neighbour list) of a sender id, -1 if it is not a neighbour. */
int fc_node_slot(const fc_node *n, int32_t sender);

/* Stores a neighbour message; returns its slot, -1 if the sender is not a neighbour. */
int fc_node_put_neighbour(fc_node *n, const fcswarm_neighbour_t *m);

/* True if the message of this slot and step is stored. */
bool fc_node_has_neighbour(const fc_node *n, int slot, uint32_t step);

/* Step numbers are uint32 serial numbers (they travel as the int32 bits on the wire):
 * a is after b when (a - b) mod 2^32 is in 1 .. 2^31 - 1, so the order holds across
 * the int32 sign change at 2^31 steps (248 days at 100 Hz) and the wrap at 2^32. */
bool fc_step_after(uint32_t a, uint32_t b);

/* One controller step (see above). utime of the outputs = s->utime. */
void fc_node_compute(fc_node *n, const fcswarm_sensors_t *s, const fcswarm_target_t *t,
                     fcswarm_neighbour_t *nbr_out, fcswarm_telemetry_t *tel_out,
                     fcswarm_command_t *cmd_out);

#ifdef __cplusplus
}
#endif

#endif /* FC_NODE_H */
