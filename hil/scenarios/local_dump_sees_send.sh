#!/bin/bash
# On the host, no VM: what cansend | candump do on a vcan, laprob_can_send | laprob_can_dump do on
# a local: bus. Two dumps, one FD and one classic-only, see the frames in order.
#   local_dump_sees_send.sh LAPROB_CAN_SEND LAPROB_CAN_DUMP
set -euo pipefail
send=$1 dump=$2
out=${LAPROB_HIL_RESULTS:?set LAPROB_HIL_RESULTS to a results directory}
mkdir -p "$out"
bus="hil-$$"

fd64=$(for i in $(seq 0 63); do printf '%02X' "$i"; done)
frames=(123#DEADBEEF 12345678#01 321#R 321#R3 7FF# 000#0102030405060708 123##1AABB "1FFFFFFF##0$fd64")
expected=(123#DEADBEEF 12345678#01 321#R 321#R3 7FF# 000#0102030405060708 123##5AABB "1FFFFFFF##4$fd64")
classic=(123#DEADBEEF 12345678#01 321#R 321#R3 7FF# 000#0102030405060708)

rm -f "$out"/dump*.ready
timeout 30 "$dump" -n "${#frames[@]}" -T 25000 --ready-file "$out/dump1.ready" "local:$bus" > "$out/dump1.log" &
d1=$!
timeout 30 "$dump" -n "${#classic[@]}" -T 25000 --no-fd --ready-file "$out/dump2.ready" "local:$bus" > "$out/dump2.log" &
d2=$!
for _ in $(seq 200); do
  [ -e "$out/dump1.ready" ] && [ -e "$out/dump2.ready" ] && break
  sleep 0.05
done
"$send" --wait-peers 2 --wait-ms 10000 "local:$bus" "${frames[@]}"
wait "$d1"; wait "$d2"

strip() { sed -E "s/^\([0-9]+\.[0-9]{6}\) $bus //" "$1"; }
cat "$out/dump1.log"
diff -u <(printf '%s\n' "${expected[@]}") <(strip "$out/dump1.log")
diff -u <(printf '%s\n' "${classic[@]}") <(strip "$out/dump2.log")
echo "PASS: both dumps saw what was sent on local:$bus"
