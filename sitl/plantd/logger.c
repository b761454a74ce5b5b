/*
 * fcswarm-logger [-l URL | --lcm-url=URL] [-f] [-q] [-c REGEX] [--receive-time] FILE
 *
 * An LCM event logger for the control group of a run, a drop-in for the options of
 * lcm-logger that a launcher uses. The difference: its subscription queue is
 * unbounded (lcm_subscription_set_queue_capacity 0). lcm-logger keeps LCM's default of
 * 30 queued messages, and a lockstep publishes 2 N + 1 messages per step on the control
 * group at hundreds of steps per second, so whenever lcm-logger's thread is
 * descheduled for a few milliseconds (a busy host, N + 2 processes) it silently drops
 * commands, telemetry and truth records. This one never drops a message it received.
 *
 * It records only what the run publishes on the control group (fc_rx.h): a datagram on
 * a channel of the run whose payload passes fc_rx_check for that channel's type, and
 * LCM's own self-test message; everything else is counted by reason and left out (the
 * line `rx accepted=N rejected=M ...` on stderr at exit), so a stranger on the group
 * cannot put a malformed record into the log.
 *
 * Without a recv_buf_size option in URL it asks for a 4 MiB kernel receive buffer.
 * Events are written as received, through stdio, flushed every 100 ms and at exit
 * (SIGINT, SIGTERM). Exit code 0, 1 on errors.
 *
 * Event timestamps are simulated time, as in a batch log: every fcswarm message starts
 * with its int64 utime (big-endian, after the 8-byte fingerprint), which is the event's
 * timestamp; so lcm-logplayer replays a multi-process log at the simulation's speed, and
 * the batch and multi-process logs of a run carry the same timestamps. A message too
 * short to hold one, or whose utime is negative, gets the previous event's timestamp.
 * --receive-time writes receive times instead (lcm-logger's behaviour).
 */
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "fc_rx.h"
#include "fc_runkey.h"

static volatile sig_atomic_t g_signal = 0;

static void on_signal(int sig)
{
    g_signal = sig;
}

typedef struct {
    lcm_eventlog_t *log;
    long long events;
    int failed;
    int receive_time;        /* --receive-time: lcm-logger's timestamps */
    int64_t last_timestamp;  /* of the previous event */
    fc_rx_counts rx;
} logger;

/* The simulated utime of an fcswarm message: the big-endian int64 after its fingerprint. */
static int64_t message_utime(const uint8_t *data, size_t size, int64_t fallback)
{
    uint64_t v = 0;
    size_t i;
    if (size < 16u) return fallback;
    for (i = 8u; i < 16u; ++i) v = (v << 8) | (uint64_t)data[i];
    if (v > (uint64_t)INT64_MAX) return fallback; /* negative: not a time */
    return (int64_t)v;
}

/* What lcm_create publishes on its own group to test the loopback. */
#define SELF_TEST_CHANNEL "LCM_SELF_TEST"
#define SELF_TEST_PAYLOAD "lcm self test"

/* What of rbuf is recorded: FC_RX_OK and *len, the payload without the run key's trailer
 * (fc_runkey.h: checked first, on every channel of the run; never logged). */
static fc_rx_reason judge(const lcm_recv_buf_t *rbuf, const char *channel, size_t *len)
{
    const int type = fc_rx_type_of_channel(channel);
    fc_rx_reason r;
    *len = rbuf->data_size;
    if (strcmp(channel, SELF_TEST_CHANNEL) == 0) { /* LCM's own, untagged: its fixed text only */
        return rbuf->data_size == strlen(SELF_TEST_PAYLOAD) &&
                       memcmp(rbuf->data, SELF_TEST_PAYLOAD, rbuf->data_size) == 0
                   ? FC_RX_OK
                   : FC_RX_FINGERPRINT;
    }
    if (type < 0) {
        return FC_RX_CHANNEL;
    }
    r = fc_runkey_check(channel, rbuf->data, rbuf->data_size, len);
    return r != FC_RX_OK ? r : fc_rx_check((fc_msg_type)type, rbuf->data, *len);
}

static void on_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    logger *lg = (logger *)user;
    lcm_eventlog_event_t ev;
    size_t len = 0u;
    const fc_rx_reason r = judge(rbuf, channel, &len);
    if (r != FC_RX_OK) {
        fc_rx_count(&lg->rx, r);
        return;
    }
    ++lg->rx.accepted;
    memset(&ev, 0, sizeof ev);
    ev.eventnum = lg->events;
    ev.timestamp = lg->receive_time ? rbuf->recv_utime
                                    : message_utime((const uint8_t *)rbuf->data, len, lg->last_timestamp);
    lg->last_timestamp = ev.timestamp;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = (int32_t)len;
    ev.channel = (char *)channel;
    ev.data = rbuf->data;
    if (lcm_eventlog_write_event(lg->log, &ev) != 0) {
        lg->failed = 1;
        return;
    }
    ++lg->events;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static const char *usage =
    "usage: fcswarm-logger [-l URL | --lcm-url=URL] [-f|--force] [-q|--quiet] [-c REGEX]\n"
    "                      [--receive-time] [--run-key-fd N] FILE\n"
    "  Records every message on URL to FILE (an LCM event log), with an unbounded\n"
    "  subscription queue; event timestamps are the messages' simulated utime (receive\n"
    "  times with --receive-time). Stops on SIGINT or SIGTERM. --run-key-fd N: read the run's\n"
    "  32-byte key from descriptor N: only datagrams with its tag are recorded, without it.\n";

