/*
 * The authentication step of the receive and send paths: see msg/msg_auth.h.
 */
#include "msg/msg_auth.h"

#include <stdio.h>
#include <string.h>

void arm_msg_auth_default_settings(arm_msg_auth_settings_t *s) {
    memset(s, 0, sizeof *s);
    s->max_age_us = ARM_AUTH_DEFAULT_MAX_AGE_US;
}

int arm_msg_auth_validate_settings(const arm_msg_auth_settings_t *s, char *err, size_t errlen) {
    const char *why = NULL;
    if (!s)
        why = "auth settings: NULL";
    else if (!s->key_path && !s->insecure)
        why = "--key FILE is required (the mission's key, mode 0600); --insecure runs "
              "unsigned, accepting any message from anyone on the LCM network";
    else if (s->key_path && s->insecure)
        why = "--key and --insecure exclude each other";
    else if (s->replay && !s->key_path)
        why = "--replay needs --key FILE (the recorded mission's key)";
    else if (s->max_age_us < 0)
        why = "auth settings: max_age_us must be >= 0";
    if (why && err && errlen > 0) snprintf(err, errlen, "%s", why);
    return why ? ARM_ERR_INVALID : ARM_OK;
}

bool arm_msg_auth_cli_option(arm_msg_auth_settings_t *s, int id, const char *arg) {
    switch (id) {
    case ARM_MSG_AUTH_OPT_INSECURE: s->insecure = true; return true;
    case ARM_MSG_AUTH_OPT_REPLAY: s->replay = true; return true;
    case ARM_MSG_AUTH_OPT_KEY: s->key_path = arg; return true;
    default: return false;
    }
}

int arm_msg_auth_init(arm_msg_auth_t *a, const arm_msg_auth_settings_t *s, int sender, char *err,
                      size_t errlen) {
    if (!a) return ARM_ERR_INVALID;
    memset(a, 0, sizeof *a);
    int rc = arm_msg_auth_validate_settings(s, err, errlen);
    if (rc != ARM_OK) return rc;
    a->sender = sender;
    if (s->insecure) {
        a->mode = ARM_MSG_AUTH_INSECURE;
        return ARM_OK;
    }
    if (arm_auth_init() != ARM_OK) {
        snprintf(err, errlen, "libsodium cannot start");
        return ARM_ERR_STATE;
    }
    arm_auth_key_t k;
    rc = arm_auth_key_load(&k, s->key_path, err, errlen);
    if (rc != ARM_OK) return rc;
    a->mode = s->replay ? ARM_MSG_AUTH_REPLAY : ARM_MSG_AUTH_SIGNED;
    rc = arm_auth_signer_init(&a->signer, &k, sender);
    if (rc == ARM_OK) rc = arm_auth_verifier_init(&a->verifier, &k, s->replay ? 0 : s->max_age_us);
    arm_auth_key_wipe(&k);
    if (rc != ARM_OK) snprintf(err, errlen, "auth: sender id %d out of range", sender);
    return rc;
}

arm_auth_verdict_t arm_msg_auth_recv(arm_msg_auth_t *a, const char *channel, const void *data,
                                     size_t len, size_t *payload_len, int *sender_out) {
    if (a->mode == ARM_MSG_AUTH_INSECURE) {
        a->unchecked++;
        if (payload_len) *payload_len = len;
        if (sender_out) *sender_out = -1;
        return ARM_AUTH_OK;
    }
    const int s = arm_auth_channel_sender(channel);
    const uint32_t allowed = s >= 0 ? ARM_AUTH_BIT(s) : 0;
    return arm_auth_verify(&a->verifier, channel, data, len, allowed, arm_auth_wall_us(),
                           payload_len, sender_out);
}

int arm_msg_auth_seal(arm_msg_auth_t *a, const char *channel, uint8_t *buf, size_t len,
                      size_t cap) {
    if (len > cap || len > (size_t)INT32_MAX) return ARM_ERR_CAPACITY;
    if (a->mode != ARM_MSG_AUTH_SIGNED) return (int)len;
    return arm_auth_sign(&a->signer, channel, buf, len, cap, arm_auth_wall_us());
}

const char *arm_msg_auth_mode_name(const arm_msg_auth_t *a) {
    static const char *names[] = { "signed", "replay", "insecure" };
    return a && a->mode >= 0 && a->mode <= ARM_MSG_AUTH_INSECURE ? names[a->mode] : "?";
}

int64_t arm_msg_auth_rejected(const arm_msg_auth_t *a) {
    return a ? arm_auth_rejected(&a->verifier) : 0;
}

int arm_msg_auth_format(const arm_msg_auth_t *a, char *buf, size_t n) {
    const int64_t *c = a->verifier.counts;
    if (a->mode == ARM_MSG_AUTH_INSECURE)
        return snprintf(buf, n, "auth insecure: %lld messages taken unchecked",
                        (long long)a->unchecked);
    return snprintf(buf, n,
                    "auth %s: accepted %lld, refused missing %lld, unknown_sender "
                    "%lld, bad_mac %lld, replayed %lld, stale %lld",
                    arm_msg_auth_mode_name(a), (long long)c[ARM_AUTH_OK],
                    (long long)c[ARM_AUTH_MISSING], (long long)c[ARM_AUTH_UNKNOWN_SENDER],
                    (long long)c[ARM_AUTH_BAD_MAC], (long long)c[ARM_AUTH_REPLAYED],
                    (long long)c[ARM_AUTH_STALE]);
}

int arm_msg_auth_json(const arm_msg_auth_t *a, char *buf, size_t n) {
    const int64_t *c = a->verifier.counts;
    return snprintf(buf, n,
                    "{\"mode\": \"%s\", \"accepted\": %lld, \"unchecked\": %lld, "
                    "\"missing\": %lld, \"unknown_sender\": %lld, \"bad_mac\": %lld, "
                    "\"replayed\": %lld, \"stale\": %lld}",
                    arm_msg_auth_mode_name(a), (long long)c[ARM_AUTH_OK], (long long)a->unchecked,
                    (long long)c[ARM_AUTH_MISSING], (long long)c[ARM_AUTH_UNKNOWN_SENDER],
                    (long long)c[ARM_AUTH_BAD_MAC], (long long)c[ARM_AUTH_REPLAYED],
                    (long long)c[ARM_AUTH_STALE]);
}

void arm_msg_auth_destroy(arm_msg_auth_t *a) {
    if (!a) return;
    arm_auth_signer_wipe(&a->signer);
    arm_auth_verifier_wipe(&a->verifier);
}
