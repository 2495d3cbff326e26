#!/bin/bash
# One daemon HIL scenario: the whole simulated robot of the main job (scripts/run-sim: the arm
# simulator, the wrist node, laprobd, the scripted operator) on one CAN bus with a bus recorder,
# one fault caused while the daemon follows the operator, and the outcome checked from the daemon's
# log and LCM log (check_run.py), the bus log (laprob_daemon_bus_check, laprob_wrist_log_check) and
# the simulators' logs. The same scenario runs on the userspace bus (local:) at the shipped
# config/sim.yaml, and on vcan0 in the UML guest (socketcan:vcan0) with the time scaled
# (uml-timing.overrides, README.md).
#
#   daemon_scenario.sh SCENARIO SPEC RUN_SIM BUILD_DIR LOG_CHECK BUS_CHECK CAN_DUMP CAN_SEND LOG2CSV DBC
#     SCENARIO  normal | command-loss | inject | bus-off | restart
#     SPEC      socketcan:vcan0 | local:<name> ("local:auto" picks a fresh name)
#
# Every wait is on an observable event (a line in a log, a file, frames in the bus log) with a
# bounded timeout; nothing sleeps to let time pass. Results in $LAPROB_HIL_RESULTS: run/ (run-sim's
# output: laprobd.log, the LCM log and its CSVs, the simulators' and the operator's logs),
# run-sim.log, bus.log (candump -L format), check.log, figures.txt.
# Exit status: 0 pass; 1 fail; 2 usage; 4 inconclusive three times in a row (the machine stalled
# the daemon into a link timeout the scenario did not cause; each such run is repeated).
set -uo pipefail
[ $# = 10 ] || { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
scenario=$1 spec=$2 run_sim=$3 build=$4 check_bin=$5 bus_check=$6 dump_bin=$7 send_bin=$8 log2csv=$9 dbc=${10}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$(dirname "$run_sim")/.." && pwd)
out=${LAPROB_HIL_RESULTS:?run through ctest or run-in-uml (LAPROB_HIL_RESULTS)}
mkdir -p "$out"
case $scenario in normal|command-loss|inject|bus-off|restart) ;; *) echo "unknown scenario $scenario"; exit 2 ;; esac
case $spec in
  local:auto) spec="local:daemon-$scenario-$$" ;;
  local:?*|socketcan:?*) ;;
  *) echo "SPEC: socketcan:IF or local:NAME"; exit 2 ;;
