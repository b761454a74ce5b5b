/* blake2s and auth: BLAKE2s against RFC 7693 (Appendix B vector, Appendix E self-test),
 * the neighbour-link tags against every single-bit change, and the replay window
 * against replays, reordering, reboots of either end and the step wrap. */
#include <stdio.h>
#include <string.h>

#include "fc_auth.h"
#include "fc_blake2s.h"
#include "fc_test.h"
#include "fc_wire.h"

/* The Cortex-M variant of the compression (FC_BLAKE2S_UNROLL 0: one round in a loop; the
 * library on this host has the unrolled one), compiled here under other names so that the
 * host checks both against the same references. */
#define FC_BLAKE2S_UNROLL 0
#define fc_blake2s_init fc_b2s_loop_init
#define fc_blake2s_update fc_b2s_loop_update
#define fc_blake2s_absorb_full_block fc_b2s_loop_absorb_full_block
#define fc_blake2s_final fc_b2s_loop_final
#define fc_blake2s_hash fc_b2s_loop_hash
#define fc_blake2s_iv fc_b2s_loop_iv
#define fc_blake2s_sigma fc_b2s_loop_sigma
#include "../../firmware/src/blake2s.c"
#undef fc_blake2s_init
#undef fc_blake2s_update
#undef fc_blake2s_absorb_full_block
#undef fc_blake2s_final
#undef fc_blake2s_hash
#undef fc_blake2s_iv
#undef fc_blake2s_sigma
#undef FC_BLAKE2S_UNROLL

static void hex_eq(const uint8_t *got, const char *want_hex, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        unsigned byte;
        ck_assert(sscanf(want_hex + 2 * i, "%2x", &byte) == 1);
        ck_assert_msg(got[i] == (uint8_t)byte, "byte %zu: got %02x want %02x", i, got[i], byte);
    }
}

START_TEST(blake2s_matches_rfc7693_appendix_b)
{
    uint8_t md[32];
    ck_assert_int_eq(fc_blake2s_hash(md, 32, NULL, 0, (const uint8_t *)"abc", 3), 0);
    hex_eq(md, "508c5e8c327c14e2e1a72ba34eeb452f37458b209ed63a294d999b4c86675982", 32);
}
END_TEST

/* RFC 7693 Appendix E: a Fibonacci byte sequence... */
static void selftest_seq(uint8_t *out, size_t len, uint32_t seed)
{
    uint32_t a = 0xDEAD4BADu * seed, b = 1u, t;
    size_t i;
    for (i = 0; i < len; ++i) {
        t = a + b;
        a = b;
        b = t;
        out[i] = (uint8_t)(t >> 24);
    }
}

/* the library's functions, or the loop variant's (below) */
typedef struct {
    int (*init)(fc_blake2s_state *, size_t, const uint8_t *, size_t);
    void (*update)(fc_blake2s_state *, const uint8_t *, size_t);
    void (*final)(fc_blake2s_state *, uint8_t *);
    int (*hash)(uint8_t *, size_t, const uint8_t *, size_t, const uint8_t *, size_t);
} b2s_impl;
static const b2s_impl b2s_lib = {fc_blake2s_init, fc_blake2s_update, fc_blake2s_final, fc_blake2s_hash};
static const b2s_impl b2s_loop = {fc_b2s_loop_init, fc_b2s_loop_update, fc_b2s_loop_final, fc_b2s_loop_hash};

/* ...hashed unkeyed and keyed at every digest and input length of the appendix, the
 * results hashed again; the RFC gives the final 256-bit value */
static void appendix_e(const b2s_impl *b, uint8_t md[32])
{
    static const size_t md_len[4] = {16, 20, 28, 32};
    static const size_t in_len[6] = {0, 3, 64, 65, 255, 1024};
    uint8_t in[1024], key[32];
    fc_blake2s_state grand;
    size_t i, j;
    ck_assert_int_eq(b->init(&grand, 32, NULL, 0), 0);
    for (i = 0; i < 4; ++i)
        for (j = 0; j < 6; ++j) {
            selftest_seq(in, in_len[j], (uint32_t)in_len[j]);
            ck_assert_int_eq(b->hash(md, md_len[i], NULL, 0, in, in_len[j]), 0);
            b->update(&grand, md, md_len[i]);
            selftest_seq(key, md_len[i], (uint32_t)md_len[i]);
            ck_assert_int_eq(b->hash(md, md_len[i], key, md_len[i], in, in_len[j]), 0);
            b->update(&grand, md, md_len[i]);
        }
    b->final(&grand, md);
}

