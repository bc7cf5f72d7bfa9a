/*
 * armchair-pil-bridge: robot I's firmware on an emulated Cortex-M4 (processor-in-the-loop,
 * docs/FIRMWARE.md "Processor-in-the-loop").
 *
 *   armchair-pil-bridge --id I (--qemu ELF | --socket PATH) [--scenario FILE] [options]
 *
 * Relays the LCM bytes of PLAN and ROBOT_STATE_<I>, unchanged, into the MCU's UART as
 * frames (firmware/frame.h: COBS, length, CRC-32), and publishes the firmware's CMD frames
 * on ROBOT_CMD_<I>. First it sends a CONFIG frame (robot id and the controller settings,
 * built as armchair-robot builds them: defaults, then the scenario), then again once a
 * second (the firmware ignores an unchanged one, so a restarted bridge resumes a running
 * firmware). With --qemu the bridge starts qemu-system-arm on mps2-an386 with the image and
 * its UART on a private unix socket (and stops it at exit); with --socket it connects to
 * a QEMU started elsewhere (-chardev socket,path=PATH,server=on).
 *
 * At SIGINT/SIGTERM it asks the firmware for its counters and timings (a STATS frame),
 * writes them to --stats-out as JSON, prints one line to stderr and exits 0.
 * Authentication (docs/SECURITY.md "The microcontroller"): the bridge is the trusted
 * boundary. With --key FILE it verifies every PLAN and ROBOT_STATE_<I> (msg/msg_auth.h)
 * before it frames it (a refused message never reaches the UART), sends the MCU the message
 * without its trailer, and signs every command it publishes as firmware I; --insecure does
 * neither. One of the two is required.
 * Exit status: 2 bad usage, 1 LCM, socket or QEMU failure.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "core/cli.h"
#include "core/rng.h"
#include "core/scenario.h"
#include "firmware/controller.h"
#include "firmware/frame.h"
#include "firmware/pil_wire.h"
#include "lcm_types/channels.h"
#include "msg/msg_auth.h"

#define BRIDGE_QUEUE              1000 /* LCM subscription queue, messages */
#define BRIDGE_CONFIG_PERIOD_MS   1000
#define BRIDGE_CONNECT_TIMEOUT_MS 10000
#define BRIDGE_STATS_WAIT_MS      1000 /* run_mission.sh allows 1.5 s for a clean exit */

static volatile sig_atomic_t g_stop = 0; /* the one file-scope variable: for the handler */

static void on_signal(int sig) {
    (void)sig;
    g_stop = 1;
}

typedef struct bridge {
    int id;
    const char *qemu_elf, *socket_path, *scenario, *url, *stats_out;
    int icount_shift;
    int corrupt_every, drop_every; /* frames to the MCU; 0: no fault */
    int plans_after;               /* >= 0: every PLAN frame after this many is corrupted */
    int cut_after; /* > 0: after this many frames and a command, send half a frame and exit 3 */
    uint64_t fault_seed;
    int quiet;
    arm_ctrl_settings_t set;
    char chan_state[ARM_CHAN_LEN], chan_cmd[ARM_CHAN_LEN];
    char sock_dir[64], sock_buf[128];
    pid_t qemu;
    int fd;
    lcm_t *lcm;
    arm_frame_rx_t rx;
    uint8_t type;
    uint8_t in[ARM_FRAME_MAX_PAYLOAD];
    size_t in_len;
    uint8_t out[ARM_FRAME_ENCODED_MAX(ARM_FRAME_MAX_PAYLOAD)];
    arm_rng_t rng;
    int64_t plan_frames;
    int64_t frames_out, corrupted, dropped, cmds, publish_errors, plans, states;
    bool have_stats;
    int64_t stats[ARM_PIL_STATS_N];
    int64_t cmds_at_stats; /* cmds when stats arrived: the firmware sent them after those */
    arm_msg_auth_settings_t auth_set;
    arm_msg_auth_t auth; /* verifies PLAN / ROBOT_STATE, signs ROBOT_CMD */
    int64_t auth_refused, auth_log_ms;
    uint8_t signed_cmd[ARM_FRAME_MAX_PAYLOAD + ARM_AUTH_TRAILER_BYTES];
} bridge_t;

