/* fc_node: one UAV's controller step between LCM messages (fc_node.h). */
#include "fc_node.h"

#include <string.h>

fc_status fc_node_init(fc_node *n, const fc_controller_params *p, fc_vec3 p0, fc_vec3 q0)
{
    int j;
    memset(n, 0, sizeof *n);
    n->id = (int32_t)p->id;
    fc_netmodel_ideal(&n->net);
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        n->link[j].step = -1;
    }
    return fc_controller_init(&n->ctl, p, p0, q0);
}

void fc_node_set_network(fc_node *n, const fc_netmodel *net)
{
    n->net = *net;
}

fc_status fc_node_restart(fc_node *n, const fcswarm_sensors_t *s)
{
    const fc_controller_params p = n->ctl.p;
    fc_sensors sens;
    int j, h;
    fc_sensors_from_msgs(s, NULL, &sens);
    /* the same controller state whatever ran before (a fresh process or the batch) */
    memset(&n->ctl, 0, sizeof n->ctl);
    memset(n->have_latest, 0, sizeof n->have_latest);
    memset(n->link_tel, 0, sizeof n->link_tel);
    n->start_step = (int64_t)s->step;
    /* nothing of a step before the restart is used: drop it from the history (a message
     * of a later step, which may come before our own sensors, is kept) */
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        for (h = 0; h < FC_NODE_HISTORY; ++h) {
            if (n->have[j][h] && fc_step_after((uint32_t)s->step, n->hist[j][h].step)) {
                n->have[j][h] = false;
            }
        }
    }
    return fc_controller_init(&n->ctl, &p, sens.p, sens.q);
}

int fc_node_slot(const fc_node *n, int32_t sender)
{
    int j;
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        if ((int32_t)n->ctl.p.neighbour_ids[j] == sender) {
            return j;
        }
    }
    return -1;
}

static int hist_index(uint32_t step)
{
    return (int)(step % FC_NODE_HISTORY);
}

bool fc_step_after(uint32_t a, uint32_t b)
{
    return a - b - 1u < 0x7fffffffu;
}

int fc_node_put_neighbour(fc_node *n, const fcswarm_neighbour_t *m)
{
    int slot = fc_node_slot(n, m->id);
    int h;
    int64_t due = -1;
    fc_net_fate fate;
    if (slot < 0) {
        return -1;
    }
    /* a message of a step before the last restart (serial numbers: steps wrap; a node
     * never restarted, start_step 0, takes every step) */
    if (n->start_step > 0 && fc_step_after((uint32_t)n->start_step, (uint32_t)m->step)) {
        return slot;
    }
    h = hist_index((uint32_t)m->step);
    /* never replace a newer message by an older one of the same ring slot, nor decide
     * twice about one message */
    if (n->have[slot][h] && !fc_step_after((uint32_t)m->step, n->hist[slot][h].step)) {
        return slot;
    }
    /* the model's decision is a function of the step as sent; its due step is compared
     * with k only through the latency due - step (fc_node_compute), so it wraps too */
    fate = fc_net_decide(&n->net, &n->link[slot], m->id, n->id, (int64_t)(uint32_t)m->step, &due);
    fc_neighbour_from_msg(m, &n->hist[slot][h]);
    n->have[slot][h] = true;
    n->due[slot][h] = fate == FC_NET_DELIVERED ? due : -1;
    ++n->stats[slot].received;
    switch (fate) {
    case FC_NET_LOST_RANDOM: ++n->stats[slot].lost_random; break;
    case FC_NET_LOST_OUTAGE: ++n->stats[slot].lost_outage; break;
    case FC_NET_LOST_CRASH: ++n->stats[slot].lost_crash; break;
    case FC_NET_DELIVERED: break;
    }
    return slot;
}

bool fc_node_has_neighbour(const fc_node *n, int slot, uint32_t step)
{
    int h;
    if (slot < 0 || slot >= FC_MAX_NEIGHBOURS) {
        return false;
    }
    h = hist_index(step);
    return n->have[slot][h] && n->hist[slot][h].step == step;
}

static uint32_t sat_inc(uint32_t c)
{
    return c == UINT32_MAX ? c : c + 1u;
}

/* The message of step k - 1 of slot j: delivered (late if beyond the controller's max
 * age) or lost; not stored by now (a transport loss outside lockstep) counts as lost. */