START_TEST(blake2s_passes_the_rfc7693_appendix_e_self_test)
{
    uint8_t md[32];
    appendix_e(&b2s_lib, md);
    hex_eq(md, "6a411f08ce25adcdfb02aba641451cec53c598b24f4fc787fbdc88797f4c1dfe", 32);
}
END_TEST

START_TEST(blake2s_incremental_equals_one_shot_and_refuses_bad_lengths)
{
    uint8_t in[300], a[32], b[32], key[32];
    fc_blake2s_state s;
    size_t cut;
    selftest_seq(in, sizeof in, 7u);
    selftest_seq(key, sizeof key, 9u);
    ck_assert_int_eq(fc_blake2s_hash(a, 32, key, 32, in, sizeof in), 0);
    for (cut = 0; cut <= sizeof in; cut += 13) { /* every split, across block boundaries */
        ck_assert_int_eq(fc_blake2s_init(&s, 32, key, 32), 0);
        fc_blake2s_update(&s, in, cut);
        fc_blake2s_update(&s, in + cut, sizeof in - cut);
        fc_blake2s_final(&s, b);
        ck_assert_mem_eq(a, b, 32);
    }
    ck_assert_int_eq(fc_blake2s_init(&s, 0, NULL, 0), -1);
    ck_assert_int_eq(fc_blake2s_init(&s, 33, NULL, 0), -1);
    ck_assert_int_eq(fc_blake2s_init(&s, 32, key, 33), -1);
    ck_assert_int_eq(fc_blake2s_init(&s, 32, NULL, 4), -1);
}
END_TEST

static uint32_t xorshift32(uint32_t *x)
{
    *x ^= *x << 13;
    *x ^= *x >> 17;
    *x ^= *x << 5;
    return *x;
}

/* Hashes in[0..n) in pieces of random sizes (0 and whole blocks included, so a piece can
 * end on a block boundary, fill the buffer exactly or be hashed straight from the input). */
static void hash_in_pieces(const b2s_impl *b, uint8_t *out, size_t outlen, const uint8_t *key, size_t keylen,
                           const uint8_t *in, size_t n, uint32_t *cut_rng)
{
    fc_blake2s_state s;
    size_t at = 0;
    ck_assert_int_eq(b->init(&s, outlen, key, keylen), 0);
    while (at < n) {
        const uint32_t r = xorshift32(cut_rng);
        size_t piece = (r & 3u) == 0u ? 64u * ((r >> 2) % 3u) : (r >> 2) % 130u;
        if (piece > n - at) piece = n - at;
        b->update(&s, in + at, piece);
        at += piece;
    }
    b->final(&s, out);
}

/* 300 random (key of 0..32 bytes, message of 0..1000 bytes, digest of 1..32 bytes), each
 * hashed in one call and in random pieces by both variants of the compression; all the
 * digests, concatenated, hashed unkeyed to 32 bytes give CPython's hashlib.blake2s value
 * for the same sequence (xorshift32 from 0x2545F491: per case keylen = next % 33, key
 * bytes, n = next % 1001, message bytes (each next & 0xFF), outlen = 1 + next % 32; then
 *   g = hashlib.blake2s(); g.update(hashlib.blake2s(msg, digest_size=outlen, key=key).digest())
 * for each case; g.hexdigest()). */
