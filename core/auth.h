/*
 * Message authentication (docs/SECURITY.md): a keyed MAC with the sender's id and a
 * monotonic counter, appended to an LCM message as a fixed trailer, and its verifier with
 * a per-sender replay window. The primitive is libsodium's HMAC-SHA-512-256
 * (crypto_auth_hmacsha512256, multi-part); the tags are compared with crypto_verify_32
 * (constant time). Nothing here is a hand-written MAC.
 *
 * Wire form (the trailer, ARM_AUTH_TRAILER_BYTES = 48, after the encoded message):
 *   offset  0  4 bytes  magic "ARMS"
 *           4  1 byte   version (ARM_AUTH_VERSION)
 *           5  1 byte   sender id (link id, ARM_AUTH_SENDER_*), 0..ARM_AUTH_MAX_SENDERS-1
 *           6  2 bytes  zero
 *           8  8 bytes  counter, big endian, > 0; strictly increasing per sender
 *          16 32 bytes  tag = HMAC-SHA-512-256(key, channel || 0x00 || payload || trailer[0..16))
 * The encoded message itself is unchanged, so every LCM decoder (C, Python, lcm-spy,
 * lcm-logplayer replays, the log tools) reads a signed message as before: LCM decoders
 * stop at the end of their type and ignore trailing bytes. The channel name is covered, so
 * a message cannot be moved to another channel (ROBOT_CMD_1 as ROBOT_CMD_2).
 *
 * Counter: the signer uses max(previous + 1, wall clock in us), so a restarted sender with
 * the same key continues above its old counters (as MAVLink 2's timestamp). The verifier
 * keeps, per sender, the ARM_AUTH_WINDOW highest counters accepted: a counter above the
 * lowest of them that is not one of them is accepted (reordering within the window);
 * one already accepted is a replay; one at or below the window is stale. The first message
 * of a sender is accepted only when its counter is not older than max_age_us by the
 * verifier's wall clock (0 turns this off: offline replay of a log), which keeps an old
 * recording of the same mission out of a receiver that starts (or restarts) late.
 *
 * No allocation, no hidden state: the caller owns the structs; the key is wiped by
 * arm_auth_*_wipe. libsodium must be initialised (arm_auth_init) before any other call.
 * Not thread-safe per struct.
 */
#ifndef ARM_AUTH_H
#define ARM_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/arm_common.h"

#define ARM_AUTH_KEY_BYTES          32 /* crypto_auth_hmacsha512256_KEYBYTES */
#define ARM_AUTH_TAG_BYTES          32 /* crypto_auth_hmacsha512256_BYTES */
#define ARM_AUTH_HEADER_BYTES       16 /* magic, version, sender, zero, counter */
#define ARM_AUTH_TRAILER_BYTES      48 /* header + tag */
#define ARM_AUTH_VERSION            1
#define ARM_AUTH_MAX_SENDERS        32  /* sender ids 0..31 (a uint32_t mask of allowed ones) */
#define ARM_AUTH_WINDOW             64  /* counters remembered per sender (reordering window) */
#define ARM_AUTH_KEY_FILE_MAX       256 /* bytes read from a key file at most */
#define ARM_AUTH_DEFAULT_MAX_AGE_US 60000000LL /* first message of a sender: <= 60 s old */

/* Sender (link) ids: one per process role. */
#define ARM_AUTH_SENDER_SIM      1  /* TEAM_STATE, ROBOT_STATE_<i>, MISSION_EVENT, SUMMARY */
#define ARM_AUTH_SENDER_PLANNER  2  /* PLAN */
#define ARM_AUTH_SENDER_ROBOT0   16 /* firmware of robot i (1..9): 16 + i, ROBOT_CMD_<i> */
#define ARM_AUTH_SENDER_ROBOT(i) (ARM_AUTH_SENDER_ROBOT0 + (i))
#define ARM_AUTH_BIT(id)         ((uint32_t)1u << (id))

/* The sender allowed on channel (lcm_types/channels.h): TEAM_STATE, ROBOT_STATE_<i>,
 * MISSION_EVENT, MISSION_SUMMARY the sim; PLAN the planner; ROBOT_CMD_<i> firmware i.
 * -1 for any other channel. */
int arm_auth_channel_sender(const char *channel);

/* Why a message was refused; ARM_AUTH_OK accepts it. Counted per reason by receivers. */
typedef enum arm_auth_verdict {
    ARM_AUTH_OK = 0,
    ARM_AUTH_MISSING = 1,        /* no trailer: unsigned, truncated, bad magic or version */
    ARM_AUTH_UNKNOWN_SENDER = 2, /* sender id not allowed on this channel */
    ARM_AUTH_BAD_MAC = 3,        /* tag does not match (another key, altered bytes) */
    ARM_AUTH_REPLAYED = 4,       /* counter already accepted from this sender */
    ARM_AUTH_STALE = 5,          /* counter below the window, or a first message too old */
    ARM_AUTH_N_VERDICTS = 6
} arm_auth_verdict_t;

