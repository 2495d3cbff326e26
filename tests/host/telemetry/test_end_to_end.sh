#!/usr/bin/env bash
# Publisher -> log -> CSV -> plots: the demo publishes through laprob::telemetry::Publisher into a log
# (file:// URL, sender thread), laprob_log2csv converts it, scripts/plot-telemetry draws it.
#   test_end_to_end.sh DEMO LOG2CSV PLOT_SCRIPT
set -euo pipefail
demo="$1"; log2csv="$2"; plot="$3"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$demo" --url "file://$tmp/run.lcmlog?mode=w" --duration 0.5 --decimate master=10
"$log2csv" "$tmp/run.lcmlog" "$tmp/csv"
rows() { echo $(( $(wc -l <"$tmp/csv/$1.csv") - 1 )); }
[ "$(rows LAPROB_ROBOT_STATE)" -eq 500 ] || { echo "FAIL: robot state rows $(rows LAPROB_ROBOT_STATE)"; exit 1; }
[ "$(rows LAPROB_WRENCH)" -eq 500 ] || { echo "FAIL: wrench rows"; exit 1; }
[ "$(rows LAPROB_MASTER)" -eq 50 ] || { echo "FAIL: master rows (decimation 10)"; exit 1; }
[ "$(rows LAPROB_LOOP_STATS)" -eq 5 ] || { echo "FAIL: loop stats rows (decimation 100)"; exit 1; }
[ "$(rows LAPROB_EVENT)" -eq 2 ] || { echo "FAIL: event rows"; exit 1; }
"$plot" --title "end to end" "$tmp/csv" "$tmp/png"
for p in tracking rcm_error force; do
  [ "$(stat -c %s "$tmp/png/$p.png")" -gt 10000 ] || { echo "FAIL: $p.png too small"; exit 1; }
done
echo "ok: end to end"
