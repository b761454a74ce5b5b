/* fc_node: one UAV's controller step between LCM messages (fc_node.h). */
#include "fc_node.h"

#include <math.h>
#include <string.h>

#include "fc_wire.h"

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
    if (n->auth_on) {
        n->auth.epoch = (uint32_t)s->step + 1u;
        fc_auth_reset_windows(&n->auth);
    }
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

void fc_node_count_rx(fc_node *n, int reason)
{
    if (reason == FC_RX_FINGERPRINT || reason == FC_RX_TRUNCATED || reason == FC_RX_TRAILING ||
        reason == FC_RX_LENGTH || reason == FC_RX_NONFINITE || reason == FC_RX_ID) {
        if (n->rx_refused[reason] < UINT32_MAX) {
            ++n->rx_refused[reason];
        }
    }
}

int fc_node_set_key(fc_node *n, const uint8_t master[FC_AUTH_KEY_BYTES])
{
    fc_auth_peer peers[FC_MAX_NEIGHBOURS];
    uint8_t own[FC_AUTH_KEY_BYTES];
    const int np = n->ctl.p.n_neighbours;
    const int64_t skew_us = fc_node_time_us(n, FC_NODE_AUTH_SKEW_STEPS);
    int j, rc = 0;
    n->auth_on = false;
    if (master == NULL || np < 0 || np > FC_MAX_NEIGHBOURS || np > FC_AUTH_MAX_PEERS) {
        return -1;
    }
    for (j = 0; j < np && rc == 0; ++j) {
        peers[j].id = n->ctl.p.neighbour_ids[j];
        rc = fc_auth_derive_key(master, peers[j].id, peers[j].key);
    }
    if (rc == 0) rc = fc_auth_derive_key(master, (uint16_t)n->id, own);
    if (rc == 0) rc = fc_auth_init(&n->auth, (uint16_t)n->id, 1u, own, peers, np, skew_us > 0 ? skew_us : 1);
    memset(own, 0, sizeof own);
    memset(peers, 0, sizeof peers);
    n->auth_on = rc == 0;
    return rc;
}

int64_t fc_node_time_us(const fc_node *n, uint32_t step)
{
    return (int64_t)llround((double)step * (double)n->ctl.p.dt * 1e6);
}

/* The header and canonical bytes (fc_wire.h) of a neighbour_t. */
static void auth_input(const fcswarm_neighbour_t *m, fc_auth_header *h, uint8_t bytes[FC_NEIGHBOUR_WIRE_BYTES])
{
    fc_neighbour_msg w;
    fc_neighbour_from_msg(m, &w);
    (void)fc_neighbour_pack(&w, bytes);
    h->sender = (uint16_t)m->id;
    h->epoch = (uint32_t)m->epoch;
    h->step = (uint32_t)m->step;
    h->time_us = m->utime;
}

static int hist_index(uint32_t step);

fc_auth_result fc_node_verify_neighbour(fc_node *n, const fcswarm_neighbour_t *m, int64_t now_us)
{
    fc_auth_header h;
    uint8_t bytes[FC_NEIGHBOUR_WIRE_BYTES];
    const int slot = fc_node_slot(n, m->id);
    if (!n->auth_on) {
        return FC_AUTH_OK;
    }
    if (m->id < 0 || m->id > 65535 || (m->valid != 0 && m->valid != 1)) {
        /* fc_neighbour_from_msg would narrow these: the bytes signed would not be the
         * fields received */
        ++n->auth.rejected[FC_AUTH_MALFORMED];
        return FC_AUTH_MALFORMED;
    }
    auth_input(m, &h, bytes);
    if (slot >= 0) {
        const int k = hist_index((uint32_t)m->step);
        if (n->have[slot][k] && n->hist[slot][k].step == (uint32_t)m->step &&
            memcmp(n->tag[slot][k], m->tag, FC_AUTH_TAG_BYTES) == 0) {
            /* the stored message's tag: the message again (a resend), or its tag on other
             * fields. Verified on a copy of the state, whose window has the step already
             * (a replay) unless a restart emptied it: either is the same message */
            fc_auth scratch; /* on the stack, wiped below: the batch verifies on several threads */
            fc_auth_result r;
            scratch = n->auth;
            r = n->in_process ? fc_auth_admit(&scratch, &h, now_us)
                              : fc_auth_verify(&scratch, &h, bytes, sizeof bytes, (const uint8_t *)m->tag, now_us);
            fc_auth_wipe(&scratch);
            if (r == FC_AUTH_REPLAY || r == FC_AUTH_OK) {
                ++n->duplicates;
                return FC_AUTH_OK;
            }
            ++n->auth.rejected[r];
            return r;
        }
    }
    return n->in_process ? fc_auth_admit(&n->auth, &h, now_us)
                         : fc_auth_verify(&n->auth, &h, bytes, sizeof bytes, (const uint8_t *)m->tag, now_us);
}

