#!/usr/bin/env bash
# scripts/lcm-spy puts lcm.jar and laprob_lcmtypes.jar on the CLASSPATH, passes its arguments through,
# and starts lcm-spy's main class (its --help, since there is no display here).
#   test_lcm_spy_script.sh SCRIPT BUILD_DIR
set -euo pipefail
script="$1"; build="$2"
jar="$build/host/telemetry/laprob_lcmtypes.jar"
out="$(LAPROB_BUILD_DIR="$build" LAPROB_LCM_SPY_DRY_RUN=1 "$script" --lcm-url='memq://' 2>/dev/null)"
echo "$out"
grep -q "CLASSPATH=/usr/share/java/lcm.jar:$jar" <<<"$out" || { echo "FAIL: class path"; exit 1; }
grep -q "lcm.spy.Spy --lcm-url=memq://\$" <<<"$out" || { echo "FAIL: arguments"; exit 1; }
help="$(LAPROB_BUILD_DIR="$build" "$script" --help 2>&1 || true)"
grep -q "usage: lcm-spy" <<<"$help" || { echo "FAIL: lcm-spy did not start: $help"; exit 1; }
echo "ok: lcm-spy starts"
