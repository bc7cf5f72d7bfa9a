/* Atomic output files (see atomic_file.h). */
#include "core/atomic_file.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

#include "core/arm_common.h"

static int fail(char *err, size_t errlen, const char *path, const char *what, int e) {
    if (err && errlen > 0) snprintf(err, errlen, "%s: %s: %s", path, what, strerror(e));
    return ARM_ERR_IO;
}

int arm_afile_open(arm_afile_t *a, const char *path, char *err, size_t errlen) {
    if (!a || !path) return ARM_ERR_INVALID;
    memset(a, 0, sizeof *a);
    if (strlen(path) >= sizeof a->path) {
        if (err && errlen > 0)
            snprintf(err, errlen, "%.64s...: path longer than %d characters", path,
                     ARM_AFILE_PATH_LEN - 1);
        return ARM_ERR_RANGE;
    }
    snprintf(a->path, sizeof a->path, "%s", path);
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", path, (long)getpid());
    a->f = fopen(a->tmp, "w");
    if (!a->f) return fail(err, errlen, a->tmp, "cannot create", errno);
    return ARM_OK;
}

int arm_afile_commit(arm_afile_t *a, char *err, size_t errlen) {
    if (!a || !a->f) return ARM_ERR_INVALID;
    int e = 0;
    const char *what = NULL;
    if (ferror(a->f))
        e = errno ? errno : EIO, what = "write failed";
    else if (fflush(a->f) != 0)
        e = errno, what = "write failed";
    else if (fsync(fileno(a->f)) != 0)
        e = errno, what = "sync failed";
    if (fclose(a->f) != 0 && !what) e = errno, what = "write failed";
    a->f = NULL;
    if (!what && rename(a->tmp, a->path) != 0) e = errno, what = "cannot rename the temporary file";
    if (what) {
        unlink(a->tmp);
        return fail(err, errlen, a->path, what, e);
    }
    return ARM_OK;
}

void arm_afile_abort(arm_afile_t *a) {
    if (!a || !a->f) return;
    fclose(a->f);
    a->f = NULL;
    unlink(a->tmp);
}

int arm_afile_append(int fd, const char *path, const void *buf, size_t len, char *err,
                     size_t errlen) {
    if (fd < 0 || (!buf && len > 0)) return ARM_ERR_INVALID;
    const off_t start = lseek(fd, 0, SEEK_END);
    if (start < 0) return fail(err, errlen, path, "cannot find its end", errno);
    const char *p = buf;
    size_t done = 0;
    while (done < len) {
        ssize_t w = write(fd, p + done, len - done);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            int e = w < 0 ? errno : EIO;
            if (ftruncate(fd, start) == 0) {
                if (err && errlen > 0)
                    snprintf(err, errlen,
                             "%s: write failed: %s (nothing of this record "
                             "written)",
                             path, strerror(e));
            } else if (err && errlen > 0) {
                snprintf(err, errlen,
                         "%s: write failed: %s; the file keeps %zu bytes of the "
                         "record (cannot cut it: %s)",
                         path, strerror(e), done, strerror(errno));
            }
            return ARM_ERR_IO;
        }
        done += (size_t)w;
    }
    return ARM_OK;
}