static int64_t now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static void usage(FILE *f) {
    fprintf(f,
            "usage: armchair-pil-bridge --id I (--qemu ELF | --socket PATH) [options]\n"
            "  Robot I's firmware on an emulated Cortex-M4 (QEMU mps2-an386): relays PLAN and\n"
            "  ROBOT_STATE_<I> into its UART (framed: COBS, length, CRC-32) and publishes its\n"
            "  ROBOT_CMD_<I> replies.\n"
            "options:\n"
            "  --id I                robot id, 1..%d (required)\n"
            "  --qemu ELF            start qemu-system-arm with this image "
            "(build/m4/armchair-robot-m4.elf)\n"
            "  --socket PATH         connect to a running QEMU's serial socket instead\n"
            "  --icount-shift N      run QEMU with -icount shift=N: the virtual clock counts\n"
            "                        instructions (for the firmware's timings; ~30x slower)\n"
            "  --scenario FILE       controller settings from the scenario, as armchair-robot\n"
            "  --lcm-url URL         LCM provider (default: $LCM_DEFAULT_URL or udpm default)\n"
            "  --stats-out FILE      the firmware's counters and timings as JSON at exit\n"
            "  --fault-corrupt-every N  flip one byte of every N-th frame to the MCU\n"
            "  --fault-drop-every N     lose one byte of every N-th frame to the MCU\n"
            "  --fault-plans-after N corrupt every PLAN frame after the first N (a stale plan)\n"
            "  --fault-cut-after N   after N frames, once the firmware has answered, send half\n"
            "                        of the next and exit 3 (a crash)\n"
            "  --fault-seed S        seed of the fault positions (default 1)\n"
            "  --key FILE            the mission's key (mode 0600): verify PLAN and the states\n"
            "                        before the UART, sign the commands (docs/SECURITY.md)\n"
            "  --insecure            neither (one of --key and --insecure is required)\n"
            "  --quiet               no log lines\n"
            "  --help                this text\n",
            ARM_MAX_ROBOTS);
}

static int parse_args(bridge_t *b, int argc, char **argv) {
    b->icount_shift = -1;
    b->fault_seed = 1;
    b->plans_after = -1;
    arm_msg_auth_default_settings(&b->auth_set);
    enum {
        O_QUIET = 256,
        O_ID,
        O_QEMU,
        O_SOCKET,
        O_ICOUNT_SHIFT,
        O_SCENARIO,
        O_LCM_URL,
        O_STATS_OUT,
        O_CORRUPT_EVERY,
        O_DROP_EVERY,
        O_PLANS_AFTER,
        O_CUT_AFTER,
        O_FAULT_SEED
    };
    static const struct option options[] = {
        { "quiet", no_argument, NULL, O_QUIET },
        { "id", required_argument, NULL, O_ID },
        { "qemu", required_argument, NULL, O_QEMU },
        { "socket", required_argument, NULL, O_SOCKET },
        { "icount-shift", required_argument, NULL, O_ICOUNT_SHIFT },
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "lcm-url", required_argument, NULL, O_LCM_URL },
        { "stats-out", required_argument, NULL, O_STATS_OUT },
        { "fault-corrupt-every", required_argument, NULL, O_CORRUPT_EVERY },
        { "fault-drop-every", required_argument, NULL, O_DROP_EVERY },
        { "fault-plans-after", required_argument, NULL, O_PLANS_AFTER },
        { "fault-cut-after", required_argument, NULL, O_CUT_AFTER },
        { "fault-seed", required_argument, NULL, O_FAULT_SEED },
        ARM_MSG_AUTH_CLI_OPTIONS,
        { NULL, 0, NULL, 0 },
    };
    arm_cli_t c; /* core/cli.h */
    arm_cli_init(&c, "armchair-pil-bridge", argc, argv, options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        const char *v = c.arg;
        long long n;
        if (arm_msg_auth_cli_option(&b->auth_set, id, v)) continue;
        switch (id) {
        case ARM_CLI_HELP: usage(stdout); exit(0);
        case ARM_CLI_ERROR: return -1;
        case O_QUIET: b->quiet = 1; break;
        case O_ID:
            if (arm_cli_int_arg(&c, 1, ARM_MAX_ROBOTS, &n)) return -1;
            b->id = (int)n;
            break;
        case O_QEMU: b->qemu_elf = v; break;
        case O_SOCKET: b->socket_path = v; break;
        case O_ICOUNT_SHIFT:
            if (arm_cli_int_arg(&c, 0, 10, &n)) return -1;
            b->icount_shift = (int)n;
            break;
        case O_SCENARIO: b->scenario = v; break;
        case O_LCM_URL: b->url = v; break;
        case O_STATS_OUT: b->stats_out = v; break;
        case O_CORRUPT_EVERY:
            if (arm_cli_int_arg(&c, 0, INT_MAX, &n)) return -1;
            b->corrupt_every = (int)n;
            break;
        case O_DROP_EVERY:
            if (arm_cli_int_arg(&c, 0, INT_MAX, &n)) return -1;
            b->drop_every = (int)n;
            break;
        case O_PLANS_AFTER:
            if (arm_cli_int_arg(&c, 0, INT_MAX, &n)) return -1;
            b->plans_after = (int)n;
            break;
        case O_CUT_AFTER:
            if (arm_cli_int_arg(&c, 1, INT_MAX, &n)) return -1;
            b->cut_after = (int)n;
            break;
        case O_FAULT_SEED:
            if (arm_cli_int_arg(&c, 0, LLONG_MAX, &n)) return -1;
            b->fault_seed = (uint64_t)n;
            break;
        default: return arm_cli_fail(&c, "not handled (a bug)");
        }
    }
    if (b->id == 0) {
        fprintf(stderr, "armchair-pil-bridge: --id is required (try --help)\n");
        return -1;
    }
    if (!b->qemu_elf == !b->socket_path) {
        fprintf(stderr, "armchair-pil-bridge: give exactly one of --qemu ELF and --socket PATH\n");
        return -1;
    }
    if (b->qemu_elf && access(b->qemu_elf, R_OK) != 0) {
        fprintf(stderr, "armchair-pil-bridge: --qemu: cannot read '%s' (make firmware-m4)\n",
                b->qemu_elf);
        return -1;
    }
    return 0;
}