void fc_node_set_in_process(fc_node *n, bool on)
{
    n->in_process = on;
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
    memcpy(n->tag[slot][h], m->tag, FC_AUTH_TAG_BYTES);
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
    if (n->auth_on) { /* signed outside fc_controller_step: its budget is the controller's */
        fc_auth_header head;
        uint8_t bytes[FC_NEIGHBOUR_WIRE_BYTES];
        nbr_out->epoch = (int32_t)n->auth.epoch;
        if (n->in_process) {
            memset(nbr_out->tag, 0, sizeof nbr_out->tag);
        } else {
            auth_input(nbr_out, &head, bytes);
            (void)fc_auth_sign(&n->auth, head.step, head.time_us, bytes, sizeof bytes, (uint8_t *)nbr_out->tag, NULL);
        }
    }
    fc_telemetry_to_msg(&tel, &n->ctl.p, n->id, s->utime, tel_out);
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        tel_out->link_received[j] = fc_count_to_i32(n->link_tel[j].received);
        tel_out->link_lost[j] = fc_count_to_i32(n->link_tel[j].lost);
        tel_out->link_late[j] = fc_count_to_i32(n->link_tel[j].late);
        tel_out->link_reordered[j] = fc_count_to_i32(n->link_tel[j].reordered);
    }
    fc_command_to_msg(&tel, n->id, s->utime, cmd_out);
    tel_out->auth_wrong_fingerprint = fc_count_to_i32(n->rx_refused[FC_RX_FINGERPRINT]);
    tel_out->auth_nonfinite = fc_count_to_i32(n->rx_refused[FC_RX_NONFINITE]);
    tel_out->auth_truncated = fc_count_to_i32(n->rx_refused[FC_RX_TRUNCATED]);
    tel_out->auth_trailing = fc_count_to_i32(n->rx_refused[FC_RX_TRAILING]);
    tel_out->auth_bad_length = fc_count_to_i32(n->rx_refused[FC_RX_LENGTH]);
    tel_out->auth_wrong_sender = fc_count_to_i32(n->rx_refused[FC_RX_ID]);
    if (n->auth_on) {
        const uint32_t *r = n->auth.rejected;
        tel_out->auth_on = 1;
        tel_out->auth_bad_tag = fc_count_to_i32(r[FC_AUTH_BAD_TAG]);
        tel_out->auth_replay = fc_count_to_i32(r[FC_AUTH_REPLAY]);
        tel_out->auth_old_epoch = fc_count_to_i32(r[FC_AUTH_OLD_EPOCH]);
        tel_out->auth_stale = fc_count_to_i32(r[FC_AUTH_STALE]);
        tel_out->auth_unknown_sender = fc_count_to_i32(r[FC_AUTH_UNKNOWN_SENDER]);
        tel_out->auth_malformed = fc_count_to_i32(r[FC_AUTH_MALFORMED]);
    }
}
