/*
 * The authentication step of every receive and send path (docs/SECURITY.md): one endpoint
 * per process, built from its command line (--key FILE, --insecure, --replay), that
 * verifies each received message before anything decodes it and signs each message it
 * publishes. The sim, the planner and the firmware call it first in their LCM handlers
 * and last before lcm_publish; the MAC itself is core/auth.h.
 *
 * Modes:
 *   signed    (--key FILE) every message published is signed with the process's sender
 *             id; every message received must carry a valid tag of the channel's one
 *             sender (arm_auth_channel_sender), a counter inside the sender's window, and,
 *             for a sender's first message, be at most max_age_us old.
 *   replay    (--key FILE --replay) for a process fed from a recorded log: received
 *             messages are verified with the mission's key but their age is not checked;
 *             nothing it publishes is signed, so no live process (robot or sim) acts on it.
 *   insecure  (--insecure) nothing is signed or verified, as before this module; the
 *             processes say so on stderr and the sim's summary records it.
 * Neither --key nor --insecure is a usage error: unsigned operation is never a default.
 *
 * A refused message is counted per reason (counts(), the closing lines, the sim's summary)
 * and must not be used at all: the caller returns from its handler. The caller logs the
 * refusal through its own rate-limited log (at most one line a second).
 * No allocation; the struct (about 17 KiB) is the caller's, static storage is fine.
 */
#ifndef ARM_MSG_AUTH_H
#define ARM_MSG_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/auth.h"

typedef enum arm_msg_auth_mode {
    ARM_MSG_AUTH_SIGNED = 0,
    ARM_MSG_AUTH_REPLAY = 1,
    ARM_MSG_AUTH_INSECURE = 2
} arm_msg_auth_mode_t;

typedef struct arm_msg_auth_settings {
    const char *key_path; /* --key FILE (mode 0600); NULL only with insecure */
    bool insecure;        /* --insecure */
    bool replay;          /* --replay: verify any age, sign nothing */
    int64_t max_age_us;   /* first message of a sender; default ARM_AUTH_DEFAULT_MAX_AGE_US */
} arm_msg_auth_settings_t;

typedef struct arm_msg_auth {
    arm_msg_auth_mode_t mode;
    int sender; /* this process's sender id */
    arm_auth_signer_t signer;
    arm_auth_verifier_t verifier; /* counts per verdict: verifier.counts */
    int64_t unchecked;            /* insecure: messages taken without a check */
} arm_msg_auth_t;

void arm_msg_auth_default_settings(arm_msg_auth_settings_t *s);

/* Exactly one of key_path and insecure; replay needs key_path; max_age_us >= 0.
 * ARM_OK or ARM_ERR_INVALID with err naming the options. */
int arm_msg_auth_validate_settings(const arm_msg_auth_settings_t *s, char *err, size_t errlen);

/* Command-line entries for the shared option parser (core/cli.h): put
 * ARM_MSG_AUTH_CLI_OPTIONS (--key FILE, --insecure) and, in a program that reads a recorded
 * log, ARM_MSG_AUTH_CLI_REPLAY (--replay) into the long options table and hand every id the
 * parser returns to arm_msg_auth_cli_option: true when it was one of these (recorded in s). */
enum { ARM_MSG_AUTH_OPT_KEY = 0x4100, ARM_MSG_AUTH_OPT_INSECURE, ARM_MSG_AUTH_OPT_REPLAY };
#define ARM_MSG_AUTH_CLI_OPTIONS                                         \
    { "key", 1 /* required_argument */, NULL, ARM_MSG_AUTH_OPT_KEY }, {  \
        "insecure", 0 /* no_argument */, NULL, ARM_MSG_AUTH_OPT_INSECURE \
    }
#define ARM_MSG_AUTH_CLI_REPLAY \
    { "replay", 0 /* no_argument */, NULL, ARM_MSG_AUTH_OPT_REPLAY }
bool arm_msg_auth_cli_option(arm_msg_auth_settings_t *s, int id, const char *arg);

/* Validate s, start libsodium, load the key (core/auth.h: mode 0600 enforced) and set the
 * process's sender id. ARM_OK, or the error with err saying why (the key file's name, its
 * mode and the chmod to run). */
int arm_msg_auth_init(arm_msg_auth_t *a, const arm_msg_auth_settings_t *s, int sender, char *err,
                      size_t errlen);

/* The receive path's first step for data[0..len) on channel: ARM_AUTH_OK with
 * *payload_len the encoded message's length (insecure: len, unchecked), else the reason,
 * counted; *sender_out (may be NULL) the trailer's sender id or -1. now: the wall clock. */
arm_auth_verdict_t arm_msg_auth_recv(arm_msg_auth_t *a, const char *channel, const void *data,
                                     size_t len, size_t *payload_len, int *sender_out);

/* The send path's last step: sign buf[0..len) (capacity cap) in place. Returns the length
 * to publish: len + ARM_AUTH_TRAILER_BYTES when signed, len in replay and insecure modes;
 * a negative arm_err_t when buf is too small. A repeat is sealed again (a new counter). */
int arm_msg_auth_seal(arm_msg_auth_t *a, const char *channel, uint8_t *buf, size_t len, size_t cap);

/* "signed", "replay" or "insecure". */
const char *arm_msg_auth_mode_name(const arm_msg_auth_t *a);

/* Messages refused, all reasons. */
int64_t arm_msg_auth_rejected(const arm_msg_auth_t *a);

/* "auth signed: accepted N, refused missing N, unknown_sender N, bad_mac N, replayed N,
 * stale N" (the closing lines of the three programs). Returns snprintf's value. */
int arm_msg_auth_format(const arm_msg_auth_t *a, char *buf, size_t n);

/* {"mode": "signed", "accepted": N, "missing": N, ...}: the sim's summary. */
int arm_msg_auth_json(const arm_msg_auth_t *a, char *buf, size_t n);

/* Wipe the key material (NULL-safe). */
void arm_msg_auth_destroy(arm_msg_auth_t *a);

#endif /* ARM_MSG_AUTH_H */