START_TEST(blake2s_random_keys_lengths_and_splits_match_hashlib)
{
    static uint8_t in[1000];
    uint8_t key[32], one[32], a[32], b[32], c[32];
    uint32_t rng = 0x2545F491u, cut_rng = 0x9E3779B9u;
    fc_blake2s_state grand;
    size_t i, k, keylen, n, outlen;
    ck_assert_int_eq(fc_blake2s_init(&grand, 32, NULL, 0), 0);
    for (k = 0; k < 300; ++k) {
        keylen = xorshift32(&rng) % 33u;
        for (i = 0; i < keylen; ++i) key[i] = (uint8_t)(xorshift32(&rng) & 0xFFu);
        n = xorshift32(&rng) % 1001u;
        for (i = 0; i < n; ++i) in[i] = (uint8_t)(xorshift32(&rng) & 0xFFu);
        outlen = 1u + xorshift32(&rng) % 32u;
        ck_assert_int_eq(fc_blake2s_hash(one, outlen, key, keylen, in, n), 0);
        ck_assert_int_eq(fc_b2s_loop_hash(a, outlen, key, keylen, in, n), 0);
        ck_assert_msg(memcmp(one, a, outlen) == 0, "case %zu: the two variants differ (keylen %zu, n %zu)", k,
                      keylen, n);
        hash_in_pieces(&b2s_lib, b, outlen, key, keylen, in, n, &cut_rng);
        hash_in_pieces(&b2s_loop, c, outlen, key, keylen, in, n, &cut_rng);
        ck_assert_msg(memcmp(one, b, outlen) == 0, "case %zu: pieces differ from one call (keylen %zu, n %zu)", k,
                      keylen, n);
        ck_assert_msg(memcmp(one, c, outlen) == 0, "case %zu: loop variant in pieces differs (keylen %zu, n %zu)",
                      k, keylen, n);
        fc_blake2s_update(&grand, one, outlen);
    }
    fc_blake2s_final(&grand, a);
    hex_eq(a, "a3a06c3b51eb2cc30569d53952dc70551cbddaddda872cf887aaeaf9ae0d748c", 32);
}
END_TEST

/* Both variants give the RFC 7693 Appendix B digest of "abc" and its Appendix E value
 * (the first through the library, so here the loop variant). */
START_TEST(blake2s_loop_variant_matches_rfc7693)
{
    uint8_t md[32];
    ck_assert_int_eq(fc_b2s_loop_hash(md, 32, NULL, 0, (const uint8_t *)"abc", 3), 0);
    hex_eq(md, "508c5e8c327c14e2e1a72ba34eeb452f37458b209ed63a294d999b4c86675982", 32);
    appendix_e(&b2s_loop, md);
    hex_eq(md, "6a411f08ce25adcdfb02aba641451cec53c598b24f4fc787fbdc88797f4c1dfe", 32);
}
END_TEST

/* --- auth ------------------------------------------------------------------------ */

enum { SENDER = 7, RECEIVER = 3 };
static const int64_t SKEW = 500000; /* 0.5 s */

static void keys(uint8_t master[32], uint8_t k_sender[32], uint8_t k_other[32])
{
    selftest_seq(master, 32, 42u);
    ck_assert_int_eq(fc_auth_derive_key(master, SENDER, k_sender), 0);
    ck_assert_int_eq(fc_auth_derive_key(master, 9, k_other), 0);
}

/* a receiver that hears SENDER and UAV 9, and the sender's own fc_auth */
static void pair(fc_auth *rx, fc_auth *tx, uint32_t sender_epoch)
{
    uint8_t master[32], ks[32], k9[32], kr[32];
    fc_auth_peer peers[2];
    keys(master, ks, k9);
    ck_assert_int_eq(fc_auth_derive_key(master, RECEIVER, kr), 0);
    peers[0].id = SENDER;
    memcpy(peers[0].key, ks, 32);
    peers[1].id = 9;
    memcpy(peers[1].key, k9, 32);
    ck_assert_int_eq(fc_auth_init(rx, RECEIVER, 1u, kr, peers, 2, SKEW), 0);
    ck_assert_int_eq(fc_auth_init(tx, SENDER, sender_epoch, ks, NULL, 0, SKEW), 0);
}

typedef struct {
    fc_auth_header h;
    uint8_t payload[80];
    uint8_t tag[FC_AUTH_TAG_BYTES];
} msg;

static msg sent(const fc_auth *tx, uint32_t step)
{
    msg m;
    selftest_seq(m.payload, sizeof m.payload, step + 1u);
    /* sent at 1 s + step us: every test message is fresh at now = 1 s unless a test says */
    ck_assert_int_eq(fc_auth_sign(tx, step, 1000000 + (int64_t)step, m.payload, sizeof m.payload, m.tag, &m.h), 0);
    return m;
}

static fc_auth_result got(fc_auth *rx, const msg *m, int64_t now)
{
    return fc_auth_verify(rx, &m->h, m->payload, sizeof m->payload, m->tag, now);
}

