#!/bin/bash
# One wrist HIL scenario: a simulated wrist node (laprob_wrist_node), the host test client
# (laprob_wrist_client) and a bus recorder on one bus, then the log checked with the protocol
# (laprob_wrist_log_check). The same scenario runs on SocketCAN (vcan, inside the UML guest:
# candump -L records, cansend injects, ip link takes the interface down) and on the userspace bus
# (laprob_can_dump records, laprob_can_send injects, a bus-off error frame takes the bus away).
#
#   wrist_scenario.sh SCENARIO SPEC NODE CLIENT LOG_CHECK CAN_DUMP CAN_SEND DBC
#     SCENARIO  normal | command-loss | inject | bus-off | restart
#     SPEC      socketcan:vcan0 | local:<name> ("local:auto" picks a fresh name)
#
# Every wait is on an observable event (a ready file, a marker file the client writes, frames in
# the log, a line in the node's log) with a bounded timeout; nothing sleeps to let time pass.
# Results in $LAPROB_HIL_RESULTS: bus.log (candump -L format), node.log, client.log, client.csv,
# check.log, figures.txt.
set -uo pipefail
scenario=$1 spec=$2 node_bin=$3 client_bin=$4 check_bin=$5 dump_bin=$6 send_bin=$7 dbc=$8
out=${LAPROB_HIL_RESULTS:?run through run-in-uml or ctest (LAPROB_HIL_RESULTS)}
mkdir -p "$out"
markers=$out/markers
rm -rf "$markers" && mkdir -p "$markers"
# Scratch space: the guest's private tmpfs (run-in-uml mounts /dev/shm; its /tmp is the host's, on
# hostfs, where every write is expensive); on the host $TMPDIR or /tmp.
if [ -n "${LAPROB_HIL_GUEST:-}" ]; then scratch=/dev/shm; else scratch=${TMPDIR:-/tmp}; fi
rm -f "$out"/{bus.log,node.log,client.log,client.csv,check.log,figures.txt,node.ready,dump.ready,inject.done,summary.txt,node.stats}

case $spec in
  local:auto) spec="local:wrist-$scenario-$$" ;;
esac
kind=${spec%%:*} bus=${spec#*:}

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  if [ "$kind" = socketcan ]; then ip link set "$bus" up 2>/dev/null; fi
  if [ "${buslog:-}" != "$out/bus.log" ] && [ -e "${buslog:-}" ] && [ ! -e "$out/bus.log" ]; then cp "$buslog" "$out/bus.log"; fi
}
trap cleanup EXIT

fail() { echo "SCENARIO FAIL ($scenario on $spec): $*"; show; exit 1; }
show() {
  echo "----- node.log -----"; tail -n 30 "$out/node.log" 2>/dev/null
  echo "----- client.log -----"; cat "$out/client.log" 2>/dev/null
}
# wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND every 10 ms until it succeeds (SECONDS of
# wall time: waits on the client's progress are multiplied by the time scale). The pause
# is bash's own read timeout on a FIFO nobody writes to: no process per poll (that is expensive in
# the UML guest, where every system call of every process goes through the guest kernel).
pause_fifo=$(mktemp -u "$scratch/wrist-pause.XXXXXX")
mkfifo "$pause_fifo" && exec {pause_fd}<>"$pause_fifo" && rm -f "$pause_fifo" || { echo "mkfifo $pause_fifo failed"; exit 2; }
pause() { read -r -t "$1" -u "$pause_fd" _ || true; }
wait_for() {
  local limit=$1 what=$2; shift 2
  local n=$((limit * 100))
  for ((i = 0; i < n; i++)); do
    "$@" && return 0
    if [ -n "${client_pid:-}" ] && ! kill -0 "$client_pid" 2>/dev/null; then
      wait_client
      [ "$client_rc" = 4 ] && return 1  # an inconclusive run: the caller gives up this run
      fail "the client exited (status $client_rc) while waiting for $what"
    fi
    pause 0.01
  done
  fail "timed out after ${limit} s waiting for $what"
}
# The bus log: inside the UML guest on its private tmpfs (writing 3,300 lines/s through hostfs
# costs the guest dearly, and a log written there was found cut short), copied to the results at
# the end; on the host straight into them.
buslog=$out/bus.log
node_batch=()
if [ -n "${LAPROB_HIL_GUEST:-}" ]; then
  buslog=$scratch/wrist-bus-$$.log
  # One wake-up per node millisecond (10 ticks): the guest's timers wake a process about every
  # 1.2 ms at best anyway, and every wake-up costs system calls.
  node_batch=(--ticks-per-wake 10)
