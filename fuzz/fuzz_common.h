/*
 * Shared helpers of the libFuzzer targets in fuzz/ (built by mk/fuzz.mk).
 *
 * FUZZ_CHECK aborts with a message when a property of the code under test does not hold:
 * libFuzzer records the input as a crash, exactly as for a sanitizer report. Every target
 * states its properties next to the call it fuzzes.
 *
 * FUZZ_LCM_FIXED_TARGET(T, validate) defines LLVMFuzzerTestOneInput for an LCM type T whose
 * fields are all of fixed size (no strings, no variable arrays): decode with the generated
 * armchair_T_decode, then (on success)
 *   - round trip: the decoded length equals armchair_T_encoded_size, encoding the message
 *     again gives the same bytes as the input prefix that was decoded (LCM's encoding of a
 *     fixed-size type is canonical), and decoding those bytes gives the same struct;
 *   - validate(&msg, data, size), the receiver's own checks (may be a no-op).
 */
#ifndef ARM_FUZZ_COMMON_H
#define ARM_FUZZ_COMMON_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_CHECK(cond, ...)                                                               \
    do {                                                                                    \
        if (!(cond)) {                                                                      \
            fprintf(stderr, "FUZZ_CHECK failed at %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                                   \
            fputc('\n', stderr);                                                            \
            abort();                                                                        \
        }                                                                                   \
    } while (0)

/* Open findings (fuzz/FINDINGS.md) that belong to another part are tolerated by default, so
 * that a long run goes on finding new things; FUZZ_STRICT=1 in the environment turns the
 * tolerance off (how the inputs in fuzz/open/<target>/ reproduce them). */
static inline bool fuzz_strict(void) {
    static int strict = -1;
    if (strict < 0) {
        const char *v = getenv("FUZZ_STRICT");
        strict = v != NULL && v[0] == '1';
    }
    return strict != 0;
}

/* An error message written by the code under test must be a NUL-terminated string inside
 * its buffer. */
static inline void fuzz_check_errmsg(const char *err, size_t errlen) {
    if (errlen > 0) FUZZ_CHECK(memchr(err, '\0', errlen) != NULL, "error message not terminated");
}

/* Big-endian int32 at p (LCM wire order). */
static inline int32_t fuzz_be32(const uint8_t *p) {
    return (int32_t)(((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) |
                     (uint32_t)p[3]);
}

#define FUZZ_LCM_FIXED_TARGET(T, validate)                                                  \
    int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {                          \
        static armchair_##T m1, m2;                                                         \
        memset(&m1, 0, sizeof m1);                                                          \
        int maxlen = size > (size_t)INT32_MAX ? INT32_MAX : (int)size;                      \
        int n = armchair_##T##_decode(data, 0, maxlen, &m1);                                \
        if (n < 0) return 0;                                                                \
        FUZZ_CHECK((size_t)n <= size, "decoded %d bytes of %zu", n, size);                  \
        int want = armchair_##T##_encoded_size(&m1);                                        \
        FUZZ_CHECK(n == want, "decoded %d bytes, encoded_size %d", n, want);                \
        uint8_t *buf = malloc((size_t)n);                                                   \
        FUZZ_CHECK(buf != NULL, "malloc");                                                  \
        int e = armchair_##T##_encode(buf, 0, n, &m1);                                      \
        FUZZ_CHECK(e == n, "encode gave %d, expected %d", e, n);                            \
        FUZZ_CHECK(memcmp(buf, data, (size_t)n) == 0, "re-encoded bytes differ");           \
        /* one byte short must fail, never read past the end */                             \
        FUZZ_CHECK(armchair_##T##_encode(buf, 0, n - 1, &m1) < 0, "encode into short buf"); \
        memset(&m2, 0, sizeof m2);                                                          \
        FUZZ_CHECK(armchair_##T##_decode(buf, 0, n - 1, &m2) < 0, "decode of short buf");   \
        memset(&m2, 0, sizeof m2);                                                          \
        FUZZ_CHECK(armchair_##T##_decode(buf, 0, n, &m2) == n, "second decode");            \
        FUZZ_CHECK(memcmp(&m1, &m2, sizeof m1) == 0, "second decode differs");              \
        free(buf);                                                                          \
        validate(&m1, data, size);                                                          \
        armchair_##T##_decode_cleanup(&m1);                                                 \
        armchair_##T##_decode_cleanup(&m2);                                                 \
        return 0;                                                                           \
    }

#endif /* ARM_FUZZ_COMMON_H */
