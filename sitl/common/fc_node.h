/*
 * fc_node: one UAV's controller step between LCM messages, shared by the node process
 * (sitl/node) and the single-process batch runner (sitl/batch), so that both modes
 * call fc_controller_step with exactly the same inputs.
 *
 * Step k: fc_node_compute takes sensors(k), target(k) (NULL if the UAV does not hear
 * the target) and, for each configured neighbour, the newest stored neighbour message
 * the network model (fc_netmodel.h) has delivered by step k (with the ideal network:
 * that of step k - 1, none at step 0), and produces neighbour(k), telemetry(k) and
 * command(k). Messages that arrive before they are due (a neighbour may be one step
 * ahead; a delayed message is due some steps later) are kept until then.
 *
 * The model decides about every message when fc_node_put_neighbour stores it (a pure
 * function of seed, sender, receiver and step), so the batch, which hands messages
 * over in one loop, and a node process, which gets them from the bus in any order,
 * use the same messages at the same steps. A lost message is still stored as
 * received (fc_node_has_neighbour: the lockstep waits for the transport, not for the
 * radio), it is only never used.
 */
#ifndef FC_NODE_H
#define FC_NODE_H

#include <stdbool.h>
#include <stdint.h>

#include "fc_auth.h"
#include "fc_controller.h"
#include "fc_msgmap.h"
#include "fc_netmodel.h"
#include "fc_rx.h"