esac
kind=${spec%%:*} bus=${spec#*:}
guest=${LAPROB_HIL_GUEST:-}

# Scratch: in the UML guest its private tmpfs (every write through hostfs costs the guest dearly),
# copied to the results at the end; on the host the results directory itself.
if [ -n "$guest" ]; then work=/dev/shm/daemon-$scenario; else work=$out; fi
run=$work/run
rm -rf "$run" "$out/run" "$out"/{bus.log,run-sim.log,check.log,figures.txt,inject.frames,runs.txt}
mkdir -p "$work"
# A local: bus lives in a directory of its own, removed at the end (socket paths under the results
# directory would be too long; a killed process leaves its socket behind).
local_dir=
if [ "$kind" = local ]; then
  local_dir=$(mktemp -d "${TMPDIR:-/tmp}/laprob-dhil.XXXXXX") || exit 2
  export LAPROB_CAN_LOCAL_DIR=$local_dir
fi

# --- timing: the configuration and the scale -------------------------------------------------
# On the host: the shipped configuration, real time. In the guest (no CAN in this kernel, and a
# system call costs 70-280 us there instead of ~1 us): the daemon at its slowest loop, the wrist
# node in slow motion, every timeout widened (uml-timing.overrides says which and why).
config=$root/config/sim.yaml
node_scale=1
poll_s=0.01
run_sim_args=()
if [ -n "$guest" ]; then
  config=$work/uml.yaml
  "$here/config-overlay.sh" "$root/config/sim.yaml" "$here/uml-timing.overrides" "$config" || exit 2
  node_scale=$(sed -n 's/^# node-time-scale: *\([0-9]*\).*/\1/p' "$here/uml-timing.overrides")
  op_rate=$(sed -n 's/^# operator-rate-hz: *\([0-9]*\).*/\1/p' "$here/uml-timing.overrides")
  run_sim_args+=(--no-realtime --operator-rate-hz "$op_rate" --ready-timeout-s 240
                 --node-arg --time-scale --node-arg "$node_scale" --node-arg --ticks-per-wake --node-arg 10)
  poll_s=0.05
fi
cfg() {  # cfg SECTION KEY: a value of the daemon's configuration
  awk -v s="$1" -v k="$2" '/^[a-z_]+:/ { sec = $1; sub(/:.*/, "", sec) }
    sec == s && $1 == k ":" { print $2; exit }' "$config"
}
heartbeat_timeout_s=$(cfg wrist heartbeat_timeout_s)
watchdog_s=$(cfg wrist watchdog_timeout_s)
loop_period_s=$(cfg loop period_s)
ms() { awk -v s="$1" 'BEGIN { printf "%d", s * 1000 + 0.5 }'; }
echo "scenario $scenario on $spec: config $config (loop $(ms "$loop_period_s") ms, heartbeat timeout" \
     "$(ms "$heartbeat_timeout_s") ms, node watchdog $(ms "$watchdog_s") ms node time), node time scale $node_scale"

# The recorder must not fall behind the bus (3,300 frames/s) when the machine is busy: on the host
# SCHED_FIFO 10 where permitted, below the robot's processes (run-sim: 60-80).
recorder_rt=()
if [ -z "$guest" ] && chrt -f 10 true 2>/dev/null; then recorder_rt=(chrt -f 10); fi

# --- polling without a process per poll ---------------------------------------------------
pause_fifo=$work/pause-$$
rm -f "$pause_fifo"
mkfifo "$pause_fifo" && exec {pause_fd}<>"$pause_fifo" && rm -f "$pause_fifo" || { echo "mkfifo failed"; exit 2; }
pause() { read -r -t "$1" -u "$pause_fd" _ || true; }

# Log followers: follow NAME FILE keeps FILE open; its complete lines accumulate in lines_NAME.
declare -A follow_fd follow_part
follow() {
  local fd
  exec {fd}<"$2" || return 1
  follow_fd[$1]=$fd
  follow_part[$1]=""
  declare -g -a "lines_$1=()"
}
refresh() {
  local name=$1 line
  local -n arr="lines_$1"
  while :; do
    line=""
    if ! IFS= read -r -u "${follow_fd[$name]}" line; then follow_part[$name]+=$line; return 0; fi
    arr+=("${follow_part[$name]}$line")
    follow_part[$name]=""
  done
}

pids=()
runsim_pid=
dump_pid=
stop_all() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  pids=()
}
cleanup() {
  stop_all
  if [ "$kind" = socketcan ]; then ip link set "$bus" up 2>/dev/null; fi
  [ -z "$local_dir" ] || rm -rf "$local_dir"
  if [ "$work" != "$out" ] && [ -d "$work" ]; then
    for f in bus.log run-sim.log inject.frames check.log; do [ -e "$work/$f" ] && cp "$work/$f" "$out/$f"; done
    [ -d "$run" ] && cp -r "$run" "$out/run"
  fi
}
trap cleanup EXIT

show() {
  echo "----- run-sim.log -----"; tail -n 30 "$work/run-sim.log" 2>/dev/null
  echo "----- laprobd.log -----"; grep -v 'frame-rejected\|rx-overflow' "$run/laprobd.log" 2>/dev/null | tail -n 25
  echo "----- wrist_node.log -----"; tail -n 12 "$run/wrist_node.log" 2>/dev/null
  echo "----- iiwa_sim.log -----"; tail -n 4 "$run/iiwa_sim.log" 2>/dev/null
}
fail() { echo "SCENARIO FAIL ($scenario on $spec): $*"; show; exit 1; }

