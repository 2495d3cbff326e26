#!/usr/bin/env bash
# Instructions per 10 kHz step and per 1 kHz step of the wrist controller, counted by callgrind
# (deterministic) on the host build of laprob_firmware_step_cost.
#
#   step_cost.sh <path/to/laprob_firmware_step_cost> [fast_steps] [slow_steps]
#
# Prints "fast_step_instructions N" and "slow_step_instructions N" and exits 1 if a step is over
# its budget (10 kHz step < 2000, 1 kHz step < 20000 instructions, x86-64 host counts).
set -euo pipefail
exe=${1:?usage: step_cost.sh <laprob_firmware_step_cost> [fast_steps] [slow_steps]}
fast=${2:-10000}
slow=${3:-1000}
fast_budget=2000
slow_budget=20000
command -v valgrind >/dev/null || { echo "step_cost: valgrind not installed (scripts/install-deps.sh)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

count() {  # $1 = marked function; prints the instructions collected inside it
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" --toggle-collect="$1" \
    "$exe" "$fast" "$slow" >"$tmp/stdout" 2>"$tmp/stderr" || { cat "$tmp/stderr" >&2; exit 2; }
  sed -n 's/^==[0-9]*== Collected : \([0-9]*\)$/\1/p' "$tmp/stderr"
}

fast_total=$(count laprob_cost_fast_step)
slow_total=$(count laprob_cost_slow_step)
fast_per=$((fast_total / fast))
slow_per=$((slow_total / slow))
echo "fast_step_instructions $fast_per (budget $fast_budget, $fast steps)"
echo "slow_step_instructions $slow_per (budget $slow_budget, $slow steps)"
[ "$fast_per" -lt "$fast_budget" ] && [ "$slow_per" -lt "$slow_budget" ]
