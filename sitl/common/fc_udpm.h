/*
 * fc_udpm: LCM udpm groups received without LCM's receive thread, and a step's datagrams
 * sent in one sendmmsg (sitl/common/PROTOCOL.md, "Receiving and sending").
 *
 * LCM's udpm provider reads every joined group on a thread of its own, queues each
 * datagram and wakes the main thread through a pipe: 6-7 system calls and two context
 * switches per received datagram, most of a lockstep step's cost at hundreds of steps per
 * second. Here the process's own thread waits on the socket (the caller's pselect) and
 * takes everything the kernel holds with one recvmmsg per FC_UDPM_BATCH datagrams,
 * dispatching each to the handler of its channel with LCM's own handler signature. What
 * goes on the wire does not change: senders still publish with lcm_publish, and LCM
 * tools (lcm-logger, lcm-spy) on the same group see the same traffic.
 *
 * Accepted: LCM's unfragmented datagrams ("LC02": magic, sequence number, channel name
 * with its NUL, payload). The groups this receiver joins (a UAV's inbound and neighbour
 * groups, the control group at the plant) carry only messages of a few hundred bytes to
 * a few kB; a fragmented message ("LC03"), a datagram of another protocol, a channel name
 * longer than 63 bytes or without its NUL is dropped here, as LCM drops a datagram it
 * cannot frame, and counted in `dropped`. A channel nobody subscribed is ignored, as LCM
 * does. With a run key (fc_runkey.h) a subscribed channel's datagram is handed on only if
 * its trailer is the run key's tag, and without the trailer; else it is counted in
 * `counts` (FC_RX_NOTAG, FC_RX_BADTAG) and dropped.
 *
 * Sending (fc_udpm_tx): the datagrams of a step built here, byte for byte what
 * lcm_publish sends for an unfragmented message (LCM sends up to 65499 bytes of channel,
 * NUL and payload so on Linux; this queue's slots take 1400, FC_UDPM_SHORT_MAX): "LC02",
 * the destination's 32-bit sequence number (LCM counts per lcm_t, i.e. per group; here per
 * fc_udpm_dest), the channel and its NUL, the
 * payload with the run key's trailer (fc_runkey.h, as fc_runkey_publish adds it). Queued
 * datagrams leave in one sendmmsg (fc_udpm_tx_flush), in the order queued, each to its
 * own group: the plant's sensors and targets of a step, a node's neighbour message and
 * telemetry. The socket is LCM's send socket (IP_MULTICAST_TTL from the URL's ttl
 * option, LCM's default 0; IP_MULTICAST_LOOP on), without LCM's IP_ADD_MEMBERSHIP: the
 * receivers join their groups, and one socket sends to every UAV's group (a socket may
 * join only net.ipv4.igmp_max_memberships = 20 groups). Longer messages (truth, run_info)
 * stay with lcm_publish.
 */
#ifndef FC_UDPM_H
#define FC_UDPM_H

#include <stddef.h>
#include <stdint.h>

#include <netinet/in.h>

#include <lcm/lcm.h>

#include "fc_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_UDPM_MAX_SUBS 16   /* subscriptions of one receiver (a node: 5 + 8 neighbours in single mode) */
#define FC_UDPM_CHANNEL 64    /* LCM's longest channel name (63) and its NUL */
#define FC_UDPM_BATCH 16      /* datagrams taken per recvmmsg */
#define FC_UDPM_DATAGRAM 65536 /* the largest UDP payload */

typedef struct {
    char channel[FC_UDPM_CHANNEL];
    lcm_msg_handler_t handler;
    void *user;
} fc_udpm_sub;

typedef struct {
    int fd;        /* -1 when closed */
    int port;
    int n_subs;
    fc_udpm_sub subs[FC_UDPM_MAX_SUBS];
    uint64_t received; /* datagrams taken from the socket */
    uint64_t dropped;  /* not an unfragmented LCM datagram (above) */
    /* where a subscribed channel's datagram without the run key's tag is counted
     * (FC_RX_NOTAG / FC_RX_BADTAG, fc_runkey.h; may be NULL): set after fc_udpm_open */
    struct fc_rx_counts_s *counts;
} fc_udpm;

/* Receive buffers of one thread: every receiver of a process may share one (a handler
 * runs before the next datagram is read). FC_UDPM_BATCH x 64 kB: allocate it statically
 * or on the heap, not on a stack. */
typedef struct {
    unsigned char data[FC_UDPM_BATCH][FC_UDPM_DATAGRAM];
} fc_udpm_buffers;

/* Joins group `addr` (dotted quad) on `port` the way LCM's udpm provider does: a UDP
 * socket with SO_REUSEADDR bound to addr:port, IP_ADD_MEMBERSHIP on any interface,
 * SO_RCVBUF = recv_buf bytes (0: the kernel's default), and unlike LCM IP_MULTICAST_ALL = 0:
 * only the datagrams of this group, not of every group some socket of the host joined on
 * the port (fc_bus.h puts every UAV's group of a class on one port). Returns 0, or -1 with a one-line
 * message in err naming the group and the call that failed. */
