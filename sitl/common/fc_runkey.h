/*
 * fc_runkey: the per-run key of the multi-process SITL and the tag trailer of its own
 * datagrams (sitl/common/PROTOCOL.md, "The run key").
 *
 * The launcher makes 32 random bytes per run and hands them to every process it starts
 * through an inherited pipe (`--run-key-fd N`: only the descriptor's number is on the
 * command line; the process reads 32 bytes and closes it). Every datagram a process
 * publishes on a channel of the SITL's own (everything but the neighbour messages
 * FCS_NBR_*, which model the radio and carry the swarm key's signature, fc_auth.h) is
 * LCM's payload followed by a 16-byte trailer:
 *
 *     tag = BLAKE2s-128 keyed with the run key over  channel || 0x00 || payload
 *
 * (firmware/src/blake2s.c). Every receiver checks the trailer before fc_rx's layout
 * check and before any generated decoder, and hands on the payload without it; a
 * datagram too short to carry one (FC_RX_NOTAG) or whose trailer is not the run key's
 * tag (FC_RX_BADTAG: untagged, forged, or another run's) is dropped and counted. The
 * tag is transport only: never logged (the log holds the payloads the batch writes).
 * Without a run key (a hand-started process) nothing is tagged or checked and the
 * process says so once on stderr.
 */
#ifndef FC_RUNKEY_H
#define FC_RUNKEY_H

#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "fc_rx.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_RUNKEY_BYTES 32
#define FC_RUNKEY_TAG 16

/* Reads the key from descriptor fd (exactly 32 bytes, then end of file) and closes fd.
 * 0, or -1 with a one-line message in err (which never holds key material). */
int fc_runkey_read_fd(int fd, char *err, size_t errlen);
/* "--run-key-fd N" from argv: the option's value, or -1 when absent; -2 on a bad value. */
int fc_runkey_fd_arg(const char *value);
/* Sets the process's run key (the tests); key NULL clears it. */
void fc_runkey_set(const uint8_t key[FC_RUNKEY_BYTES]);
int fc_runkey_active(void);
/* When no key is set: says once on stderr that `who`'s SITL traffic is unauthenticated. */
void fc_runkey_note_unauthenticated(const char *who);

/* True for the channels the run key covers (all but FCS_NBR_*). */
int fc_runkey_covers(const char *channel);
/* tag of channel || 0 || payload under the run key (the key must be set). */
void fc_runkey_tag(const char *channel, const void *payload, size_t len, uint8_t tag[FC_RUNKEY_TAG]);
/* buf holds len payload bytes and room for FC_RUNKEY_TAG more: appends the trailer when
 * a key is set and it covers channel. Returns the datagram's payload length. */
size_t fc_runkey_seal(const char *channel, uint8_t *buf, size_t len);
/* A received payload (trailer included) of a covered channel: FC_RX_OK with *inner_len =
 * len - 16 when the trailer is the tag, else FC_RX_NOTAG / FC_RX_BADTAG. Without a key, or
 * on a channel it does not cover: FC_RX_OK, *inner_len = len. Constant-time comparison. */
fc_rx_reason fc_runkey_check(const char *channel, const void *payload, size_t len, size_t *inner_len);

/* lcm_publish of payload + trailer (only payload without a key or on FCS_NBR_*). Returns
 * lcm_publish's value, or -1 when the datagram would not fit. */
int fc_runkey_publish(lcm_t *l, const char *channel, const void *payload, size_t len);

/* A generated type's publish with the trailer: encodes into a buffer of the process's
 * one publishing thread, then fc_runkey_publish. T is the type's C name. */
#define FC_RUNKEY_PUBLISH(T, l, channel, msg)                                                        \
    fc_runkey_publish_encoded((l), (channel), fc_runkey_buffer(),                                   \
                              T##_encode(fc_runkey_buffer(), 0, (int)FC_RUNKEY_MAX_PAYLOAD, (msg)))
#define FC_RUNKEY_MAX_PAYLOAD (1u << 22) /* run_info carries the scenario: LCM fragments it */
uint8_t *fc_runkey_buffer(void);
/* n < 0 (the encoder failed: the message does not fit): -1, nothing published. */
int fc_runkey_publish_encoded(lcm_t *l, const char *channel, const uint8_t *buf, int n);

#ifdef __cplusplus
}
#endif

#endif /* FC_RUNKEY_H */
