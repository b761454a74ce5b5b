/* auth (fc_auth.h): tags and replay windows of the neighbour link. */
#include "fc_auth.h"

#include "fc_blake2s.h"

static void fc_put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xffu);
    p[1] = (uint8_t)(v >> 8);
}

static void fc_put32(uint8_t *p, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i) p[i] = (uint8_t)((v >> (8 * i)) & 0xffu);
}

static void fc_put64(uint8_t *p, uint64_t v)
{
    int i;
    for (i = 0; i < 8; ++i) p[i] = (uint8_t)((v >> (8 * i)) & 0xffu);
}

static void fc_auth_zero(void *p, size_t n)
{
    volatile uint8_t *b = (volatile uint8_t *)p; /* not optimised away: it wipes keys */
    size_t i;
    for (i = 0; i < n; ++i) b[i] = 0u;
}

/* The keyed state of key: BLAKE2s-128 with its key block absorbed, so that a tag costs
 * the message's blocks only (2 of the 3 compressions of a neighbour message). */
static void fc_auth_keyed(const uint8_t key[FC_AUTH_KEY_BYTES], fc_blake2s_state *keyed)
{
    (void)fc_blake2s_init(keyed, FC_AUTH_TAG_BYTES, key, FC_AUTH_KEY_BYTES);
    fc_blake2s_absorb_full_block(keyed);
}

/* BLAKE2s-128 keyed with the key of keyed over the encoded header and the payload (the
 * header is never empty: the key block was due to be compressed) */
static void fc_auth_tag(const fc_blake2s_state *keyed, const fc_auth_header *h, const uint8_t *payload,
                        size_t len, uint8_t tag[FC_AUTH_TAG_BYTES])
{
    uint8_t head[FC_AUTH_HEADER_BYTES];
    fc_blake2s_state s = *keyed;
    fc_put16(head, h->sender);
    fc_put32(head + 2, h->epoch);
    fc_put32(head + 6, h->step);
    fc_put64(head + 10, (uint64_t)h->time_us);
    fc_blake2s_update(&s, head, sizeof head);
    fc_blake2s_update(&s, payload, len);
    fc_blake2s_final(&s, tag);
}

int fc_auth_init(fc_auth *a, uint16_t id, uint32_t epoch, const uint8_t key[FC_AUTH_KEY_BYTES],
                 const fc_auth_peer *peers, int n, int64_t max_skew_us)
{
    int i, j, k;
    if (a == 0) return -1;
    fc_auth_zero(a, sizeof *a);
    if (key == 0 || n < 0 || n > FC_AUTH_MAX_PEERS || (n > 0 && peers == 0) || max_skew_us <= 0) return -1;
    for (i = 0; i < n; ++i)
        for (j = 0; j < i; ++j)
            if (peers[i].id == peers[j].id) return -1;
    a->id = id;
    a->epoch = epoch;
    for (k = 0; k < FC_AUTH_KEY_BYTES; ++k) a->key[k] = key[k];
    fc_auth_keyed(a->key, &a->keyed);
    a->max_skew_us = max_skew_us;
    a->n_peers = n;
    for (i = 0; i < n; ++i) {
        a->peer[i].id = peers[i].id;
        for (k = 0; k < FC_AUTH_KEY_BYTES; ++k) a->peer[i].key[k] = peers[i].key[k];
        fc_auth_keyed(a->peer[i].key, &a->peer[i].keyed);
    }
    return 0;
}

int fc_auth_sign(const fc_auth *a, uint32_t step, int64_t time_us, const uint8_t *payload, size_t len,
                 uint8_t tag[FC_AUTH_TAG_BYTES], fc_auth_header *header_out)
{
    fc_auth_header h;
    if (a == 0 || tag == 0 || (payload == 0 && len > 0)) return -1;
    h.sender = a->id;
    h.epoch = a->epoch;
    h.step = step;
    h.time_us = time_us;
    fc_auth_tag(&a->keyed, &h, payload, len, tag);
    if (header_out != 0) *header_out = h;
    return 0;
}

/* Tags compared in constant time: no early exit that times the first wrong byte. */
static bool fc_auth_tags_equal(const uint8_t *x, const uint8_t *y)
{
    uint8_t d = 0u;
    int i;
    for (i = 0; i < FC_AUTH_TAG_BYTES; ++i) d = (uint8_t)(d | (x[i] ^ y[i]));
    return d == 0u;
}