START_TEST(auth_accepts_the_sender_and_rejects_every_single_bit_change)
{
    fc_auth rx, tx;
    msg m, x;
    size_t byte;
    int bit;
    pair(&rx, &tx, 1u);
    m = sent(&tx, 100u);
    ck_assert_int_eq(m.h.sender, SENDER);
    ck_assert_int_eq(m.h.epoch, 1u);
    for (byte = 0; byte < sizeof m.payload; ++byte) /* the payload, as encoded */
        for (bit = 0; bit < 8; ++bit) {
            x = m;
            x.payload[byte] ^= (uint8_t)(1u << bit);
            ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
        }
    for (byte = 0; byte < FC_AUTH_TAG_BYTES; ++byte) { /* the tag */
        x = m;
        x.tag[byte] ^= 0x80u;
        ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
    }
    x = m, x.h.step ^= 1u; /* every header field is covered */
    ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
    x = m, x.h.epoch += 1u;
    ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
    x = m, x.h.time_us += 1;
    ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
    x = m, x.h.sender = 9; /* claiming to be another UAV the receiver hears */
    ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_BAD_TAG);
    x = m, x.h.sender = 11; /* one it does not hear */
    ck_assert_int_eq(got(&rx, &x, 1000000), FC_AUTH_UNKNOWN_SENDER);
    ck_assert_int_eq(got(&rx, &m, 1000000), FC_AUTH_OK); /* the genuine one, after all that */
    ck_assert_uint_eq(rx.rejected[FC_AUTH_BAD_TAG], 8u * sizeof m.payload + FC_AUTH_TAG_BYTES + 4u);
    ck_assert_uint_eq(rx.rejected[FC_AUTH_UNKNOWN_SENDER], 1u);
    ck_assert_uint_eq(rx.rejected[FC_AUTH_OK], 1u);
}
END_TEST

START_TEST(auth_window_accepts_reordering_once_and_refuses_replays)
{
    fc_auth rx, tx;
    msg m[200];
    uint32_t k;
    pair(&rx, &tx, 1u);
    for (k = 0; k < 200; ++k) m[k] = sent(&tx, k);
    ck_assert_int_eq(got(&rx, &m[100], 1000000), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &m[100], 1000000), FC_AUTH_REPLAY);          /* the same again */
    ck_assert_int_eq(got(&rx, &m[98], 1000000), FC_AUTH_OK);               /* late, in the window */
    ck_assert_int_eq(got(&rx, &m[98], 1000000), FC_AUTH_REPLAY);           /* once */
    ck_assert_int_eq(got(&rx, &m[100 - FC_AUTH_WINDOW + 1], 1000000), FC_AUTH_OK); /* oldest in it */
    ck_assert_int_eq(got(&rx, &m[100 - FC_AUTH_WINDOW], 1000000), FC_AUTH_REPLAY); /* just behind it */
    ck_assert_int_eq(got(&rx, &m[105], 1000000), FC_AUTH_OK);               /* moves the window */
    ck_assert_int_eq(got(&rx, &m[101], 1000000), FC_AUTH_OK);               /* a gap filled late */
    ck_assert_int_eq(got(&rx, &m[98], 1000000), FC_AUTH_REPLAY);           /* still remembered */
    ck_assert_int_eq(got(&rx, &m[199], 1000000), FC_AUTH_OK);               /* a jump past the window */
    ck_assert_int_eq(got(&rx, &m[105], 1000000), FC_AUTH_REPLAY);          /* now 94 behind: outside */
}
END_TEST

START_TEST(auth_window_after_a_jump_admits_unseen_steps_inside_it)
{
    fc_auth rx, tx;
    msg a, b, c;
    pair(&rx, &tx, 1u);
    a = sent(&tx, 10u);
    b = sent(&tx, 100u);
    c = sent(&tx, 60u);
    ck_assert_int_eq(got(&rx, &a, 1000000), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &b, 1000000), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &c, 1000000), FC_AUTH_OK); /* 40 behind 100, never accepted */
    ck_assert_int_eq(got(&rx, &c, 1000000), FC_AUTH_REPLAY);
    ck_assert_int_eq(got(&rx, &a, 1000000), FC_AUTH_REPLAY); /* 90 behind: outside */
}
END_TEST