# daemon_faulted: true once the daemon's log shows it latched a fault.
fault_scan=0
daemon_faulted() {
  local -n arr=lines_daemon
  refresh daemon
  for ((; fault_scan < ${#arr[@]}; fault_scan++)); do
    [[ ${arr[fault_scan]} == *'[daemon]'*'-> fault'* ]] && return 0
  done
  return 1
}
# wait_line NAME GLOB SECONDS WHAT: polls until a line of NAME's log matches GLOB (sets
# matched_line); gives up after SECONDS (a failure), or earlier when run-sim has ended or the
# daemon latched a fault it was not waited for (returns 1: the run is then judged as a whole,
# inconclusive if a stall of the machine explains it).
wait_line() {
  local name=$1 glob=$2 limit=$3 what=$4 i=0 t_end
  local -n arr="lines_$1"
  t_end=$((SECONDS + limit))
  while :; do
    refresh "$name"
    for ((; i < ${#arr[@]}; i++)); do
      if [[ ${arr[i]} == $glob ]]; then matched_line=${arr[i]}; return 0; fi
    done
    if ! kill -0 "$runsim_pid" 2>/dev/null; then echo "(run-sim ended while waiting for $what)"; return 1; fi
    if [ "$name" != daemon ] && daemon_faulted; then echo "(the daemon latched a fault while waiting for $what)"; return 1; fi
    [ "$SECONDS" -lt "$t_end" ] || fail "timed out after $limit s waiting for $what"
    pause "$poll_s"
  done
}
since_ms() {  # since_ms T: milliseconds from wall time T ($EPOCHREALTIME format) to now
  local now=$EPOCHREALTIME
  echo $(( (${now%.*} - ${1%.*}) * 1000 + (10#${now#*.} - 10#${1#*.}) / 1000 ))
}
wait_file() {  # wait_file FILE SECONDS WHAT
  local t_end=$((SECONDS + $2))
  until [ -e "$1" ]; do
    [ "$SECONDS" -lt "$t_end" ] || fail "timed out after $2 s waiting for $3"
    pause "$poll_s"
  done
}

# --- the scenario's parts ------------------------------------------------------------------
# The operator's script (laprob_scripted_operator): presence, settle, align to the tool, steady,
# then "pivot +x" (segment 4), the first motion. Every fault is caused once it runs.
duration=5
motion_delay_s=0.75
sim_extra=()
node_extra=()
case $scenario in
  normal) duration=10 ;;
  inject) duration=6 ;;
  command-loss) sim_extra=(--sim-arg --stats-every --sim-arg 0.01) ;;
  bus-off)
    # Off the bus for 300 ms after the bus-off (a pulled cable, not a glitch the node rides out
    # within the daemon's heartbeat timeout).
    node_extra=(--node-arg --bus-off-restart-ms --node-arg 300) ;;
esac
[ -z "$guest" ] || duration=$((duration * 2))

inject_frames() {  # the frames of the inject scenario, sent with the bus's own sender
  local t_end=$((SECONDS + 10)) rc
  while :; do
    "$bus_check" inject-frames "$work/bus.log" --node 1 > "$work/inject.frames" 2>&1
    rc=$?
    [ "$rc" = 0 ] && break
    [ "$rc" = 3 ] || fail "laprob_daemon_bus_check inject-frames: $(cat "$work/inject.frames")"
    if daemon_faulted; then echo "(the daemon latched a fault before the injection)"; return 1; fi
    [ "$SECONDS" -lt "$t_end" ] || fail "the bus log holds no frames to inject from"
    pause "$poll_s"
  done
  cat "$work/inject.frames"
  local frames=() line
  while read -r line; do
    case $line in FRAME\ *) frames+=("${line##* }") ;; esac
  done < "$work/inject.frames"
  # 20 ms apart: the node's firmware faults CommError after 8 rejected frames in a row, and the
  # daemon's setpoints in between reset that count.
  "$send_bin" --gap-us 20000 "$spec" "${frames[@]}" || fail "laprob_can_send failed"
}

# One run: recorder, run-sim, the action; sets runsim_rc, action_t.
attempt() {
  rm -rf "$run" "$work"/{bus.log,run-sim.log,dump.ready,candump.err,dump.err}
  mkdir -p "$run"
  action_t=
  reached=0
  fault_scan=0

  # 1. The recorder, listening before anything is sent.
  if [ "$kind" = socketcan ]; then
    candump -L -D "$bus" > "$work/bus.log" 2> "$work/candump.err" &
    dump_pid=$!
    pids+=($dump_pid)
    # Listening once vcan's receive list has one more entry.
    local t_end=$((SECONDS + 10))
    until grep -q " $bus " /proc/net/can/rcvlist_all 2>/dev/null; do
      [ "$SECONDS" -lt "$t_end" ] || fail "candump did not start listening"
      pause "$poll_s"
    done
  else
    "${recorder_rt[@]}" "$dump_bin" --no-fd --ready-file "$work/dump.ready" "$spec" > "$work/bus.log" 2> "$work/dump.err" &
    dump_pid=$!
    pids+=($dump_pid)
    wait_file "$work/dump.ready" 10 "laprob_can_dump to join $spec"
  fi

  # 2. The robot.
  "$run_sim" --build-dir "$build" --no-build --no-plots --config "$config" --can "$spec" --out "$run" \
    --duration-s "$duration" "${run_sim_args[@]}" "${sim_extra[@]}" "${node_extra[@]}" > "$work/run-sim.log" 2>&1 &
  runsim_pid=$!
  pids+=($runsim_pid)
  wait_file "$run/laprobd.pid" 60 "run-sim to start the daemon"
  follow daemon "$run/laprobd.log"
  follow node "$run/wrist_node.log"
  follow sim "$run/iiwa_sim.log"
  local ready_limit=60
  [ -z "$guest" ] || ready_limit=300
  wait_line daemon '*[daemon]*-> following*' "$ready_limit" "the daemon to follow the operator" || return 0
  wait_file "$run/operator.log" 10 "the operator's log"
  follow operator "$run/operator.log"
  wait_line operator '*segment  4: pivot +x*' 30 "the operator's first motion (pivot +x)" || return 0
  # Into the pivot's middle (1.5 s, minimum jerk: fastest at 0.75 s): the checks confirm from the
  # LCM log that the arm was moving when the fault came.
  pause "$motion_delay_s"

  # 3. The action, mid-motion. (PIDs read first, with builtins: the action's time is taken right
  # before the action itself.)
  reached=1
  local daemon_pid node_pid
  read -r daemon_pid < "$run/laprobd.pid"
  read -r node_pid < "$run/wrist_node.pid"
  case $scenario in
    command-loss)
      action_t=$EPOCHREALTIME
      kill -KILL "$daemon_pid" || fail "could not kill the daemon"
      echo "laprobd killed (SIGKILL) at $action_t"
      # The arm simulator stops commanding (its quality meter sees no answers) and brakes; the node's
      # watchdog disables it.
      wait_line sim '*aborts=[1-9]*' $((10 * node_scale)) "the arm simulator to abort commanding" || return 0
      echo "arm simulator: $matched_line (seen $(since_ms "$action_t") ms after the kill)"
      wait_line node '*mode enabled -> fault*' $((10 * node_scale)) "the wrist node's watchdog" || return 0
      echo "wrist node: $matched_line (seen $(since_ms "$action_t") ms after the kill)"
      ;;
    inject)
      action_t=$EPOCHREALTIME
      inject_frames || return 0
      echo "injected from $action_t"
      ;;
    bus-off)
      if [ "$kind" = socketcan ]; then
        action_t=$EPOCHREALTIME
        ip link set "$bus" down || fail "ip link set $bus down"
        echo "ip link set $bus down at $action_t"
        wait_line daemon '*[daemon]*-> fault*' $((10 * node_scale)) "the daemon to latch a fault" || { ip link set "$bus" up; return 0; }
        wait_line node '*off the bus*' $((10 * node_scale)) "the node to go off the bus" || { ip link set "$bus" up; return 0; }
        ip link set "$bus" up || fail "ip link set $bus up"
        echo "ip link set $bus up"
      else
        action_t=$EPOCHREALTIME
        # CAN_ERR_BUSOFF: every endpoint's controller reports bus-off; the node goes off the bus.
        "$send_bin" --gap-us 20000 "$spec" 20000040#0000000000000000 02F#0000000000000000 || fail "laprob_can_send failed"
        echo "bus-off error frame injected at $action_t"
      fi
      wait_line daemon '*[daemon]*-> fault*' $((10 * node_scale)) "the daemon to latch a fault" || return 0
      ;;
    restart)
      action_t=$EPOCHREALTIME
      kill -USR1 "$node_pid" || fail "could not signal the node"
      echo "node reset (SIGUSR1) at $action_t"
      wait_line daemon '*[daemon]*-> fault*' $((10 * node_scale)) "the daemon to latch a fault" || return 0
      ;;
  esac
  [ -z "$action_t" ] || echo "$action_t" > "$work/action.time"
}

