/* Cost of the run key's tag trailer (sitl/common/fc_runkey.h) on this host: the publisher's
 * tag and the receiver's check of a datagram of the SITL's own channels, for the sizes of
 * a sensors_t (68 bytes) and a telemetry_t (419 bytes) payload on their channels, ns per
 * datagram over many. `make bench-runkey`. Prints figures (and the load average) only.
 * Instructions per call: valgrind --tool=callgrind build/host/bench/bench_runkey 1000, then
 * callgrind_annotate --inclusive=yes (fc_runkey_tag, fc_runkey_check over 2 x 1000 calls). */
#define _DEFAULT_SOURCE /* getloadavg */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fc_runkey.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static long N = 200000;

static void bench(const char *channel, size_t len)
{
    static uint8_t d[512 + FC_RUNKEY_TAG];
    size_t inner = 0u, ok = 0u;
    long i;
    double t0, sign_s, verify_s;
    for (i = 0; i < (long)len; ++i) d[i] = (uint8_t)((unsigned long)i * 13u + 5u);
    t0 = now_s();
    for (i = 0; i < N; ++i) {
        d[0] = (uint8_t)i; /* a different datagram each time */
        fc_runkey_tag(channel, d, len, d + len);
    }
    sign_s = now_s() - t0;
    t0 = now_s();
    for (i = 0; i < N; ++i) {
        ok += fc_runkey_check(channel, d, len + FC_RUNKEY_TAG, &inner) == FC_RX_OK;
    }
    verify_s = now_s() - t0;
    printf("  %-14s %4zu B payload: tag %6.0f ns, check %6.0f ns per datagram (%zu of %ld checks passed)\n",
           channel, len, 1e9 * sign_s / (double)N, 1e9 * verify_s / (double)N, ok, N);
}

/* argv[1]: datagrams per case (default 200000; few under callgrind, for instruction counts) */
int main(int argc, char **argv)
{
    uint8_t key[FC_RUNKEY_BYTES];
    double load[1] = {0.0};
    size_t i;
    if (argc > 1 && atol(argv[1]) > 0) N = atol(argv[1]);
    for (i = 0; i < sizeof key; ++i) key[i] = (uint8_t)(i * 7u + 1u);
    fc_runkey_set(key);
    (void)getloadavg(load, 1);
    printf("bench-runkey: BLAKE2s-128 trailer of the SITL's own datagrams (load average %.2f)\n", load[0]);
    bench("FCS_SENSORS_3", 68u);
    bench("FCS_TEL", 419u);
    return 0;
}
