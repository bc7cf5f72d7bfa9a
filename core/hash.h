/*
 * The checksums of the file formats (docs/FORMATS.md): CRC-32 (IEEE, zlib-compatible) of
 * policy tables and networks, FNV-1a 64 of a scenario's layout. Pure functions: no state,
 * no allocation, thread-safe.
 */
#ifndef ARM_HASH_H
#define ARM_HASH_H

#include <stddef.h>
#include <stdint.h>

/* CRC-32 of buf[0..len): reflected polynomial 0xEDB88320, initial value and final xor
 * 0xFFFFFFFF (zlib's crc32(0, buf, len)); "123456789" gives 0xCBF43926, no bytes 0. */
uint32_t arm_crc32(const uint8_t *buf, size_t len);

/* FNV-1a 64 of buf[0..len): offset basis 0xcbf29ce484222325, prime 0x100000001b3. */
uint64_t arm_fnv1a64(const uint8_t *buf, size_t len);

#endif /* ARM_HASH_H */
