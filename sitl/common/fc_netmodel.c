/* fc_netmodel: the radio between the UAVs (fc_netmodel.h). */
#include "fc_netmodel.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Streams: independent decisions about the same message. */
enum { STREAM_LOSS = 1u, STREAM_JITTER = 2u, STREAM_GE_START = 3u, STREAM_GE_STEP = 4u };

void fc_netmodel_ideal(fc_netmodel *m)
{
    memset(m, 0, sizeof *m);
}

/* SplitMix64's finaliser (a bijection of 64-bit words with full avalanche). */
static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double fc_net_uniform(uint64_t seed, int32_t sender, int32_t receiver, int64_t step, uint32_t stream)
{
    /* each counter is mixed in turn, with the golden-ratio increment of SplitMix64 */
    const uint64_t golden = 0x9e3779b97f4a7c15ULL;
    uint64_t h = mix64(seed + golden);
    h = mix64((h ^ ((uint64_t)(uint32_t)sender << 32 | (uint64_t)(uint32_t)receiver)) + golden);
    h = mix64((h ^ (uint64_t)step) + golden);
    h = mix64((h ^ (uint64_t)stream) + golden);
    return (double)(h >> 11) * (1.0 / 9007199254740992.0); /* 2^-53 */
}

int fc_net_down(const fc_netmodel *m, int32_t uav, int64_t k)
{
    int i;
    for (i = 0; i < m->n_crashes; ++i) {
        if (m->crash_uav[i] == uav && m->crash_at[i] <= k && k < m->crash_restart[i]) {
            return 1;
        }
    }
    return 0;
}

int64_t fc_net_start_step(const fc_netmodel *m, int32_t uav, int64_t k)
{
    int64_t start = 0;
    int i;
    for (i = 0; i < m->n_crashes; ++i) {
        if (m->crash_uav[i] == uav && m->crash_restart[i] <= k && m->crash_restart[i] > start) {
            start = m->crash_restart[i];
        }
    }
    return start;
}

/* Gilbert-Elliott: the bad state of the link at step s. Stationary start at step 0;
 * bad -> good with probability r = 1 / burst_steps (mean bad run 1/r steps), good -> bad
 * with p = r pi / (1 - pi), so that the stationary bad probability is pi = loss_prob. */
static int ge_bad(const fc_netmodel *m, fc_net_link *link, int32_t sender, int32_t receiver, int64_t s)
{
    const double r = 1.0 / m->burst_steps;
    const double p = m->loss_prob < 1.0 ? r * m->loss_prob / (1.0 - m->loss_prob) : 1.0;
    fc_net_link local = {-1, 0};
    fc_net_link *l = link != NULL ? link : &local;
    int64_t k;
    int bad;
    if (l->step < 0 || l->step > s) { /* start over */
        bad = fc_net_uniform(m->seed, sender, receiver, 0, STREAM_GE_START) < m->loss_prob;
        k = 0;
    } else {
        bad = l->bad;
        k = l->step;
    }
    while (k < s) {
        const double u = fc_net_uniform(m->seed, sender, receiver, ++k, STREAM_GE_STEP);
        bad = bad ? u >= r : u < p;
    }
    l->step = s;
    l->bad = bad;
    return bad;
}

static int in_outage(const fc_netmodel *m, int32_t sender, int32_t receiver, int64_t s)
{
    int i;
    for (i = 0; i < m->n_outages; ++i) {
        const int32_t uav = m->outage_uav[i], peer = m->outage_peer[i];
        const int link = peer == 0 ? (uav == sender || uav == receiver) : (uav == sender && peer == receiver);
        if (link && m->outage_from[i] <= s && s < m->outage_to[i]) {
            return 1;
        }
    }
    return 0;
}

fc_net_fate fc_net_decide(const fc_netmodel *m, fc_net_link *link, int32_t sender, int32_t receiver,
                          int64_t s, int64_t *deliver)
{
    double latency = m->delay_steps;
    int64_t d, lag;
    int i, lost;
    if (m->jitter_steps > 0.0) {
        latency += m->jitter_steps * fc_net_uniform(m->seed, sender, receiver, s, STREAM_JITTER);
    }
    /* the first step at or after s + latency; 1e-9 steps absorb the rounding of
     * delay_s / dt (0.05 / 0.01 is 5.000000000000001) */
    lag = (int64_t)ceil(latency - 1e-9);
    d = s + (lag < 1 ? 1 : lag);
    *deliver = d;
    if (fc_net_down(m, sender, s)) {
        return FC_NET_LOST_CRASH;
    }
    if (in_outage(m, sender, receiver, s)) {
        return FC_NET_LOST_OUTAGE;
    }
    for (i = 0; i < m->n_crashes; ++i) {
        if (m->crash_uav[i] == receiver && m->crash_at[i] <= d && s < m->crash_restart[i]) {
            return FC_NET_LOST_CRASH;
        }
    }
    if (m->loss_prob <= 0.0) {
        lost = 0;
    } else if (m->burst_steps > 0.0) {
        lost = ge_bad(m, link, sender, receiver, s);
    } else {
        lost = fc_net_uniform(m->seed, sender, receiver, s, STREAM_LOSS) < m->loss_prob;
    }
    return lost ? FC_NET_LOST_RANDOM : FC_NET_DELIVERED;
}