START_TEST(auth_a_rebooted_sender_is_accepted_and_its_old_boot_is_not)
{
    fc_auth rx, tx1, tx2;
    msg old, fresh;
    pair(&rx, &tx1, 1u);
    tx2 = tx1;
    tx2.epoch = 2u; /* the same UAV after a reboot: boot counter incremented, steps from 0 */
    old = sent(&tx1, 5000u);
    fresh = sent(&tx2, 0u);
    fresh.h.time_us = old.h.time_us + 10000; /* time goes on across the reboot */
    ck_assert_int_eq(fc_auth_sign(&tx2, 0u, fresh.h.time_us, fresh.payload, sizeof fresh.payload, fresh.tag, NULL), 0);
    ck_assert_int_eq(got(&rx, &old, old.h.time_us), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &fresh, fresh.h.time_us), FC_AUTH_OK); /* step 0 < 5000, new epoch */
    ck_assert_int_eq(got(&rx, &old, fresh.h.time_us), FC_AUTH_OLD_EPOCH);
}
END_TEST

START_TEST(auth_after_the_receivers_reboot_a_recorded_message_is_too_old)
{
    fc_auth rx, tx;
    msg m;
    pair(&rx, &tx, 1u);
    m = sent(&tx, 100u);
    ck_assert_int_eq(got(&rx, &m, m.h.time_us), FC_AUTH_OK);
    fc_auth_reset_windows(&rx); /* the receiver reboots: its windows are gone */
    ck_assert_int_eq(got(&rx, &m, m.h.time_us + SKEW + 1), FC_AUTH_STALE);
    ck_assert_int_eq(got(&rx, &m, m.h.time_us - SKEW - 1), FC_AUTH_STALE); /* from the future too */
    ck_assert_int_eq(got(&rx, &m, m.h.time_us + SKEW), FC_AUTH_OK);        /* inside the bound */
}
END_TEST

START_TEST(auth_window_works_across_the_step_wrap)
{
    fc_auth rx, tx;
    msg a, b, c;
    pair(&rx, &tx, 1u);
    a = sent(&tx, 0xFFFFFFF0u);
    b = sent(&tx, 5u); /* 21 steps later, across 2^32 */
    c = sent(&tx, 0xFFFFFFFEu);
    a.h.time_us = b.h.time_us = c.h.time_us = 0; /* freshness aside */
    ck_assert_int_eq(fc_auth_sign(&tx, a.h.step, 0, a.payload, sizeof a.payload, a.tag, NULL), 0);
    ck_assert_int_eq(fc_auth_sign(&tx, b.h.step, 0, b.payload, sizeof b.payload, b.tag, NULL), 0);
    ck_assert_int_eq(fc_auth_sign(&tx, c.h.step, 0, c.payload, sizeof c.payload, c.tag, NULL), 0);
    ck_assert_int_eq(got(&rx, &a, 0), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &b, 0), FC_AUTH_OK);
    ck_assert_int_eq(got(&rx, &c, 0), FC_AUTH_OK); /* 7 behind 5, in the window */
    ck_assert_int_eq(got(&rx, &a, 0), FC_AUTH_REPLAY);
}
END_TEST

START_TEST(auth_keys_are_per_uav_and_init_refuses_bad_arguments)
{
    uint8_t master[32], k1[32], k2[32], k1b[32], other[32];
    fc_auth a;
    fc_auth_peer dup[2];
    selftest_seq(master, 32, 1u);
    ck_assert_int_eq(fc_auth_derive_key(master, 1, k1), 0);
    ck_assert_int_eq(fc_auth_derive_key(master, 2, k2), 0);
    ck_assert_int_eq(fc_auth_derive_key(master, 1, k1b), 0);
    ck_assert_mem_eq(k1, k1b, 32);
    ck_assert(memcmp(k1, k2, 32) != 0);
    selftest_seq(other, 32, 2u); /* another master: other keys */
    ck_assert_int_eq(fc_auth_derive_key(other, 1, k1b), 0);
    ck_assert(memcmp(k1, k1b, 32) != 0);
    dup[0].id = dup[1].id = 4;
    memcpy(dup[0].key, k1, 32);
    memcpy(dup[1].key, k2, 32);
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, k1, dup, 2, SKEW), -1);       /* a sender twice */
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, k1, dup, -1, SKEW), -1);
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, k1, dup, FC_AUTH_MAX_PEERS + 1, SKEW), -1);
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, NULL, NULL, 0, SKEW), -1);
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, k1, NULL, 0, 0), -1);
    ck_assert_int_eq(fc_auth_verify(NULL, NULL, NULL, 0, NULL, 0), FC_AUTH_MALFORMED);
    ck_assert_int_eq(fc_auth_init(&a, 1, 1, k1, dup, 1, SKEW), 0);
    fc_auth_wipe(&a);
    ck_assert_int_eq(a.key[0] | a.peer[0].key[0] | a.key[31], 0);
    ck_assert_str_eq(fc_auth_result_name(FC_AUTH_REPLAY), "replay");
}
END_TEST

