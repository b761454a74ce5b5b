/*
 * fcswarm-node --id N --bus URL [--timeout S] [--single-group] [--key-file PATH]
 *
 * One UAV's flight software over LCM (sitl/common/PROTOCOL.md). It reads no scenario:
 * it says hello until the plant sends its node_config_t, initialises the firmware from
 * it, joins its neighbours' groups, acknowledges, then runs the lockstep:
 *   step k: wait for sensors(k) (and target(k) if it hears the target) and, for k >= 1,
 *   neighbour(k-1) of every neighbour; fc_controller_step (through fc_node_compute,
 *   shared with fcswarm-batch); publish neighbour(k), then telemetry(k), which carries
 *   command(k) (one datagram to the plant per step: PROTOCOL.md, "Messages").
 * Exit codes: 0 on the plant's shutdown, 4 on a timeout (the message names what it
 * waited for), 2 bad arguments or a refused configuration, 1 other errors, 130 signal.
 *
 * The configuration also brings the [network] model (fc_netmodel.h: which neighbour
 * messages the controller gets, and when), start_step (a process started for a restart
 * or a rejoin initialises its controller from sensors(start_step)) and realtime (no
 * lockstep: compute on every sensors, wait for no neighbour). Lost lockstep datagrams are
 * recovered (PROTOCOL.md, "Lost datagrams"): a missing neighbour message is asked for
 * again (resend_t), outputs are published again when the plant repeats the sensors.
 *
 * --key-file PATH: the swarm's key file (sitl/common/fc_keyfile.h): every neighbour
 * message sent is signed, every one received verified (fc_node_verify_neighbour) before
 * the controller can see it; refused ones are counted by reason in telemetry. Without
 * it authentication is off (said once at start). The key is read from the file, never
 * from the command line.
 *
 * --run-key-fd N: the run's 32-byte key, read from the inherited descriptor N (then
 * closed): every datagram but the neighbour messages tagged when sent and checked when
 * received (sitl/common/fc_runkey.h). Without it: untagged, unchecked, said once.
 *
 * --timeout S: how long to wait for the configuration (default 30 s). The lockstep waits
 * use the scenario's bus.timeout_s from the configuration: neighbours timeout_s (with
 * on_timeout = "hold": timeout_s / 2, then the node goes on without the silent
 * neighbour); sensors 2 timeout_s + 1 s, since the plant may spend one timeout_s on a
 * silent UAV before it publishes them.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "fc_bus.h"
#include "fc_keyfile.h"
#include "fc_msgmap.h"
#include "fc_netmodel.h"
#include "fc_node.h"
#include "fc_rx.h"
#include "fc_udpm.h"
#include "fc_runkey.h"

#include "fcswarm_command_t.h"
#include "fcswarm_hello_t.h"
#include "fcswarm_neighbour_t.h"
#include "fcswarm_node_config_t.h"
#include "fcswarm_ready_t.h"
#include "fcswarm_resend_t.h"
#include "fcswarm_sensors_t.h"
#include "fcswarm_shutdown_t.h"
#include "fcswarm_target_t.h"
#include "fcswarm_telemetry_t.h"

enum { EXIT_OK = 0, EXIT_ERR = 1, EXIT_USAGE = 2, EXIT_TIMEOUT = 4, EXIT_SIGNAL = 130 };

#define URL_LEN 256
#define CH_LEN 64
#define HELLO_PERIOD_S 0.1
/* neighbour messages kept to be sent again: a receiver asks for step k - 1 while this
 * node may already be at step k + 1 (it waits for nobody's step k + 1 sensors) */
#define SENT_KEPT 4

static volatile sig_atomic_t g_signal = 0;