static int build_settings(bridge_t *b) {
    arm_ctrl_default_settings(&b->set);
    if (b->scenario) {
        static arm_scenario_t scn;
        char err[ARM_ERRMSG_LEN];
        if (arm_scenario_load(&scn, b->scenario, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-pil-bridge: --scenario: %s\n", err);
            return -1;
        }
        b->set.a_max_mps2 = scn.params.a_max_mps2;
        b->set.v_max_mps = scn.params.v_max_mps;
        b->set.sample_period_s = scn.params.sample_period_s;
        b->set.cmd_period_s = scn.params.sample_period_s / 10.0;
    }
    char err[ARM_ERRMSG_LEN];
    if (arm_ctrl_validate_settings(&b->set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-pil-bridge: %s\n", err);
        return -1;
    }
    return 0;
}

/* ---- serial side ------------------------------------------------------------------- */

static int write_all(int fd, const uint8_t *p, size_t n) {
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* One frame to the MCU, with the injected faults. */
static int send_frame(bridge_t *b, uint8_t type, const uint8_t *p, size_t n) {
    size_t w = arm_frame_encode(type, p, n, b->out, sizeof b->out);
    if (w == 0) return -1;
    b->frames_out++;
    /* the cut waits for a command: the firmware has answered this bridge (a loaded QEMU
     * may not have taken the first frames yet), so a restart test can tell its counters
     * ran on (scripts/test_suite_pil.sh) */
    if (b->cut_after > 0 && b->frames_out > b->cut_after && b->cmds > 0) {
        (void)write_all(b->fd, b->out, w / 2);
        /* let QEMU take the half frame before the connection drops (it discards what it
         * has not passed to the UART when the peer goes): the socket drained, then 1 s */
        for (int t = 0, q = 1; q > 0 && t < 300; t++) {
            if (ioctl(b->fd, TIOCOUTQ, &q) != 0) break;
            usleep(10000);
        }
        usleep(1000000);
        fprintf(stderr, "armchair-pil-bridge %d: --fault-cut-after %d: cut frame %lld, exiting\n",
                b->id, b->cut_after, (long long)b->frames_out);
        _exit(3); /* as a crash: QEMU, if ours, is left to the caller */
    }
    const bool stale =
        type == ARM_FRAME_PLAN && b->plans_after >= 0 && ++b->plan_frames > b->plans_after;
    if (((b->corrupt_every > 0 && b->frames_out % b->corrupt_every == 0) || stale) && w > 4) {
        size_t k = 2 + arm_rng_uniform_int(&b->rng, (uint32_t)(w - 4));
        b->out[k] ^= (uint8_t)(1u << arm_rng_uniform_int(&b->rng, 8));
        b->corrupted++;
    }
    if (b->drop_every > 0 && b->frames_out % b->drop_every == 0 && w > 4) {
        size_t k = 2 + arm_rng_uniform_int(&b->rng, (uint32_t)(w - 4));
        memmove(b->out + k, b->out + k + 1, w - k - 1);
        w--;
        b->dropped++;
    }
    return write_all(b->fd, b->out, w);
}

static int send_config(bridge_t *b) {
    uint8_t p[ARM_PIL_CONFIG_BYTES];
    if (arm_pil_config_encode(p, sizeof p, b->id, &b->set) != ARM_PIL_CONFIG_BYTES) return -1;
    return send_frame(b, ARM_FRAME_CONFIG, p, sizeof p);
}

static bool on_begin(void *user, uint8_t type, uint16_t len) {
    bridge_t *b = user;
    b->type = type;
    b->in_len = 0;
    return (type == ARM_FRAME_CMD || type == ARM_FRAME_STATS) && len <= sizeof b->in;
}

static void on_data(void *user, uint8_t byte) {
    bridge_t *b = user;
    if (b->in_len < sizeof b->in) b->in[b->in_len++] = byte;
}

static void write_stats_file(const bridge_t *b);

static void on_end(void *user, bool ok) {
    bridge_t *b = user;
    if (!ok) return;
    if (b->type == ARM_FRAME_CMD) {
        memcpy(b->signed_cmd, b->in, b->in_len);
        int n = arm_msg_auth_seal(&b->auth, b->chan_cmd, b->signed_cmd, b->in_len,
                                  sizeof b->signed_cmd);
        if (n < 0 || lcm_publish(b->lcm, b->chan_cmd, b->signed_cmd, (unsigned)n) != 0)
            b->publish_errors++;
        else
            b->cmds++;
    } else if (b->type == ARM_FRAME_STATS &&
               arm_pil_stats_decode(b->in, b->in_len, b->stats) == ARM_PIL_STATS_BYTES) {
        b->have_stats = true;
        b->cmds_at_stats = b->cmds;
        write_stats_file(b); /* every second (the CONFIG's answer): a killed bridge leaves
                              * counters at most a second old */
    }
}

static int serial_read(bridge_t *b) {
    uint8_t buf[4096];
    ssize_t r = read(b->fd, buf, sizeof buf);
    if (r < 0 && errno == EINTR) return 0;
    if (r <= 0) return -1;
    for (ssize_t i = 0; i < r; i++) arm_frame_rx_push(&b->rx, buf[i]);
    return 0;
}

/* ---- LCM side ---------------------------------------------------------------------- */

/* Authentication first: false when refused (counted, logged once a second at most). */
static bool bridge_auth(bridge_t *b, const char *ch, const lcm_recv_buf_t *rb, size_t *len) {
    int sender = -1;
    arm_auth_verdict_t v = arm_msg_auth_recv(&b->auth, ch, rb->data, rb->data_size, len, &sender);
    if (v == ARM_AUTH_OK) return true;
    b->auth_refused++;
    if (!b->quiet && now_ms() - b->auth_log_ms >= 1000) {
        b->auth_log_ms = now_ms();
        fprintf(stderr, "armchair-pil-bridge %d: %s refused (%s, sender %d), not sent to the MCU\n",
                b->id, ch, arm_auth_verdict_name(v), sender);
    }
    return false;
}

static void on_plan(const lcm_recv_buf_t *rb, const char *ch, void *user) {
    bridge_t *b = user;
    b->plans++;
    size_t len;
    if (!bridge_auth(b, ch, rb, &len)) return;
    if (send_frame(b, ARM_FRAME_PLAN, rb->data, len) != 0 && !b->quiet)
        fprintf(stderr, "armchair-pil-bridge %d: PLAN of %u bytes not sent\n", b->id,
                rb->data_size);
}

static void on_state(const lcm_recv_buf_t *rb, const char *ch, void *user) {
    bridge_t *b = user;
    b->states++;
    size_t len;
    if (!bridge_auth(b, ch, rb, &len)) return;
    if (send_frame(b, ARM_FRAME_STATE, rb->data, len) != 0 && !b->quiet)
        fprintf(stderr, "armchair-pil-bridge %d: state of %u bytes not sent\n", b->id,
                rb->data_size);
}

/* ---- QEMU -------------------------------------------------------------------------- */

static int start_qemu(bridge_t *b) {
    snprintf(b->sock_dir, sizeof b->sock_dir, "/tmp/armchair-pil-XXXXXX");
    if (!mkdtemp(b->sock_dir)) {
        fprintf(stderr, "armchair-pil-bridge: mkdtemp: %s\n", strerror(errno));
        return -1;
    }
    snprintf(b->sock_buf, sizeof b->sock_buf, "%s/uart.sock", b->sock_dir);
    b->socket_path = b->sock_buf;
    char chardev[256], icount[32];
    snprintf(chardev, sizeof chardev, "socket,id=pil,path=%s,server=on,wait=off", b->sock_buf);
    snprintf(icount, sizeof icount, "shift=%d", b->icount_shift);
    const char *icount_opt = b->icount_shift >= 0 ? "-icount" : NULL;
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGTERM); /* QEMU goes when the bridge goes, however */
        execlp("qemu-system-arm", "qemu-system-arm", "-M", "mps2-an386", "-cpu", "cortex-m4",
               "-display", "none", "-monitor", "none", "-chardev", chardev, "-serial",
               "chardev:pil", "-kernel", b->qemu_elf, icount_opt, icount, (char *)NULL);
        fprintf(stderr, "armchair-pil-bridge: cannot run qemu-system-arm: %s\n", strerror(errno));
        _exit(127);
    }
    b->qemu = pid;
    return 0;
}

static void stop_qemu(bridge_t *b) {
    if (b->qemu > 0) {
        kill(b->qemu, SIGTERM);
        waitpid(b->qemu, NULL, 0);
        b->qemu = 0;
    }
    if (b->sock_dir[0]) {
        unlink(b->sock_buf);
        rmdir(b->sock_dir);
    }
}

static int connect_serial(bridge_t *b) {
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(b->socket_path) >= sizeof sa.sun_path) {
        fprintf(stderr, "armchair-pil-bridge: --socket: path too long\n");
        return -1;
    }
    strcpy(sa.sun_path, b->socket_path);
    const int64_t t0 = now_ms();
    while (!g_stop) {
        int fd = socket(AF_UNIX, SOCK_STREAM, 0);
        if (fd < 0) return -1;
        if (connect(fd, (struct sockaddr *)&sa, sizeof sa) == 0) {
            b->fd = fd;
            return 0;
        }
        close(fd);
        if (b->qemu > 0 && waitpid(b->qemu, NULL, WNOHANG) == b->qemu) {
            b->qemu = 0;
            fprintf(stderr, "armchair-pil-bridge: qemu-system-arm exited\n");
            return -1;
        }
        if (now_ms() - t0 > BRIDGE_CONNECT_TIMEOUT_MS) {
            fprintf(stderr, "armchair-pil-bridge: cannot connect to %s: %s\n", b->socket_path,
                    strerror(errno));
            return -1;
        }
        usleep(20000);
    }
    return -1;
}

