/*
 * The LCM host of the step loop (sim/step_loop.h): what armchair-sim runs.
 *
 * Publishes TEAM_STATE at each sampling instant, ROBOT_STATE_<id> every substep,
 * MISSION_EVENT for every event and, at the end, MISSION_SUMMARY; listens to PLAN and
 * ROBOT_CMD_<id>. Two modes (docs/SYSTEM.md "Lockstep and real time"):
 *   - lockstep: after TEAM_STATE(k) it waits for PLAN(k); after the ROBOT_STATEs of a
 *     substep it waits for the ROBOT_CMD of every robot answering them (same utime and
 *     mission id). A peer that does not answer within peer_timeout_us stops the mission
 *     with a message naming it. Peers must be listening before TEAM_STATE(0) (the run
 *     script waits for their multicast memberships); with retry_us > 0, TEAM_STATE(0) is
 *     repeated every retry_us until PLAN(0) comes (off by default); other repeats only
 *     with the fault settings below.
 *   - real time: substep j of step k is published at wall time start + utime(k, j); the
 *     command applied over a substep is the one answering its state received before the
 *     substep's wall slot ends, else the last safe command (below); late plans and
 *     commands are simply late.
 * Faults (docs/RELIABILITY.md): with cmd_retry_us / plan_retry_us > 0 a lockstep sim asks
 * again before its timeouts (the same ROBOT_STATE to the robots that have not answered, the
 * same TEAM_STATE); the firmware and the planner answer a repeat with the same command or
 * plan bytes. With cmd_timeout_us > 0 a robot still silent then gets the last safe command,
 * counted (missed_cmds), instead of the mission stopping: its last tracking command when at
 * most cmd_hold_us old (half a period by default) and of the same sampling period, else the
 * sim's brake (u = -s v, at most a_max per axis, no reversal within a substep: the
 * firmware's brake law); real time does the same for a substep whose slot ends without a
 * command. With plan_timeout_us > 0 a missing PLAN(k) is counted (missed_plans) and the
 * step goes on without one (the firmware keeps its last plan; its watchdog brakes a stale
 * one). pace_us > 0 makes each lockstep step last at least that wall time (tests that act
 * at a given step). TEAM_STATE.robot_alive[i] says whether robot i answered at least one
 * state of the step that just ended (both modes).
 * Authentication (set.auth, docs/SECURITY.md): before anything else every PLAN and
 * ROBOT_CMD is verified (MAC, sender, counter); a refused one is counted (auth_refused) and
 * never used; every message published is signed.
 * Validation: every PLAN and ROBOT_CMD is checked (msg/msg_check.h) before it is used;
 * undecodable, invalid (rejected) and not-ours (ignored: another mission, not awaited,
 * late, duplicate) messages are counted, rejections logged at most once a second.
 *
 * Every message is encoded into the host's own fixed buffers and sent with lcm_publish;
 * received messages are decoded into the host's structs (no allocation, no pointer into an
 * LCM buffer kept). Not thread-safe: one thread drives it.
 */
#ifndef ARM_SIM_LCM_IO_H
#define ARM_SIM_LCM_IO_H

#include <signal.h>
#include <lcm/lcm.h>

#include "armchair_mission_event_t.h"
#include "armchair_mission_summary_t.h"
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include "lcm_types/channels.h"
#include "msg/msg_auth.h"
#include "core/ratelog.h"
#include "msg/msg_check.h"
#include "msg/msg_convert.h"
#include "sim/step_loop.h"

#define ARM_LCM_IO_DEFAULT_PEER_TIMEOUT_US 60000000 /* 60 s: a slow MILP solve included */
#define ARM_LCM_IO_DEFAULT_RETRY_US        0 /* TEAM_STATE(0) repeat period; 0 = never repeat */
#define ARM_LCM_IO_BUF_LEN                 4096 /* >= encoded TEAM_STATE / ROBOT_STATE / EVENT / SUMMARY */
#define ARM_LCM_IO_QUEUE                   1024 /* subscription queue capacity, messages */

