#!/usr/bin/env bash
# The Java classes decode what the C++ publisher sends, as lcm-spy does: publish the demo telemetry
# into a log (file:// URL), then decode every event with LaprobSpyCheck (lcm.spy.LCMTypeDatabase).
#   test_java_decode.sh DEMO JAVA CLASSPATH
set -euo pipefail
demo="$1"; java="$2"; classpath="$3"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$demo" --url "file://$tmp/demo.lcmlog?mode=w" --direct --duration 0.3 --quiet
"$java" -Djava.awt.headless=true -cp "$classpath" LaprobSpyCheck "$tmp/demo.lcmlog" \
  LAPROB_ROBOT_STATE=laprob.lcmt_robot_state LAPROB_WRENCH=laprob.lcmt_wrench_estimate \
  LAPROB_LOOP_STATS=laprob.lcmt_loop_stats LAPROB_LINK_STATS=laprob.lcmt_link_stats \
  LAPROB_MASTER=laprob.lcmt_master_state LAPROB_EVENT=laprob.lcmt_event