static void on_signal(int sig)
{
    g_signal = sig;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

typedef struct {
    int id;
    fc_bus bus;
    double config_timeout;

    /* received on this thread (fc_udpm.h): no LCM receive thread, one recvmmsg per burst */
    fc_udpm inbound;  /* config, sensors, target, shutdown, resend (joined) */
    fc_udpm nbr[1]; /* one socket on the neighbour port joined to every neighbour's group
                     * (fc_udpm_join); none in single-group mode */
    int n_nbr_rx;
    lcm_t *control;  /* hello, ready, resent telemetry (publish only) */
    lcm_t *outbound; /* own neighbour group (publish only): resent neighbour messages */
    /* a step's two datagrams, neighbour(k) then telemetry(k), in one sendmmsg (fc_udpm.h) */
    fc_udpm_tx tx;
    fc_udpm_dest to_control, to_outbound;

    char ch_config[CH_LEN], ch_sensors[CH_LEN], ch_target[CH_LEN], ch_nbr_out[CH_LEN], ch_resend[CH_LEN];
    lcm_t *ask[FC_MAX_NEIGHBOURS]; /* neighbours' inbound groups, to ask for a lost message */

    /* the last step's outputs, published again when the datagrams were lost: the plant
     * sends sensors(k) again (telemetry, command), a neighbour asks (neighbour) */
    int have_last;
    fcswarm_neighbour_t sent_nb[SENT_KEPT]; /* neighbour(s) in slot s % SENT_KEPT */
    fcswarm_telemetry_t last_tel; /* carries the step's command */
    int resend_outputs; /* sensors of the last step came again */

    /* received */
    int have_config;
    fcswarm_node_config_t *config; /* a copy */
    int config_repeats;            /* configs received after the first */
    fcswarm_sensors_t sensors;
    int have_sensors;
    fcswarm_target_t target;
    int have_target;
    int shutdown;
    char shutdown_status[256];

    /* after the configuration */
    fc_node node;
    int64_t start_step;            /* the step this process starts at (a restart: > 0) */
    int realtime;                  /* no lockstep (node_config_t.realtime) */
    long skipped;                  /* realtime: steps whose sensors came too late or never */
    long computed;                 /* steps computed and published */
    double last_step_end;          /* monotonic time the last step was published */
    fc_bus_policy policy;
    int silent[FC_MAX_NEIGHBOURS]; /* hold mode: a neighbour that timed out */
    sigset_t wait_mask;            /* signal mask while waiting: SIGINT, SIGTERM open */

    const char *key_file; /* --key-file, or NULL: authentication off */
    uint8_t master[FC_AUTH_KEY_BYTES]; /* read from key_file; wiped once the keys are derived */

    uint32_t step;   /* the step being computed (serial): messages of other steps are judged by it */
    fc_rx_counts rx; /* every datagram handed to a handler (fc_rx.h) */
} node_ctx;

/* ---------------------------------------------------------------- handlers */

/* Every handler gets a message that passed fc_rx_decode; what cannot be right for this
 * node (another UAV's id on its own channel, a step it cannot be at) is rejected and
 * counted, never stored. */
static void on_config(node_ctx *c, const fcswarm_node_config_t *msg)
{
    if (msg->id != c->id) {
        fc_rx_reject(&c->rx, FC_RX_ID);
        return;
    }
    if (c->have_config) {
        ++c->config_repeats;
        return;
    }
    c->config = fcswarm_node_config_t_copy(msg);
    c->have_config = c->config != NULL;
}

/* The plant publishes sensors(k) and target(k) only after every command(k - 1): while
 * this node computes step k nothing but k (and, for a node that fell behind and reads
 * its queue, k + 1) can be the plant's. A message of another step would take the place
 * of the real one (the newest step is kept). */
#define FC_REJOIN_MAX_STEPS 1048576u /* 2^20 steps, 2.9 h at 100 Hz */
static int plausible_plant_step(const node_ctx *c, int32_t step)
{
    /* k or k + 1 as serial numbers (steps wrap: fc_step_after); where the plant may go on
     * without this node (on_timeout = "hold", real time) also a later step, bounded: the
     * node rejoins there (wait_sensors) */
    const uint32_t ahead = (uint32_t)step - c->step;
    if (ahead <= 1u) {
        return 1;
    }
    return (c->policy.on_timeout == FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_HOLD || c->realtime) &&
           ahead < FC_REJOIN_MAX_STEPS;
}

static void on_sensors(node_ctx *c, const fcswarm_sensors_t *msg)
{
    if (msg->id != c->id) {
        fc_rx_reject(&c->rx, FC_RX_ID);
        return;
    }
    if (c->have_last && msg->step == c->last_tel.step) {
        /* sensors of the step we computed last, again: the plant lacks our command or
         * telemetry of it (the kernel lost them; PROTOCOL.md "Lost datagrams"). Not used as
         * sensors (counted as a step rejection); until the bus is authenticated a stranger
         * can trigger this re-send, which the plant ignores as a command of an old step. */
        c->resend_outputs = 1;
        fc_rx_reject(&c->rx, FC_RX_STEP);
        return;
    }
    if (!plausible_plant_step(c, msg->step)) {
        fc_rx_reject(&c->rx, FC_RX_STEP);
        return;
    }
    if (!c->have_sensors || fc_step_after((uint32_t)msg->step, (uint32_t)c->sensors.step)) {
        c->sensors = *msg;
        c->have_sensors = 1;
    }
}

static void on_target(node_ctx *c, const fcswarm_target_t *msg)
{
    if (!plausible_plant_step(c, msg->step)) {
        fc_rx_reject(&c->rx, FC_RX_STEP);
        return;
    }
    if (!c->have_target || fc_step_after((uint32_t)msg->step, (uint32_t)c->target.step)) {
        c->target = *msg;
        c->have_target = 1;
    }
}

/* channel: FCS_NBR_<sender>. A neighbour computes step j only after sensors(j), which
 * needs this node's command(j - 1): while this node is at step k no neighbour can be
 * past k (k + 1 for a node that fell behind). A message of a later step would hold its
 * history slot against the real one (fc_node_put_neighbour keeps the newer), one of
 * another sender than its group's is not that neighbour's. */
static void on_neighbour(node_ctx *c, const char *channel, const fcswarm_neighbour_t *msg)
{
    int slot;
    if (!c->have_config) {
        return;
    }
    if (atoi(channel + strlen(FC_CH_NBR)) != msg->id || fc_node_slot(&c->node, msg->id) < 0) {
        fc_rx_reject(&c->rx, FC_RX_ID);
        fc_node_count_rx(&c->node, FC_RX_ID); /* telemetry auth_wrong_sender */
        return;
    }
    /* authentication first (a replay of an old step is counted as one), at this node's
     * step's simulated time */
    if (fc_node_verify_neighbour(&c->node, msg, fc_node_time_us(&c->node, c->step)) != FC_AUTH_OK) {
        return;
    }
    /* steps k + 1 - FC_NODE_HISTORY .. k + 1 only (serial numbers): a later one is not
     * the neighbour's yet, an older one has left the history ring unused */
    if (c->step + 1u - (uint32_t)msg->step >= (uint32_t)FC_NODE_HISTORY) {
        fc_rx_reject(&c->rx, FC_RX_STEP);
        return;
    }
    slot = fc_node_put_neighbour(&c->node, msg);
    if (slot >= 0 && c->silent[slot]) {
        fprintf(stderr, "uav %d: neighbour %d is back (message of step %d)\n", c->id, (int)msg->id,
                (int)msg->step);
        c->silent[slot] = 0;
    }
}

/* A neighbour asks for our message of a step again (the kernel lost it, PROTOCOL.md). */
static void on_resend(node_ctx *c, const fcswarm_resend_t *msg)
{
    const fcswarm_neighbour_t *m = &c->sent_nb[(uint32_t)msg->step % SENT_KEPT];
    if (c->have_last && m->step == msg->step && c->outbound != NULL) {
        (void)FC_RUNKEY_PUBLISH(fcswarm_neighbour_t, c->outbound, c->ch_nbr_out, m);
    }
}

static void on_shutdown(node_ctx *c, const fcswarm_shutdown_t *msg)
{
    c->shutdown = 1;
    (void)snprintf(c->shutdown_status, sizeof c->shutdown_status, "%s",
                   msg->status != NULL ? msg->status : "");
}

/* LCM hands the raw datagram here; only a message fc_rx_decode accepts reaches the
 * handlers above (and the generated decoders). */
#define RX_HANDLER(name, TYPE, msg_t, handle, release)                                     \
    static void name(const lcm_recv_buf_t *rbuf, const char *channel, void *user)           \
    {                                                                                        \
        node_ctx *c = (node_ctx *)user;                                                      \
        msg_t m;                                                                             \
        (void)channel;                                                                       \
        if (fc_rx_decode(TYPE, rbuf->data, rbuf->data_size, &m, &c->rx) == FC_RX_OK) {       \
            handle;                                                                          \
            if (release) {                                                                   \
                fc_rx_release(TYPE, &m);                                                     \
            }                                                                                \
        }                                                                                    \
    }
RX_HANDLER(rx_config, FC_MSG_CONFIG, fcswarm_node_config_t, on_config(c, &m), 1)
RX_HANDLER(rx_sensors, FC_MSG_SENSORS, fcswarm_sensors_t, on_sensors(c, &m), 0)
RX_HANDLER(rx_target, FC_MSG_TARGET, fcswarm_target_t, on_target(c, &m), 0)
/* neighbour datagrams: the decode's refusals are also counted for telemetry (auth_*) */
static void rx_neighbour(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_ctx *c = (node_ctx *)user;
    fcswarm_neighbour_t m;
    const fc_rx_reason r = fc_rx_decode(FC_MSG_NEIGHBOUR, rbuf->data, rbuf->data_size, &m, &c->rx);
    if (r == FC_RX_OK) {
        on_neighbour(c, channel, &m);
    } else if (c->have_config) {
        fc_node_count_rx(&c->node, r);
    }
}
RX_HANDLER(rx_shutdown, FC_MSG_SHUTDOWN, fcswarm_shutdown_t, on_shutdown(c, &m), 1)
RX_HANDLER(rx_resend, FC_MSG_RESEND, fcswarm_resend_t, on_resend(c, &m), 0)

/* Subscribes a raw receiver; 0 or -1. */
static int subscribe(fc_udpm *u, const char *channel, lcm_msg_handler_t h, node_ctx *c)
{
    return fc_udpm_subscribe(u, channel, h, c);
}

/* The receive buffers of the node's one thread (fc_udpm.h). */
static fc_udpm_buffers g_rx_buffers;

/* ---------------------------------------------------------------- waiting */

/* Waits until `deadline` (monotonic seconds) for messages on every joined instance and
 * dispatches whatever arrives; returns 1 if something was handled, 0 at the deadline,
 * -1 on a signal or an error. No busy loop: pselect() on the LCM file descriptors. */
static int pump_some(node_ctx *c, double deadline, int inbound_only);
static int pump(node_ctx *c, double deadline)
{
    return pump_some(c, deadline, 0);
}

/* The neighbours' groups read without waiting: what came while the node waited for its
 * sensors on its inbound group only. 0, or -1 on a socket error. */
static int take_neighbours(node_ctx *c)
{
    int i;
    for (i = 0; i < c->n_nbr_rx; ++i) {
        if (fc_udpm_drain(&c->nbr[i], &g_rx_buffers) < 0) {
            fprintf(stderr, "uav %d: receiving on port %d: %s\n", c->id, c->nbr[i].port, strerror(errno));
            return -1;
        }
    }
    return 0;
}

/* inbound_only: wait on the inbound group alone (sensors, target, config, resend,
 * shutdown); the neighbours' datagrams stay queued in their sockets, where they wake
 * nobody, until take_neighbours. A node waiting for its sensors is so woken once per step,
 * not once per neighbour message of the step before (each arrives while it waits). */
static int pump_some(node_ctx *c, double deadline, int inbound_only)
{
    fc_udpm *all[FC_MAX_NEIGHBOURS + 1];
    int fds[FC_MAX_NEIGHBOURS + 1];
    int n = 0, i, maxfd = -1, rc;
    fd_set set;
    struct timespec ts;
    double left = deadline - now_s();

    if (left < 0.0) {
        left = 0.0;
    }
    all[n++] = &c->inbound;
    for (i = 0; i < c->n_nbr_rx && !inbound_only; ++i) {
        all[n++] = &c->nbr[i];
    }
    FD_ZERO(&set);
    for (i = 0; i < n; ++i) {
        fds[i] = all[i]->fd;
        FD_SET(fds[i], &set);
        if (fds[i] > maxfd) {
            maxfd = fds[i];
        }
    }
    ts.tv_sec = (time_t)left;
    ts.tv_nsec = (long)((left - (double)ts.tv_sec) * 1e9);
    /* pselect: SIGINT/SIGTERM are blocked except here (LCM's threads never see them) */
    rc = pselect(maxfd + 1, &set, NULL, NULL, &ts, &c->wait_mask);
    if (g_signal) {
        return -1;
    }
    if (rc < 0) {
        if (errno == EINTR) {
            return 0;
        }
        perror("pselect");
        return -1;
    }
    if (rc == 0) {
        return 0;
    }
    for (i = 0; i < n; ++i) {
        if (FD_ISSET(fds[i], &set) && fc_udpm_drain(all[i], &g_rx_buffers) < 0) {
            fprintf(stderr, "uav %d: receiving on port %d: %s\n", c->id, all[i]->port, strerror(errno));
            return -1;
        }
    }
    return 1;
}

/* ---------------------------------------------------------------- setup */

/* Joins the group of a class (fc_udpm.h); 0, or -1 with the reason on stderr. */
static int join_bus(node_ctx *c, fc_udpm *u, fc_bus_class cls, int id)
{
    char err[256], group[16];
    const int port = fc_bus_port(&c->bus, cls, id);
    if (port < 0 || fc_bus_group(&c->bus, cls, id, group, sizeof group) != 0) {
        fprintf(stderr, "uav %d: UAV id %d cannot be on the bus: ids must be 1 .. %d\n", c->id, id,
                FC_BUS_MAX_ID);
        return -1;
    }
    if (fc_udpm_open(u, group, port, fc_bus_recv_buf(&c->bus), err, sizeof err) != 0) {
        fprintf(stderr, "uav %d: cannot join the bus: %s\n", c->id, err);
        return -1;
    }
    u->counts = &c->rx; /* datagrams without the run key's tag (fc_runkey.h) */
    return 0;
}

static lcm_t *open_bus(node_ctx *c, fc_bus_class cls, int id)
{
    char url[URL_LEN], err[256];
    lcm_t *l;
    if (fc_bus_url(&c->bus, cls, id, url, sizeof url, err, sizeof err) != 0) {
        fprintf(stderr, "uav %d: %s\n", c->id, err);
        return NULL;
    }
    l = lcm_create(url);
    if (l == NULL) {
        fprintf(stderr, "uav %d: cannot open the bus %s\n", c->id, url);
    }
    return l;
}

/* The step's send socket and its two groups: the control group and the UAV's own
 * neighbour group (in single-group mode both the base URL's). 0, or -1 said on stderr. */
static int open_tx(node_ctx *c)
{
    char err[256];
    if (fc_udpm_dest_of(&c->to_control, &c->bus, FC_BUS_CONTROL, 0) != 0 ||
        fc_udpm_dest_of(&c->to_outbound, &c->bus, FC_BUS_NEIGHBOUR, c->id) != 0) {
        fprintf(stderr, "uav %d: UAV id %d cannot be on the bus\n", c->id, c->id);
        return -1;
    }
    if (fc_udpm_tx_open(&c->tx, fc_udpm_ttl(c->bus.options), err, sizeof err) != 0) {
        fprintf(stderr, "uav %d: cannot open the bus: %s\n", c->id, err);
        return -1;
    }
    return 0;
}

static void publish_ready(node_ctx *c, fc_status st)
{
    fcswarm_ready_t r;
    memset(&r, 0, sizeof r);
    r.id = c->id;
    r.status = (int32_t)st;
    (void)FC_RUNKEY_PUBLISH(fcswarm_ready_t, c->control, FC_CH_READY, &r);
}

/* After the configuration: controller, neighbour groups, ready. */
static int configure(node_ctx *c)
{
    fc_controller_params p;
    fc_vec3 p0, q0;
    fc_status st;
    char err[256], ch[CH_LEN];
    int j;

    if (fc_params_from_msg(c->config, &p, &p0, &q0, &c->policy, err, sizeof err) != 0) {
        fprintf(stderr, "uav %d: %s\n", c->id, err);
        publish_ready(c, FC_ERR_NULL);
        return EXIT_USAGE;
    }
    if (!(c->policy.timeout_s > 0.0) || !isfinite(c->policy.timeout_s)) {
        fprintf(stderr, "uav %d: configuration has bus timeout %g s, must be > 0\n", c->id,
                c->policy.timeout_s);
        publish_ready(c, FC_ERR_NULL);
        return EXIT_USAGE;
    }
    st = fc_node_init(&c->node, &p, p0, q0);
    if (st != FC_OK) {
        fprintf(stderr, "uav %d: configuration refused: %s (%s)\n", c->id, fc_status_name(st),
                fc_status_field(st));
        publish_ready(c, st);
        return EXIT_USAGE;
    }
    if (c->key_file != NULL) {
        const int krc = fc_node_set_key(&c->node, c->master);
        fc_keyfile_wipe(c->master, sizeof c->master);
        if (krc != 0) {
            fprintf(stderr, "uav %d: cannot set up authentication with %s\n", c->id, c->key_file);
            publish_ready(c, FC_ERR_NULL);
            return EXIT_USAGE;
        }
    }
    {
        static fc_netmodel net; /* large: not on the stack */
        if (fc_netmodel_from_msg(c->config, &net, err, sizeof err) != 0 || c->config->start_step < 0) {
            fprintf(stderr, "uav %d: %s\n", c->id,
                    c->config->start_step < 0 ? "configuration has a negative start_step" : err);
            publish_ready(c, FC_ERR_NULL);
            return EXIT_USAGE;
        }
        fc_node_set_network(&c->node, &net);
        c->start_step = c->config->start_step;
        c->realtime = c->config->realtime != 0;
    }
    /* join each neighbour's group before saying ready: nothing it sends is missed */
    c->n_nbr_rx = 0;
    if (!c->bus.single && p.n_neighbours > 0) {
        /* one socket on the neighbour port for every neighbour's group: one recvmmsg a step */
        if (fc_udpm_open(&c->nbr[0], NULL, fc_bus_port(&c->bus, FC_BUS_NEIGHBOUR, c->id), fc_bus_recv_buf(&c->bus),
                         err, sizeof err) != 0) {
            fprintf(stderr, "uav %d: cannot join the bus: %s\n", c->id, err);
            return EXIT_ERR;
        }
        c->nbr[0].counts = &c->rx;
        c->n_nbr_rx = 1;
    }
    for (j = 0; j < p.n_neighbours; ++j) {
        int nid = (int)p.neighbour_ids[j];
        fc_udpm *u = &c->inbound;
        if (!c->bus.single) {
            char group[16];
            u = &c->nbr[0];
            if (fc_bus_group(&c->bus, FC_BUS_NEIGHBOUR, nid, group, sizeof group) != 0 ||
                fc_udpm_join(u, group, err, sizeof err) != 0) {
                fprintf(stderr, "uav %d: cannot join neighbour %d's group: %s\n", c->id, nid, err);
                return EXIT_ERR;
            }
        }
        fc_bus_channel(ch, sizeof ch, FC_CH_NBR, nid);
        if (subscribe(u, ch, rx_neighbour, c) != 0) {
            fprintf(stderr, "uav %d: cannot subscribe to %s\n", c->id, ch);
            return EXIT_ERR;
        }
    }
    if (c->bus.single) {
        c->outbound = c->control;
    } else {
        c->outbound = open_bus(c, FC_BUS_NEIGHBOUR, c->id);
        if (c->outbound == NULL) {
            return EXIT_ERR;
        }
    }
    if (open_tx(c) != 0) {
        return EXIT_ERR;
    }
    publish_ready(c, FC_OK);
    return EXIT_OK;
}

/* ---------------------------------------------------------------- the run */

static int wait_config(node_ctx *c)
{
    const double start = now_s(), deadline = start + c->config_timeout;
    double next_hello = start;
    fcswarm_hello_t h;
    memset(&h, 0, sizeof h);
    h.id = c->id;
    while (!c->have_config && !c->shutdown) {
        double t = now_s(), until;
        if (t >= deadline) {
            fprintf(stderr, "uav %d: timeout after %.1f s waiting for its configuration from the plant\n",
                    c->id, c->config_timeout);
            return EXIT_TIMEOUT;
        }
        if (t >= next_hello) {
            (void)FC_RUNKEY_PUBLISH(fcswarm_hello_t, c->control, FC_CH_HELLO, &h);
            next_hello = t + HELLO_PERIOD_S;
        }
        until = next_hello < deadline ? next_hello : deadline;
        if (pump(c, until) < 0) {
            return g_signal ? EXIT_SIGNAL : EXIT_ERR;
        }
    }
    return EXIT_OK;
}

/* Handles whatever arrives within `seconds` (0: only what is there already, bounded).
 * Used when this process may not have run for a while (SIGSTOP, descheduled): what
 * the kernel kept meanwhile is taken first, and what was in flight gets a moment. */
static int drain(node_ctx *c, double seconds)
{
    const double until = now_s() + seconds;
    int rc = 1, i;
    for (i = 0; i < 100000 && rc >= 0 && (rc > 0 || now_s() < until); ++i) {
        rc = pump(c, seconds > 0.0 ? until : 0.0);
    }
    return rc < 0 ? -1 : 0;
}

/* A wait that ends more than LATE_S after its deadline did not run meanwhile (a
 * stopped process): it first takes DRAIN_S to handle what came, then decides. Normal
 * waits end at their deadline and never spend that time (it would hold the plant up). */
#define LATE_S 0.1
#define DRAIN_S 0.5
static int woke_late(double deadline)
{
    return now_s() - deadline > LATE_S;
}

/* Waits for sensors(*k) and, if the UAV hears the target, target(*k). A node that finds
 * the plant already further on (it was stopped, or too slow, and the plant held its
 * command, on_timeout = "hold") cannot catch up with its old state: it rejoins at the
 * plant's step, its controller started again from those sensors (fc_node_restart), *k
 * moved on. */
static int wait_sensors(node_ctx *c, uint32_t *k)
{
    const int hears = c->node.ctl.p.hears_target;
    const double limit = 2.0 * c->policy.timeout_s + 1.0;
    const double deadline = now_s() + limit;
    if (c->last_step_end > 0.0 && now_s() - c->last_step_end > 0.5 * c->policy.timeout_s) {
        /* a long gap (e.g. SIGSTOP): skip the sensors of steps the plant has left behind */
        if (drain(c, 0.0) < 0) {
            return g_signal ? EXIT_SIGNAL : EXIT_ERR;
        }
    }
    int drained = 0;
    for (;;) {
        int got_s, got_t, rc;
        const int ahead = c->have_sensors && fc_step_after((uint32_t)c->sensors.step, *k);
        if (ahead && c->realtime) {
            /* realtime: the plant does not wait; go on with the newest sensors */
            c->skipped += (long)((uint32_t)c->sensors.step - *k);
            *k = (uint32_t)c->sensors.step;
        } else if (ahead) {
            fc_status st;
            fprintf(stderr,
                    "uav %d: at step %u, the plant is already at step %u: rejoining there with the "
                    "controller started again from the current sensors\n",
                    c->id, (unsigned)*k, (unsigned)c->sensors.step);
            *k = (uint32_t)c->sensors.step;
            st = fc_node_restart(&c->node, &c->sensors);
            if (st != FC_OK) {
                fprintf(stderr, "uav %d: restart refused: %s (%s)\n", c->id, fc_status_name(st),
                        fc_status_field(st));
                return EXIT_ERR;
            }
        }
        c->step = *k;
        if (c->resend_outputs) {
            c->resend_outputs = 0;
            (void)FC_RUNKEY_PUBLISH(fcswarm_telemetry_t, c->control, FC_CH_TEL, &c->last_tel);
        }
        got_s = c->have_sensors && (uint32_t)c->sensors.step == *k;
        got_t = !hears || (c->have_target && (uint32_t)c->target.step == *k);
        if (c->shutdown) {
            return EXIT_OK;
        }
        if (got_s && got_t) {
            return EXIT_OK;
        }
        if (c->config_repeats > 0 && *k == c->start_step) {
            /* the plant did not hear our ready: say it again */
            c->config_repeats = 0;
            publish_ready(c, FC_OK);
        }
        if (!drained && woke_late(deadline)) {
            drained = 1;
            if (drain(c, DRAIN_S) < 0) {
                return g_signal ? EXIT_SIGNAL : EXIT_ERR;
            }
            continue;
        }
        if (now_s() >= deadline) {
            fprintf(stderr, "uav %d: timeout after %.1f s waiting for %s of step %u\n", c->id, limit,
                    !got_s ? (got_t || !hears ? "sensors" : "sensors and target") : "target", (unsigned)*k);
            return EXIT_TIMEOUT;
        }
        rc = pump_some(c, deadline, 1);
        if (rc < 0) {
            return g_signal ? EXIT_SIGNAL : EXIT_ERR;
        }
    }
}

/* A neighbour whose message of step s the transport must bring: not one that is crashed
 * then ([[network.crash]]: it sends nothing), nor one of a step before this process
 * started (sent before it joined). */
static int expected(const node_ctx *c, int j, uint32_t s)
{
    return !c->silent[j] && !(c->node.start_step > 0 && fc_step_after((uint32_t)c->node.start_step, s)) &&
           !fc_net_down(&c->node.net, (int32_t)c->node.ctl.p.neighbour_ids[j], (int64_t)s) &&
           !fc_node_has_neighbour(&c->node, j, s);
}

/* Waits for neighbour(k-1) of every neighbour that is not silent. */
/* Asks neighbour slot j to publish its message of step s again (the kernel lost it). */
static void ask_again(node_ctx *c, int j, uint32_t s)
{
    fcswarm_resend_t r;
    char ch[CH_LEN];
    const int nid = (int)c->node.ctl.p.neighbour_ids[j];
    if (c->ask[j] == NULL) {
        c->ask[j] = c->bus.single ? c->control : open_bus(c, FC_BUS_INBOUND, nid);
        if (c->ask[j] == NULL) {
            return; /* said by open_bus; the wait's timeout names the neighbour */
        }
    }
    memset(&r, 0, sizeof r);
    r.requester = c->id;
    r.step = (int32_t)s;
    r.utime = c->sensors.utime;
    fc_bus_channel(ch, sizeof ch, FC_CH_RESEND, nid);
    (void)FC_RUNKEY_PUBLISH(fcswarm_resend_t, c->ask[j], ch, &r);
}

static int wait_neighbours(node_ctx *c, uint32_t k)
{
    const int hold = c->policy.on_timeout == FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_HOLD;
    const double limit = hold ? 0.5 * c->policy.timeout_s : c->policy.timeout_s;
    const double deadline = now_s() + limit;
    const int n = c->node.ctl.p.n_neighbours;
    double next_ask = now_s() + FC_RESEND_S;
    int j, drained = 0;
    if (take_neighbours(c) < 0) { /* neighbour(k - 1) came while the node waited for sensors(k) */
        return EXIT_ERR;
    }
    if (k == 0 || c->realtime) { /* realtime: whatever has arrived is used */
        return EXIT_OK;
    }
    for (;;) {
        int missing = 0, rc;
        for (j = 0; j < n; ++j) {
            if (expected(c, j, k - 1)) {
                ++missing;
            }
        }
        if (c->shutdown || missing == 0) {
            return EXIT_OK;
        }
        if (!drained && woke_late(deadline)) {
            drained = 1;
            if (drain(c, DRAIN_S) < 0) {
                return g_signal ? EXIT_SIGNAL : EXIT_ERR;
            }
            continue;
        }
        if (now_s() >= deadline) {
            char ids[128];
            size_t len = 0;
            ids[0] = '\0';
            for (j = 0; j < n; ++j) {
                if (expected(c, j, k - 1)) {
                    int w = snprintf(ids + len, sizeof ids - len, "%s%d", len ? ", " : "",
                                     (int)c->node.ctl.p.neighbour_ids[j]);
                    if (w > 0 && (size_t)w < sizeof ids - len) {
                        len += (size_t)w;
                    }
                    if (hold) {
                        c->silent[j] = 1;
                    }
                }
            }
            if (hold) {
                fprintf(stderr,
                        "uav %d: no message of step %u from neighbour %s after %.1f s; going on "
                        "without it (on_timeout = hold)\n",
                        c->id, (unsigned)(k - 1u), ids, limit);
                return EXIT_OK;
            }
            fprintf(stderr, "uav %d: timeout after %.1f s waiting for neighbour %s of step %u\n", c->id,
                    limit, ids, (unsigned)(k - 1u));
            return EXIT_TIMEOUT;
        }
        if (now_s() >= next_ask) { /* lost by the kernel? ask again, every FC_RESEND_S */
            for (j = 0; j < n; ++j) {
                if (expected(c, j, k - 1)) {
                    ask_again(c, j, k - 1);
                }
            }
            next_ask = now_s() + FC_RESEND_S;
        }
        rc = pump(c, deadline < next_ask ? deadline : next_ask);
        if (rc < 0) {
            return g_signal ? EXIT_SIGNAL : EXIT_ERR;
        }
    }
}

/* neighbour(k), then telemetry(k) (which carries command(k)), both in one sendmmsg; a
 * message too long for one LCM datagram would go through LCM (none is). 0, or -1. */
static int publish_step(node_ctx *c, const fcswarm_neighbour_t *nb, const fcswarm_telemetry_t *tel)
{
    int rc = 0;
    if (FC_UDPM_QUEUE(fcswarm_neighbour_t, &c->tx, &c->to_outbound, c->ch_nbr_out, nb) != 0) {
        rc |= FC_RUNKEY_PUBLISH(fcswarm_neighbour_t, c->outbound, c->ch_nbr_out, nb);
    }
    if (FC_UDPM_QUEUE(fcswarm_telemetry_t, &c->tx, &c->to_control, FC_CH_TEL, tel) != 0) {
        rc |= fc_udpm_tx_flush(&c->tx); /* keep the order: neighbour first */
        rc |= FC_RUNKEY_PUBLISH(fcswarm_telemetry_t, c->control, FC_CH_TEL, tel);
    }
    rc |= fc_udpm_tx_flush(&c->tx);
    if (rc != 0 && c->tx.failed > 0) {
        fprintf(stderr, "uav %d: sending: %s\n", c->id, strerror(c->tx.last_errno));
    }
    return rc != 0 ? -1 : 0;
}

static int run(node_ctx *c)
{
    int rc;
    uint32_t k; /* a serial number: wraps at 2^32 like the firmware's step */
    fc_bus_channel(c->ch_config, sizeof c->ch_config, FC_CH_CONFIG, c->id);
    fc_bus_channel(c->ch_sensors, sizeof c->ch_sensors, FC_CH_SENSORS, c->id);
    fc_bus_channel(c->ch_target, sizeof c->ch_target, FC_CH_TARGET, c->id);
    fc_bus_channel(c->ch_nbr_out, sizeof c->ch_nbr_out, FC_CH_NBR, c->id);
    fc_bus_channel(c->ch_resend, sizeof c->ch_resend, FC_CH_RESEND, c->id);

    if (join_bus(c, &c->inbound, FC_BUS_INBOUND, c->id) != 0) {
        return EXIT_ERR;
    }
    c->control = open_bus(c, FC_BUS_CONTROL, 0); /* single: the base URL itself */
    if (c->control == NULL) {
        return EXIT_ERR;
    }
    /* subscribe first, then say hello */
    if (subscribe(&c->inbound, c->ch_config, rx_config, c) != 0 ||
        subscribe(&c->inbound, c->ch_sensors, rx_sensors, c) != 0 ||
        subscribe(&c->inbound, c->ch_target, rx_target, c) != 0 ||
        subscribe(&c->inbound, FC_CH_SHUTDOWN, rx_shutdown, c) != 0 ||
        subscribe(&c->inbound, c->ch_resend, rx_resend, c) != 0) {
        fprintf(stderr, "uav %d: cannot subscribe on the inbound group\n", c->id);
        return EXIT_ERR;
    }

    rc = wait_config(c);
    if (rc != EXIT_OK || c->shutdown) {
        return rc;
    }
    rc = configure(c);
    if (rc != EXIT_OK) {
        return rc;
    }
    for (k = (uint32_t)c->start_step;; ++k) {
        fcswarm_neighbour_t nb;
        fcswarm_telemetry_t tel;
        fcswarm_command_t cmd;
        c->step = k;
        rc = wait_sensors(c, &k); /* k moves on when the node rejoins further on */
        if (rc != EXIT_OK || c->shutdown) {
            return rc;
        }
        if (k == c->start_step && k > 0 && c->node.start_step != k) {
            /* a restarted UAV (start_step > 0): the controller starts from sensors(k) */
            fc_status st = fc_node_restart(&c->node, &c->sensors);
            if (st != FC_OK) {
                fprintf(stderr, "uav %d: restart refused: %s (%s)\n", c->id, fc_status_name(st),
                        fc_status_field(st));
                return EXIT_ERR;
            }
        }
        rc = wait_neighbours(c, k);
        if (rc != EXIT_OK || c->shutdown) {
            return rc;
        }
        fc_node_compute(&c->node, &c->sensors, c->node.ctl.p.hears_target ? &c->target : NULL, &nb,
                        &tel, &cmd);
        /* neighbour first, so that it is out before the plant can start step k + 1; the
         * telemetry carries the command (cmd, the same fields, is the batch's record) */
        if (publish_step(c, &nb, &tel) != 0) {
            fprintf(stderr, "uav %d: publishing step %u failed\n", c->id, (unsigned)k);
            return EXIT_ERR;
        }
        c->sent_nb[(uint32_t)k % SENT_KEPT] = nb;
        c->last_tel = tel;
        c->have_last = 1;
        ++c->computed;
        c->last_step_end = now_s();
    }
}

static const char *usage =
    "usage: fcswarm-node --id N --bus URL [--timeout S] [--single-group] [--key-file PATH]\n"
    "                    [--run-key-fd N]\n"
    "  One UAV's firmware over LCM. URL: udpm://GROUP:PORT[?options], the base URL of the\n"
    "  run (sitl/common/PROTOCOL.md). --timeout: wait for the configuration (default 30 s).\n"
    "  --single-group: every class on the base URL (benchmark comparison layout).\n"
    "  --key-file: the swarm's key file: neighbour messages signed and verified.\n"
    "  --run-key-fd: read the run's 32-byte key from descriptor N (and close it): every\n"
    "  datagram but the neighbour messages tagged and checked (sitl/common/fc_runkey.h).\n";

static int parse_double(const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    *out = strtod(s, &end);
    return errno == 0 && end != s && *end == '\0' && isfinite(*out);
}

int main(int argc, char **argv)
{
    static node_ctx ctx;
    node_ctx *c = &ctx;
    const char *bus_url = NULL;
    char err[256];
    double v;
    int i, rc, single = 0;
    struct sigaction sa;
    sigset_t block, old;

    c->id = -1;
    c->config_timeout = 30.0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(usage, stdout);
            return EXIT_OK;
        } else if (strcmp(a, "--single-group") == 0) {
            single = 1;
        } else if (strcmp(a, "--key-file") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "fcswarm-node: %s needs a value\n%s", a, usage);
                return EXIT_USAGE;
            }
            c->key_file = argv[++i];
        } else if (strcmp(a, "--run-key-fd") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "fcswarm-node: %s needs a value\n%s", a, usage);
                return EXIT_USAGE;
            }
            if (fc_runkey_read_fd(fc_runkey_fd_arg(argv[++i]), err, sizeof err) != 0) {
                fprintf(stderr, "fcswarm-node: %s\n", err);
                return EXIT_USAGE;
            }
        } else if ((strcmp(a, "--id") == 0 || strcmp(a, "--bus") == 0 || strcmp(a, "--timeout") == 0)) {
            if (i + 1 >= argc) {
                fprintf(stderr, "fcswarm-node: %s needs a value\n%s", a, usage);
                return EXIT_USAGE;
            }
            ++i;
            if (strcmp(a, "--bus") == 0) {
                bus_url = argv[i];
            } else if (!parse_double(argv[i], &v)) {
                fprintf(stderr, "fcswarm-node: %s: '%s' is not a number\n", a, argv[i]);
                return EXIT_USAGE;
            } else if (strcmp(a, "--id") == 0) {
                if (v != floor(v) || v < 1 || v > FC_BUS_MAX_ID) {
                    fprintf(stderr, "fcswarm-node: --id %s: must be a whole number in 1..%d\n", argv[i],
                            FC_BUS_MAX_ID);
                    return EXIT_USAGE;
                }
                c->id = (int)v;
            } else {
                if (!(v > 0.0)) {
                    fprintf(stderr, "fcswarm-node: --timeout %s: must be > 0\n", argv[i]);
                    return EXIT_USAGE;
                }
                c->config_timeout = v;
            }
        } else {
            fprintf(stderr, "fcswarm-node: unexpected argument %s\n%s", a, usage);
            return EXIT_USAGE;
        }
    }
    if (c->id < 0 || bus_url == NULL) {
        fprintf(stderr, "fcswarm-node: %s\n%s", c->id < 0 ? "no --id given" : "no --bus given", usage);
        return EXIT_USAGE;
    }
    if (fc_bus_parse(bus_url, &c->bus, err, sizeof err) != 0) {
        fprintf(stderr, "fcswarm-node: %s\n", err);
        return EXIT_USAGE;
    }
    c->bus.single = single != 0;
    fc_runkey_note_unauthenticated("fcswarm-node");
    if (c->key_file != NULL) {
        if (fc_keyfile_load(c->key_file, c->master, err, sizeof err) != 0) {
            fprintf(stderr, "fcswarm-node: %s\n", err);
            return EXIT_USAGE;
        }
    } else {
        fprintf(stderr, "uav %d: no key file: neighbour messages are neither signed nor verified\n", c->id);
    }

    /* SIGINT/SIGTERM stay blocked and are let in
     * only by pselect() in pump(), which they then interrupt */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    (void)sigaction(SIGINT, &sa, NULL);
    (void)sigaction(SIGTERM, &sa, NULL);
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    (void)sigprocmask(SIG_BLOCK, &block, &old);
    sigdelset(&old, SIGINT);
    sigdelset(&old, SIGTERM);
    c->wait_mask = old;
    rc = run(c);
    /* what the neighbours' groups still hold (read only once a step's sensors are in): every
     * datagram received is judged and counted before the census below */
    (void)take_neighbours(c);
    if (c->realtime) {
        fprintf(stderr, "uav %d: realtime: computed %ld steps, skipped %ld\n", c->id, c->computed,
                c->skipped);
    }
    if (rc == EXIT_SIGNAL || g_signal) {
        fprintf(stderr, "uav %d: interrupted by signal %d\n", c->id, (int)g_signal);
        rc = EXIT_SIGNAL;
    }
    if (c->node.auth_on) { /* said only when something was refused */
        const uint32_t *r = c->node.auth.rejected;
        if (r[FC_AUTH_BAD_TAG] + r[FC_AUTH_REPLAY] + r[FC_AUTH_OLD_EPOCH] + r[FC_AUTH_STALE] +
                r[FC_AUTH_UNKNOWN_SENDER] + r[FC_AUTH_MALFORMED] > 0) {
            fprintf(stderr, "uav %d: authentication refused", c->id);
            for (i = 1; i < FC_AUTH_N_RESULTS; ++i) {
                fprintf(stderr, " %s %u", fc_auth_result_name((fc_auth_result)i), (unsigned)r[i]);
            }
            fprintf(stderr, " (accepted %u, resends %u)\n", (unsigned)r[FC_AUTH_OK], (unsigned)c->node.duplicates);
        }
    }
    if (fc_rx_total_rejected(&c->rx) > 0) { /* said only when something was refused */
        fc_rx_format(&c->rx, err, sizeof err);
        fprintf(stderr, "uav %d: %s\n", c->id, err);
    }
    return rc;
}
