/*
 * fc_udpm: the receiving side of an LCM udpm group without LCM's receive thread
 * (sitl/common/PROTOCOL.md, "Receiving").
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
 */
#ifndef FC_UDPM_H
#define FC_UDPM_H

#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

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
 * socket with SO_REUSEADDR bound to INADDR_ANY:port, IP_ADD_MEMBERSHIP on any interface,
 * SO_RCVBUF = recv_buf bytes (0: the kernel's default), and unlike LCM IP_MULTICAST_ALL = 0:
 * only the datagrams of this group, not of every group some socket of the host joined on
 * the port (fc_bus.h puts every UAV's group of a class on one port). Returns 0, or -1 with a one-line
 * message in err naming the group and the call that failed. */
int fc_udpm_open(fc_udpm *u, const char *addr, int port, int recv_buf, char *err, size_t errlen);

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

#ifdef __cplusplus
}
#endif

#endif /* FC_UDPM_H */
