/* Cost of the neighbour-link authentication (fc_auth.h) on this host: sign and verify
 * of a neighbour-message-sized payload (80 bytes, 2 BLAKE2s blocks with the header plus
 * the key block), ns per call over many calls; and the BLAKE2s compression in x86
 * instructions per 64-byte block (callgrind, when valgrind is installed: this program
 * run under it with `--blocks N` for two N, the difference divided, so start-up and
 * finalisation cancel). `make bench-auth`; the Cortex-M4 count is measured on the QEMU
 * target (docs/firmware.md). Prints figures only. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fc_auth.h"
#include "fc_blake2s.h"

enum { BLOCKS_FEW = 100, BLOCKS_MANY = 2100 };
static uint8_t blocks_in[64 * BLOCKS_MANY + 1];

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* one keyed update of nblocks blocks and a byte (so every block is compressed by update) */
static void hash_blocks(unsigned long nblocks, uint8_t md[32])
{
    fc_blake2s_state s;
    static const uint8_t key[32] = {1};
    (void)fc_blake2s_init(&s, 32, key, sizeof key);
    fc_blake2s_update(&s, blocks_in, 64u * nblocks + 1u);
    fc_blake2s_final(&s, md);
}

/* instructions of `self --blocks n` under callgrind, or -1 */
static long long callgrind_count(const char *self, unsigned long n)
{
    char cmd[1024], line[512];
    long long count = -1;
    FILE *p;
    if (strchr(self, '\'') != NULL || strlen(self) > 900) return -1;
    snprintf(cmd, sizeof cmd, "valgrind --tool=callgrind --callgrind-out-file=/dev/null --log-fd=1 '%s' --blocks %lu 2>/dev/null",
             self, n);
    p = popen(cmd, "r");
    if (p == NULL) return -1;
    while (fgets(line, sizeof line, p) != NULL) {
        const char *c = strstr(line, "Collected : ");
        if (c != NULL) count = strtoll(c + 12, NULL, 10);
    }
    if (pclose(p) != 0) return -1;
    return count;
}

static void bench_blocks(const char *self)
{
    enum { WALL_BLOCKS = 1000, WALL_ROUNDS = 200 };
    uint8_t md[32];
    char load[64] = "?";
    FILE *f = fopen("/proc/loadavg", "r");
    double t0, wall;
    unsigned r;
    long long few, many;
    if (f != NULL) {
        if (fgets(load, sizeof load, f) == NULL) strcpy(load, "?");
        load[strcspn(load, " ")] = '\0';
        fclose(f);
    }
    t0 = now_s();
    for (r = 0; r < WALL_ROUNDS; ++r) hash_blocks(WALL_BLOCKS, md);
    wall = now_s() - t0;
    printf("bench-auth: BLAKE2s, host: %.1f ns per 64-byte block (wall, %u x %u blocks; load average %s)\n",
           1e9 * wall / (WALL_ROUNDS * WALL_BLOCKS), (unsigned)WALL_ROUNDS, (unsigned)WALL_BLOCKS, load);
    few = callgrind_count(self, BLOCKS_FEW);
    many = few < 0 ? -1 : callgrind_count(self, BLOCKS_MANY);
    if (many < 0)
        printf("bench-auth: BLAKE2s, host: no callgrind count (valgrind not found or failed)\n");
    else
        printf("bench-auth: BLAKE2s, host: %.1f instructions per 64-byte block (callgrind, %d and %d blocks; %.2f per byte)\n",
               (double)(many - few) / (BLOCKS_MANY - BLOCKS_FEW), (int)BLOCKS_FEW, (int)BLOCKS_MANY,
               (double)(many - few) / (64.0 * (BLOCKS_MANY - BLOCKS_FEW)));
}

int main(int argc, char **argv)
{
    enum { N = 4096, ROUNDS = 50 };
    static uint8_t tags[N][FC_AUTH_TAG_BYTES];
    static fc_auth_header heads[N];
    uint8_t master[32], k1[32], k2[32], payload[80];
    fc_auth tx, rx;
    fc_auth_peer peer;
    unsigned i, r, ok = 0;
    double t0, sign_s = 0.0, verify_s = 0.0;
    for (i = 0; i < sizeof blocks_in; ++i) blocks_in[i] = (uint8_t)(i * 31u);
    if (argc == 3 && strcmp(argv[1], "--blocks") == 0) { /* the callgrind run */
        const unsigned long n = strtoul(argv[2], NULL, 10);
        uint8_t md[32];
        if (n > BLOCKS_MANY) return 2;
        hash_blocks(n, md);
        printf("digest byte 0: %02x\n", md[0]);
        return 0;
    }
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
    bench_blocks(argv[0]);
    return ok == (unsigned)(N * ROUNDS) ? 0 : 1;
}
