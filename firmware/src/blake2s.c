/* BLAKE2s, RFC 7693 (sec 3.1 G, sec 3.2 F, sec 3.3 the padding and finalisation). */
#include "fc_blake2s.h"

/* RFC 7693 sec 2.6: the SHA-256 IV */
static const uint32_t fc_blake2s_iv[8] = {0x6A09E667u, 0xBB67AE85u, 0x3C6EF372u, 0xA54FF53Au,
                                          0x510E527Fu, 0x9B05688Cu, 0x1F83D9ABu, 0x5BE0CD19u};

/* RFC 7693 sec 2.7: the message schedule of the ten rounds */
static const uint8_t fc_blake2s_sigma[10][16] = {
    {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},
    {14, 10, 4, 8, 9, 15, 13, 6, 1, 12, 0, 2, 11, 7, 5, 3},
    {11, 8, 12, 0, 5, 2, 15, 13, 10, 14, 3, 6, 7, 1, 9, 4},
    {7, 9, 3, 1, 13, 12, 11, 14, 2, 6, 5, 10, 4, 0, 15, 8},
    {9, 0, 5, 7, 2, 4, 10, 15, 14, 1, 11, 12, 6, 8, 3, 13},
    {2, 12, 6, 10, 0, 11, 8, 3, 4, 13, 7, 5, 15, 14, 1, 9},
    {12, 5, 1, 15, 14, 13, 4, 10, 0, 7, 6, 3, 9, 2, 8, 11},
    {13, 11, 7, 14, 12, 1, 3, 9, 5, 0, 15, 4, 8, 6, 2, 10},
    {6, 15, 14, 9, 11, 3, 0, 8, 12, 2, 13, 7, 1, 4, 10, 5},
    {10, 2, 8, 4, 7, 6, 1, 5, 15, 11, 9, 14, 3, 12, 13, 0},
};

static uint32_t fc_rotr32(uint32_t x, unsigned n) { return (x >> n) | (x << (32u - n)); }

static uint32_t fc_load32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* G of sec 3.1 with BLAKE2s's rotations (R1..R4 = 16, 12, 8, 7) */
#define FC_B2S_G(a, b, c, d, x, y)          \
    do {                                    \
        v[a] = v[a] + v[b] + (x);           \
        v[d] = fc_rotr32(v[d] ^ v[a], 16u); \
        v[c] = v[c] + v[d];                 \
        v[b] = fc_rotr32(v[b] ^ v[c], 12u); \
        v[a] = v[a] + v[b] + (y);           \
        v[d] = fc_rotr32(v[d] ^ v[a], 8u);  \
        v[c] = v[c] + v[d];                 \
        v[b] = fc_rotr32(v[b] ^ v[c], 7u);  \
    } while (0)

/* F of sec 3.2: compresses one block; last marks the final block (f0 = ~0). */
static void fc_blake2s_compress(fc_blake2s_state *s, const uint8_t *block, int last)
{
    uint32_t m[16], v[16];
    int i, r;
    for (i = 0; i < 16; ++i) m[i] = fc_load32(block + 4 * i);
    for (i = 0; i < 8; ++i) {
        v[i] = s->h[i];
        v[i + 8] = fc_blake2s_iv[i];
    }
    v[12] ^= s->t[0];
    v[13] ^= s->t[1];
    if (last) v[14] = ~v[14];
    for (r = 0; r < 10; ++r) {
        const uint8_t *sg = fc_blake2s_sigma[r];
        FC_B2S_G(0, 4, 8, 12, m[sg[0]], m[sg[1]]);
        FC_B2S_G(1, 5, 9, 13, m[sg[2]], m[sg[3]]);
        FC_B2S_G(2, 6, 10, 14, m[sg[4]], m[sg[5]]);
        FC_B2S_G(3, 7, 11, 15, m[sg[6]], m[sg[7]]);
        FC_B2S_G(0, 5, 10, 15, m[sg[8]], m[sg[9]]);
        FC_B2S_G(1, 6, 11, 12, m[sg[10]], m[sg[11]]);
        FC_B2S_G(2, 7, 8, 13, m[sg[12]], m[sg[13]]);
        FC_B2S_G(3, 4, 9, 14, m[sg[14]], m[sg[15]]);
    }
    for (i = 0; i < 8; ++i) s->h[i] ^= v[i] ^ v[i + 8];
}

static void fc_blake2s_count(fc_blake2s_state *s, uint32_t n)
{
    s->t[0] += n;
    if (s->t[0] < n) ++s->t[1];
}

int fc_blake2s_init(fc_blake2s_state *s, size_t outlen, const uint8_t *key, size_t keylen)
{
    size_t i;
    if (s == 0 || outlen == 0 || outlen > FC_BLAKE2S_MAX_OUT || keylen > FC_BLAKE2S_MAX_KEY ||
        (keylen > 0 && key == 0))
        return -1;
    for (i = 0; i < 8; ++i) s->h[i] = fc_blake2s_iv[i];
    /* parameter block word 0: digest length, key length, fanout 1, depth 1 (sec 2.8) */
    s->h[0] ^= 0x01010000u ^ ((uint32_t)keylen << 8) ^ (uint32_t)outlen;
    s->t[0] = s->t[1] = 0u;
    s->used = 0;
    s->outlen = outlen;
    for (i = 0; i < FC_BLAKE2S_BLOCK; ++i) s->buf[i] = 0u;
    if (keylen > 0) { /* the key, zero-padded, is the first block (sec 3.3) */
        for (i = 0; i < keylen; ++i) s->buf[i] = key[i];
        s->used = FC_BLAKE2S_BLOCK;
    }
    return 0;
}

void fc_blake2s_update(fc_blake2s_state *s, const uint8_t *in, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        if (s->used == FC_BLAKE2S_BLOCK) { /* a full block is compressed only once more input follows */
            fc_blake2s_count(s, FC_BLAKE2S_BLOCK);
            fc_blake2s_compress(s, s->buf, 0);
            s->used = 0;
        }
        s->buf[s->used++] = in[i];
    }
}

void fc_blake2s_absorb_full_block(fc_blake2s_state *s)
{
    size_t i;
    if (s->used != FC_BLAKE2S_BLOCK) return;
    fc_blake2s_count(s, FC_BLAKE2S_BLOCK);
    fc_blake2s_compress(s, s->buf, 0);
    s->used = 0;
    for (i = 0; i < FC_BLAKE2S_BLOCK; ++i) s->buf[i] = 0u;
}

void fc_blake2s_final(fc_blake2s_state *s, uint8_t *out)
{
    size_t i;
    fc_blake2s_count(s, (uint32_t)s->used);
    for (i = s->used; i < FC_BLAKE2S_BLOCK; ++i) s->buf[i] = 0u;
    fc_blake2s_compress(s, s->buf, 1);
    for (i = 0; i < s->outlen; ++i) out[i] = (uint8_t)(s->h[i / 4] >> (8u * (unsigned)(i % 4)));
    /* wipe: the state holds key-dependent values */
    for (i = 0; i < 8; ++i) s->h[i] = 0u;
    for (i = 0; i < FC_BLAKE2S_BLOCK; ++i) s->buf[i] = 0u;
    s->used = 0;
}

int fc_blake2s_hash(uint8_t *out, size_t outlen, const uint8_t *key, size_t keylen, const uint8_t *in, size_t n)
{
    fc_blake2s_state s;
    if (fc_blake2s_init(&s, outlen, key, keylen) != 0) return -1;
    fc_blake2s_update(&s, in, n);
    fc_blake2s_final(&s, out);
    return 0;
}