/* The sender's replay window: accept (and record) or refuse step in epoch. */
static fc_auth_result fc_auth_window(fc_auth_sender *p, uint32_t epoch, uint32_t step)
{
    int32_t d;
    if (!p->seen || epoch > p->epoch) { /* first message, or a new boot of the sender */
        p->seen = true;
        p->epoch = epoch;
        p->newest = step;
        p->window = 1u;
        return FC_AUTH_OK;
    }
    if (epoch < p->epoch) return FC_AUTH_OLD_EPOCH;
    d = (int32_t)(step - p->newest); /* serial-number difference: steps wrap at 2^32 */
    if (d > 0) {
        p->window = (uint32_t)d >= FC_AUTH_WINDOW ? 0u : p->window << (uint32_t)d;
        p->window |= 1u;
        p->newest = step;
        return FC_AUTH_OK;
    }
    if ((uint32_t)(-(int64_t)d) >= FC_AUTH_WINDOW) return FC_AUTH_REPLAY;
    {
        const uint64_t bit = (uint64_t)1u << (uint32_t)(-d);
        if (p->window & bit) return FC_AUTH_REPLAY;
        p->window |= bit;
    }
    return FC_AUTH_OK;
}

/* The sender's key slot, or 0 */
static fc_auth_sender *fc_auth_peer_of(fc_auth *a, uint16_t sender)
{
    fc_auth_sender *p = 0;
    int i;
    for (i = 0; i < a->n_peers; ++i)
        if (a->peer[i].id == sender) p = &a->peer[i];
    return p;
}

/* Freshness, then the replay window: what a message whose tag matched must still pass */
static fc_auth_result fc_auth_fresh(const fc_auth *a, fc_auth_sender *p, const fc_auth_header *h,
                                    int64_t now_us)
{
    /* |now - t| without overflow: both are int64 microseconds */
    const int64_t lo = now_us - a->max_skew_us, hi = now_us + a->max_skew_us;
    return (h->time_us < lo || h->time_us > hi) ? FC_AUTH_STALE : fc_auth_window(p, h->epoch, h->step);
}

static fc_auth_result fc_auth_count(fc_auth *a, fc_auth_result r)
{
    a->rejected[r] = a->rejected[r] < UINT32_MAX ? a->rejected[r] + 1u : a->rejected[r];
    return r;
}

fc_auth_result fc_auth_verify(fc_auth *a, const fc_auth_header *h, const uint8_t *payload, size_t len,
                              const uint8_t tag[FC_AUTH_TAG_BYTES], int64_t now_us)
{
    fc_auth_result r = FC_AUTH_UNKNOWN_SENDER;
    fc_auth_sender *p;
    if (a == 0) return FC_AUTH_MALFORMED;
    if (h == 0 || tag == 0 || (payload == 0 && len > 0)) {
        r = FC_AUTH_MALFORMED;
    } else if ((p = fc_auth_peer_of(a, h->sender)) != 0) {
        uint8_t want[FC_AUTH_TAG_BYTES];
        fc_auth_tag(&p->keyed, h, payload, len, want);
        r = fc_auth_tags_equal(want, tag) ? fc_auth_fresh(a, p, h, now_us) : FC_AUTH_BAD_TAG;
        fc_auth_zero(want, sizeof want);
    }
    return fc_auth_count(a, r);
}

fc_auth_result fc_auth_admit(fc_auth *a, const fc_auth_header *h, int64_t now_us)
{
    fc_auth_sender *p;
    if (a == 0) return FC_AUTH_MALFORMED;
    if (h == 0) return fc_auth_count(a, FC_AUTH_MALFORMED);
    p = fc_auth_peer_of(a, h->sender);
    return fc_auth_count(a, p != 0 ? fc_auth_fresh(a, p, h, now_us) : FC_AUTH_UNKNOWN_SENDER);
}

void fc_auth_reset_windows(fc_auth *a)
{
    int i;
    if (a == 0) return;
    for (i = 0; i < a->n_peers; ++i) {
        a->peer[i].seen = false;
        a->peer[i].epoch = 0u;
        a->peer[i].newest = 0u;
        a->peer[i].window = 0u;
    }
}

int fc_auth_derive_key(const uint8_t master[FC_AUTH_KEY_BYTES], uint16_t id, uint8_t key[FC_AUTH_KEY_BYTES])
{
    static const char label[] = "fcswarm-uav-key";
    uint8_t in[sizeof label - 1 + 2];
    size_t i;
    if (master == 0 || key == 0) return -1;
    for (i = 0; i + 1 < sizeof label; ++i) in[i] = (uint8_t)label[i];
    fc_put16(in + sizeof label - 1, id);
    return fc_blake2s_hash(key, FC_AUTH_KEY_BYTES, master, FC_AUTH_KEY_BYTES, in, sizeof in);
}

void fc_auth_wipe(fc_auth *a)
{
    if (a != 0) fc_auth_zero(a, sizeof *a);
}

const char *fc_auth_result_name(fc_auth_result r)
{
    switch (r) {
    case FC_AUTH_OK: return "ok";
    case FC_AUTH_BAD_TAG: return "bad_tag";
    case FC_AUTH_REPLAY: return "replay";
    case FC_AUTH_OLD_EPOCH: return "old_epoch";
    case FC_AUTH_STALE: return "stale";
    case FC_AUTH_UNKNOWN_SENDER: return "unknown_sender";
    case FC_AUTH_MALFORMED: return "malformed";
    case FC_AUTH_N_RESULTS: break;
    }
    return "?";
}
