# Sourced by the scripts that record a mission with lcm-logger (run_mission.sh,
# test_suite_faults.sh). wait_log_summary LOG: before stopping the logger, wait until the
# sim's last message, MISSION_SUMMARY, is in the log file (at most 10 s; the logger flushes
# every 100 ms, but under load its writer thread can be seconds behind: a fixed 0.5 s lost
# the last two steps of a log), then one more flush interval. Returns 0 in every case (a
# log without the summary is the log check's business).
wait_log_summary() {
  local t=0
  while [ $t -lt 100 ] && ! grep -aq MISSION_SUMMARY "$1" 2>/dev/null; do
    sleep 0.1; t=$((t + 1))
  done
  sleep 0.3
  return 0
}