fi

receivers() { grep -c " $bus " /proc/net/can/rcvlist_all 2>/dev/null; }
more_receivers_than() { [ "$(receivers)" -gt "$1" ]; }
injection_frames_ready() { "$check_bin" inject-frames "$buslog" --node 1 > "$out/inject.frames" 2> /dev/null; }

# The node and the client keep 10 kHz / 1 kHz cycles and a 10 ms watchdog between them: on a loaded
# machine a normal-priority process can wait longer than that for a core. Run both under
# SCHED_FIFO where allowed (LAPROB_HIL_RT=0 turns it off).
# Not inside the UML guest: its kernel is one host process, where SCHED_FIFO tasks only starve the
# guest's own kernel threads (RT throttling).
rt=()
if [ "${LAPROB_HIL_RT:-1}" != 0 ] && [ -z "${LAPROB_HIL_GUEST:-}" ] && chrt -f 1 true 2>/dev/null; then
  rt=(--rt-priority 20)
fi

# 0. Time scale. In the UML guest every system call of every process goes through the guest kernel
# (ptrace): measured here at 90-280 us each (the host's load decides), against about 4 us on the
# host. At the protocol's real rates (3,300 frames/s, each sent once and received by two or three
# processes, 1 kHz host and node cycles) the scenario makes about 19 system calls per millisecond:
# more than the guest has. And the guest stalls now and then for 100-170 ms of wall time (the node
# alone in the guest, 5 s at host load 5: largest wake-up lateness 112 ms; the client, in the
# scenarios: up to 167 ms), a tripped 10 ms watchdog at real speed. So the guest runs the scenario
# in slow motion: node, client and log check take --time-scale S (S wall seconds per protocol
# second; every time, timeout, watchdog and figure stays in protocol time): S = 20 (a 160 ms stall
# becomes 8 ms), more if the measured system-call cost needs it for a guest load of about 40 %.
# On the host S = 1.
scale=1
if [ -n "${LAPROB_HIL_GUEST:-}" ]; then
  t0=$(date +%s%N)
  dd if=/dev/zero of=/dev/null bs=1 count=5000 2>/dev/null  # 10,000 read/write calls
  t1=$(date +%s%N)
  syscall_us=$(( (t1 - t0) / 10000000 ))
  scale=$(( (syscall_us * 19 + 399) / 400 ))
  [ "$scale" -ge 20 ] || scale=20
  scale=${LAPROB_HIL_TIME_SCALE:-$scale}
  echo "guest: ${syscall_us} us per system call (dd, 10,000 calls): time scale $scale"
  if [ "$scale" -gt 30 ]; then
    echo "SCENARIO FAIL ($scenario on $spec): the UML guest needs ${syscall_us} us per system call; even" \
         "30 x slow motion would not carry the protocol's traffic. The host's cores are busy elsewhere."
    exit 1
  fi
fi
timing=(--time-scale "$scale")

# The trajectory: 3 s on the host (1.5 turns of the 0.5 Hz bend circle). In the guest, where every
# protocol second costs 20-30 s of wall time, one full turn (2 s: every bend direction, thrust
# through two full periods, the 0.5 s fade in and out): the same checks (tracking bound, samples and
# echoed setpoints per second of trajectory, bus load, decode) over one period instead of 1.5. The
# command loss comes 1.0 s in (the fade-in done, the wrist moving at full amplitude), the restart at
# the trajectory's midway as on the host (1.0 s in).
traj_s=3 loss_at_s=1.5
[ -z "${LAPROB_HIL_GUEST:-}" ] || { traj_s=2; loss_at_s=1.0; }