static void account_sent(fc_node *n, int j, uint32_t k)
{
    const uint32_t step = k - 1u;
    const int h = hist_index(step);
    fc_node_link_telemetry *a = &n->link_tel[j];
    if (k == 0u || (n->start_step > 0 && !fc_step_after(k, (uint32_t)n->start_step))) {
        return; /* no message of a step before the (re)start is this node's */
    }
    if (!(n->have[j][h] && n->hist[j][h].step == step) || n->due[j][h] < 0) {
        a->lost = sat_inc(a->lost);
        return;
    }
    a->received = sat_inc(a->received);
    if (n->due[j][h] - (int64_t)step > (int64_t)n->ctl.p.max_neighbour_age) {
        a->late = sat_inc(a->late);
    }
}

/* The link's message in use moved from step `from` to the newer step `to` at step k: every
 * delivered message between them is overtaken, never used (it is due at k, with `to`, or
 * later: one due before k would have been in use before). */
static void account_overtaken(fc_node *n, int j, uint32_t from, uint32_t to)
{
    /* only the ring's depth before `to` can still be stored */
    uint32_t step = to - from > FC_NODE_HISTORY ? to - FC_NODE_HISTORY : from + 1u;
    for (; step != to; ++step) {
        const int h = hist_index(step);
        if (n->have[j][h] && n->hist[j][h].step == step && n->due[j][h] >= 0) {
            n->link_tel[j].reordered = sat_inc(n->link_tel[j].reordered);
        }
    }
}

void fc_node_compute(fc_node *n, const fcswarm_sensors_t *s, const fcswarm_target_t *t,
                     fcswarm_neighbour_t *nbr_out, fcswarm_telemetry_t *tel_out,
                     fcswarm_command_t *cmd_out)
{
    fc_neighbour_msg in[FC_MAX_NEIGHBOURS], out;
    fc_sensors sens;
    fc_telemetry tel;
    uint32_t k = (uint32_t)s->step;
    int j, h, m = 0;

    fc_sensors_from_msgs(s, t, &sens);
    /* per neighbour, in the order of the list: its newest message delivered by step k:
     * of a step before k (serial numbers: its age k - step modulo 2^32 in 1 .. 2^31 - 1)
     * and at least as old as the latency the model gave it (due - step) */
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        /* newest first, from step k - 1 back to the one already used (or the ring's
         * depth): the first delivered message found is the newest, and only steps after
         * the latest can replace it (the ring slot of step s is s mod FC_NODE_HISTORY) */
        uint32_t back, depth = FC_NODE_HISTORY;
        if (n->have_latest[j] && k - 1u - n->latest[j].step < depth) {
            depth = k - 1u - n->latest[j].step;
        }
        for (back = 0; back < depth; ++back) {
            const uint32_t step = k - 1u - back;
            const fc_neighbour_msg *cand;
            h = hist_index(step);
            cand = &n->hist[j][h];
            if (n->have[j][h] && cand->step == step && n->due[j][h] >= 0 &&
                (int64_t)(back + 1u) >= n->due[j][h] - (int64_t)cand->step) {
                if (n->have_latest[j]) {
                    account_overtaken(n, j, n->latest[j].step, step);
                }
                n->latest[j] = *cand;
                n->have_latest[j] = true;
                break;
            }
        }
        if (n->have_latest[j]) {
            in[m++] = n->latest[j];
        }
        account_sent(n, j, k);
    }
    memset(&tel, 0, sizeof tel);
    (void)fc_controller_step(&n->ctl, &sens, m > 0 ? in : NULL, m, &tel);
    tel.step = k; /* also on the non-finite-sensor path */
    fc_controller_message(&n->ctl, &out);
    fc_neighbour_to_msg(&out, s->utime, nbr_out);
    fc_telemetry_to_msg(&tel, &n->ctl.p, n->id, s->utime, tel_out);
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        tel_out->link_received[j] = fc_count_to_i32(n->link_tel[j].received);
        tel_out->link_lost[j] = fc_count_to_i32(n->link_tel[j].lost);
        tel_out->link_late[j] = fc_count_to_i32(n->link_tel[j].late);
        tel_out->link_reordered[j] = fc_count_to_i32(n->link_tel[j].reordered);
    }
    fc_command_to_msg(&tel, n->id, s->utime, cmd_out);
}