/* The canonical layout (fc_wire.h), byte by byte, on a message whose fields are distinct. */
START_TEST(wire_packs_the_documented_little_endian_layout)
{
    fc_neighbour_msg m, back;
    uint8_t b[FC_NEIGHBOUR_WIRE_BYTES];
    memset(&m, 0, sizeof m);
    m.id = 0x0102u;
    m.step = 0x03040506u;
    m.valid = true;
    m.p_est.v[0] = 1.0f;   /* 0x3f800000 */
    m.e_q_dot.v[2] = -2.0f; /* 0xc0000000, the last float */
    m.q_est.v[1] = 0.5f;   /* 0x3f000000, float 4 */
    ck_assert_uint_eq(FC_NEIGHBOUR_WIRE_BYTES, 115u);
    ck_assert_uint_eq(fc_neighbour_pack(&m, b), FC_NEIGHBOUR_WIRE_BYTES);
    hex_eq(b, "020106050403" "01" "0000803f", 11);
    hex_eq(b + 7 + 4 * 4, "0000003f", 4);
    hex_eq(b + 7 + 4 * 26, "000000c0", 4);
    ck_assert_int_eq(fc_neighbour_unpack(b, &back), 0);
    ck_assert_uint_eq(back.id, m.id);
    ck_assert_uint_eq(back.step, m.step);
    ck_assert(back.valid);
    ck_assert(back.p_est.v[0] == 1.0f && back.q_est.v[1] == 0.5f && back.e_q_dot.v[2] == -2.0f);
}
END_TEST

/* Every float of the message reaches its own 4 bytes (a field left out of the layout
 * would be unsigned), and unpack gives the bits back, a NaN's payload included. */
START_TEST(wire_every_field_changes_its_bytes_and_round_trips_bit_for_bit)
{
    fc_neighbour_msg m, back;
    uint8_t ref[FC_NEIGHBOUR_WIRE_BYTES], b[FC_NEIGHBOUR_WIRE_BYTES], again[FC_NEIGHBOUR_WIRE_BYTES];
    float *f[FC_NEIGHBOUR_WIRE_FLOATS];
    int i, k, changed;
    union { float f; uint32_t u; } nan_bits;
    memset(&m, 0, sizeof m);
    m.id = 7u;
    m.step = 9u;
    f[0] = &m.p_est.v[0]; f[1] = &m.p_est.v[1]; f[2] = &m.p_est.v[2];
    f[3] = &m.q_est.v[0]; f[4] = &m.q_est.v[1]; f[5] = &m.q_est.v[2];
    f[6] = &m.h.v[0]; f[7] = &m.h.v[1]; f[8] = &m.h.v[2];
    f[9] = &m.h_dot.v[0]; f[10] = &m.h_dot.v[1]; f[11] = &m.h_dot.v[2];
    f[12] = &m.e_p.v[0]; f[13] = &m.e_p.v[1]; f[14] = &m.e_p.v[2];
    f[15] = &m.e_q.v[0]; f[16] = &m.e_q.v[1]; f[17] = &m.e_q.v[2];
    f[18] = &m.q_est_dot.v[0]; f[19] = &m.q_est_dot.v[1]; f[20] = &m.q_est_dot.v[2];
    f[21] = &m.h_ddot.v[0]; f[22] = &m.h_ddot.v[1]; f[23] = &m.h_ddot.v[2];
    f[24] = &m.e_q_dot.v[0]; f[25] = &m.e_q_dot.v[1]; f[26] = &m.e_q_dot.v[2];
    for (i = 0; i < FC_NEIGHBOUR_WIRE_FLOATS; ++i) *f[i] = (float)(i + 1) * 0.25f;
    (void)fc_neighbour_pack(&m, ref);
    for (i = 0; i < FC_NEIGHBOUR_WIRE_FLOATS; ++i) {
        const float keep = *f[i];
        *f[i] = -keep;
        (void)fc_neighbour_pack(&m, b);
        *f[i] = keep;
        changed = 0;
        for (k = 0; k < FC_NEIGHBOUR_WIRE_BYTES; ++k)
            if (b[k] != ref[k]) {
                ck_assert_msg(k >= 7 + 4 * i && k < 11 + 4 * i, "float %d changed byte %d", i, k);
                ++changed;
            }
        ck_assert_msg(changed > 0, "float %d is not in the layout", i);
    }
    nan_bits.u = 0x7fc01234u;
    m.h_dot.v[1] = nan_bits.f;
    m.valid = false;
    (void)fc_neighbour_pack(&m, b);
    ck_assert_int_eq(fc_neighbour_unpack(b, &back), 0);
    (void)fc_neighbour_pack(&back, again);
    ck_assert_mem_eq(b, again, FC_NEIGHBOUR_WIRE_BYTES);
    b[6] = 2u; /* a valid byte that no message packs to */
    ck_assert_int_eq(fc_neighbour_unpack(b, &back), -1);
    ck_assert_uint_eq(back.id, 0u);
    ck_assert_uint_eq(fc_neighbour_pack(NULL, b), 0u);
}
END_TEST

