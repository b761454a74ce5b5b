/*
 * fc_keyfile: the swarm's key file (scenario [network] key_file, or --key-file), read by
 * every process that signs or verifies neighbour messages (fcswarm-node, fcswarm-batch)
 * and checked by the scenario loader. A text file:
 *
 *   # comments and blank lines anywhere
 *   format = fcswarm-key-1
 *   master = <64 hex digits: the swarm's 32-byte master secret>
 *
 * Each UAV's key is fc_auth_derive_key(master, id) (firmware/include/fc_auth.h); on an
 * aircraft only its own key and its neighbours' would be loaded (docs/firmware.md,
 * "Authentication"). An error names the file and line and never quotes the line (it may
 * hold key material).
 */
#ifndef FC_KEYFILE_H
#define FC_KEYFILE_H

#include <stddef.h>
#include <stdint.h>

#include "fc_auth.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_KEYFILE_FORMAT "fcswarm-key-1"
#define FC_KEYFILE_MAX_BYTES 4096 /* a key file is a few lines */

/* Reads path into master. Returns 0, or -1 with "path:line: message" (or "path: message")
 * in err; master is then zeroed. */
int fc_keyfile_load(const char *path, uint8_t master[FC_AUTH_KEY_BYTES], char *err, size_t errlen);

/* Zeroes n bytes of key material in a way the compiler keeps. */
void fc_keyfile_wipe(void *p, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* FC_KEYFILE_H */
