#!/usr/bin/env bash
# laprob_lcmtypes.jar holds one class per laprob LCM type (jar tf).
#   test_jar.sh JAR_TOOL JAR TYPE...
set -euo pipefail
jar_tool="$1"; jar="$2"; shift 2
[ -s "$jar" ] || { echo "FAIL: $jar missing or empty"; exit 1; }
listing="$("$jar_tool" tf "$jar")"
status=0
for t in "$@"; do
  if grep -qx "laprob/$t.class" <<<"$listing"; then
    echo "ok: laprob/$t.class"
  else
    echo "FAIL: laprob/$t.class not in $jar"; status=1
  fi
done
exit $status
