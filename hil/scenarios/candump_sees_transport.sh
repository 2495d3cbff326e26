#!/bin/bash
# Inside the UML guest: candump -L on vcan0 records exactly what laprob_can_send sends through the
# socketcan transport, and laprob_can_dump (the transport's receive side) prints the same lines,
# timestamps included.
#   candump_sees_transport.sh LAPROB_CAN_SEND LAPROB_CAN_DUMP [IFACE]
set -euo pipefail
send=$1 dump=$2 iface=${3:-vcan0}
out=${LAPROB_HIL_RESULTS:?run me through run-in-uml}

fd64=$(for i in $(seq 0 63); do printf '%02X' "$i"; done)
frames=(123#DEADBEEF 12345678#01 321#R 321#R3 7FF# 000#0102030405060708 123##1AABB "1FFFFFFF##0$fd64")
# candump prints FD frames' flags with CANFD_FDF (0x4), which Linux 6.1 sets on every FD frame.
expected=(123#DEADBEEF 12345678#01 321#R 321#R3 7FF# 000#0102030405060708 123##5AABB "1FFFFFFF##4$fd64")
n=${#frames[@]}

receivers() { grep -c " $iface " /proc/net/can/rcvlist_all || true; }
before=$(receivers)
timeout 30 candump -L -n "$n" "$iface" > "$out/candump.log" &
candump_pid=$!
rm -f "$out/dump.ready"
timeout 30 "$dump" -n "$n" -T 25000 --ready-file "$out/dump.ready" "socketcan:$iface" > "$out/laprob_dump.log" &
dump_pid=$!

# Both must be listening before anything is sent: candump shows up in the kernel's receive lists.
for _ in $(seq 200); do
  if [ "$(receivers)" -ge $((before + 2)) ] && [ -e "$out/dump.ready" ]; then break; fi
  sleep 0.05
done
[ -e "$out/dump.ready" ] || { echo "laprob_can_dump did not start"; exit 1; }
[ "$(receivers)" -ge $((before + 2)) ] || { echo "candump did not start"; cat /proc/net/can/rcvlist_all; exit 1; }

"$send" "socketcan:$iface" "${frames[@]}"
wait "$candump_pid" || { echo "candump failed or timed out"; cat "$out/candump.log"; exit 1; }
wait "$dump_pid" || { echo "laprob_can_dump failed or timed out"; cat "$out/laprob_dump.log"; exit 1; }

echo "candump -L:"; cat "$out/candump.log"
printf '%s\n' "${expected[@]}" > "$out/expected.txt"
sed -E "s/^\([0-9]+\.[0-9]{6}\) $iface //" "$out/candump.log" > "$out/candump.frames"
if ! diff -u "$out/expected.txt" "$out/candump.frames"; then
  echo "FAIL: candump did not record what the transport sent"; exit 1
fi
if ! diff -u "$out/candump.log" "$out/laprob_dump.log"; then
  echo "FAIL: laprob_can_dump and candump -L disagree"; exit 1
fi
echo "PASS: candump saw all $n frames; laprob_can_dump printed the same lines"
