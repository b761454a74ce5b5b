/* BLAKE2s, RFC 7693 (sec 3.1 G, sec 3.2 F, sec 3.3 the padding and finalisation).
 * The compression keeps the 16 working words in locals, G inlined (a macro). Two
 * variants, chosen at compile time, same bytes (tests/firmware/test_auth.c runs both):
 * - FC_BLAKE2S_UNROLL 1 (hosts): the ten rounds unrolled, each round's sigma row (sec 2.7)
 *   as constant message indices;
 * - FC_BLAKE2S_UNROLL 0 (Cortex-M, the default there: its flash budget is 32 KiB and the
 *   unrolled rounds are 2860 B more on the M4, 4460 B against 1548 B): one round in a
 *   loop, the indices read from the sigma table (one byte load more per message word). */
#include "fc_blake2s.h"

#include <string.h>

#ifndef FC_BLAKE2S_UNROLL
#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
#define FC_BLAKE2S_UNROLL 0
#else
#define FC_BLAKE2S_UNROLL 1
#endif
#endif

/* RFC 7693 sec 2.6: the SHA-256 IV */
#define FC_B2S_IV0 0x6A09E667u
#define FC_B2S_IV1 0xBB67AE85u
#define FC_B2S_IV2 0x3C6EF372u
#define FC_B2S_IV3 0xA54FF53Au
#define FC_B2S_IV4 0x510E527Fu
#define FC_B2S_IV5 0x9B05688Cu
#define FC_B2S_IV6 0x1F83D9ABu
#define FC_B2S_IV7 0x5BE0CD19u

const uint32_t fc_blake2s_iv[8] = {FC_B2S_IV0, FC_B2S_IV1, FC_B2S_IV2, FC_B2S_IV3,
                                          FC_B2S_IV4, FC_B2S_IV5, FC_B2S_IV6, FC_B2S_IV7};