inject() {  # one frame, with the bus's own tool
  if [ "$kind" = socketcan ]; then
    cansend "$bus" "$1"
  else
    # laprob_can_send stays on the bus for 40 ms after the frame (a frame of node 15 that node 1
    # ignores, 20 ms gaps): an endpoint that is sending when a peer leaves drops that peer's
    # connection, unread frames included (host/can local_bus.cpp send() on EPIPE), so a sender
    # that exits at once can lose its frame at a busy node.
    "$send_bin" --gap-us 20000 "$spec" "$1" 02F#0000000000000000
  fi
}

# One run of the scenario: recorder, node, client, the action; sets client_rc.
attempt() {
  rm -rf "$markers" && mkdir -p "$markers"
  rm -f "$buslog" "$out"/{node.ready,dump.ready,inject.done,inject.frames,summary.txt,node.stats}

  # 1. The recorder, listening before anything is sent.
  if [ "$kind" = socketcan ]; then
    local before
    before=$(receivers)
    # Line-buffered on the host (the log is read while it grows); block-buffered in the guest, where
    # every write is a guest system call (the inject scenario then finds its frames a few ms later).
    local linebuf=(stdbuf -oL)
    [ -z "${LAPROB_HIL_GUEST:-}" ] || linebuf=()
    "${linebuf[@]}" candump -L -D "$bus" > "$buslog" 2> "$out/candump.err" &
    pids+=($!)
    wait_for 10 "candump to listen" more_receivers_than "$before"
  else
    "$dump_bin" --no-fd --ready-file "$out/dump.ready" "$spec" > "$buslog" 2> "$out/dump.err" &
    pids+=($!)
    wait_for 10 "laprob_can_dump to join $spec" test -e "$out/dump.ready"
  fi

  # 2. The node.
  "$node_bin" --can "$spec" "${rt[@]}" "${timing[@]}" "${node_batch[@]}" --ready-file "$out/node.ready" \
    --stats-file "$out/node.stats" > "$out/node.log" 2>&1 &
  node_pid=$!
  pids+=($node_pid)
  wait_for 10 "the node to start" test -e "$out/node.ready"

  # 3. The client, with the scenario's options.
  local client_args=(--can "$spec" "${rt[@]}" "${timing[@]}" --marker-dir "$markers" --record "$out/client.csv"
                     --summary-file "$out/summary.txt")
  case $scenario in
    normal) client_args+=(--duration-s "$traj_s") ;;
    command-loss) client_args+=(--duration-s "$traj_s" --stop-sending-at-s "$loss_at_s") ;;
    inject) client_args+=(--duration-s 0 --hold-s 10 --hold-until-file "$out/inject.done" --expect-rejects 3) ;;
    bus-off) client_args+=(--duration-s 0 --expect-bus-loss) ;;
    restart) client_args+=(--duration-s "$traj_s" --expect-restart) ;;
    *) echo "unknown scenario $scenario"; exit 2 ;;
  esac
  "$client_bin" "${client_args[@]}" > "$out/client.log" 2>&1 &
  client_pid=$!
  pids+=($client_pid)

  # 4. The scenario's action, triggered by what the client reports.
  case $scenario in
    inject)
      wait_for $((30 * scale)) "the client to hold" test -e "$markers/hold-settled" || return
      # The frames to inject come from the recorded log itself: a corrupted copy of the latest
      # setpoint, replays of the Enable and Home commands, a replay of a setpoint of this hold.
      wait_for $((10 * scale)) "setpoints of the hold in the log" injection_frames_ready || return
      cat "$out/inject.frames"
      while read -r what frame; do
        inject "$frame" || fail "could not inject $what $frame"
        echo "injected $what $frame"
      done < "$out/inject.frames"
      touch "$out/inject.done"
      ;;
    bus-off)
      wait_for $((30 * scale)) "the client to hold" test -e "$markers/hold" || return
      if [ "$kind" = socketcan ]; then
        ip link set "$bus" down || fail "ip link set $bus down"
        echo "ip link set $bus down"
        wait_for $((10 * scale)) "the client to report the bus loss" test -e "$markers/bus-lost" || { ip link set "$bus" up; return; }
        wait_for $((10 * scale)) "the node to go off the bus" grep -q "off the bus" "$out/node.log" || { ip link set "$bus" up; return; }
        ip link set "$bus" up || fail "ip link set $bus up"
        echo "ip link set $bus up"
      else
        inject 20000040#0000000000000000  # CAN_ERR_BUSOFF: every endpoint's controller reports bus-off
        echo "injected a bus-off error frame"
      fi
      ;;
    restart)
      wait_for $((30 * scale)) "the client to be midway through the trajectory" test -e "$markers/midway" || return
      kill -USR1 "$node_pid" || fail "could not signal the node"
      echo "node reset (SIGUSR1)"
      ;;
  esac
  wait_client
}

