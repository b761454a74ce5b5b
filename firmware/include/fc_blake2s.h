/*
 * blake2s: the BLAKE2s hash of RFC 7693, with its keyed mode (RFC 7693 sec 2.9: a MAC
 * and PRF), for the message authentication of the neighbour link (fc_auth.h).
 * 32-bit arithmetic only (the Cortex-M4's word), no heap, no tables beyond sigma and
 * the IV; checked against RFC 7693's test vector, its Appendix E self-test and
 * CPython's hashlib.blake2s (tests/firmware/test_auth.c).
 */
#ifndef FC_BLAKE2S_H
#define FC_BLAKE2S_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FC_BLAKE2S_BLOCK 64
#define FC_BLAKE2S_MAX_OUT 32
#define FC_BLAKE2S_MAX_KEY 32

/* RFC 7693 sec 2.6's IV and sec 2.7's message schedule, for the host's eight-leaf
 * version of the compression (sitl/common/log_lanes.cpp). */
extern const uint32_t fc_blake2s_iv[8];
extern const uint8_t fc_blake2s_sigma[10][16];

typedef struct {
    uint32_t h[8];                  /* chained state */
    uint32_t t[2];                  /* bytes compressed, 64-bit counter */
    uint8_t buf[FC_BLAKE2S_BLOCK];  /* the block being filled */
    size_t used;                    /* bytes in buf */
    size_t outlen;
} fc_blake2s_state;

/* outlen 1..32, keylen 0..32 (key may be NULL when keylen is 0). Returns 0, or -1 for
 * lengths out of range (the state is then unusable). */
int fc_blake2s_init(fc_blake2s_state *s, size_t outlen, const uint8_t *key, size_t keylen);
void fc_blake2s_update(fc_blake2s_state *s, const uint8_t *in, size_t n);
/* Compresses a full buffered block now instead of at the next update (what update does
 * before its first byte), and zeroes the buffer. For a state that will get more input:
 * a keyed state right after init, whose key block is then absorbed once, and copied for
 * every message (fc_auth.h). No effect on a buffer that is not full. */
void fc_blake2s_absorb_full_block(fc_blake2s_state *s);
/* Writes s->outlen bytes and wipes the state. */
void fc_blake2s_final(fc_blake2s_state *s, uint8_t *out);

/* One call: out = BLAKE2s-outlen_key(in). Returns 0 or -1 as fc_blake2s_init. */
int fc_blake2s_hash(uint8_t *out, size_t outlen, const uint8_t *key, size_t keylen, const uint8_t *in, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* FC_BLAKE2S_H */
