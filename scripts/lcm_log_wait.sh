# Sourced by the scripts that record a mission with lcm-logger (run_mission.sh,
# test_suite_faults.sh).
#
# wait_log_summary LOG [LOGGER_PID [STALL_S [LCM_URL]]]: before stopping the logger, wait
# until the sim's last message, MISSION_SUMMARY, is in the log file, then 0.3 s more.
# lcm-logger flushes its file only when it writes an event at least --flush-interval after
# the previous flush, so the last events of a mission can sit in its buffer until it exits;
# with LCM_URL (udpm://ADDR:PORT...) an empty LCM_SELF_TEST message (which the log readers
# skip) is published to it every 0.2 s so that the logger writes, and flushes, again.
# There is no fixed cut-off that load could beat (a 10 s one once cut a lockstep log at
# step 3 of 14): it waits as long as the logger lives and the file keeps growing, and gives
# up only when the logger has died (LOGGER_PID given) or the file has not grown for STALL_S
# seconds (default 30). Returns 0 with the summary in the log, else 1 with the reason in
# LOG_WAIT_WHY.
lcm_log_nudge() { # lcm_log_nudge URL: one LCM datagram, channel LCM_SELF_TEST, no payload
  local hp=${1#udpm://}; hp=${hp%%\?*}
  local addr=${hp%%:*} port=${hp##*:}
  [ -n "$addr" ] && [ -n "$port" ] || return 0
  printf 'LC02\000\000\000\000LCM_SELF_TEST\000' 2>/dev/null >"/dev/udp/$addr/$port" || true
}
wait_log_summary() {
  local log=$1 pid=${2:-} stall_s=${3:-30} url=${4:-} size=-1 now still=0 tick=0
  LOG_WAIT_WHY=""
  while ! grep -aq MISSION_SUMMARY "$log" 2>/dev/null; do
    if [ -n "$pid" ] && ! kill -0 "$pid" 2>/dev/null; then
      grep -aq MISSION_SUMMARY "$log" 2>/dev/null && break
      LOG_WAIT_WHY="lcm-logger (pid $pid) exited before MISSION_SUMMARY reached $log"
      return 1
    fi
    [ -n "$url" ] && [ $((tick % 2)) -eq 0 ] && lcm_log_nudge "$url"
    tick=$((tick + 1))
    now=$(stat -c %s "$log" 2>/dev/null || echo 0)
    if [ "$now" = "$size" ]; then
      still=$((still + 1))
      if [ $still -ge $((stall_s * 10)) ]; then
        LOG_WAIT_WHY="no MISSION_SUMMARY in $log, which has not grown for $stall_s s"
        return 1
      fi
    else
      size=$now; still=0
    fi
    sleep 0.1
  done
  sleep 0.3
  return 0
}