# --- run (again, while inconclusive) and check ---------------------------------------------
verdict_inconclusive() {  # after a run that went wrong: 0 if check_run.py classify says a stall did it
  [ -s "$run/laprob.lcmlog" ] || return 1
  "$log2csv" --quiet --log-utime "$run/laprob.lcmlog" "$run/csv" > /dev/null 2>&1
  local expect=""
  case $scenario in bus-off) expect=wrist_node_lost,wrist_fault ;; restart) expect=wrist_restarted ;; esac
  python3 "$here/check_run.py" classify "$run" --expect "$expect" | tee -a "$work/check.log"
  [ "${PIPESTATUS[0]}" = 4 ]
}
normal_rc=1
for attempt_no in 1 2 3; do
  runsim_rc=
  attempt
  # run-sim ends by itself after the operator's script (a bounded wait: its own timeouts).
  t_end=$((SECONDS + duration * 3 + 120))
  while kill -0 "$runsim_pid" 2>/dev/null; do
    [ "$SECONDS" -lt "$t_end" ] || fail "run-sim did not end"
    pause 0.1
  done
  wait "$runsim_pid"
  runsim_rc=$?
  kill -TERM "$dump_pid" 2>/dev/null
  wait "$dump_pid" 2>/dev/null
  pids=()
  cat "$work/run-sim.log"
  summary=$(grep '^summary: ' "$work/run-sim.log")
  # What the run must look like: normal and inject end well; the daemon killed, or latching its
  # fault, make run-sim report that process (and only that).
  # (Killed, the daemon leaves a cut LCM log: run-sim reports laprob_log2csv too.)
  status=${summary##* status=}
  case $scenario in
    normal|inject) want_rc=0 want_status='ok' ;;
    command-loss) want_rc=1 want_status='failed:laprobd_(exit_137);*no_daemon_summary' ;;
    bus-off|restart) want_rc=1 want_status='failed:laprobd_(exit_1)' ;;
  esac
  if [ "$reached" = 1 ] && [ "$runsim_rc" = "$want_rc" ] && [[ $status == $want_status ]] &&
     [[ $status != *iiwa_sim* && $status != *wrist_node* && $status != *operator* ]]; then
    [ "$scenario" = normal ] || break
    # Normal operation: the daemon's own account (no fault, tracking and RCM within bounds). An
    # RCM excess right after a stall of the machine is no verdict: run again.
    "$log2csv" --quiet --log-utime "$run/laprob.lcmlog" "$run/csv" > "$work/log2csv.log" 2>&1 ||
      fail "the LCM log does not convert cleanly: $(cat "$work/log2csv.log")"
    python3 "$here/check_run.py" normal "$run" --min-following-s $((duration / 2)) > "$work/normal.txt"
    normal_rc=$?
    cat "$work/normal.txt"
    [ "$normal_rc" = 0 ] && break
    python3 "$here/check_run.py" rcm-stall "$run" --rcm-max-mm 0.1 | tee -a "$work/check.log"
    if [ "${PIPESTATUS[0]}" = 4 ]; then
      echo "----- run $attempt_no inconclusive (an RCM excess right after a stall of the machine); again -----"
      [ "$kind" = local ] && spec="local:daemon-$scenario-$$-$attempt_no" bus=${spec#*:}
      continue
    fi
    fail "daemon check"
  fi
  echo "----- run $attempt_no: run-sim exit $runsim_rc, status ${status:-none} (expected $want_rc, $want_status) -----"
  if verdict_inconclusive; then
    echo "----- run $attempt_no inconclusive (a stall of the machine, not the scenario); again -----"
    [ "$kind" = local ] && spec="local:daemon-$scenario-$$-$attempt_no" bus=${spec#*:}
    continue
  fi
  fail "run-sim exit $runsim_rc (expected $want_rc), summary: ${summary:-none}"
done
if [ "$attempt_no" = 3 ] && ! { [ "$reached" = 1 ] && [ "$runsim_rc" = "$want_rc" ] && [[ $status == $want_status ]] &&
                                 { [ "$scenario" != normal ] || [ "$normal_rc" = 0 ]; }; }; then
  echo "SCENARIO INCONCLUSIVE ($scenario on $spec): three runs, each stalled by the machine"
  show
  exit 4
fi
echo "runs=$attempt_no" > "$work/runs.txt"

# The checks. (The LCM log again, with each event's wall time: the reactions are measured against
# the action's wall time.)
check() { "$@" 2>&1 | tee -a "$work/check.log"; return "${PIPESTATUS[0]}"; }
lcm_rc=0
"$log2csv" --quiet --log-utime "$run/laprob.lcmlog" "$run/csv" > "$work/log2csv.log" 2>&1 || lcm_rc=$?
cat "$work/log2csv.log"
timing=()
[ "$node_scale" = 1 ] || timing=(--time-scale "$node_scale")
# The daemon's reaction: within its heartbeat timeout of the node's last heartbeat, plus what its
# loop (20 cycles) and the machine's scheduling (20 ms) add.
reaction_ms=$(awk -v h="$heartbeat_timeout_s" -v p="$loop_period_s" 'BEGIN { printf "%d", (h + 20 * p) * 1000 + 20 }')
send_period_s=$(awk -v ms="$(cfg arm send_period_ms)" 'BEGIN { print ms / 1000 }')
sim_abort_ms=$(awk -v p="$send_period_s" 'BEGIN { printf "%d", 100 * p * 0.1 * 1000 * 2 + 50 }')
last_heartbeat() { sed -n 's/^LAST_ENABLED_HEARTBEAT //p' "$work/check.log" | tail -n 1; }
case $scenario in
  normal)
    [ "$lcm_rc" = 0 ] || fail "the LCM log does not convert cleanly"
    cat "$work/normal.txt" >> "$work/check.log"
    check "$check_bin" decode "$work/bus.log" --node 1 --dbc "$dbc" "${timing[@]}" || fail "the bus log does not decode cleanly"
    ;;
  command-loss)
    # The daemon was killed: its LCM log may end in a cut event (laprob_log2csv exit 1), the rest reads.
    [ "$lcm_rc" -le 1 ] || fail "the LCM log cannot be read"
    check "$check_bin" decode "$work/bus.log" --node 1 --dbc "$dbc" --informational "${timing[@]}"
    slack=3
    [ -z "$guest" ] || slack=6
    check "$check_bin" loss "$work/bus.log" --node 1 --watchdog-ms "$(ms "$watchdog_s")" --slack-ms "$slack" "${timing[@]}" \
      || fail "the node's watchdog"
    check "$bus_check" after "$work/bus.log" --node 1 --since "$action_t" || fail "after the command loss"
    # The arm: the simulator's quality meter (answers in time over its last 100 messages, GOOD at
    # 90 %) ends commanding, and it brakes.
    check python3 "$here/check_run.py" sim-abort "$run" --max-ms "$sim_abort_ms" || fail "the arm simulator"
    ;;
  inject)
    [ "$lcm_rc" = 0 ] || fail "the LCM log does not convert cleanly"
    expect=$(sed -n 's/^EXPECT //p' "$work/inject.frames")
    check "$check_bin" decode "$work/bus.log" --node 1 --dbc "$dbc" --informational "${timing[@]}"
    check python3 "$here/check_run.py" inject "$run" --expect "$expect" --action "$action_t" || fail "daemon check"
    ;;
  bus-off)
    [ "$lcm_rc" = 0 ] || fail "the LCM log does not convert cleanly after the bus loss"
    check "$check_bin" decode "$work/bus.log" --node 1 --dbc "$dbc" --informational "${timing[@]}"
    check "$bus_check" after "$work/bus.log" --node 1 --since "$action_t" || fail "after the bus loss"
    check "$check_bin" busoff "$work/bus.log" --node 1 --min-gap-ms 50 "${timing[@]}" || fail "the node after the bus loss"
    check python3 "$here/check_run.py" fault "$run" --action "$action_t" --expect wrist_node_lost \
      --reference "$(last_heartbeat)" --max-reaction-ms "$reaction_ms" || fail "daemon check"
    ;;
  restart)
    [ "$lcm_rc" = 0 ] || fail "the LCM log does not convert cleanly after the restart"
    check "$check_bin" decode "$work/bus.log" --node 1 --dbc "$dbc" --informational "${timing[@]}"
    check "$bus_check" after "$work/bus.log" --node 1 --since "$action_t" || fail "after the restart"
    check python3 "$here/check_run.py" fault "$run" --action "$action_t" --expect wrist_restarted \
      --max-reaction-ms "$reaction_ms" || fail "daemon check"
    ;;
esac

{
  echo "scenario=$scenario spec=$spec"
  echo "$summary" | tr ' ' '\n' | grep -E '^(tip_error_mm_rms|tip_error_mm_max|rcm_error_mm_max|overruns|loop_max_us|status)='
  grep '^FIGURE' "$work/check.log" | sed 's/^FIGURE //' | tr ' ' '\n' | grep -vE '^(tip_error_mm_rms|tip_error_mm_max|rcm_error_mm_max|overruns|loop_max_us)='
  echo "node_time_scale=$node_scale"
  echo "config=$config"
  cat "$work/runs.txt"
} > "$work/figures.txt"
[ "$work" = "$out" ] || cp "$work"/{figures.txt,check.log,runs.txt,log2csv.log} "$out/"
echo "----- figures ($out/figures.txt) -----"
cat "$work/figures.txt"
echo "SCENARIO PASS ($scenario on $spec)"