/* --stats-out as JSON, written to FILE.tmp and renamed (a reader never sees half). */
static void write_stats_file(const bridge_t *b) {
    if (!b->stats_out) return;
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", b->stats_out);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "armchair-pil-bridge: --stats-out: cannot write '%s'\n", tmp);
        return;
    }
    fprintf(f,
            "{\"bridge\": {\"frames_out\": %lld, \"corrupted\": %lld, \"cut\": %lld, "
            "\"plans\": %lld, \"states\": %lld, \"cmds\": %lld, \"cmds_at_stats\": %lld, "
            "\"publish_errors\": %lld, \"rx_frames_ok\": %u, \"rx_crc_errors\": %u, "
            "\"rx_format_errors\": %u}",
            (long long)b->frames_out, (long long)b->corrupted, (long long)b->dropped,
            (long long)b->plans, (long long)b->states, (long long)b->cmds,
            (long long)b->cmds_at_stats, (long long)b->publish_errors, b->rx.stats.frames_ok,
            b->rx.stats.crc_errors, b->rx.stats.format_errors);
    if (b->have_stats) {
        fprintf(f, ", \"firmware\": {");
        for (int i = 0; i < ARM_PIL_STATS_N; i++)
            fprintf(f, "%s\"%s\": %lld", i ? ", " : "", arm_pil_stat_name(i),
                    (long long)b->stats[i]);
        fprintf(f, "}");
    }
    fprintf(f, "}\n");
    if (fclose(f) != 0 || rename(tmp, b->stats_out) != 0)
        fprintf(stderr, "armchair-pil-bridge: --stats-out: cannot write '%s'\n", b->stats_out);
}