/* The tag of a neighbour message as the tools compute it (tools/fcswarm/keys.py with
 * CPython's hashlib.blake2s: derived key and tag of this message), so the firmware, its
 * cached keyed state and the analysis agree. */
START_TEST(auth_tag_of_a_neighbour_message_matches_hashlib)
{
    uint8_t master[32], key[32], bytes[FC_NEIGHBOUR_WIRE_BYTES], tag[FC_AUTH_TAG_BYTES], again[FC_AUTH_TAG_BYTES];
    fc_neighbour_msg m;
    fc_auth a;
    unsigned i;
    for (i = 0; i < 32; ++i) master[i] = (uint8_t)(i * 7u + 1u);
    ck_assert_int_eq(fc_auth_derive_key(master, 1u, key), 0);
    hex_eq(key, "a2c721fb324f8daf9a07edddb0c5d15f493721969e6771dcd5aa39756e8583f3", 32);
    memset(&m, 0, sizeof m);
    m.id = 1u;
    m.step = 5u;
    m.valid = true;
    m.p_est.v[0] = 1.0f;
    m.p_est.v[1] = 2.0f;
    m.p_est.v[2] = 3.0f;
    (void)fc_neighbour_pack(&m, bytes);
    ck_assert_int_eq(fc_auth_init(&a, 1u, 3u, key, NULL, 0, SKEW), 0);
    ck_assert_int_eq(fc_auth_sign(&a, 5u, 50000, bytes, sizeof bytes, tag, NULL), 0);
    hex_eq(tag, "d3bdc45c9fe84b5417422b08b742f809", FC_AUTH_TAG_BYTES);
    ck_assert_int_eq(fc_auth_sign(&a, 5u, 50000, bytes, sizeof bytes, again, NULL), 0);
    ck_assert_mem_eq(tag, again, FC_AUTH_TAG_BYTES); /* the cached state is not consumed */
    {   /* the cached keyed state gives the one-shot keyed hash */
        uint8_t head[FC_AUTH_HEADER_BYTES + FC_NEIGHBOUR_WIRE_BYTES] = {1, 0, 3, 0, 0, 0, 5, 0, 0, 0, 0x50, 0xc3};
        memcpy(head + FC_AUTH_HEADER_BYTES, bytes, sizeof bytes);
        ck_assert_int_eq(fc_blake2s_hash(again, FC_AUTH_TAG_BYTES, key, 32, head, sizeof head), 0);
        ck_assert_mem_eq(tag, again, FC_AUTH_TAG_BYTES);
    }
}
END_TEST

/* fc_auth_admit is fc_auth_verify less the tag: over a random stream of correctly tagged
 * messages (steps ahead, reordered, repeated, far behind, a rebooted sender, timestamps
 * outside the skew, a sender the receiver does not hear) both receivers return the same
 * result for every message and end with the same counts and windows. */
