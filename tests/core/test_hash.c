/* core/hash: the formats' checksums against their published check values. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "core/hash.h"

/* CRC-32/ISO-HDLC (zlib's crc32): the catalogue's check value of "123456789". */
static void test_crc32_gives_the_zlib_check_values(void **state) {
    const uint8_t *d = (const uint8_t *)"123456789";

    (void)state;
    assert_true(arm_crc32(d, 9) == 0xCBF43926u);
    assert_true(arm_crc32(d, 0) == 0u);
}

/* FNV-1a 64: the offset basis for no bytes, and the reference vectors of "a" and "foobar". */
static void test_fnv1a64_gives_the_reference_vectors(void **state) {
    (void)state;
    assert_true(arm_fnv1a64((const uint8_t *)"", 0) == 0xcbf29ce484222325ULL);
    assert_true(arm_fnv1a64((const uint8_t *)"a", 1) == 0xaf63dc4c8601ec8cULL);
    assert_true(arm_fnv1a64((const uint8_t *)"foobar", 6) == 0x85944171f73967e8ULL);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_gives_the_zlib_check_values),
        cmocka_unit_test(test_fnv1a64_gives_the_reference_vectors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
