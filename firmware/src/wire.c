/* wire (fc_wire.h): the canonical little-endian layout of the neighbour message. */
#include "fc_wire.h"

#include <stddef.h>

typedef union {
    float f;
    uint32_t u;
} fc_wire_bits; /* C99 6.5.2.3: reading the other member gives the same bits */

static void fc_wire_put32(uint8_t *p, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i) p[i] = (uint8_t)((v >> (8 * i)) & 0xffu);
}

static uint32_t fc_wire_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The vector fields in wire order (fc_wire.h). */
static const size_t fc_wire_vectors[FC_NEIGHBOUR_WIRE_FLOATS / 3] = {
    offsetof(fc_neighbour_msg, p_est), offsetof(fc_neighbour_msg, q_est), offsetof(fc_neighbour_msg, h),
    offsetof(fc_neighbour_msg, h_dot), offsetof(fc_neighbour_msg, e_p),   offsetof(fc_neighbour_msg, e_q),
    offsetof(fc_neighbour_msg, q_est_dot), offsetof(fc_neighbour_msg, h_ddot),
    offsetof(fc_neighbour_msg, e_q_dot)};

size_t fc_neighbour_pack(const fc_neighbour_msg *m, uint8_t out[FC_NEIGHBOUR_WIRE_BYTES])
{
    int i;
    uint8_t *p = out + 7;
    if (m == 0 || out == 0) return 0u;
    out[0] = (uint8_t)(m->id & 0xffu);
    out[1] = (uint8_t)(m->id >> 8);
    fc_wire_put32(out + 2, m->step);
    out[6] = m->valid ? 1u : 0u;
    for (i = 0; i < FC_NEIGHBOUR_WIRE_FLOATS / 3; ++i) {
        const fc_vec3 *v = (const fc_vec3 *)(const void *)((const uint8_t *)m + fc_wire_vectors[i]);
        int j;
        for (j = 0; j < 3; ++j) {
            fc_wire_bits b;
            b.f = v->v[j];
            fc_wire_put32(p, b.u);
            p += 4;
        }
    }
    return FC_NEIGHBOUR_WIRE_BYTES;
}

int fc_neighbour_unpack(const uint8_t in[FC_NEIGHBOUR_WIRE_BYTES], fc_neighbour_msg *m)
{
    const uint8_t *p = in + 7;
    int i;
    if (m == 0) return -1;
    {
        fc_neighbour_msg zero = {0};
        *m = zero;
    }
    if (in == 0 || in[6] > 1u) return -1;
    m->id = (uint16_t)(in[0] | (in[1] << 8));
    m->step = fc_wire_get32(in + 2);
    m->valid = in[6] == 1u;
    for (i = 0; i < FC_NEIGHBOUR_WIRE_FLOATS / 3; ++i) {
        fc_vec3 *v = (fc_vec3 *)(void *)((uint8_t *)m + fc_wire_vectors[i]);
        int j;
        for (j = 0; j < 3; ++j) {
            fc_wire_bits b;
            b.u = fc_wire_get32(p);
            v->v[j] = b.f;
            p += 4;
        }
    }
    return 0;
}
