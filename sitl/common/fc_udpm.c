/* fc_udpm: an LCM udpm group received on the caller's thread (fc_udpm.h). */
#define _GNU_SOURCE /* recvmmsg */
#include "fc_udpm.h"

#include "fc_runkey.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

/* LCM's wire format (lcm/lcm_udpm.c): "LC02" then a 32-bit sequence number, both
 * big-endian, then the channel name and its NUL, then the payload. */
#define LCM_MAGIC_SHORT 0x4c433032u
#define LCM_HEADER 8u

static int fail(char *err, size_t errlen, const char *addr, int port, const char *what)
{
    if (err != NULL && errlen > 0) {
        (void)snprintf(err, errlen, "group %s:%d: %s: %s", addr, port, what, strerror(errno));
    }
    return -1;
}

int fc_udpm_open(fc_udpm *u, const char *addr, int port, int recv_buf, char *err, size_t errlen)
{
    struct sockaddr_in sa;
    struct ip_mreq mreq;
    const int one = 1, zero = 0;
    memset(u, 0, sizeof *u);
    u->fd = -1;
    u->port = port;
    memset(&mreq, 0, sizeof mreq);
    if (inet_pton(AF_INET, addr, &mreq.imr_multiaddr) != 1) {
        errno = EINVAL;
        return fail(err, errlen, addr, port, "not an IPv4 address");
    }
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    u->fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (u->fd < 0) {
        return fail(err, errlen, addr, port, "socket");
    }
    /* SO_REUSEADDR as LCM sets it: every socket bound to the port gets each datagram */
    if (setsockopt(u->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
        fc_udpm_close(u);
        return fail(err, errlen, addr, port, "SO_REUSEADDR");
    }
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_ANY);
    sa.sin_port = htons((uint16_t)port);
    if (bind(u->fd, (const struct sockaddr *)&sa, sizeof sa) != 0) {
        const int e = errno;
        fc_udpm_close(u);
        errno = e;
        return fail(err, errlen, addr, port, "bind");
    }
    /* the kernel caps the request at net.core.rmem_max; a smaller buffer is not an error
     * (LCM does not treat it as one either) */
    if (recv_buf > 0) {
        (void)setsockopt(u->fd, SOL_SOCKET, SO_RCVBUF, &recv_buf, sizeof recv_buf);
    }
    if (setsockopt(u->fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) {
        const int e = errno;
        fc_udpm_close(u);
        errno = e;
        return fail(err, errlen, addr, port, "IP_ADD_MEMBERSHIP");
    }
    /* only the groups this socket joined, not every group of the host on this port: the
     * bus layout puts all UAVs' inbound groups on one port (fc_bus.h) */
    if (setsockopt(u->fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero) != 0) {
        const int e = errno;
        fc_udpm_close(u);
        errno = e;
        return fail(err, errlen, addr, port, "IP_MULTICAST_ALL");
    }
    return 0;
}

int fc_udpm_subscribe(fc_udpm *u, const char *channel, lcm_msg_handler_t handler, void *user)
{
    fc_udpm_sub *s;
    if (u->n_subs >= FC_UDPM_MAX_SUBS || strlen(channel) >= FC_UDPM_CHANNEL) {
        return -1;
    }
    s = &u->subs[u->n_subs++];
    (void)snprintf(s->channel, sizeof s->channel, "%s", channel);
    s->handler = handler;
    s->user = user;
    return 0;
}

int fc_udpm_frame(const unsigned char *d, size_t len, const char **channel, const unsigned char **payload,
                  size_t *payload_len)
{
    const unsigned char *nul;
    size_t room;
    if (len < LCM_HEADER + 1u) {
        return 0;
    }
    if ((((uint32_t)d[0] << 24) | ((uint32_t)d[1] << 16) | ((uint32_t)d[2] << 8) | (uint32_t)d[3]) !=
        LCM_MAGIC_SHORT) {
        return 0;
    }
    room = len - LCM_HEADER < FC_UDPM_CHANNEL ? len - LCM_HEADER : FC_UDPM_CHANNEL;
    nul = (const unsigned char *)memchr(d + LCM_HEADER, 0, room);
    if (nul == NULL || nul == d + LCM_HEADER) {
        return 0; /* no NUL within 64 bytes, or an empty name */
    }
    *channel = (const char *)(d + LCM_HEADER);
    *payload = nul + 1;
    *payload_len = len - (size_t)(nul + 1 - d);
    return 1;
}

static void dispatch(fc_udpm *u, const unsigned char *d, size_t len)
{
    const char *channel;
    const unsigned char *payload;
    size_t n, inner = 0u;
    int i, checked = 0;
    if (!fc_udpm_frame(d, len, &channel, &payload, &n)) {
        ++u->dropped;
        return;
    }
    for (i = 0; i < u->n_subs; ++i) {
        if (strcmp(u->subs[i].channel, channel) == 0) {
            lcm_recv_buf_t rb;
            if (!checked) { /* the run key's trailer, before any layout check (fc_runkey.h) */
                const fc_rx_reason r = fc_runkey_check(channel, payload, n, &inner);
                if (r != FC_RX_OK) {
                    fc_rx_count(u->counts, r);
                    return;
                }
                checked = 1;
            }
            memset(&rb, 0, sizeof rb);
            rb.data = (void *)(uintptr_t)payload; /* LCM's type: handlers only read it */
            rb.data_size = (uint32_t)inner;
            u->subs[i].handler(&rb, channel, u->subs[i].user);
        }
    }
}

int fc_udpm_drain(fc_udpm *u, fc_udpm_buffers *b)
{
    struct mmsghdr msgs[FC_UDPM_BATCH];
    struct iovec iov[FC_UDPM_BATCH];
    int total = 0, i, n;
    if (u->fd < 0) {
        return 0;
    }
    for (;;) {
        memset(msgs, 0, sizeof msgs);
        for (i = 0; i < FC_UDPM_BATCH; ++i) {
            iov[i].iov_base = b->data[i];
            iov[i].iov_len = FC_UDPM_DATAGRAM;
            msgs[i].msg_hdr.msg_iov = &iov[i];
            msgs[i].msg_hdr.msg_iovlen = 1;
        }
        n = recvmmsg(u->fd, msgs, FC_UDPM_BATCH, MSG_DONTWAIT, NULL);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
                return total;
            }
            return -1;
        }
        for (i = 0; i < n; ++i) {
            /* a datagram longer than the buffer is truncated (MSG_TRUNC): not LCM's */
            if ((msgs[i].msg_hdr.msg_flags & MSG_TRUNC) != 0) {
                ++u->dropped;
                continue;
            }
            dispatch(u, b->data[i], (size_t)msgs[i].msg_len);
        }
        u->received += (uint64_t)n;
        total += n;
        if (n < FC_UDPM_BATCH) {
            return total; /* the socket is empty: no further call to learn it */
        }
    }
}

void fc_udpm_close(fc_udpm *u)
{
    if (u->fd >= 0) {
        (void)close(u->fd);
    }
    u->fd = -1;
}