/* Short name of a verdict: "ok", "missing", "unknown_sender", "bad_mac", "replayed",
 * "stale" ("?" outside the enum); the names of the summary's counters. */
const char *arm_auth_verdict_name(int v);

typedef struct arm_auth_key {
    uint8_t bytes[ARM_AUTH_KEY_BYTES];
} arm_auth_key_t;

/* sodium_init once per process. ARM_OK or ARM_ERR_STATE (libsodium cannot start). */
int arm_auth_init(void);

/* Wall clock (CLOCK_REALTIME), us since the epoch: the counters' and the max age's clock. */
uint64_t arm_auth_wall_us(void);

/* Key from text: exactly 64 hex digits, optionally followed by one newline (LF or CRLF).
 * ARM_OK or ARM_ERR_PARSE (err says why). */
int arm_auth_key_from_hex(arm_auth_key_t *k, const char *text, size_t len, char *err,
                          size_t errlen);

/* Key from file path: a regular file owned by the effective user, with no permission for
 * group or others (mode 0600 or 0400), holding the hex text above. Checked on the opened
 * descriptor (fstat), so the file checked is the file read. ARM_OK, ARM_ERR_IO (cannot
 * open or read), ARM_ERR_INVALID (not a regular file, another owner, a mode that lets
 * others read or write: err says which and the chmod to run), ARM_ERR_PARSE (content). */
int arm_auth_key_load(arm_auth_key_t *k, const char *path, char *err, size_t errlen);

/* Zero the key (sodium_memzero). NULL-safe. */
void arm_auth_key_wipe(arm_auth_key_t *k);

/* ---- signing -------------------------------------------------------------------------- */

typedef struct arm_auth_signer {
    arm_auth_key_t key;
    uint8_t sender;      /* this process's sender id */
    uint64_t counter;    /* the last counter used, 0 none */
    int64_t signed_msgs; /* messages signed */
} arm_auth_signer_t;

/* ARM_OK, ARM_ERR_INVALID (NULL), ARM_ERR_RANGE (sender id >= ARM_AUTH_MAX_SENDERS). */
int arm_auth_signer_init(arm_auth_signer_t *s, const arm_auth_key_t *k, int sender);

/* Append the trailer for message buf[0..len) on channel to buf: the counter is
 * max(s->counter + 1, now_us). buf must hold len + ARM_AUTH_TRAILER_BYTES <= cap bytes.
 * Returns the signed length (> 0) or ARM_ERR_CAPACITY / ARM_ERR_INVALID. */
int arm_auth_sign(arm_auth_signer_t *s, const char *channel, uint8_t *buf, size_t len, size_t cap,
                  uint64_t now_us);

void arm_auth_signer_wipe(arm_auth_signer_t *s);

/* ---- verifying ------------------------------------------------------------------------ */

typedef struct arm_auth_stream {
    int n;                          /* counters remembered, 0..ARM_AUTH_WINDOW */
    uint64_t seen[ARM_AUTH_WINDOW]; /* the n highest accepted, ascending */
} arm_auth_stream_t;

typedef struct arm_auth_verifier {
    arm_auth_key_t key;
    int64_t max_age_us; /* first message of a sender; 0: any age (offline) */
    arm_auth_stream_t stream[ARM_AUTH_MAX_SENDERS];
    int64_t counts[ARM_AUTH_N_VERDICTS]; /* messages per verdict (ARM_AUTH_OK: accepted) */
} arm_auth_verifier_t;
/* Footprint: about 16.7 KiB (32 senders x 64 counters x 8 bytes). */

/* max_age_us >= 0 (ARM_AUTH_DEFAULT_MAX_AGE_US for live processes, 0 for logs).
 * ARM_OK, ARM_ERR_INVALID, ARM_ERR_RANGE. */
int arm_auth_verifier_init(arm_auth_verifier_t *v, const arm_auth_key_t *k, int64_t max_age_us);

/* Check one received message data[0..len) of channel: the trailer, the sender against
 * allowed (a mask of ARM_AUTH_BIT(id)), the tag, the counter against the sender's window
 * and, for a sender's first message, against now_us - max_age_us. On ARM_AUTH_OK the
 * counter is recorded and *payload_len (may be NULL) is len - ARM_AUTH_TRAILER_BYTES, the
 * encoded message to decode; *sender (may be NULL) is the sender id when the trailer was
 * readable (else -1). Every call is counted in v->counts[verdict]. Nothing is recorded for
 * a refused message. */
arm_auth_verdict_t arm_auth_verify(arm_auth_verifier_t *v, const char *channel, const uint8_t *data,
                                   size_t len, uint32_t allowed, uint64_t now_us,
                                   size_t *payload_len, int *sender);

/* Messages refused, all reasons. */
int64_t arm_auth_rejected(const arm_auth_verifier_t *v);

/* Forget every sender's window (the counts stay): a process that takes a new key. */
void arm_auth_verifier_reset(arm_auth_verifier_t *v);

void arm_auth_verifier_wipe(arm_auth_verifier_t *v);

#endif /* ARM_AUTH_H */