/* The message's arrays are not const in the generated type; they are only read. */
#define FC_NET_ARRAY(T, a) ((T *)(uintptr_t)(a))

void fc_netmodel_to_msg(const fc_netmodel *m, fcswarm_node_config_t *msg)
{
    msg->net_seed = (int64_t)m->seed;
    msg->net_loss_prob = m->loss_prob;
    msg->net_burst_steps = m->burst_steps;
    msg->net_delay_steps = m->delay_steps;
    msg->net_jitter_steps = m->jitter_steps;
    msg->net_n_outages = (int32_t)m->n_outages;
    msg->net_outage_uav = FC_NET_ARRAY(int32_t, m->outage_uav);
    msg->net_outage_peer = FC_NET_ARRAY(int32_t, m->outage_peer);
    msg->net_outage_from_step = FC_NET_ARRAY(int64_t, m->outage_from);
    msg->net_outage_to_step = FC_NET_ARRAY(int64_t, m->outage_to);
    msg->net_n_crashes = (int32_t)m->n_crashes;
    msg->net_crash_uav = FC_NET_ARRAY(int32_t, m->crash_uav);
    msg->net_crash_at_step = FC_NET_ARRAY(int64_t, m->crash_at);
    msg->net_crash_restart_step = FC_NET_ARRAY(int64_t, m->crash_restart);
}

static int fail(char *err, size_t errlen, const char *what)
{
    if (err != NULL && errlen > 0) {
        (void)snprintf(err, errlen, "node_config_t: %s", what);
    }
    return -1;
}

int fc_netmodel_from_msg(const fcswarm_node_config_t *msg, fc_netmodel *m, char *err, size_t errlen)
{
    int i;
    fc_netmodel_ideal(m);
    if (!(msg->net_loss_prob >= 0.0 && msg->net_loss_prob <= 1.0)) {
        return fail(err, errlen, "net_loss_prob must be in [0, 1]");
    }
    if (!(msg->net_burst_steps == 0.0 || (msg->net_burst_steps >= 1.0 && isfinite(msg->net_burst_steps)))) {
        return fail(err, errlen, "net_burst_steps must be 0 or >= 1");
    }
    if (!(msg->net_delay_steps >= 0.0 && msg->net_jitter_steps >= 0.0 &&
          msg->net_delay_steps + msg->net_jitter_steps <= (double)FC_NET_MAX_LATENCY_STEPS)) {
        return fail(err, errlen, "net_delay_steps + net_jitter_steps must be in [0, FC_NET_MAX_LATENCY_STEPS]");
    }
    if (msg->net_n_outages < 0 || msg->net_n_outages > FC_NET_MAX_OUTAGES) {
        return fail(err, errlen, "net_n_outages out of range 0..FC_NET_MAX_OUTAGES");
    }
    if (msg->net_n_crashes < 0 || msg->net_n_crashes > FC_NET_MAX_CRASHES) {
        return fail(err, errlen, "net_n_crashes out of range 0..FC_NET_MAX_CRASHES");
    }
    m->seed = (uint64_t)msg->net_seed;
    m->loss_prob = msg->net_loss_prob;
    m->burst_steps = msg->net_burst_steps;
    m->delay_steps = msg->net_delay_steps;
    m->jitter_steps = msg->net_jitter_steps;
    m->n_outages = (int)msg->net_n_outages;
    for (i = 0; i < m->n_outages; ++i) {
        m->outage_uav[i] = msg->net_outage_uav[i];
        m->outage_peer[i] = msg->net_outage_peer[i];
        m->outage_from[i] = msg->net_outage_from_step[i];
        m->outage_to[i] = msg->net_outage_to_step[i];
    }
    m->n_crashes = (int)msg->net_n_crashes;
    for (i = 0; i < m->n_crashes; ++i) {
        m->crash_uav[i] = msg->net_crash_uav[i];
        m->crash_at[i] = msg->net_crash_at_step[i];
        m->crash_restart[i] = msg->net_crash_restart_step[i];
        if (m->crash_restart[i] <= m->crash_at[i]) {
            return fail(err, errlen, "a crash restarts before it begins");
        }
    }
    return 0;
}