int fc_udpm_open(fc_udpm *u, const char *addr, int port, int recv_buf, char *err, size_t errlen);
/* addr NULL: bound to INADDR_ANY:port, no group joined yet; each fc_udpm_join adds one
 * (at most net.ipv4.igmp_max_memberships, 20 by default): one socket, one recvmmsg, for
 * the datagrams of several groups (IP_MULTICAST_ALL = 0: of those only). */
int fc_udpm_join(fc_udpm *u, const char *addr, char *err, size_t errlen);

/* Handler for `channel` (exact name). 0, or -1 when FC_UDPM_MAX_SUBS are taken or the
 * name does not fit. */
int fc_udpm_subscribe(fc_udpm *u, const char *channel, lcm_msg_handler_t handler, void *user);

/* Dispatches every datagram the socket holds now, without waiting. Returns how many were
 * taken, or -1 on a socket error (errno says which). */
int fc_udpm_drain(fc_udpm *u, fc_udpm_buffers *b);

/* Frames one datagram: the channel and the payload of an LC02 datagram, or 0 for what
 * fc_udpm drops. Exposed for the tests. */
int fc_udpm_frame(const unsigned char *d, size_t len, const char **channel, const unsigned char **payload,
                  size_t *payload_len);

void fc_udpm_close(fc_udpm *u);

/* ---------------------------------------------------------------- sending */

#define FC_UDPM_SHORT_MAX 1400 /* channel + NUL + payload (+ trailer) of one queued datagram */
#define FC_UDPM_HEADER 8       /* "LC02" and the sequence number */
#define FC_UDPM_TX_MAX 32      /* datagrams per sendmmsg (a flush sends more in several) */

/* A group datagrams are sent to, with LCM's per-group sequence number. */
typedef struct {
    struct sockaddr_in sa;
    uint32_t seqno;
} fc_udpm_dest;

typedef struct {
    int fd; /* -1 when closed */
    int n;  /* datagrams queued */
    const fc_udpm_dest *to[FC_UDPM_TX_MAX];
    size_t len[FC_UDPM_TX_MAX];
    unsigned char data[FC_UDPM_TX_MAX][FC_UDPM_HEADER + FC_UDPM_SHORT_MAX];
    int open_slot;    /* fc_udpm_tx_begin's slot until fc_udpm_tx_commit, else -1 */
    fc_udpm_dest *open_to;
    size_t open_head; /* bytes of header and channel in the open slot */
    uint64_t sent;    /* datagrams the kernel took */
    uint64_t failed;  /* datagrams sendmmsg refused (errno of the last in last_errno) */
    int last_errno;
} fc_udpm_tx;

/* The send socket; ttl: the URL's ttl option (fc_udpm_ttl). 0, or -1 with a message. */
int fc_udpm_tx_open(fc_udpm_tx *t, int ttl, char *err, size_t errlen);
/* The multicast TTL a udpm URL's options ask for ("?ttl=N&..."; LCM's default 0). */
int fc_udpm_ttl(const char *options);
/* A group's address; 0, or -1 when addr is not a dotted quad or port not in 1..65535. */
int fc_udpm_dest_init(fc_udpm_dest *d, const char *addr, int port);
/* The group of a traffic class of UAV id (fc_bus.h layout, single mode included). 0, or -1
 * for an id the layout has no group for. */
int fc_udpm_dest_of(fc_udpm_dest *d, const fc_bus *bus, fc_bus_class cls, int id);

/* Queues one message: payload, with the run key's trailer on a channel it covers. 0, or
 * -1 when it is no short LCM message (channel longer than 63, channel + NUL + payload +
 * trailer over FC_UDPM_SHORT_MAX): then nothing is queued and the caller publishes it
 * with LCM. A full queue is flushed first. */
int fc_udpm_tx_queue(fc_udpm_tx *t, fc_udpm_dest *d, const char *channel, const void *payload, size_t len);
/* A generated type encoded in place (no copy): FC_UDPM_QUEUE(fcswarm_sensors_t, tx, dest,
 * channel, &msg) -> 0, or -1 as fc_udpm_tx_queue (the encoder found no room). */
#define FC_UDPM_QUEUE(T, t, d, channel, msg)                                                           \
    fc_udpm_tx_commit((t), T##_encode(fc_udpm_tx_begin((t), (d), (channel)), 0, fc_udpm_tx_room(channel), (msg)))
/* The room a payload has after `channel` (trailer reserved); <= 0 when none. */
int fc_udpm_tx_room(const char *channel);
/* The payload's place in the next slot (header and channel written); a scratch area when
 * the channel cannot be sent (then commit fails). */
unsigned char *fc_udpm_tx_begin(fc_udpm_tx *t, fc_udpm_dest *d, const char *channel);
/* Queues the begun slot with n payload bytes (n < 0: the encoder failed: -1, nothing
 * queued). */
int fc_udpm_tx_commit(fc_udpm_tx *t, int n);

/* Sends what is queued, one sendmmsg per FC_UDPM_TX_MAX, in order. 0 when the kernel
 * took every datagram, else -1 (each refused one counted in `failed`, the rest sent). */
int fc_udpm_tx_flush(fc_udpm_tx *t);
void fc_udpm_tx_close(fc_udpm_tx *t);

#ifdef __cplusplus
}
#endif

#endif /* FC_UDPM_H */
