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
    if (addr == NULL) { /* INADDR_ANY: groups joined by fc_udpm_join */
        mreq.imr_multiaddr.s_addr = htonl(INADDR_ANY);
        addr = "0.0.0.0";
    } else if (inet_pton(AF_INET, addr, &mreq.imr_multiaddr) != 1) {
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
    /* bound to the group's address (as LCM binds on Linux), not INADDR_ANY: the kernel
     * hands a multicast datagram to the sockets of its (address, port) hash slot and of
     * INADDR_ANY's, testing each; with every UAV's group of a class on one port, a socket
     * on INADDR_ANY would be tested for every datagram of every UAV of that class (O(N)
     * per datagram, O(N^2) per step) */
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    sa.sin_addr = mreq.imr_multiaddr;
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
    if (mreq.imr_multiaddr.s_addr != htonl(INADDR_ANY) &&
        setsockopt(u->fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) {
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

int fc_udpm_join(fc_udpm *u, const char *addr, char *err, size_t errlen)
{
    struct ip_mreq mreq;
    memset(&mreq, 0, sizeof mreq);
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (inet_pton(AF_INET, addr, &mreq.imr_multiaddr) != 1) {
        errno = EINVAL;
        return fail(err, errlen, addr, u->port, "not an IPv4 address");
    }
    if (setsockopt(u->fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) {
        return fail(err, errlen, addr, u->port, "IP_ADD_MEMBERSHIP");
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

/* ---------------------------------------------------------------- sending */

/* where a message goes whose channel cannot be sent (fc_udpm_tx_begin): never queued */
static unsigned char g_tx_scratch[FC_UDPM_SHORT_MAX];

int fc_udpm_ttl(const char *options)
{
    const char *v = options != NULL ? strstr(options, "ttl=") : NULL;
    long n = 0;
    /* "ttl=" as a key of its own: after '?' or '&' */
    while (v != NULL && v != options && v[-1] != '?' && v[-1] != '&') {
        v = strstr(v + 1, "ttl=");
    }
    if (v == NULL) {
        return 0; /* LCM's default: the host only */
    }
    for (v += 4; *v >= '0' && *v <= '9' && n <= 255; ++v) {
        n = n * 10 + (*v - '0');
    }
    return n <= 255 ? (int)n : 255;
}

static int tx_fail(char *err, size_t errlen, const char *what)
{
    if (err != NULL && errlen > 0) {
        (void)snprintf(err, errlen, "the send socket: %s: %s", what, strerror(errno));
    }
    return -1;
}

int fc_udpm_tx_open(fc_udpm_tx *t, int ttl, char *err, size_t errlen)
{
    const unsigned char ttl_opt = (unsigned char)(ttl < 0 ? 0 : ttl > 255 ? 255 : ttl);
    const unsigned int loop = 1;
    memset(t, 0, sizeof *t);
    t->open_slot = -1;
    t->fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (t->fd < 0) {
        return tx_fail(err, errlen, "socket");
    }
    /* as LCM's udpm provider sets its send socket */
    if (setsockopt(t->fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl_opt, sizeof ttl_opt) != 0 ||
        setsockopt(t->fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0) {
        const int e = errno;
        fc_udpm_tx_close(t);
        errno = e;
        return tx_fail(err, errlen, "IP_MULTICAST_TTL / IP_MULTICAST_LOOP");
    }
    return 0;
}

int fc_udpm_dest_init(fc_udpm_dest *d, const char *addr, int port)
{
    memset(d, 0, sizeof *d);
    d->sa.sin_family = AF_INET;
    d->sa.sin_port = htons((uint16_t)(port > 0 && port <= 65535 ? port : 0));
    return port > 0 && port <= 65535 && inet_pton(AF_INET, addr, &d->sa.sin_addr) == 1 ? 0 : -1;
}

int fc_udpm_dest_of(fc_udpm_dest *d, const fc_bus *bus, fc_bus_class cls, int id)
{
    char group[16];
    if (fc_bus_group(bus, cls, id, group, sizeof group) != 0) {
        memset(d, 0, sizeof *d);
        return -1;
    }
    return fc_udpm_dest_init(d, group, fc_bus_port(bus, cls, id));
}

int fc_udpm_tx_room(const char *channel)
{
    const size_t ch = strlen(channel);
    if (ch == 0u || ch >= FC_UDPM_CHANNEL) {
        return 0;
    }
    return (int)FC_UDPM_SHORT_MAX - (int)ch - 1 - (int)FC_RUNKEY_TAG;
}

unsigned char *fc_udpm_tx_begin(fc_udpm_tx *t, fc_udpm_dest *d, const char *channel)
{
    const size_t ch = strlen(channel);
    unsigned char *p;
    t->open_slot = -1;
    if (t->fd < 0 || d == NULL || ch == 0u || ch >= FC_UDPM_CHANNEL) {
        return g_tx_scratch;
    }
    if (t->n == FC_UDPM_TX_MAX) {
        (void)fc_udpm_tx_flush(t); /* refusals are counted there */
    }
    p = t->data[t->n];
    p[0] = 0x4c; /* "LC02", then the sequence number, big-endian (LCM's short header) */
    p[1] = 0x43;
    p[2] = 0x30;
    p[3] = 0x32;
    p[4] = (unsigned char)(d->seqno >> 24);
    p[5] = (unsigned char)(d->seqno >> 16);
    p[6] = (unsigned char)(d->seqno >> 8);
    p[7] = (unsigned char)d->seqno;
    memcpy(p + FC_UDPM_HEADER, channel, ch + 1u);
    t->open_slot = t->n;
    t->open_to = d;
    t->open_head = FC_UDPM_HEADER + ch + 1u;
    return p + t->open_head;
}

int fc_udpm_tx_commit(fc_udpm_tx *t, int n)
{
    const int slot = t->open_slot;
    unsigned char *p;
    const char *channel;
    t->open_slot = -1;
    if (slot < 0 || n < 0 || (size_t)n > (size_t)fc_udpm_tx_room((const char *)t->data[slot] + FC_UDPM_HEADER)) {
        return -1;
    }
    p = t->data[slot];
    channel = (const char *)p + FC_UDPM_HEADER;
    t->len[slot] = t->open_head + fc_runkey_seal(channel, p + t->open_head, (size_t)n); /* as fc_runkey_publish */
    t->to[slot] = t->open_to;
    ++t->open_to->seqno; /* LCM counts every message published */
    ++t->n;
    return 0;
}

int fc_udpm_tx_queue(fc_udpm_tx *t, fc_udpm_dest *d, const char *channel, const void *payload, size_t len)
{
    unsigned char *p = fc_udpm_tx_begin(t, d, channel);
    const int room = fc_udpm_tx_room(channel);
    if (room <= 0 || len > (size_t)room) {
        t->open_slot = -1;
        return -1;
    }
    if (len > 0u) {
        memcpy(p, payload, len);
    }
    return fc_udpm_tx_commit(t, (int)len);
}

int fc_udpm_tx_flush(fc_udpm_tx *t)
{
    struct mmsghdr msgs[FC_UDPM_TX_MAX];
    struct iovec iov[FC_UDPM_TX_MAX];
    int i, off = 0, rc = 0;
    if (t->n == 0) {
        return 0;
    }
    memset(msgs, 0, sizeof msgs);
    for (i = 0; i < t->n; ++i) {
        iov[i].iov_base = t->data[i];
        iov[i].iov_len = t->len[i];
        msgs[i].msg_hdr.msg_name = (void *)(uintptr_t)&t->to[i]->sa;
        msgs[i].msg_hdr.msg_namelen = sizeof t->to[i]->sa;
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
    }
    while (off < t->n) {
        const int sent = sendmmsg(t->fd, msgs + off, (unsigned int)(t->n - off), 0);
        if (sent < 0) {
            if (errno == EINTR) {
                continue;
            }
            /* this datagram refused (e.g. no route, ENOBUFS): counted, the rest go on, as
             * lcm_publish's caller would see one failed publish */
            t->last_errno = errno;
            ++t->failed;
            ++off;
            rc = -1;
            continue;
        }
        t->sent += (uint64_t)sent;
        off += sent;
    }
    t->n = 0;
    return rc;
}

void fc_udpm_tx_close(fc_udpm_tx *t)
{
    if (t->fd >= 0) {
        (void)close(t->fd);
    }
    t->fd = -1;
    t->n = 0;
}
