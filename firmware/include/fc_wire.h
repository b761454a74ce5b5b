/*
 * wire: the one canonical byte layout of the neighbour message (fc_neighbour_msg), the
 * bytes fc_auth signs and verifies (fc_auth.h), so that an autopilot without LCM tags
 * exactly what the SITL tags. Little-endian, no padding, FC_NEIGHBOUR_WIRE_BYTES long:
 *   offset 0  id      u16
 *          2  step    u32
 *          6  valid   u8 (0 or 1)
 *          7  p_est, q_est, h, h_dot, e_p, e_q, q_est_dot, h_ddot, e_q_dot:
 *             27 x IEEE-754 binary32 (their bits, x y z)
 * A transport may carry the message in any encoding (the SITL's neighbour_t); the tag is
 * over this layout of the decoded values, so any change of a field changes the bytes.
 *
 * No heap, no I/O, no globals.
 */
#ifndef FC_WIRE_H
#define FC_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "fc_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_NEIGHBOUR_WIRE_FLOATS 27
#define FC_NEIGHBOUR_WIRE_BYTES (2 + 4 + 1 + 4 * FC_NEIGHBOUR_WIRE_FLOATS) /* 115 */

/* m -> out (every byte written). Returns FC_NEIGHBOUR_WIRE_BYTES, or 0 for NULL pointers. */
size_t fc_neighbour_pack(const fc_neighbour_msg *m, uint8_t out[FC_NEIGHBOUR_WIRE_BYTES]);

/* The inverse: returns 0, or -1 for NULL pointers or a valid byte other than 0/1 (m is
 * then zeroed). fc_neighbour_unpack(fc_neighbour_pack(m)) == m, bit for bit. */
int fc_neighbour_unpack(const uint8_t in[FC_NEIGHBOUR_WIRE_BYTES], fc_neighbour_msg *m);

#ifdef __cplusplus
}
#endif

#endif /* FC_WIRE_H */
