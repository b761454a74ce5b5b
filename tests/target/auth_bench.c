/* The cost of the neighbour-link authentication on the target (`make bench-auth-arm`,
 * part of `make bench`): instructions per fc_neighbour_pack, fc_auth_sign and
 * fc_auth_verify of one neighbour message (fc_wire.h's 115 bytes), counted with the port's
 * SysTick counter under QEMU -icount shift=0 (one instruction per ns), averaged over
 * N_CALLS calls of each. Prints figures only; exits 1 if a verify fails. */
#include <stdio.h>
#include <string.h>

#include "fc_auth.h"
#include "fc_port.h"
#include "fc_wire.h"

/* the port's vector symbols (fc_port_vector): this image has no vector */
const uint8_t fcvec_in_start[1], fcvec_in_end[1], fcvec_ref_start[1], fcvec_ref_end[1];

#define N_CALLS 256u

static fc_auth tx, rx;

int main(void)
{
    uint8_t master[FC_AUTH_KEY_BYTES], k_tx[FC_AUTH_KEY_BYTES], bytes[FC_NEIGHBOUR_WIRE_BYTES];
    uint8_t tags[N_CALLS][FC_AUTH_TAG_BYTES];
    fc_auth_header heads[N_CALLS];
    fc_auth_peer peer;
    fc_neighbour_msg m;
    uint32_t per_tick, t0, pack_t, sign_t, verify_t, i, ok = 0u;
    fc_port_init();
    per_tick = fc_port_insns_per_tick();
    printf("bench-auth-arm: platform %s\n", fc_port_name());
    if (per_tick == 0u) {
        printf("bench-auth-arm: no instruction counter on this platform\n");
        return 1;
    }
    {
        const uint32_t t = fc_port_calibrate(1000000u) * per_tick;
        printf("bench-auth-arm: counter: a loop of 1000000 instructions counts %lu%s\n", (unsigned long)t,
               t > 1000000u - 2u * per_tick && t < 1000000u + 2u * per_tick ? " (instruction-accurate)"
                                                                            : " (NOT instruction-accurate)");
    }
    for (i = 0; i < FC_AUTH_KEY_BYTES; ++i) master[i] = (uint8_t)(i * 7u + 1u);
    (void)fc_auth_derive_key(master, 1u, k_tx);
    (void)fc_auth_derive_key(master, 1u, peer.key);
    peer.id = 1u;
    (void)fc_auth_init(&tx, 1u, 1u, k_tx, NULL, 0, 1000000);
    {
        uint8_t k_rx[FC_AUTH_KEY_BYTES];
        (void)fc_auth_derive_key(master, 2u, k_rx);
        (void)fc_auth_init(&rx, 2u, 1u, k_rx, &peer, 1, 1000000);
    }
    memset(&m, 0, sizeof m);
    m.id = 1u;
    m.valid = true;
    for (i = 0; i < 3u; ++i) {
        m.p_est.v[i] = 100.0f + (float)i;
        m.q_est.v[i] = 20.0f - (float)i;
    }
    t0 = fc_port_ticks();
    for (i = 0; i < N_CALLS; ++i) {
        m.step = i;
        (void)fc_neighbour_pack(&m, bytes);
    }
    pack_t = fc_port_ticks_between(t0, fc_port_ticks());
    t0 = fc_port_ticks();
    for (i = 0; i < N_CALLS; ++i) (void)fc_auth_sign(&tx, i, (int64_t)i * 10000, bytes, sizeof bytes, tags[i], &heads[i]);
    sign_t = fc_port_ticks_between(t0, fc_port_ticks());
    t0 = fc_port_ticks();
    for (i = 0; i < N_CALLS; ++i) ok += fc_auth_verify(&rx, &heads[i], bytes, sizeof bytes, tags[i], (int64_t)i * 10000) == FC_AUTH_OK;
    verify_t = fc_port_ticks_between(t0, fc_port_ticks());
    printf("bench-auth-arm: Cortex-M4 (QEMU mps2-an386, icount), %u-byte neighbour message, %lu calls each:\n",
           (unsigned)FC_NEIGHBOUR_WIRE_BYTES, (unsigned long)N_CALLS);
    printf("bench-auth-arm:   fc_neighbour_pack %lu, fc_auth_sign %lu, fc_auth_verify %lu instructions per call "
           "(+-%lu)\n",
           (unsigned long)(pack_t * per_tick / N_CALLS), (unsigned long)(sign_t * per_tick / N_CALLS),
           (unsigned long)(verify_t * per_tick / N_CALLS), (unsigned long)(per_tick / N_CALLS + 1u));
    printf("bench-auth-arm:   %lu of %lu verified; sizeof(fc_auth) = %lu bytes\n", (unsigned long)ok,
           (unsigned long)N_CALLS, (unsigned long)sizeof(fc_auth));
    return ok == N_CALLS ? 0 : 1;
}