typedef struct arm_lcm_io_settings {
    bool realtime;           /* false: lockstep */
    bool expect_plans;       /* a planner is running (false for no-support) */
    int64_t peer_timeout_us; /* lockstep: longest wait for one answer, us, > 0 (fatal) */
    int64_t retry_us;        /* lockstep: TEAM_STATE(0) repeat period, us; 0 = never */
    int64_t cmd_timeout_us;  /* lockstep: a robot silent this long gets the last safe
                                 command; 0 = off (the peer timeout stops the mission) */
    int64_t plan_timeout_us; /* lockstep: go on without PLAN(k) after this; 0 = off */
    int64_t cmd_retry_us;    /* lockstep: publish the state again to a robot that has not
                                 answered after this, until cmd_timeout_us; 0 = never */
    int64_t plan_retry_us;   /* lockstep: publish TEAM_STATE(k) again after this while no
                                 PLAN(k), until the plan or peer timeout; 0 = never */
    int64_t cmd_hold_us;     /* a missing command: the last tracking command at most this
                                 old is held, else the sim brakes; 0 = half a period */
    int64_t pace_us;         /* lockstep: each step lasts at least this wall time (lets a
                                 test act at a given step); 0 = as fast as the peers */
    bool verbose;            /* one line per step on stderr */
    bool quiet;              /* no rejection / fault lines on stderr */
    arm_msg_auth_t *auth;    /* borrowed (msg/msg_auth.h): every PLAN and ROBOT_CMD verified
                                 first, every message published signed; NULL: neither */
} arm_lcm_io_settings_t;

typedef struct arm_lcm_io_stats {
    int64_t team_states, robot_states, events; /* published */
    int64_t plans, cmds;                       /* received and used */
    int64_t ignored;                           /* received: other mission, step, late, dup */
    int64_t garbage;                           /* undecodable */
    int64_t rejected_plans, rejected_cmds;     /* decoded but invalid (never used) */
    int64_t retries;                           /* TEAM_STATE repeats */
    int64_t state_repeats;                     /* ROBOT_STATE repeats */
    int64_t late_cmds;                         /* real time: substeps without a fresh cmd */
    int64_t missed_plans;                      /* lockstep: steps run without PLAN(k);
                                                   real time: steps k >= 1 without a fresh
                                                   plan */
    int64_t late_plans;                        /* plans after the sim left step k + 1 */
    int64_t missed_cmds;                       /* commands the sim replaced (lockstep:
                                                   lost or late; real time: not in the slot) */
    int64_t held_cmds, braked_cmds;            /* of those: last command held / braking */
    int64_t missed_by_robot[ARM_MAX_ROBOTS];
    int64_t dead_steps;                    /* robot-steps with robot_alive = 0 */
    int64_t auth_refused;                  /* refused by authentication, never used
                                                   (per reason: set.auth's counts) */
    int64_t late_by_robot[ARM_MAX_ROBOTS]; /* real time: late_cmds per robot */
    int64_t dead_by_robot[ARM_MAX_ROBOTS];
    int64_t duplicate_answers[ARM_MAX_ROBOTS]; /* answers beyond the states sent for a utime:
                                                   a second process with the same --id */
    int64_t duplicate_plans;                   /* PLANs beyond the TEAM_STATEs sent for their
                                                   step: a second planner on the URL */
} arm_lcm_io_stats_t;

