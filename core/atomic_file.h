/*
 * Atomic output files: write into PATH.tmp.<pid> and rename it to PATH only when every
 * byte reached the disk (fflush, fsync, fclose all succeeded), so that a reader, a crash, a
 * signal or a full disk never leaves a partial PATH: it is the old file (or absent) or the
 * complete new one. On failure the temporary file is removed and err names the path and
 * the system's reason (e.g. "No space left on device").
 *
 * The caller owns the struct; no allocation. Not for files that other processes append to.
 */
#ifndef ARM_CORE_ATOMIC_FILE_H
#define ARM_CORE_ATOMIC_FILE_H

#include <stddef.h>
#include <stdio.h>

#define ARM_AFILE_PATH_LEN 1024 /* longest PATH accepted (the temporary name is longer) */

typedef struct arm_afile {
    FILE *f; /* write here between open and commit */
    char path[ARM_AFILE_PATH_LEN];
    char tmp[ARM_AFILE_PATH_LEN + 32];
} arm_afile_t;

/* Create the temporary file of path. ARM_OK, ARM_ERR_RANGE (path too long) or ARM_ERR_IO
 * (cannot create it: err says why). */
int arm_afile_open(arm_afile_t *a, const char *path, char *err, size_t errlen);

/* Flush, sync, close and rename onto path. ARM_OK, or ARM_ERR_IO with the temporary file
 * removed and err saying why (a write error seen by ferror counts). */
int arm_afile_commit(arm_afile_t *a, char *err, size_t errlen);

/* Close and remove the temporary file (NULL-safe, idempotent). */
void arm_afile_abort(arm_afile_t *a);

/*
 * Whole records appended to a file that grows (the campaign's row files, which a rerun
 * resumes): write buf[0..len) at the end of fd (opened O_APPEND) in as many write() calls as
 * it takes; when one fails (a full disk, a file size limit) the file is cut back to its
 * length before the call, so it never ends in part of a record. ARM_OK, or ARM_ERR_IO with
 * err "PATH: write failed: REASON (nothing of this record written)" (or, when even the cut
 * fails, "... the file keeps N bytes of it": a reader must drop a last line without its
 * newline). A process killed inside the write leaves what write() had taken: the reader's
 * rule (drop a torn last line) covers that.
 */
int arm_afile_append(int fd, const char *path, const void *buf, size_t len, char *err,
                     size_t errlen);

#endif /* ARM_CORE_ATOMIC_FILE_H */
