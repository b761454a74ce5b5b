/* fc_runkey: the run key and the tag trailer of the SITL's own datagrams (fc_runkey.h). */
#include "fc_runkey.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "fc_blake2s.h"

static int g_active = 0;
static fc_blake2s_state g_keyed; /* BLAKE2s-128 keyed with the run key, key block absorbed */
static int g_noted = 0;
/* the publishing buffer: payload + trailer (one publishing thread per process) */
static uint8_t g_buf[FC_RUNKEY_MAX_PAYLOAD + FC_RUNKEY_TAG];
static uint8_t g_copy[FC_RUNKEY_MAX_PAYLOAD + FC_RUNKEY_TAG];

static const char k_uncovered[] = "FCS_NBR_";

static void wipe(void *p, size_t n)
{
    volatile unsigned char *v = (volatile unsigned char *)p;
    while (n-- > 0u) {
        *v++ = 0u;
    }
}

void fc_runkey_set(const uint8_t key[FC_RUNKEY_BYTES])
{
    wipe(&g_keyed, sizeof g_keyed);
    g_active = 0;
    if (key != NULL && fc_blake2s_init(&g_keyed, FC_RUNKEY_TAG, key, FC_RUNKEY_BYTES) == 0) {
        fc_blake2s_absorb_full_block(&g_keyed);
        g_active = 1;
    }
}

int fc_runkey_active(void)
{
    return g_active;
}

int fc_runkey_fd_arg(const char *value)
{
    long v = 0;
    const char *p = value;
    if (p == NULL || *p == '\0') {
        return -2;
    }
    for (; *p != '\0'; ++p) {
        if (*p < '0' || *p > '9' || v > 100000) {
            return -2;
        }
        v = v * 10 + (*p - '0');
    }
    return v <= 100000 ? (int)v : -2;
}

int fc_runkey_read_fd(int fd, char *err, size_t errlen)
{
    uint8_t key[FC_RUNKEY_BYTES + 1];
    size_t got = 0u;
    int rc = 0;
    if (fd < 0) {
        (void)snprintf(err, errlen, "--run-key-fd: not a descriptor number");
        return -1;
    }
    while (got < sizeof key) { /* one byte more than a key: it must end there */
        const ssize_t n = read(fd, key + got, sizeof key - got);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) {
            (void)snprintf(err, errlen, "--run-key-fd %d: cannot read the run key: %s", fd, strerror(errno));
            rc = -1;
            break;
        }
        if (n == 0) {
            break;
        }
        got += (size_t)n;
    }
    (void)close(fd);
    if (rc == 0 && got != FC_RUNKEY_BYTES) {
        (void)snprintf(err, errlen, "--run-key-fd %d: the run key must be exactly %d bytes (got %s)", fd,
                       FC_RUNKEY_BYTES, got > FC_RUNKEY_BYTES ? "more" : "fewer");
        rc = -1;
    }
    if (rc == 0) {
        fc_runkey_set(key);
    }
    wipe(key, sizeof key);
    return rc;
}

void fc_runkey_note_unauthenticated(const char *who)
{
    if (!g_active && !g_noted) {
        g_noted = 1;
        fprintf(stderr, "%s: no run key (--run-key-fd): the SITL's own traffic is not authenticated\n", who);
    }
}

int fc_runkey_covers(const char *channel)
{
    return strncmp(channel, k_uncovered, sizeof k_uncovered - 1u) != 0;
}

void fc_runkey_tag(const char *channel, const void *payload, size_t len, uint8_t tag[FC_RUNKEY_TAG])
{
    fc_blake2s_state s = g_keyed;
    fc_blake2s_update(&s, (const uint8_t *)channel, strlen(channel) + 1u); /* with its NUL */
    fc_blake2s_update(&s, (const uint8_t *)payload, len);
    fc_blake2s_final(&s, tag);
}

fc_rx_reason fc_runkey_check(const char *channel, const void *payload, size_t len, size_t *inner_len)
{
    uint8_t want[FC_RUNKEY_TAG];
    const uint8_t *got;
    unsigned diff = 0u;
    size_t i;
    *inner_len = len;
    if (!g_active || !fc_runkey_covers(channel)) {
        return FC_RX_OK;
    }
    if (len < FC_RUNKEY_TAG) {
        return FC_RX_NOTAG;
    }
    fc_runkey_tag(channel, payload, len - FC_RUNKEY_TAG, want);
    got = (const uint8_t *)payload + (len - FC_RUNKEY_TAG);
    for (i = 0u; i < FC_RUNKEY_TAG; ++i) {
        diff |= (unsigned)(want[i] ^ got[i]);
    }
    if (diff != 0u) {
        return FC_RX_BADTAG;
    }
    *inner_len = len - FC_RUNKEY_TAG;
    return FC_RX_OK;
}

uint8_t *fc_runkey_buffer(void)
{
    return g_buf;
}

size_t fc_runkey_seal(const char *channel, uint8_t *buf, size_t len)
{
    if (g_active && fc_runkey_covers(channel)) {
        fc_runkey_tag(channel, buf, len, buf + len);
        len += FC_RUNKEY_TAG;
    }
    return len;
}

/* buf holds len payload bytes and room for the trailer after them */
static int publish_in_place(lcm_t *l, const char *channel, uint8_t *buf, size_t len)
{
    return lcm_publish(l, channel, buf, (unsigned int)fc_runkey_seal(channel, buf, len));
}

int fc_runkey_publish_encoded(lcm_t *l, const char *channel, const uint8_t *buf, int n)
{
    if (n < 0 || buf != g_buf || (size_t)n > FC_RUNKEY_MAX_PAYLOAD) {
        return -1;
    }
    return publish_in_place(l, channel, g_buf, (size_t)n);
}

int fc_runkey_publish(lcm_t *l, const char *channel, const void *payload, size_t len)
{
    if (len > FC_RUNKEY_MAX_PAYLOAD) {
        return -1;
    }
    memcpy(g_copy, payload, len);
    return publish_in_place(l, channel, g_copy, len);
}