typedef struct arm_lcm_io {
    lcm_t *lcm; /* borrowed */
    arm_lcm_io_settings_t set;
    const arm_world_t *world; /* borrowed: targets and captures for TEAM_STATE */
    int64_t mission_id;
    volatile sig_atomic_t *stop; /* set by a signal handler: stop waiting (may be NULL) */
    lcm_subscription_t *sub_plan;
    lcm_subscription_t *sub_cmd;
    /* lockstep waits */
    int want_plan_step; /* -1: not waiting */
    bool got_plan;
    int64_t want_cmd_utime; /* -1: not waiting (real time: latest state published) */
    int n_robots;
    bool got_cmd[ARM_MAX_ROBOTS];
    int last_plan_step; /* step of the latest plan taken, -1 none */
    int64_t sent_utime; /* utime of the latest ROBOT_STATE published, -1 none */
    int64_t step_utime; /* utime of the current step's TEAM_STATE */
    /* received values */
    armchair_plan_t plan_msg;     /* decode target */
    arm_plan_t plan;              /* summary of the latest accepted plan */
    bool plan_fresh;              /* real time: a plan arrived since the last TEAM_STATE */
    armchair_robot_cmd_t cmd_msg; /* decode target */
    arm_ctrl_cmd_t cmd[ARM_MAX_ROBOTS];
    bool has_cmd[ARM_MAX_ROBOTS];   /* real time: any command yet */
    bool fresh_cmd[ARM_MAX_ROBOTS]; /* a command answered a state of the current step */
    bool alive[ARM_MAX_ROBOTS];     /* robot_alive of the latest TEAM_STATE */
    /* duplicate ids: answers to the latest state of robot i vs times it was sent */
    int sent_count[ARM_MAX_ROBOTS], answer_count[ARM_MAX_ROBOTS];
    int64_t count_utime[ARM_MAX_ROBOTS];
    /* duplicate planners: PLANs answering step team_step[j] vs TEAM_STATEs sent for it, for
     * the latest step (j = 0) and the one before (j = 1: a slow planner's answer) */
    int team_step[2], team_sent[2], plan_answers[2];
    /* the peers' rejected_msgs counters: first and latest value seen in this mission */
    bool planner_rej_seen, robot_rej_seen[ARM_MAX_ROBOTS];
    int32_t planner_rej_first, planner_rej_last;
    int32_t robot_rej_first[ARM_MAX_ROBOTS], robot_rej_last[ARM_MAX_ROBOTS];
    /* real time clock */
    int64_t wall_start_us;
    int64_t last_team_wall_us; /* lockstep pacing: wall time of the latest TEAM_STATE */
    /* outgoing */
    armchair_team_state_t ts_msg;
    uint8_t buf[ARM_LCM_IO_BUF_LEN];
    arm_lcm_io_stats_t stats;
    char err[ARM_ERRMSG_LEN]; /* why the last callback failed */
    arm_ratelog_t log;        /* rejections and faults, rate-limited */
} arm_lcm_io_t;

void arm_lcm_io_default_settings(arm_lcm_io_settings_t *s);
int arm_lcm_io_validate_settings(const arm_lcm_io_settings_t *s, char *err, size_t errlen);

/* Subscribe PLAN and ROBOT_CMD_[1-9] on lcm for the mission of world w (initialised). */
int arm_lcm_io_init(arm_lcm_io_t *io, lcm_t *lcm, const arm_world_t *w,
                    const arm_lcm_io_settings_t *set, char *err, size_t errlen);

/* Start the next mission on the same subscriptions (armchair-sim --missions): world w
 * (initialised, its own mission id); per-mission state and the counters are reset. */
void arm_lcm_io_new_mission(arm_lcm_io_t *io, const arm_world_t *w);

/* The step loop's interface bound to io. */
void arm_lcm_io_bind(arm_lcm_io_t *io, arm_mission_io_t *out);

/* The mission's health (sim/step_loop.h) from the counters, reasons set. */
void arm_lcm_io_health(const arm_lcm_io_t *io, arm_mission_health_t *h);

/* Publish MISSION_SUMMARY for res (res->health included). */
int arm_lcm_io_publish_summary(arm_lcm_io_t *io, const arm_mission_result_t *res,
                               const char *scenario, arm_method_t method, uint64_t seed);

/* After the last mission: handle for us what is queued or in flight (nothing is used; a
 * refused message is still counted), so the closing counters include what peers and
 * attackers sent up to the end. ARM_OK or ARM_ERR_IO / ARM_ERR_STATE (stopped). */
#define ARM_LCM_IO_DRAIN_US 200000
int arm_lcm_io_drain(arm_lcm_io_t *io, int64_t us);

/* Unsubscribe (NULL-safe, idempotent); the lcm_t stays the caller's. */
void arm_lcm_io_cleanup(arm_lcm_io_t *io);

/* Monotonic wall clock, us. */
int64_t arm_lcm_io_now_us(void);

#endif /* ARM_SIM_LCM_IO_H */
