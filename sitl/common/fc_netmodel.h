/*
 * fc_netmodel: the radio between the UAVs, the scenario's [network] section
 * (sitl/scenario/README.md), decided once here and used by the batch (sitl/batch) and by
 * every node process (sitl/node), so that both modes lose, delay and reorder exactly the
 * same neighbour messages.
 *
 * No stateful random number generator: every decision is a pure function of
 * (seed, sender, receiver, step, stream), a SplitMix64 finaliser over those counters
 * (fc_net_uniform). A receiver can therefore decide about a message whenever it gets it,
 * in any order, and get the answer the batch gets.
 *
 * A neighbour message of step s on the directed link sender -> receiver is
 *   - lost if the sender is crashed at s (it sends nothing), if an outage covers the
 *     link at s, if the receiver is crashed at any step of [s, d] (a rebooted UAV hears
 *     only what was sent after its restart), or by the loss process: independent
 *     (burst_steps = 0: lost with probability loss_prob) or Gilbert-Elliott (a two-state
 *     Markov chain per link, lost in the bad state; mean bad-state length burst_steps,
 *     stationary bad probability loss_prob);
 *   - else delivered at step d = s + max(1, ceil(L / dt)), L = delay + jitter * u,
 *     u uniform in [0, 1): the first step whose time is >= send time + latency, and
 *     never the step it was sent in (the controller of step s computes it). Different
 *     latencies reorder messages.
 * Everything here is in steps; the scenario's seconds are converted once, by the plant
 * side (fcswarm::netmodel_of in swarm_step.hpp), and the model travels to each node in
 * its node_config_t, so the batch and the nodes decide with the same numbers.
 */
#ifndef FC_NETMODEL_H
#define FC_NETMODEL_H

#include <stddef.h>
#include <stdint.h>

#include "fcswarm_node_config_t.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_NET_MAX_OUTAGES 64
#define FC_NET_MAX_CRASHES 64
/* Longest latency in steps the model can deliver: the node's message store holds
 * FC_NODE_HISTORY = FC_NET_MAX_LATENCY_STEPS + 4 messages per neighbour. */
#define FC_NET_MAX_LATENCY_STEPS 60

/* Outages and crashes are stored as parallel arrays, the layout of node_config_t. */
typedef struct {
    uint64_t seed;
    double loss_prob;   /* [0, 1] */
    double burst_steps; /* mean loss-burst length in steps (>= 1); 0: independent losses */
    double delay_steps; /* latency = (delay_steps + jitter_steps u) steps */
    double jitter_steps;
    /* outage i: the directed link outage_uav -> outage_peer (outage_peer 0: every link to
     * and from outage_uav) is down for send steps outage_from <= s < outage_to */
    int n_outages;
    int32_t outage_uav[FC_NET_MAX_OUTAGES], outage_peer[FC_NET_MAX_OUTAGES];
    int64_t outage_from[FC_NET_MAX_OUTAGES], outage_to[FC_NET_MAX_OUTAGES];
    /* crash i: crash_uav is down at steps crash_at <= k < crash_restart */
    int n_crashes;
    int32_t crash_uav[FC_NET_MAX_CRASHES];
    int64_t crash_at[FC_NET_MAX_CRASHES], crash_restart[FC_NET_MAX_CRASHES];
} fc_netmodel;

/* What happened to one message. */
typedef enum {
    FC_NET_DELIVERED = 0,
    FC_NET_LOST_RANDOM,  /* the loss process */
    FC_NET_LOST_OUTAGE,  /* a [[network.outage]] */
    FC_NET_LOST_CRASH    /* sender or receiver crashed */
} fc_net_fate;

/* Per directed link: the Gilbert-Elliott state of the last step decided (a cache; the
 * answer never depends on it). step = -1: nothing decided yet. */
typedef struct {
    int64_t step;
    int bad;
} fc_net_link;

/* A perfect network: nothing lost, every message delivered at the next step. */
void fc_netmodel_ideal(fc_netmodel *m);

/* Uniform in [0, 1) from the counters (53 bits). */
double fc_net_uniform(uint64_t seed, int32_t sender, int32_t receiver, int64_t step, uint32_t stream);

/* 1 if uav is crashed at step k. */
int fc_net_down(const fc_netmodel *m, int32_t uav, int64_t k);

/* The step of uav's last restart at or before step k, 0 if it never restarted by then. */
int64_t fc_net_start_step(const fc_netmodel *m, int32_t uav, int64_t k);

/* The fate of the message of step s on sender -> receiver; *deliver = delivery step if
 * delivered. link may be NULL (no cache). */
fc_net_fate fc_net_decide(const fc_netmodel *m, fc_net_link *link, int32_t sender, int32_t receiver,
                          int64_t s, int64_t *deliver);

/* The network fields of a node_config_t <-> the model (the message's arrays point into
 * m, which must outlive it). from_msg checks counts and ranges: 0, or -1 with a reason. */
void fc_netmodel_to_msg(const fc_netmodel *m, fcswarm_node_config_t *msg);
int fc_netmodel_from_msg(const fcswarm_node_config_t *msg, fc_netmodel *m, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif /* FC_NETMODEL_H */