# Reaps the client once (wait_for calls it when the client is gone early).
wait_client() {
  if [ -z "${client_rc:-}" ]; then
    wait "$client_pid"
    client_rc=$?
  fi
}

stop_all() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  pids=()
}

# The client exits 4 when the node timed out because the client itself was stalled longer than the
# watchdog (a busy machine): no verdict either way. Such a run is repeated, three runs at most.
for run in 1 2 3; do
  client_rc=
  client_pid=
  attempt
  kill -TERM "$node_pid" 2>/dev/null; wait "$node_pid" 2>/dev/null
  cat "$out/client.log"
  tail -n 12 "$out/node.log"
  [ "$client_rc" = 4 ] || break
  echo "----- run $run inconclusive: the client itself was stalled past the watchdog; again -----"
  stop_all
  if [ "$kind" = local ]; then spec="local:wrist-$scenario-$$-$run" bus=${spec#*:}; fi
done
echo "runs=$run" > "$out/runs.txt"
[ "$client_rc" = 0 ] || fail "client exit status $client_rc"

# 5. The log, checked with the protocol. (Stop the recorder first so the log is complete.)
stop_all
[ "$buslog" = "$out/bus.log" ] || cp "$buslog" "$out/bus.log"
echo "bus log: $(wc -l < "$out/bus.log") frames"
check() { "$check_bin" "$@" "${timing[@]}" 2>&1 | tee -a "$out/check.log"; return "${PIPESTATUS[0]}"; }
if [ "$scenario" = normal ]; then
  check decode "$out/bus.log" --node 1 --dbc "$dbc" || fail "the bus log does not decode cleanly"
else
  check decode "$out/bus.log" --node 1 --dbc "$dbc" --informational
fi
case $scenario in
  command-loss)
    slack=3  # the node's wake-up lateness in bus timestamps
    [ -z "${LAPROB_HIL_GUEST:-}" ] || slack=6  # plus its 1 ms batches and the guest's ~1.2 ms timer
    check loss "$out/bus.log" --node 1 --watchdog-ms 10 --slack-ms "$slack" || fail "command loss check" ;;
  inject)
    tolerance=0
    [ "$kind" = socketcan ] || tolerance=1  # no global frame order on a local: bus
    check injection "$out/bus.log" --node 1 --min-rejects 3 --order-tolerance "$tolerance" || fail "injection check" ;;
  bus-off) check busoff "$out/bus.log" --node 1 --min-gap-ms 50 || fail "bus-off check" ;;
  restart) check restart "$out/bus.log" --node 1 || fail "restart check" ;;
esac

{
  echo "scenario=$scenario spec=$spec"
  cat "$out/summary.txt" 2>/dev/null
  grep '^FIGURE' "$out/check.log" | sed 's/^FIGURE //' | tr ' ' '\n'
  grep -E '^(overruns|late_over_1ms|max_late_us|ticks|wakeups)=' "$out/node.stats" 2>/dev/null | sed 's/^/node_/'
  echo "realtime_priority=${rt[*]:-none}"
  echo "time_scale=$scale"
  cat "$out/runs.txt"
} > "$out/figures.txt"
echo "----- figures ($out/figures.txt) -----"
cat "$out/figures.txt"
echo "SCENARIO PASS ($scenario on $spec)"