static void write_stats(bridge_t *b, bool final_stats) {
    if (!b->quiet || !final_stats)
        fprintf(stderr,
                "armchair-pil-bridge %d: %lld frames out (%lld corrupted, %lld cut), %lld plans, "
                "%lld states, %lld commands published; firmware: %s\n",
                b->id, (long long)b->frames_out, (long long)b->corrupted, (long long)b->dropped,
                (long long)b->plans, (long long)b->states, (long long)b->cmds,
                final_stats     ? "final stats received"
                : b->have_stats ? "stats of the last second"
                                : "no stats");
    write_stats_file(b);
}

int main(int argc, char **argv) {
    static bridge_t br; /* ~40 KiB of frame buffers */
    bridge_t *b = &br;
    if (parse_args(b, argc, argv) != 0 || build_settings(b) != 0) return 2;
    char aerr[ARM_ERRMSG_LEN];
    if (arm_msg_auth_init(&b->auth, &b->auth_set, ARM_AUTH_SENDER_ROBOT(b->id), aerr,
                          sizeof aerr) != ARM_OK) {
        fprintf(stderr, "armchair-pil-bridge %d: %s\n", b->id, aerr);
        return 2;
    }
    arm_rng_init_stream(&b->rng, b->fault_seed, ARM_STREAM_FAULT);
    arm_chan_robot_state(b->chan_state, b->id);
    arm_chan_robot_cmd(b->chan_cmd, b->id);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    b->lcm = lcm_create(b->url);
    if (!b->lcm) {
        fprintf(stderr, "armchair-pil-bridge: cannot start LCM\n");
        return 1;
    }
    if (b->qemu_elf && start_qemu(b) != 0) {
        lcm_destroy(b->lcm);
        return 1;
    }
    int rc = 1;
    const arm_frame_sink_t sink = { on_begin, on_data, on_end, b };
    arm_frame_rx_init(&b->rx, &sink);
    if (connect_serial(b) != 0) goto out;
    if (send_config(b) != 0) goto out;
    lcm_subscription_t *sp = lcm_subscribe(b->lcm, ARM_CHAN_PLAN, on_plan, b);
    lcm_subscription_t *ss = lcm_subscribe(b->lcm, b->chan_state, on_state, b);
    lcm_subscription_set_queue_capacity(sp, BRIDGE_QUEUE);
    lcm_subscription_set_queue_capacity(ss, BRIDGE_QUEUE);
    const int lfd = lcm_get_fileno(b->lcm);
    int64_t last_config = now_ms();
    rc = 0;
    while (!g_stop) {
        fd_set fds;
        FD_ZERO(&fds);
        FD_SET(lfd, &fds);
        FD_SET(b->fd, &fds);
        struct timeval tv = { 0, 200000 };
        int n = select((lfd > b->fd ? lfd : b->fd) + 1, &fds, NULL, NULL, &tv);
        if (n < 0 && errno != EINTR) {
            rc = 1;
            break;
        }
        if (n > 0 && FD_ISSET(b->fd, &fds) && serial_read(b) != 0) {
            fprintf(stderr, "armchair-pil-bridge %d: the serial connection closed\n", b->id);
            rc = 1;
            break;
        }
        if (n > 0 && FD_ISSET(lfd, &fds) && lcm_handle(b->lcm) != 0) {
            rc = 1;
            break;
        }
        if (now_ms() - last_config >= BRIDGE_CONFIG_PERIOD_MS) {
            last_config = now_ms();
            if (send_config(b) != 0) {
                rc = 1;
                break;
            }
        }
    }
    /* the firmware's counters: ask, wait for the answer (no faults on this frame) */
    b->corrupt_every = b->drop_every = b->cut_after = 0;
    b->plans_after = -1;
    const bool had = b->have_stats;
    b->have_stats = false;
    if (rc == 0 && send_frame(b, ARM_FRAME_STATS_REQ, NULL, 0) == 0) {
        const int64_t t0 = now_ms();
        while (!b->have_stats && now_ms() - t0 < BRIDGE_STATS_WAIT_MS) {
            fd_set fds;
            FD_ZERO(&fds);
            FD_SET(b->fd, &fds);
            struct timeval tv = { 0, 100000 };
            if (select(b->fd + 1, &fds, NULL, NULL, &tv) > 0 && serial_read(b) != 0) break;
        }
    }
    const bool final_stats = b->have_stats;
    b->have_stats = b->have_stats || had;
    write_stats(b, final_stats);
    {
        char line[ARM_ERRMSG_LEN];
        arm_msg_auth_format(&b->auth, line, sizeof line);
        fprintf(stderr, "armchair-pil-bridge %d: %s\n", b->id, line);
    }
out:
    if (b->fd > 0) close(b->fd);
    stop_qemu(b);
    lcm_destroy(b->lcm);
    return rc;
}
