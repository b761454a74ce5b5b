"""The per-run key of a multi-process run (sitl/common/fc_runkey.h, PROTOCOL.md "The run
key"): 32 random bytes made by the launcher for each run, handed to every process it
starts through an inherited pipe (`--run-key-fd N`: only the descriptor's number is on
the command line; the child reads the 32 bytes and closes it). The key is kept in the
launcher's memory only: never on a command line, in an environment, a log, launch.json or
metrics.json.

Every datagram of the SITL's own channels (all but the neighbour messages FCS_NBR_*) is
LCM's payload followed by tag(channel, payload) = BLAKE2s-128 keyed with the run key over
channel || 0x00 || payload. Python's hashlib BLAKE2s is the reference implementation's,
so tag() here equals the processes' fc_runkey_tag.
"""

import hashlib
import hmac
import os

KEY_BYTES = 32
TAG_BYTES = 16
OPTION = "--run-key-fd"
UNCOVERED_PREFIX = "FCS_NBR_"  # neighbour messages: the swarm key's signature (they model the radio)


def new_key():
    """32 bytes from the kernel's CSPRNG (getrandom)."""
    return os.urandom(KEY_BYTES)


def covers(channel):
    return not channel.startswith(UNCOVERED_PREFIX)


def tag(key, channel, payload):
    return hashlib.blake2s(channel.encode() + b"\0" + bytes(payload), digest_size=TAG_BYTES, key=key).digest()


def tagged(key, channel, payload):
    """payload with its trailer (unchanged on a channel the run key does not cover)."""
    return bytes(payload) + tag(key, channel, payload) if covers(channel) else bytes(payload)


def untag(key, channel, data):
    """The payload of a received datagram whose trailer is the key's tag, else None (on a
    channel the run key does not cover: data itself)."""
    if not covers(channel):
        return bytes(data)
    if len(data) < TAG_BYTES:
        return None
    payload, t = bytes(data[:-TAG_BYTES]), bytes(data[-TAG_BYTES:])
    return payload if hmac.compare_digest(t, tag(key, channel, payload)) else None


def key_pipe(key):
    """The read end of a pipe that holds key (and is closed for writing: the child reads
    32 bytes, then end of file). The caller passes it to one child (pass_fds) and closes
    it after the start. A pipe holds far more than 32 bytes: the write never blocks."""
    r, w = os.pipe()
    try:
        os.write(w, key)
    finally:
        os.close(w)
    return r


__all__ = ["KEY_BYTES", "OPTION", "TAG_BYTES", "covers", "key_pipe", "new_key", "tag", "tagged", "untag"]
