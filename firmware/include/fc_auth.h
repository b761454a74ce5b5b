/*
 * auth: authentication of the neighbour link (issue 10). Every neighbour message is
 * sent with a 128-bit tag, BLAKE2s-128 keyed with the SENDER's 32-byte key (fc_blake2s.h),
 * over a fixed header (sender id, boot epoch, step, timestamp) and the message's bytes as
 * encoded; a receiver knows the keys of the UAVs it hears (its neighbour list), checks
 * the tag in constant time, then the message's freshness and its place in the sender's
 * replay window:
 *   - a sender's epoch is its boot counter, incremented in non-volatile memory at every
 *     boot before its first message: a rebooted sender (new epoch, steps from 0) is
 *     accepted at once, its messages of an earlier boot never again;
 *   - within an epoch, the newest accepted step N and a window of FC_AUTH_WINDOW steps
 *     behind it: a step newer than N moves the window, an older step inside it is
 *     accepted once (the reordering the network allows), anything older is a replay;
 *   - the timestamp (GNSS time, the common time base of the swarm) must be within
 *     max_skew_us of the receiver's own time: after a reboot of the RECEIVER, whose
 *     windows are then empty, a recorded message of an earlier epoch is too old.
 * Per-sender keys: a captured UAV gives away its own key and those of the UAVs it hears,
 * not the swarm's (fc_auth_derive_key: the ground derives them from one master secret
 * that never flies).
 *
 * No heap, no I/O, no globals; state in the caller-owned fc_auth. Keys are wiped by
 * fc_auth_wipe.
 */
#ifndef FC_AUTH_H
#define FC_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fc_blake2s.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_AUTH_KEY_BYTES 32
#define FC_AUTH_TAG_BYTES 16
#define FC_AUTH_HEADER_BYTES 18 /* id u16, epoch u32, step u32, timestamp i64; little-endian */
#define FC_AUTH_WINDOW 64       /* steps of reordering accepted behind the newest */
#ifndef FC_AUTH_MAX_PEERS
#define FC_AUTH_MAX_PEERS 8     /* = FC_MAX_NEIGHBOURS: the senders a UAV hears */
#endif

typedef enum {
    FC_AUTH_OK = 0,
    FC_AUTH_BAD_TAG,        /* the tag does not match: forged, corrupted, or another key */
    FC_AUTH_REPLAY,         /* a step already accepted, or older than the window */
    FC_AUTH_OLD_EPOCH,      /* a message of an earlier boot of its sender */
    FC_AUTH_STALE,          /* timestamp farther than max_skew_us from the receiver's time */
    FC_AUTH_UNKNOWN_SENDER, /* no key for this sender id */
    FC_AUTH_MALFORMED,      /* NULL pointers, an over-long payload */
    FC_AUTH_N_RESULTS
} fc_auth_result;

typedef struct {
    uint16_t sender;   /* the UAV that sent the message */
    uint32_t epoch;    /* its boot counter */
    uint32_t step;     /* its step k */
    int64_t time_us;   /* its time of sending, microseconds of the swarm's time base */
} fc_auth_header;

typedef struct {
    uint16_t id;
    uint8_t key[FC_AUTH_KEY_BYTES];
} fc_auth_peer;

typedef struct {
    uint16_t id;
    uint8_t key[FC_AUTH_KEY_BYTES];
    fc_blake2s_state keyed; /* BLAKE2s-128 with key, its key block absorbed: copied per message */
    bool seen;        /* a message has been accepted */
    uint32_t epoch;   /* of the newest accepted message */
    uint32_t newest;  /* its step */
    uint64_t window;  /* bit i: step newest - i accepted */
} fc_auth_sender;

typedef struct {
    uint16_t id;                      /* this UAV */
    uint32_t epoch;                   /* this boot */
    uint8_t key[FC_AUTH_KEY_BYTES];   /* this UAV's own key (it signs with it) */
    fc_blake2s_state keyed;           /* its keyed state (fc_auth_sender.keyed) */
    int64_t max_skew_us;              /* freshness bound (> 0) */
    int n_peers;
    fc_auth_sender peer[FC_AUTH_MAX_PEERS];
    uint32_t rejected[FC_AUTH_N_RESULTS]; /* count per result (FC_AUTH_OK: accepted) */
} fc_auth;

/* Sets up this UAV's authentication: its id and boot epoch, its own key, the keys of the
 * n senders it hears (distinct ids, n <= FC_AUTH_MAX_PEERS), the freshness bound.
 * Returns 0, or -1 (and a zeroed a) for invalid arguments. */
int fc_auth_init(fc_auth *a, uint16_t id, uint32_t epoch, const uint8_t key[FC_AUTH_KEY_BYTES],
                 const fc_auth_peer *peers, int n, int64_t max_skew_us);

/* The tag of this UAV's message: header (sender = a->id, epoch = a->epoch, the step and
 * time given) and payload. Returns 0, or -1 for NULL pointers. */
int fc_auth_sign(const fc_auth *a, uint32_t step, int64_t time_us, const uint8_t *payload, size_t len,
                 uint8_t tag[FC_AUTH_TAG_BYTES], fc_auth_header *header_out);

/* Checks a received message at the receiver's time now_us: tag, then freshness and
 * replay; the sender's window moves only for an accepted message. Counts the result. */
fc_auth_result fc_auth_verify(fc_auth *a, const fc_auth_header *h, const uint8_t *payload, size_t len,
                              const uint8_t tag[FC_AUTH_TAG_BYTES], int64_t now_us);

/* fc_auth_verify without the tag: unknown sender, freshness and the replay window, counted
 * the same way. Only for a transport that cannot forge or alter a message (a simulation
 * passing the sender's own bytes in memory, where every tag would match): the same result
 * as fc_auth_verify on a correctly tagged message, without its two compressions. */
fc_auth_result fc_auth_admit(fc_auth *a, const fc_auth_header *h, int64_t now_us);

/* Forgets every sender's window (what a receiver's reboot does), keeping the keys. */
void fc_auth_reset_windows(fc_auth *a);

/* Key of UAV id derived from the swarm's master secret: BLAKE2s-256 keyed with the
 * master over "fcswarm-uav-key" || id (little-endian u16). For the ground: the master
 * never flies. Returns 0, or -1 for NULL pointers. */
int fc_auth_derive_key(const uint8_t master[FC_AUTH_KEY_BYTES], uint16_t id, uint8_t key[FC_AUTH_KEY_BYTES]);

/* Zeroes every key and window (before the memory is reused). */
void fc_auth_wipe(fc_auth *a);

const char *fc_auth_result_name(fc_auth_result r);

#ifdef __cplusplus
}
#endif

#endif /* FC_AUTH_H */
