/* core/atomic_file: PATH is the old file or the complete new one, never a partial one. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "core/arm_common.h"
#include "core/atomic_file.h"

static char g_dir[] = "/tmp/test_atomic_file.XXXXXX";
static char g_path[256];

static int setup(void **state) {
    (void)state;
    if (!mkdtemp(g_dir)) return -1;
    snprintf(g_path, sizeof g_path, "%s/out.json", g_dir);
    return 0;
}

static int teardown(void **state) {
    (void)state;
    unlink(g_path);
    rmdir(g_dir);
    return 0;
}

static void read_all(char *buf, size_t n) {
    FILE *f = fopen(g_path, "r");
    assert_non_null(f);
    size_t k = fread(buf, 1, n - 1, f);
    buf[k] = '\0';
    fclose(f);
}

static void test_commit_replaces_only_at_the_end(void **state) {
    (void)state;
    char err[256], buf[64];
    FILE *f = fopen(g_path, "w");
    assert_non_null(f);
    fputs("old\n", f);
    fclose(f);
    arm_afile_t a;
    assert_int_equal(arm_afile_open(&a, g_path, err, sizeof err), ARM_OK);
    fputs("new\n", a.f);
    read_all(buf, sizeof buf);
    assert_string_equal(buf, "old\n"); /* before the commit: the old file */
    assert_int_equal(access(a.tmp, F_OK), 0);
    assert_int_equal(arm_afile_commit(&a, err, sizeof err), ARM_OK);
    read_all(buf, sizeof buf);
    assert_string_equal(buf, "new\n");
    assert_int_not_equal(access(a.tmp, F_OK), 0); /* the temporary file is gone */
}

static void test_abort_leaves_nothing(void **state) {
    (void)state;
    char err[256];
    unlink(g_path);
    arm_afile_t a;
    assert_int_equal(arm_afile_open(&a, g_path, err, sizeof err), ARM_OK);
    fputs("partial", a.f);
    arm_afile_abort(&a);
    arm_afile_abort(&a); /* idempotent */
    assert_int_not_equal(access(g_path, F_OK), 0);
    assert_int_not_equal(access(a.tmp, F_OK), 0);
}

static void test_errors_name_the_path_and_the_reason(void **state) {
    (void)state;
    char err[256], path[300];
    arm_afile_t a;
    snprintf(path, sizeof path, "%s/no/such/dir/out.json", g_dir);
    assert_int_equal(arm_afile_open(&a, path, err, sizeof err), ARM_ERR_IO);
    assert_non_null(strstr(err, "cannot create"));
    assert_non_null(strstr(err, "No such file or directory"));
    static char long_path[ARM_AFILE_PATH_LEN + 8];
    memset(long_path, 'x', sizeof long_path - 1);
    assert_int_equal(arm_afile_open(&a, long_path, err, sizeof err), ARM_ERR_RANGE);
    /* a write error seen by the stream: no file, the reason given */
    assert_int_equal(arm_afile_open(&a, g_path, err, sizeof err), ARM_OK);
    unlink(g_path);
    FILE *keep = a.f;
    a.f = fopen("/dev/full", "w"); /* writes fail with ENOSPC */
    assert_non_null(a.f);
    fclose(keep);
    unlink(a.tmp);
    fputs("x", a.f);
    assert_int_equal(arm_afile_commit(&a, err, sizeof err), ARM_ERR_IO);
    assert_non_null(strstr(err, "No space left on device"));
    assert_int_not_equal(access(g_path, F_OK), 0);
}

/* A record that does not fit (file size limit, as a full disk) leaves the file as it was. */
static void test_append_whole_records_only(void **state) {
    (void)state;
    char path[] = "/tmp/arm_test_append_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    fd = open(path, O_WRONLY | O_APPEND);
    assert_true(fd >= 0);
    char err[256];
    const char row[] = "1,2,3\n";
    assert_int_equal(arm_afile_append(fd, path, row, sizeof row - 1, err, sizeof err), ARM_OK);
    assert_int_equal(arm_afile_append(fd, path, row, sizeof row - 1, err, sizeof err), ARM_OK);
    /* a limit of 16 bytes: the third row (18 bytes in all) is written in part, then EFBIG */
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    lim = old;
    lim.rlim_cur = 16;
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    int rc = arm_afile_append(fd, path, row, sizeof row - 1, err, sizeof err);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, prev);
    assert_int_equal(rc, ARM_ERR_IO);
    assert_non_null(strstr(err, "write failed: File too large (nothing of this record written)"));
    assert_non_null(strstr(err, path));
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_size, 12); /* the two whole rows, nothing of the third */
    assert_int_equal(arm_afile_append(fd, path, row, sizeof row - 1, err, sizeof err), ARM_OK);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_size, 18);
    close(fd);
    unlink(path);
    assert_int_equal(arm_afile_append(-1, path, row, 1, err, sizeof err), ARM_ERR_INVALID);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commit_replaces_only_at_the_end),
        cmocka_unit_test(test_abort_leaves_nothing),
        cmocka_unit_test(test_errors_name_the_path_and_the_reason),
        cmocka_unit_test(test_append_whole_records_only),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