START_TEST(auth_admit_decides_as_verify_on_correctly_tagged_messages)
{
    fc_auth rx_v, rx_a, tx, tx_rebooted;
    uint32_t rng = 12345u, step = 100u, epoch_hi = 1u;
    int i, r, seen_results = 0;
    pair(&rx_v, &tx, 1u);
    rx_a = rx_v;
    for (i = 0; i < 20000; ++i) {
        msg m;
        int64_t now;
        rng = rng * 1664525u + 1013904223u;
        switch ((rng >> 24) % 8u) {
        case 0: step += 1u + ((rng >> 8) % 3u); break;         /* ahead */
        case 1: step -= (rng >> 8) % 8u; break;                /* reordered or repeated */
        case 2: step -= 40u + (rng >> 8) % 60u; break;         /* near and beyond the window */
        case 3: ++epoch_hi; break;                             /* the sender reboots */
        default: ++step; break;
        }
        if ((rng >> 20) % 16u == 0u) {                         /* a message of an earlier boot */
            ck_assert_int_eq(fc_auth_init(&tx_rebooted, SENDER, epoch_hi > 1u ? epoch_hi - 1u : 1u,
                                          tx.key, NULL, 0, SKEW), 0);
        } else {
            ck_assert_int_eq(fc_auth_init(&tx_rebooted, SENDER, epoch_hi, tx.key, NULL, 0, SKEW), 0);
        }
        m = sent(&tx_rebooted, step);
        if ((rng >> 16) % 32u == 0u) m.h.sender = 11;          /* not heard */
        now = 1000000 + (int64_t)step + (((rng >> 4) % 64u == 0u) ? 2 * SKEW : 0);
        r = (int)got(&rx_v, &m, now);
        ck_assert_int_eq((int)fc_auth_admit(&rx_a, &m.h, now), r);
        seen_results |= 1 << r;
    }
    ck_assert_mem_eq(rx_a.rejected, rx_v.rejected, sizeof rx_v.rejected);
    ck_assert_mem_eq(rx_a.peer, rx_v.peer, sizeof rx_v.peer);
    /* the stream reached every decision but the tag's and the malformed's */
    ck_assert_int_eq(seen_results, (1 << FC_AUTH_OK) | (1 << FC_AUTH_REPLAY) | (1 << FC_AUTH_OLD_EPOCH) |
                                       (1 << FC_AUTH_STALE) | (1 << FC_AUTH_UNKNOWN_SENDER));
    ck_assert_int_eq((int)fc_auth_admit(&rx_a, NULL, 0), FC_AUTH_MALFORMED);
    ck_assert_int_eq((int)fc_auth_admit(NULL, NULL, 0), FC_AUTH_MALFORMED);
}
END_TEST

Suite *auth_suite(void)
{
    Suite *s = suite_create("auth");
    TCase *tc = tcase_create("blake2s");
    tcase_add_test(tc, blake2s_matches_rfc7693_appendix_b);
    tcase_add_test(tc, blake2s_passes_the_rfc7693_appendix_e_self_test);
    tcase_add_test(tc, blake2s_incremental_equals_one_shot_and_refuses_bad_lengths);
    tcase_add_test(tc, blake2s_random_keys_lengths_and_splits_match_hashlib);
    tcase_add_test(tc, blake2s_loop_variant_matches_rfc7693);
    suite_add_tcase(s, tc);
    tc = tcase_create("link");
    tcase_add_test(tc, auth_accepts_the_sender_and_rejects_every_single_bit_change);
    tcase_add_test(tc, auth_window_accepts_reordering_once_and_refuses_replays);
    tcase_add_test(tc, auth_window_after_a_jump_admits_unseen_steps_inside_it);
    tcase_add_test(tc, auth_a_rebooted_sender_is_accepted_and_its_old_boot_is_not);
    tcase_add_test(tc, auth_after_the_receivers_reboot_a_recorded_message_is_too_old);
    tcase_add_test(tc, auth_window_works_across_the_step_wrap);
    tcase_add_test(tc, auth_keys_are_per_uav_and_init_refuses_bad_arguments);
    tcase_add_test(tc, auth_admit_decides_as_verify_on_correctly_tagged_messages);
    suite_add_tcase(s, tc);
    tc = tcase_create("wire");
    tcase_add_test(tc, wire_packs_the_documented_little_endian_layout);
    tcase_add_test(tc, wire_every_field_changes_its_bytes_and_round_trips_bit_for_bit);
    tcase_add_test(tc, auth_tag_of_a_neighbour_message_matches_hashlib);
    suite_add_tcase(s, tc);
    return s;
}