int main(int argc, char **argv)
{
    const char *url = NULL, *path = NULL, *regex = ".*";
    int force = 0, quiet = 0, receive_time = 0, i;
    logger lg;
    lcm_t *lcm;
    lcm_subscription_t *sub;
    struct sigaction sa;
    sigset_t block, wait_mask;
    struct stat st;
    double next_flush;
    static char url_buf[512];

    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(usage, stdout);
            return 0;
        } else if (strcmp(a, "-f") == 0 || strcmp(a, "--force") == 0) {
            force = 1;
        } else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0) {
            quiet = 1;
        } else if (strcmp(a, "--receive-time") == 0) {
            receive_time = 1;
        } else if (strncmp(a, "--lcm-url=", 10) == 0) {
            url = a + 10;
        } else if ((strcmp(a, "-l") == 0 || strcmp(a, "--lcm-url") == 0 || strcmp(a, "-c") == 0 ||
                    strcmp(a, "--channel") == 0) &&
                   i + 1 < argc) {
            if (a[1] == 'l' || a[2] == 'l') {
                url = argv[++i];
            } else {
                regex = argv[++i];
            }
        } else if (strcmp(a, "--run-key-fd") == 0 && i + 1 < argc) {
            char err[256];
            if (fc_runkey_read_fd(fc_runkey_fd_arg(argv[++i]), err, sizeof err) != 0) {
                fprintf(stderr, "fcswarm-logger: %s\n", err);
                return 2;
            }
        } else if (strncmp(a, "--channel=", 10) == 0) {
            regex = a + 10;
        } else if (a[0] == '-') {
            fprintf(stderr, "fcswarm-logger: unknown option %s\n%s", a, usage);
            return 2;
        } else if (path == NULL) {
            path = a;
        } else {
            fprintf(stderr, "fcswarm-logger: unexpected argument %s\n%s", a, usage);
            return 2;
        }
    }
    if (path == NULL) {
        fprintf(stderr, "fcswarm-logger: no FILE given\n%s", usage);
        return 2;
    }
    if (!force && stat(path, &st) == 0) {
        fprintf(stderr, "fcswarm-logger: refusing to overwrite %s (use -f)\n", path);
        return 1;
    }

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    (void)sigaction(SIGINT, &sa, NULL);
    (void)sigaction(SIGTERM, &sa, NULL);
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    (void)sigprocmask(SIG_BLOCK, &block, &wait_mask);
    sigdelset(&wait_mask, SIGINT);
    sigdelset(&wait_mask, SIGTERM);

    fc_runkey_note_unauthenticated("fcswarm-logger");
    memset(&lg, 0, sizeof lg);
    lg.receive_time = receive_time;
    lg.log = lcm_eventlog_create(path, "w");
    if (lg.log == NULL) {
        fprintf(stderr, "fcswarm-logger: cannot create %s: %s\n", path, strerror(errno));
        return 1;
    }
    if (url != NULL && strstr(url, "recv_buf_size=") == NULL && strlen(url) < sizeof url_buf - 40u) {
        /* a large kernel receive buffer unless the URL says otherwise (capped at rmem_max) */
        (void)snprintf(url_buf, sizeof url_buf, "%s%srecv_buf_size=%d", url,
                       strchr(url, '?') == NULL ? "?" : (url[strlen(url) - 1] == '?' ? "" : "&"),
                       4194304);
        url = url_buf;
    }
    lcm = lcm_create(url);
    if (lcm == NULL) {
        fprintf(stderr, "fcswarm-logger: cannot open the bus %s\n", url != NULL ? url : "(default)");
        return 1;
    }
    sub = lcm_subscribe(lcm, regex, on_message, &lg);
    if (sub == NULL) {
        fprintf(stderr, "fcswarm-logger: cannot subscribe to %s\n", regex);
        return 1;
    }
    (void)lcm_subscription_set_queue_capacity(sub, 0);
    if (!quiet) {
        fprintf(stderr, "fcswarm-logger: recording %s to %s\n", url != NULL ? url : "(default)", path);
    }
    next_flush = now_s() + 0.1;
    while (!g_signal && !lg.failed) {
        const int fd = lcm_get_fileno(lcm);
        fd_set set;
        struct timespec ts = {0, 100000000L};
        int rc;
        FD_ZERO(&set);
        FD_SET(fd, &set);
        rc = pselect(fd + 1, &set, NULL, NULL, &ts, &wait_mask);
        if (rc > 0 && lcm_handle(lcm) != 0) {
            fprintf(stderr, "fcswarm-logger: lcm_handle failed\n");
            break;
        }
        if (rc < 0 && errno != EINTR) {
            perror("fcswarm-logger: pselect");
            break;
        }
        if (now_s() >= next_flush) {
            (void)fflush(lg.log->f);
            next_flush = now_s() + 0.1;
        }
    }
    /* what is already queued is written too */
    while (!lg.failed && lcm_handle_timeout(lcm, 0) > 0) {
    }
    lcm_destroy(lcm);
    (void)fflush(lg.log->f);
    lcm_eventlog_destroy(lg.log);
    if (lg.failed) {
        fprintf(stderr, "fcswarm-logger: cannot write %s\n", path);
        return 1;
    }
    if (!quiet) {
        fprintf(stderr, "fcswarm-logger: %lld events\n", lg.events);
    }
    if (fc_rx_total_rejected(&lg.rx) > 0) { /* said only when something was refused */
        char line[512];
        fc_rx_format(&lg.rx, line, sizeof line);
        fprintf(stderr, "fcswarm-logger: %s\n", line);
    }
    return 0;
}
