#!/usr/bin/env bash
# Boots the Cortex-M4F self-test image in QEMU (MPS2-AN386) and checks its result.
#
#   run-qemu.sh [--qemu PATH] [--timeout SECONDS] laprob_m4_selftest.elf
#
# Passes (exit 0) only if BOTH
#   * QEMU's exit status is 0 -- the image ends with semihosting SYS_EXIT and its status
#     reaches the host (0 pass, 1 a check failed, 2 fault; 124 here means the timeout hit), and
#   * the output contains the line "selftest: PASS" and no "selftest: FAIL" line.
# Used by the host build's CTest test firmware_cortex_m4_qemu and by the cross build's `qemu`
# target. Semihosting output arrives on QEMU's stderr; it is merged into stdout here.
set -uo pipefail

qemu="${LAPROB_QEMU_SYSTEM_ARM:-}"
timeout_s=60
elf=""
while [ $# -gt 0 ]; do
  case "$1" in
    --qemu) qemu="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) elf="$1"; shift ;;
  esac
done

if [ -z "$elf" ]; then
  echo "run-qemu: usage: $0 [--qemu PATH] [--timeout SECONDS] image.elf" >&2
  exit 2
fi
if [ ! -f "$elf" ]; then
  echo "run-qemu: FAIL: image '$elf' does not exist -- the cross build (target laprob_firmware_m4) did not produce it; run 'cmake --build <build dir>' and look at its output" >&2
  exit 1
fi
if [ -z "$qemu" ] || [[ "$qemu" == *-NOTFOUND ]]; then
  qemu="$(command -v qemu-system-arm || true)"
fi
if [ -z "$qemu" ] || [ ! -x "$qemu" ]; then
  echo "run-qemu: FAIL: qemu-system-arm not found; it is needed to run the Cortex-M4F self-test. Install it with: sudo scripts/install-deps.sh (Debian package qemu-system-arm)" >&2
  exit 1
fi

cmd=("$qemu" -M mps2-an386 -nographic -semihosting-config enable=on,target=native -kernel "$elf")
echo "run-qemu: ${cmd[*]}"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
# stdin from /dev/null: with -nographic QEMU would otherwise grab the terminal for its monitor.
timeout --kill-after=5 "$timeout_s" "${cmd[@]}" </dev/null >"$out" 2>&1
rc=$?
cat "$out"

status=0
if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
  echo "run-qemu: FAIL: timed out after ${timeout_s} s (exit $rc)"
  status=1
elif [ "$rc" -ne 0 ]; then
  echo "run-qemu: FAIL: QEMU exit status $rc (image: 1 = a check failed, 2 = fault)"
  status=1
fi
if grep -q 'Lockup' "$out"; then
  echo "run-qemu: FAIL: the CPU locked up (a fault while handling a fault: corrupted stack or vector table)"
  status=1
fi
if grep -qx 'selftest: FAIL' "$out"; then
  echo "run-qemu: FAIL: the image reported 'selftest: FAIL'"
  status=1
elif ! grep -qx 'selftest: PASS' "$out"; then
  echo "run-qemu: FAIL: no 'selftest: PASS' line in the output"
  status=1
fi
if [ "$status" -eq 0 ]; then
  echo "run-qemu: OK (exit status 0, selftest: PASS)"
fi
exit "$status"