/* RFC 7693 sec 2.7: the message schedule of the ten rounds */
const uint8_t fc_blake2s_sigma[10][16] = {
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

/* a rotate the compilers turn into one instruction (ror on ARM, ror/rorx on x86) */
#define FC_B2S_ROTR(x, n) (((x) >> (n)) | ((x) << (32 - (n))))

/* G of sec 3.1 with BLAKE2s's rotations (R1..R4 = 16, 12, 8, 7) */
#define FC_B2S_G(a, b, c, d, x, y)        \
    do {                                  \
        a = a + b + (x);                  \
        d = FC_B2S_ROTR(d ^ a, 16);       \
        c = c + d;                        \
        b = FC_B2S_ROTR(b ^ c, 12);       \
        a = a + b + (y);                  \
        d = FC_B2S_ROTR(d ^ a, 8);        \
        c = c + d;                        \
        b = FC_B2S_ROTR(b ^ c, 7);        \
    } while (0)

/* round r: the columns, then the diagonals; M(r, i) is the message word sigma[r][i] */
#define FC_B2S_ROUND(r, M)                                   \
    do {                                                     \
        FC_B2S_G(v0, v4, v8, v12, M(r, 0), M(r, 1));         \
        FC_B2S_G(v1, v5, v9, v13, M(r, 2), M(r, 3));         \
        FC_B2S_G(v2, v6, v10, v14, M(r, 4), M(r, 5));        \
        FC_B2S_G(v3, v7, v11, v15, M(r, 6), M(r, 7));        \
        FC_B2S_G(v0, v5, v10, v15, M(r, 8), M(r, 9));        \
        FC_B2S_G(v1, v6, v11, v12, M(r, 10), M(r, 11));      \
        FC_B2S_G(v2, v7, v8, v13, M(r, 12), M(r, 13));       \
        FC_B2S_G(v3, v4, v9, v14, M(r, 14), M(r, 15));       \
    } while (0)

/* A message word, little-endian (sec 2.4). On a little-endian target (the compiler says
 * so: GCC's and Clang's __BYTE_ORDER__) it is the bytes as they are: a 4-byte memcpy,
 * which the compilers emit as one load (unaligned loads are legal on x86 and the
 * Cortex-M4/M7). Otherwise, or with an unknown byte order, shifts. */
static uint32_t fc_b2s_load32(const uint8_t *p)
{
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    uint32_t w;
    memcpy(&w, p, sizeof w);
    return w;
#else
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
#endif
}

#if FC_BLAKE2S_UNROLL
/* the words in an array, indexed by constants (the compilers fold sigma[r][i]) */
#define FC_B2S_M(r, i) m[fc_blake2s_sigma[r][i]]
#else
/* the words read from the block where each round uses them (one indexed load: a copy
 * on the stack costs an address computation more per word on the Cortex-M) */
#define FC_B2S_M(r, i) fc_b2s_load32(block + 4u * fc_blake2s_sigma[r][i])
#endif

/* GCC's first instruction-scheduling pass interleaves the G of a round and then runs out
 * of the Cortex-M's 13 registers: spills (the function 255 instructions without it, 295
 * with it; M4 verify 5707 against 6907). Off for this function there. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
#define FC_B2S_NO_SCHED __attribute__((optimize("no-schedule-insns")))
#else
#define FC_B2S_NO_SCHED
#endif

/* F of sec 3.2: compresses one block; f0 is 0, or ~0 for the final block. */
FC_B2S_NO_SCHED static void fc_blake2s_compress(uint32_t h[8], const uint32_t t[2], const uint8_t *block, uint32_t f0)
{
    uint32_t v0 = h[0], v1 = h[1], v2 = h[2], v3 = h[3], v4 = h[4], v5 = h[5], v6 = h[6], v7 = h[7];
    uint32_t v8 = FC_B2S_IV0, v9 = FC_B2S_IV1, v10 = FC_B2S_IV2, v11 = FC_B2S_IV3;
    uint32_t v12 = FC_B2S_IV4 ^ t[0], v13 = FC_B2S_IV5 ^ t[1], v14 = FC_B2S_IV6 ^ f0, v15 = FC_B2S_IV7;
#if FC_BLAKE2S_UNROLL
    uint32_t m[16];
    int i;
    for (i = 0; i < 16; ++i) m[i] = fc_b2s_load32(block + 4 * i);
    FC_B2S_ROUND(0, FC_B2S_M);
    FC_B2S_ROUND(1, FC_B2S_M);
    FC_B2S_ROUND(2, FC_B2S_M);
    FC_B2S_ROUND(3, FC_B2S_M);
    FC_B2S_ROUND(4, FC_B2S_M);
    FC_B2S_ROUND(5, FC_B2S_M);
    FC_B2S_ROUND(6, FC_B2S_M);
    FC_B2S_ROUND(7, FC_B2S_M);
    FC_B2S_ROUND(8, FC_B2S_M);
    FC_B2S_ROUND(9, FC_B2S_M);
#else
    int r;
    for (r = 0; r < 10; ++r) FC_B2S_ROUND(r, FC_B2S_M);
#endif
    h[0] ^= v0 ^ v8;
    h[1] ^= v1 ^ v9;
    h[2] ^= v2 ^ v10;
    h[3] ^= v3 ^ v11;
    h[4] ^= v4 ^ v12;
    h[5] ^= v5 ^ v13;
    h[6] ^= v6 ^ v14;
    h[7] ^= v7 ^ v15;
}

/* counts one block, then compresses it (not the final one) */
static void fc_blake2s_block(fc_blake2s_state *s, const uint8_t *block)
{
    s->t[0] += FC_BLAKE2S_BLOCK;
    if (s->t[0] < FC_BLAKE2S_BLOCK) ++s->t[1];
    fc_blake2s_compress(s->h, s->t, block, 0u);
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
    memset(s->buf, 0, sizeof s->buf);
    if (keylen > 0) { /* the key, zero-padded, is the first block (sec 3.3) */
        memcpy(s->buf, key, keylen);
        s->used = FC_BLAKE2S_BLOCK;
    }
    return 0;
}

/* A block is compressed only once more input follows (the last one, even full, is
 * final's): the buffer is topped up and compressed, then whole blocks are compressed
 * straight from the input, all but the last; the rest (1..64 bytes) is buffered. */
void fc_blake2s_update(fc_blake2s_state *s, const uint8_t *in, size_t n)
{
    size_t room;
    if (n == 0) return;
    room = FC_BLAKE2S_BLOCK - s->used;
    if (n > room) {
        memcpy(s->buf + s->used, in, room);
        in += room;
        n -= room;
        fc_blake2s_block(s, s->buf);
        s->used = 0;
        while (n > FC_BLAKE2S_BLOCK) {
            fc_blake2s_block(s, in);
            in += FC_BLAKE2S_BLOCK;
            n -= FC_BLAKE2S_BLOCK;
        }
    }
    memcpy(s->buf + s->used, in, n);
    s->used += n;
}

void fc_blake2s_absorb_full_block(fc_blake2s_state *s)
{
    if (s->used != FC_BLAKE2S_BLOCK) return;
    fc_blake2s_block(s, s->buf);
    s->used = 0;
    memset(s->buf, 0, sizeof s->buf);
}

void fc_blake2s_final(fc_blake2s_state *s, uint8_t *out)
{
    size_t i;
    s->t[0] += (uint32_t)s->used;
    if (s->t[0] < (uint32_t)s->used) ++s->t[1];
    memset(s->buf + s->used, 0, FC_BLAKE2S_BLOCK - s->used);
    fc_blake2s_compress(s->h, s->t, s->buf, 0xFFFFFFFFu);
    for (i = 0; i < s->outlen; ++i) out[i] = (uint8_t)(s->h[i / 4] >> (8u * (unsigned)(i % 4)));
    /* wipe: the state holds key-dependent values */
    for (i = 0; i < 8; ++i) s->h[i] = 0u;
    memset(s->buf, 0, sizeof s->buf);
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