#ifdef __cplusplus
extern "C" {
#endif

/* stored messages per neighbour, indexed by step mod FC_NODE_HISTORY: every message
 * still in flight (latency <= FC_NET_MAX_LATENCY_STEPS) and a few steps of lockstep slack */
#define FC_NODE_HISTORY (FC_NET_MAX_LATENCY_STEPS + 4)

/* What the network did to the messages of one neighbour (counted when they arrive). */
typedef struct {
    uint32_t received;                   /* messages the transport delivered */
    uint32_t lost_random, lost_outage, lost_crash;
} fc_node_link_stats;

/* The per-link statistics of telemetry_t (link_*), counted by fc_node_compute at step k for
 * the message of step k - 1 (which the lockstep has stored by then in both modes), and for
 * the messages a newer one overtook when the link's message in use advances; zeroed at a
 * restart, like a fresh node process. */
typedef struct {
    uint32_t received, lost, late, reordered;
} fc_node_link_telemetry;

typedef struct {
    fc_controller ctl;
    int32_t id;
    fc_netmodel net;    /* ideal after fc_node_init */
    int64_t start_step; /* 0, or the step of the last restart (fc_node_restart) */
    fc_neighbour_msg hist[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY];
    bool have[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY];
    int64_t due[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY]; /* delivery step; -1: lost */
    /* the newest message delivered so far, kept apart from the store: a neighbour one
     * step ahead may overwrite its store slot before this node computes (in a node
     * process, not in the batch), which must not change what the controller gets */
    fc_neighbour_msg latest[FC_MAX_NEIGHBOURS];
    bool have_latest[FC_MAX_NEIGHBOURS];
    fc_net_link link[FC_MAX_NEIGHBOURS];
    fc_node_link_stats stats[FC_MAX_NEIGHBOURS];
    /* authentication (fc_node_set_key): off until a key is set */
    bool auth_on;
    bool in_process;    /* fc_node_set_in_process: tags neither made nor checked */
    fc_auth auth;       /* own key, neighbours' keys and replay windows, counts per result */
    uint8_t tag[FC_MAX_NEIGHBOURS][FC_NODE_HISTORY][FC_AUTH_TAG_BYTES]; /* of hist */
    uint32_t duplicates; /* a stored message again, bit for bit (a resend): not verified */
    fc_node_link_telemetry link_tel[FC_MAX_NEIGHBOURS];
    uint32_t rx_refused[FC_RX_REASONS]; /* fc_node_count_rx, by fc_rx_reason */
} fc_node;

/* The replay window's freshness bound, in steps of the receiver's clock: a message
 * more than this from the receiver's step is stale. Wider than anything the lockstep
 * and the network model let legitimately happen (latency <= FC_NET_MAX_LATENCY_STEPS,
 * one step of lockstep slack). */
#define FC_NODE_AUTH_SKEW_STEPS FC_AUTH_WINDOW

/* fc_controller_init with these parameters, an ideal network; the node's id is p->id. */
fc_status fc_node_init(fc_node *n, const fc_controller_params *p, fc_vec3 p0, fc_vec3 q0);

/* The network model for the messages this node receives (copied). */
void fc_node_set_network(fc_node *n, const fc_netmodel *net);

/* The UAV's flight computer rebooted: the controller starts again (same parameters)
 * from sensors s (position and velocity as its initial state, SPEC E8 applied to the
 * current state), at step s->step; messages of earlier steps are never used. With
 * authentication it boots with epoch s->step + 1 (every boot's epoch is above the
 * earlier ones': in the SITL the step of the boot stands for the aircraft's boot counter)
 * and forgets its senders' replay windows, as a rebooted receiver does. */
fc_status fc_node_restart(fc_node *n, const fcswarm_sensors_t *s);

/* Authentication on: this UAV's key and its neighbours' derived from the swarm's master
 * secret (fc_auth_derive_key), epoch 1 (fc_node_restart moves it on), freshness
 * FC_NODE_AUTH_SKEW_STEPS steps. Every outgoing message is then signed (fc_node_compute:
 * epoch and tag over fc_wire.h's bytes), every incoming one must pass
 * fc_node_verify_neighbour before fc_node_put_neighbour. Returns 0, or -1 (auth off). */
int fc_node_set_key(fc_node *n, const uint8_t master[FC_AUTH_KEY_BYTES]);

/* For the batch, whose nodes hand each other the sender's own bytes in memory (no
 * transport that could forge or alter them, no attacker): with on, outgoing messages
 * carry their epoch but an all-zero tag, and incoming ones go through fc_auth_admit
 * (sender, freshness, replay window: every check but the tag's, counted alike) instead of
 * fc_auth_verify. What the controller gets, every counter and the log are those of the
 * tagged path (tests/sitl: the batch's logs with and without --verify-tags are identical,
 * also under the network model's loss, latency and crashes); it saves the two BLAKE2s
 * compressions per message sent and received. A node process never sets it. */
void fc_node_set_in_process(fc_node *n, bool on);

/* Checks a received neighbour message at the receiver's simulated time now_us (its
 * current step's): FC_AUTH_OK if authentication is off, or if the message is one
 * already stored, tag for tag (a resend; counted in duplicates, not verified again: the
 * same result in a node process, which may get a message twice, and in the batch);
 * else fc_auth_verify's result, counted in n->auth.rejected, after the wire checks
 * (an id outside 0..65535 or a valid other than 0/1: FC_AUTH_MALFORMED). */
fc_auth_result fc_node_verify_neighbour(fc_node *n, const fcswarm_neighbour_t *m, int64_t now_us);

/* A neighbour datagram the transport delivered that never reached
 * fc_node_verify_neighbour: refused by the checked decode (fc_rx.h: FC_RX_FINGERPRINT,
 * FC_RX_TRUNCATED, FC_RX_TRAILING, FC_RX_LENGTH, FC_RX_NONFINITE) or, decoded, from
 * another sender than its group's / no neighbour (FC_RX_ID). Counted with or without a
 * key, never reset (a restart does not), reported in telemetry_t auth_wrong_fingerprint
 * .. auth_wrong_sender. Only a node process calls it (the batch has no transport), so a
 * run without a hostile peer reports 0 in both modes. Other reasons are ignored. */
void fc_node_count_rx(fc_node *n, int reason);

/* The receiver's clock for fc_node_verify_neighbour: simulated time of step k in
 * microseconds, round(k dt 1e6) with the controller's dt (the same in both modes). */
int64_t fc_node_time_us(const fc_node *n, uint32_t step);

/* Slot (index in the neighbour list) of a sender id, -1 if it is not a neighbour. */
int fc_node_slot(const fc_node *n, int32_t sender);

/* Stores a neighbour message and decides its fate; returns its slot, -1 if the sender
 * is not a neighbour. A message of a step before start_step is ignored. */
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
