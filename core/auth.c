/*
 * Message authentication: see core/auth.h and docs/SECURITY.md.
 */
#include "core/auth.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <sodium.h>

#include "lcm_types/channels.h"

static const uint8_t k_magic[4] = { 'A', 'R', 'M', 'S' };

_Static_assert(ARM_AUTH_KEY_BYTES == crypto_auth_hmacsha512256_KEYBYTES, "key size");
_Static_assert(ARM_AUTH_TAG_BYTES == crypto_auth_hmacsha512256_BYTES, "tag size");
_Static_assert(ARM_AUTH_TRAILER_BYTES == ARM_AUTH_HEADER_BYTES + ARM_AUTH_TAG_BYTES, "trailer");
_Static_assert(ARM_AUTH_MAX_SENDERS <= 32, "sender mask is a uint32_t");

__attribute__((format(printf, 4, 5))) static int fail(char *err, size_t errlen, int code,
                                                      const char *fmt, ...) {
    if (err && errlen > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

const char *arm_auth_verdict_name(int v) {
    static const char *names[ARM_AUTH_N_VERDICTS] = { "ok",      "missing",  "unknown_sender",
                                                      "bad_mac", "replayed", "stale" };
    return v >= 0 && v < ARM_AUTH_N_VERDICTS ? names[v] : "?";
}

int arm_auth_channel_sender(const char *channel) {
    static const char *k_sim[] = { ARM_CHAN_TEAM_STATE, ARM_CHAN_MISSION_EVENT,
                                   ARM_CHAN_MISSION_SUMMARY };
    if (!channel) return -1;
    for (size_t i = 0; i < sizeof k_sim / sizeof k_sim[0]; i++)
        if (!strcmp(channel, k_sim[i])) return ARM_AUTH_SENDER_SIM;
    if (!strcmp(channel, ARM_CHAN_PLAN)) return ARM_AUTH_SENDER_PLANNER;
    char buf[ARM_CHAN_LEN];
    for (int id = 1; id <= ARM_MAX_ROBOTS; id++) {
        if (!strcmp(channel, arm_chan_robot_state(buf, id))) return ARM_AUTH_SENDER_SIM;
        if (!strcmp(channel, arm_chan_robot_cmd(buf, id))) return ARM_AUTH_SENDER_ROBOT(id);
    }
    return -1;
}

int arm_auth_init(void) {
    return sodium_init() < 0 ? ARM_ERR_STATE : ARM_OK;
}

uint64_t arm_auth_wall_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int arm_auth_key_from_hex(arm_auth_key_t *k, const char *text, size_t len, char *err,
                          size_t errlen) {
    if (!k || (!text && len > 0)) return fail(err, errlen, ARM_ERR_INVALID, "key: NULL argument");
    size_t n = len;
    if (n > 0 && text[n - 1] == '\n') n--;
    if (n > 0 && text[n - 1] == '\r') n--;
    if (n != 2 * ARM_AUTH_KEY_BYTES) {
        return fail(err, errlen, ARM_ERR_PARSE,
                    "expected 64 hex digits (32 bytes) and at most a newline, got %zu "
                    "characters",
                    n);
    }
    for (size_t i = 0; i < ARM_AUTH_KEY_BYTES; i++) {
        int hi = hexval(text[2 * i]), lo = hexval(text[2 * i + 1]);
        if (hi < 0 || lo < 0) {
            sodium_memzero(k, sizeof *k);
            return fail(err, errlen, ARM_ERR_PARSE, "character %zu is not a hex digit",
                        2 * i + (hi < 0 ? 1 : 2));
        }
        k->bytes[i] = (uint8_t)(hi << 4 | lo);
    }
    return ARM_OK;
}

int arm_auth_key_load(arm_auth_key_t *k, const char *path, char *err, size_t errlen) {
    if (!k || !path) return fail(err, errlen, ARM_ERR_INVALID, "key file: NULL argument");
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return fail(err, errlen, ARM_ERR_IO, "key file %s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        close(fd);
        return fail(err, errlen, ARM_ERR_IO, "key file %s: cannot stat: %s", path, strerror(errno));
    }
    int rc = ARM_OK;
    if (!S_ISREG(st.st_mode))
        rc = fail(err, errlen, ARM_ERR_INVALID, "key file %s: not a regular file", path);
    else if (st.st_uid != geteuid())
        rc = fail(err, errlen, ARM_ERR_INVALID,
                  "key file %s: owned by uid %u, not by this process's uid %u", path,
                  (unsigned)st.st_uid, (unsigned)geteuid());
    else if ((st.st_mode & 077) != 0)
        rc = fail(err, errlen, ARM_ERR_INVALID,
                  "key file %s: mode %04o lets group or others use it; it must be 0600 "
                  "(chmod 600 %s)",
                  path, (unsigned)(st.st_mode & 07777), path);
    if (rc != ARM_OK) {
        close(fd);
        return rc;
    }
    char text[ARM_AUTH_KEY_FILE_MAX];
    size_t got = 0;
    for (;;) {
        ssize_t r = read(fd, text + got, sizeof text - got);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) {
            rc = fail(err, errlen, ARM_ERR_IO, "key file %s: cannot read: %s", path,
                      strerror(errno));
            break;
        }
        if (r == 0) break;
        got += (size_t)r;
        if (got == sizeof text) {
            rc = fail(err, errlen, ARM_ERR_PARSE,
                      "key file %s: longer than a key (64 hex digits and a newline)", path);
            break;
        }
    }
    close(fd);
    if (rc == ARM_OK) {
        char why[ARM_ERRMSG_LEN];
        rc = arm_auth_key_from_hex(k, text, got, why, sizeof why);
        if (rc != ARM_OK) fail(err, errlen, rc, "key file %s: %s", path, why);
    }
    sodium_memzero(text, sizeof text);
    return rc;
}

void arm_auth_key_wipe(arm_auth_key_t *k) {
    if (k) sodium_memzero(k, sizeof *k);
}

/* ---- the MAC -------------------------------------------------------------------------- */

static void put_u64(uint8_t *p, uint64_t v) {
    for (int i = 7; i >= 0; i--) {
        p[i] = (uint8_t)v;
        v >>= 8;
    }
}

static uint64_t get_u64(const uint8_t *p) {
    uint64_t v = 0;
    for (int i = 0; i < 8; i++) v = v << 8 | p[i];
    return v;
}

/* tag = HMAC-SHA-512-256(key, channel || 0 || payload || header) */
static void mac(const arm_auth_key_t *k, const char *channel, const uint8_t *payload, size_t len,
                const uint8_t header[ARM_AUTH_HEADER_BYTES], uint8_t tag[ARM_AUTH_TAG_BYTES]) {
    crypto_auth_hmacsha512256_state st;
    static const uint8_t zero = 0;
    crypto_auth_hmacsha512256_init(&st, k->bytes, ARM_AUTH_KEY_BYTES);
    crypto_auth_hmacsha512256_update(&st, (const uint8_t *)channel, strlen(channel));
    crypto_auth_hmacsha512256_update(&st, &zero, 1);
    crypto_auth_hmacsha512256_update(&st, payload, len);
    crypto_auth_hmacsha512256_update(&st, header, ARM_AUTH_HEADER_BYTES);
    crypto_auth_hmacsha512256_final(&st, tag);
    sodium_memzero(&st, sizeof st);
}

/* ---- signing -------------------------------------------------------------------------- */

int arm_auth_signer_init(arm_auth_signer_t *s, const arm_auth_key_t *k, int sender) {
    if (!s || !k) return ARM_ERR_INVALID;
    if (sender < 0 || sender >= ARM_AUTH_MAX_SENDERS) return ARM_ERR_RANGE;
    memset(s, 0, sizeof *s);
    s->key = *k;
    s->sender = (uint8_t)sender;
    return ARM_OK;
}

int arm_auth_sign(arm_auth_signer_t *s, const char *channel, uint8_t *buf, size_t len, size_t cap,
                  uint64_t now_us) {
    if (!s || !channel || !buf) return ARM_ERR_INVALID;
    if (len > cap || cap - len < ARM_AUTH_TRAILER_BYTES ||
        len + ARM_AUTH_TRAILER_BYTES > (size_t)INT32_MAX)
        return ARM_ERR_CAPACITY;
    uint64_t c = s->counter + 1;
    if (now_us > c) c = now_us;
    s->counter = c;
    uint8_t *h = buf + len;
    memcpy(h, k_magic, sizeof k_magic);
    h[4] = ARM_AUTH_VERSION;
    h[5] = s->sender;
    h[6] = h[7] = 0;
    put_u64(h + 8, c);
    mac(&s->key, channel, buf, len, h, h + ARM_AUTH_HEADER_BYTES);
    s->signed_msgs++;
    return (int)(len + ARM_AUTH_TRAILER_BYTES);
}

void arm_auth_signer_wipe(arm_auth_signer_t *s) {
    if (s) sodium_memzero(s, sizeof *s);
}

/* ---- verifying ------------------------------------------------------------------------ */

int arm_auth_verifier_init(arm_auth_verifier_t *v, const arm_auth_key_t *k, int64_t max_age_us) {
    if (!v || !k) return ARM_ERR_INVALID;
    if (max_age_us < 0) return ARM_ERR_RANGE;
    memset(v, 0, sizeof *v);
    v->key = *k;
    v->max_age_us = max_age_us;
    return ARM_OK;
}

/* The window's verdict on counter c (nothing recorded). */
static arm_auth_verdict_t window_check(const arm_auth_verifier_t *v, const arm_auth_stream_t *w,
                                       uint64_t c, uint64_t now_us) {
    if (w->n == 0) {
        if (v->max_age_us > 0 && now_us > (uint64_t)v->max_age_us &&
            c < now_us - (uint64_t)v->max_age_us)
            return ARM_AUTH_STALE;
        return ARM_AUTH_OK;
    }
    if (c > w->seen[w->n - 1]) return ARM_AUTH_OK;
    if (w->n == ARM_AUTH_WINDOW && c <= w->seen[0]) return ARM_AUTH_STALE;
    for (int i = 0; i < w->n; i++)
        if (w->seen[i] == c) return ARM_AUTH_REPLAYED;
    return ARM_AUTH_OK;
}

/* Record an accepted counter: insert in order, dropping the lowest when full. */
static void window_add(arm_auth_stream_t *w, uint64_t c) {
    int i = w->n;
    if (w->n == ARM_AUTH_WINDOW) {
        memmove(w->seen, w->seen + 1, (ARM_AUTH_WINDOW - 1) * sizeof w->seen[0]);
        i = ARM_AUTH_WINDOW - 1;
    } else {
        w->n++;
    }
    while (i > 0 && w->seen[i - 1] > c) {
        w->seen[i] = w->seen[i - 1];
        i--;
    }
    w->seen[i] = c;
}

arm_auth_verdict_t arm_auth_verify(arm_auth_verifier_t *v, const char *channel, const uint8_t *data,
                                   size_t len, uint32_t allowed, uint64_t now_us,
                                   size_t *payload_len, int *sender) {
    arm_auth_verdict_t r;
    if (sender) *sender = -1;
    if (payload_len) *payload_len = 0;
    if (!v) return ARM_AUTH_MISSING;
    const uint8_t *h =
        len >= ARM_AUTH_TRAILER_BYTES && data ? data + len - ARM_AUTH_TRAILER_BYTES : NULL;
    if (!channel || !h || memcmp(h, k_magic, sizeof k_magic) != 0 || h[4] != ARM_AUTH_VERSION ||
        h[6] != 0 || h[7] != 0) {
        r = ARM_AUTH_MISSING;
        goto out;
    }
    const int id = h[5];
    if (sender) *sender = id;
    if (id >= ARM_AUTH_MAX_SENDERS || !(allowed & ARM_AUTH_BIT(id))) {
        r = ARM_AUTH_UNKNOWN_SENDER;
        goto out;
    }
    uint8_t tag[ARM_AUTH_TAG_BYTES];
    const size_t plen = len - ARM_AUTH_TRAILER_BYTES;
    mac(&v->key, channel, data, plen, h, tag);
    if (crypto_verify_32(tag, h + ARM_AUTH_HEADER_BYTES) != 0) {
        r = ARM_AUTH_BAD_MAC;
        goto out;
    }
    const uint64_t c = get_u64(h + 8);
    arm_auth_stream_t *w = &v->stream[id];
    r = c == 0 ? ARM_AUTH_STALE : window_check(v, w, c, now_us);
    if (r == ARM_AUTH_OK) {
        window_add(w, c);
        if (payload_len) *payload_len = plen;
    }
out:
    v->counts[r]++;
    return r;
}

int64_t arm_auth_rejected(const arm_auth_verifier_t *v) {
    int64_t n = 0;
    if (v)
        for (int i = 1; i < ARM_AUTH_N_VERDICTS; i++) n += v->counts[i];
    return n;
}

void arm_auth_verifier_reset(arm_auth_verifier_t *v) {
    if (v) memset(v->stream, 0, sizeof v->stream);
}

void arm_auth_verifier_wipe(arm_auth_verifier_t *v) {
    if (v) sodium_memzero(v, sizeof *v);
}
