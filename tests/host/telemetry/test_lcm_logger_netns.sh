#!/usr/bin/env bash
# lcm-logger round trip over udpm:// multicast, inside a network namespace this test creates (so no
# packet can reach the machine's real interfaces), removed again on every exit path:
#   1. lcm-logger records while the demo publishes 1 s of 1 kHz telemetry (Publisher, sender thread);
#      laprob_log2csv finds every message of every channel in the log.
#   2. the multicast route is deleted while the demo publishes: failures are counted, nothing throws,
#      the demo reports them (exit 1).
#   test_lcm_logger_netns.sh DEMO LOG2CSV
# Every step has its own time limit, well inside CTest's, so the cleanup always runs. Namespaces
# this test left behind earlier (its creator gone, e.g. killed) are removed first.
# Exit 77 (CTest: skipped) only if this machine cannot create a namespace (not root).
set -euo pipefail
demo="$1"; log2csv="$2"
ns="laprob-tlm-$$-$RANDOM"
url='udpm://239.255.76.67:7667?ttl=0'
tmp="$(mktemp -d)"
logger_pid=""
demo_pid=""

stop_pid() {  # pid: TERM, then KILL after 5 s
  local pid="$1" i
  kill -TERM "$pid" 2>/dev/null || return 0
  for i in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}
cleanup() {
  if [ -n "$logger_pid" ]; then stop_pid "$logger_pid"; fi
  if [ -n "$demo_pid" ]; then stop_pid "$demo_pid"; fi
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

for old in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^laprob-tlm-[0-9]+-[0-9]+$' || true); do
  pid="${old#laprob-tlm-}"; pid="${pid%%-*}"
  if ! kill -0 "$pid" 2>/dev/null; then
    echo "removing namespace $old left by an earlier run"
    ip netns del "$old" || true
  fi
done

if ! ip netns add "$ns" 2>"$tmp/err"; then
  echo "SKIP: cannot create a network namespace: $(cat "$tmp/err")"
  exit 77
fi
in_ns() { timeout 30 ip netns exec "$ns" "$@"; }
in_ns ip link set lo up
in_ns ip link set lo multicast on
in_ns ip route add 224.0.0.0/4 dev lo
echo "namespace $ns: $(in_ns ip route show | tr '\n' ';')"

# 1. the round trip. `ip netns exec` execs lcm-logger, so $! is the logger (SIGTERM flushes and exits).
# A large receive buffer, so the kernel drops nothing while the logger waits for a CPU.
ip netns exec "$ns" lcm-logger -q -f --lcm-url="$url&recv_buf_size=4194304" "$tmp/run.lcmlog" &
logger_pid=$!
sleep 0.5  # let the logger join the group
in_ns "$demo" --url "$url" --duration 1 | tee "$tmp/demo.txt"
sleep 0.3  # let the logger drain its socket
stop_pid "$logger_pid"
logger_pid=""
timeout 30 "$log2csv" "$tmp/run.lcmlog" "$tmp/csv"
rows() { echo $(( $(wc -l <"$tmp/csv/$1.csv") - 1 )); }
udp() {  # a column of the namespace's Udp counters (/proc/net/snmp)
  in_ns awk -v want="$1" '/^Udp:/ { n++; if (n == 1) { for (i = 1; i <= NF; i++) col[$i] = i } else print $col[want] }' /proc/net/snmp
}
out_datagrams="$(udp OutDatagrams)"
in_datagrams="$(udp InDatagrams)"
published="$(awk '/^channel / { for (i = 1; i < NF; i++) if ($i == "published") s += $(i + 1) } END { print s + 0 }' "$tmp/demo.txt")"
status=0
# What the publisher did is exact: one datagram per published message (plus lcm-logger's own LCM
# self-test datagram), all delivered to the logger's socket.
if [ "$out_datagrams" -ne $((published + 1)) ] || [ "$in_datagrams" -ne "$out_datagrams" ]; then
  echo "FAIL: $published published, namespace sent $out_datagrams and delivered $in_datagrams datagrams"; status=1
else
  echo "ok: $published published = $out_datagrams - 1 datagrams sent, all delivered to the logger's socket"
fi
# What lcm-logger wrote: everything, unless its user-space queue dropped some while the machine was
# too loaded to schedule it (then at least half, none extra, and said so).
check() {  # channel expected
  local n; n="$(rows "$1")"
  if [ "$n" -eq "$2" ]; then
    echo "ok: $1: $n rows"
  elif [ "$n" -lt "$2" ] && [ "$n" -ge $(( ($2 + 1) / 2 )) ]; then
    echo "ok: $1: $n rows of $2 (lcm-logger dropped $(( $2 - n )) in user space: machine load $(cut -d' ' -f1 /proc/loadavg))"
  else
    echo "FAIL: $1: $n rows, expected $2"; status=1
  fi
}
check LAPROB_ROBOT_STATE 1000
check LAPROB_WRENCH 1000
check LAPROB_MASTER 1000
check LAPROB_LOOP_STATS 10
check LAPROB_LINK_STATS 10
check LAPROB_EVENT 2
grep -q '^publish_cost mode background' "$tmp/demo.txt" || { echo "FAIL: no cost line"; status=1; }

# 2. the route goes away while publishing: counted failures, no crash
ip netns exec "$ns" timeout 30 "$demo" --url "$url" --duration 1 --direct >"$tmp/fail.txt" 2>&1 &
demo_pid=$!
sleep 0.3
in_ns ip route del 224.0.0.0/4 dev lo
set +e
wait "$demo_pid"
rc=$?
set -e
demo_pid=""
grep '^channel LAPROB_ROBOT_STATE' "$tmp/fail.txt" || true
failures="$(awk '/^channel LAPROB_ROBOT_STATE/ { for (i = 1; i < NF; i++) if ($i == "failures") print $(i + 1) }' "$tmp/fail.txt")"
if [ "$rc" -ne 1 ] || [ -z "$failures" ] || [ "$failures" -eq 0 ]; then
  echo "FAIL: without a route the demo should count failures and exit 1 (rc $rc, failures '${failures}')"
  tail -20 "$tmp/fail.txt"
  status=1
else
  echo "ok: $failures publish failures counted without a route (exit $rc)"
fi
exit $status
