/* Cost of the neighbour-link authentication (fc_auth.h) on this host: sign and verify
 * of a neighbour-message-sized payload (80 bytes, 2 BLAKE2s blocks with the header plus
 * the key block), ns per call over many calls. `make bench-auth`; the Cortex-M4 count
 * is measured on the QEMU target (docs/firmware.md). Prints figures only. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "fc_auth.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void)
{
    enum { N = 4096, ROUNDS = 50 };
    static uint8_t tags[N][FC_AUTH_TAG_BYTES];
    static fc_auth_header heads[N];
    uint8_t master[32], k1[32], k2[32], payload[80];
    fc_auth tx, rx;
    fc_auth_peer peer;
    unsigned i, r, ok = 0;
    double t0, sign_s = 0.0, verify_s = 0.0;
    for (i = 0; i < 32; ++i) master[i] = (uint8_t)(i * 7u + 1u);
    for (i = 0; i < sizeof payload; ++i) payload[i] = (uint8_t)i;
    fc_auth_derive_key(master, 1, k1);
    fc_auth_derive_key(master, 2, k2);
    peer.id = 1;
    memcpy(peer.key, k1, 32);
    fc_auth_init(&tx, 1, 1, k1, NULL, 0, 1000000);
    for (r = 0; r < ROUNDS; ++r) {
        /* each round: N messages signed, then the same N verified by a fresh receiver
         * (timed apart: neither loop's time is derived from the other's) */
        fc_auth_init(&rx, 2, 1, k2, &peer, 1, 1000000);
        t0 = now_s();
        for (i = 0; i < N; ++i) fc_auth_sign(&tx, r * N + i, 0, payload, sizeof payload, tags[i], &heads[i]);
        sign_s += now_s() - t0;
        t0 = now_s();
        for (i = 0; i < N; ++i) ok += fc_auth_verify(&rx, &heads[i], payload, sizeof payload, tags[i], 0) == FC_AUTH_OK;
        verify_s += now_s() - t0;
    }
    printf("bench-auth: host, %zu-byte payload: sign %.0f ns, verify %.0f ns per message (%u of %u accepted)\n",
           sizeof payload, 1e9 * sign_s / (N * ROUNDS), 1e9 * verify_s / (N * ROUNDS), ok, (unsigned)(N * ROUNDS));
    printf("bench-auth: sizeof(fc_auth) = %zu bytes (FC_AUTH_MAX_PEERS = %d)\n", sizeof(fc_auth), FC_AUTH_MAX_PEERS);
    return ok == (unsigned)(N * ROUNDS) ? 0 : 1;
}
