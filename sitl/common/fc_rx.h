/*
 * fc_rx: the checked-decode layer every receiver of the SITL bus uses (plant, nodes,
 * logger; sitl/common/PROTOCOL.md "Hostile input"). Any process that can reach a
 * multicast group can send anything, so nothing a datagram says is believed before it
 * is checked:
 *
 *   1. fingerprint: the first 8 bytes are the type's LCM hash;
 *   2. layout: the payload is walked field by field from the type's field table (the
 *      .lcm file, below) with size_t arithmetic: every array count read from the wire
 *      must be >= 0 and its elements must fit in the bytes that remain, every string
 *      length must be >= 1, fit, and end with its NUL, and the walk must end exactly
 *      at the end of the datagram (no truncation, no trailing bytes). Only then does the
 *      lcm-gen decoder run, so its own bounds check (`sizeof(int32_t) * elements`, an
 *      int that overflows for counts near 2^31 / 4) is never reached with a hostile
 *      count;
 *   3. values: for the types a process acts on (commands, sensors, target, neighbour
 *      messages, configurations) every float and double must be finite.
 *
 * What the receiver then judges (a step that cannot be the current one, an id that is
 * not in the run or not addressed to it) is counted with fc_rx_reject(). Each process
 * prints its counters at exit (fc_rx_format) and never stops or waits longer because of
 * a rejected message.
 */
#ifndef FC_RX_H
#define FC_RX_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_MSG_HELLO = 0,
    FC_MSG_READY,
    FC_MSG_COMMAND,
    FC_MSG_TELEMETRY,
    FC_MSG_TRUTH,
    FC_MSG_RUN_INFO,
    FC_MSG_SHUTDOWN,
    FC_MSG_CONFIG,
    FC_MSG_SENSORS,
    FC_MSG_TARGET,
    FC_MSG_NEIGHBOUR,
    FC_MSG_RESEND,
    FC_MSG_COUNT
} fc_msg_type;

/* Why a datagram was not acted upon. */
typedef enum {
    FC_RX_OK = 0,
    FC_RX_FINGERPRINT, /* not the type of its channel */
    FC_RX_TRUNCATED,   /* ends before its last field */
    FC_RX_TRAILING,    /* bytes after its last field */
    FC_RX_LENGTH,      /* an array count or string length that cannot fit (or < 0) */
    FC_RX_NONFINITE,   /* a NaN or infinite float/double where a value is acted upon */
    FC_RX_STEP,        /* a step that cannot be right now (receiver's judgement) */
    FC_RX_ID,          /* an id not in the run / not addressed to this receiver */
    FC_RX_CHANNEL,     /* a channel nobody of the run publishes on this group (logger) */
    FC_RX_NOTAG,       /* shorter than the run key's tag trailer (fc_runkey.h) */
    FC_RX_BADTAG,      /* its trailer is not the run key's tag: untagged, forged, another run's */
    FC_RX_REASONS
} fc_rx_reason;

/* Queue capacity of every subscription of a receiver (LCM's default of 30 lets a
 * flood of junk on one channel crowd out the real messages while a process computes). */
#define FC_RX_QUEUE 16384

typedef struct fc_rx_counts_s {
    uint64_t accepted;
    uint64_t rejected[FC_RX_REASONS]; /* [FC_RX_OK] unused */
} fc_rx_counts;

/* Exact checks 1-3 above; FC_RX_OK or the first reason found. Never reads outside
 * buf[0 .. len). */
fc_rx_reason fc_rx_check(fc_msg_type type, const void *buf, size_t len);

/* fc_rx_check, then the generated decoder into out (a fcswarm_<type>_t of the type);
 * counts the outcome in c (may be NULL). On FC_RX_OK a type with arrays or strings
 * (config, truth, run_info, shutdown) owns heap memory: fc_rx_release(type, out). */
fc_rx_reason fc_rx_decode(fc_msg_type type, const void *buf, size_t len, void *out, fc_rx_counts *c);
void fc_rx_release(fc_msg_type type, void *out);

/* A message that decoded but that the receiver refuses (FC_RX_STEP, FC_RX_ID, ...):
 * moves it from accepted to rejected[reason]. */
void fc_rx_reject(fc_rx_counts *c, fc_rx_reason reason);
void fc_rx_count(fc_rx_counts *c, fc_rx_reason reason); /* a rejection without a decode */

uint64_t fc_rx_total_rejected(const fc_rx_counts *c);
const char *fc_rx_reason_name(fc_rx_reason r); /* "fingerprint", "truncated", ... */
const char *fc_msg_type_name(fc_msg_type t);   /* "command_t", ... */

/* The type published on a channel of the run (FCS_CMD, FCS_SENSORS_3, ...); -1 for any
 * other channel. */
int fc_rx_type_of_channel(const char *channel);

/* "rx accepted=N rejected=M fingerprint=a truncated=b ..." (every reason, in enum
 * order): the exit line of every receiver that refused anything (none: no line),
 * parsed by tests and tools. */
void fc_rx_format(const fc_rx_counts *c, char *out, size_t outlen);

/* Encoded size of a type without variable parts (hello, ready, command, telemetry,
 * sensors, target, neighbour, uav_truth as a nested element): fingerprint included for
 * the top-level types; 0 for the variable types. */
size_t fc_rx_fixed_size(fc_msg_type type);

#ifdef __cplusplus
}
#endif

#endif /* FC_RX_H */
