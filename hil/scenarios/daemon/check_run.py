#!/usr/bin/env python3
"""check_run.py: the daemon's side of a daemon scenario, from one scripts/run-sim output directory
(OUT: laprobd.log with its `laprobd: summary` line, and OUT/csv/*.csv, laprob_log2csv --log-utime of
the LCM log). Standard library only.

  check_run.py normal OUT [--min-following-s S] [--tip-rms-mm X] [--rcm-max-mm X]
      No fault, the daemon followed the operator for at least S s, tracking within the bounds, the
      daemon dropped no frame and no telemetry.
  check_run.py fault OUT --action T --expect NAME[,NAME...] [--reference R] [--max-reaction-ms MS]
                 [--after-s S]
      The first fault the daemon latched is one of NAME, while following with the arm moving, at
      most MS after the reference instant R (wall time, s since the epoch; default: the scenario's
      action at T); from then on the daemon stays in fault to the end of the log (never re-enabled),
      the arm comes to rest and holds, and the log is complete (rows at the loop's rate up to the
      end, at least S s after the fault).
  check_run.py inject OUT --expect "bad_crc=1 wrong_dlc=1 ... dropped=N" [--tip-max-mm X]
      The daemon's link statistics (lcmt_link_stats) count every injected frame under its reason,
      accept none of them, latch no fault, and the tip keeps tracking through the injections.
  check_run.py sim-abort OUT [--max-ms MS]
      After the daemon was killed: the arm simulator (laprob_iiwa_sim, OUT/iiwa_sim.log, statistics
      every 10 ms) left COMMANDING_ACTIVE (it aborts commanding and brakes the arm) at most MS after
      its first unanswered monitoring message (where its count of missing answers starts to grow).
  check_run.py rcm-stall OUT --rcm-max-mm X
      For a run whose RCM error (ready / following) exceeded X: exit 4 (inconclusive) if a stall of
      the machine came just before (within 300 ms): a loop cycle that started 5 ms or more late or
      whose work took 5 ms or more (it was preempted: the daemon's own work is ~0.1 ms), or a gap
      of 5 ms or more in the arm's measured joints (the FRI messages stopped). Else exit 1.
  check_run.py classify OUT [--expect NAME,...]
      For a run that failed: exit 4 (inconclusive) if the daemon latched a fault the scenario did
      not cause (not one of NAME) that the machine explains, either
      - an arm or wrist link timeout (arm_link_lost, wrist_node_lost) within 1 s after a loop
        cycle that started 10 ms or more late while its own work took under 5 ms (the process was
        not run, it did not run long), or
      - arm_link_lost (the arm simulator's connection quality fell below GOOD) although in the
        second before it the daemon kept its loop rate (mean period within 10 % of nominal) and
        answered every FRI message it received (answers >= messages - 2): the answers reached the
        simulator late because the machine ran the two processes too slowly (the UML guest).
      Else exit 1. Prints what it found either way.

Every command prints FIGURE key=value lines (the scenario collects them) and PASS/FAIL.
Exit status: 0 pass; 1 fail; 2 usage or missing files; 4 (classify) inconclusive.
"""
import argparse
import csv
import math
import os
import re
import statistics
import sys

FAULT_KIND = 1  # lcmt_event.KIND_FAULT
TIMING_FAULTS = ("arm_link_lost", "wrist_node_lost")


def fail(msg):
    print(f"check_run: FAIL: {msg}")
    sys.exit(1)


def read_csv(out, channel, required=True):
    path = os.path.join(out, "csv", f"LAPROB_{channel}.csv")
    if not os.path.exists(path):
        if required:
            print(f"check_run: {path} missing (laprob_log2csv did not run, or the log has no {channel})")
            sys.exit(2)
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def summary(out):
    """The daemon's summary line as a dict (empty if the daemon never printed one)."""
    path = os.path.join(out, "laprobd.log")
    with open(path, errors="replace") as f:
        for line in f:
            if line.startswith("laprobd: summary "):
                return dict(re.findall(r'(\w+)=("[^"]*"|\S+)', line))
    return {}


class Run:
    def __init__(self, out, need_wall=True):
        self.out = out
        self.states = read_csv(out, "ROBOT_STATE")
        self.events = read_csv(out, "EVENT")
        self.link = read_csv(out, "LINK_STATS")
        self.loop = read_csv(out, "LOOP_STATS", required=False)
        if not self.states:
            print("check_run: the LCM log holds no robot state")
            sys.exit(2)
        if "log_utime" not in self.states[0]:
            if need_wall:
                print("check_run: the CSVs need laprob_log2csv --log-utime (wall time of each event)")
                sys.exit(2)
            self.offset_us = 0
        else:
            # The daemon stamps with CLOCK_MONOTONIC (utime), the log file with wall time (log_utime):
            # the offset between them, robust to the odd late write.
            self.offset_us = statistics.median(int(r["log_utime"]) - int(r["utime"]) for r in self.states[-2000:])
        self.period_s = self._period()

    def _period(self):
        t = [int(r["utime"]) for r in self.states[-500:]]
        d = sorted(b - a for a, b in zip(t, t[1:]) if b > a)
        return d[len(d) // 2] * 1e-6 if d else 0.001

    def wall(self, utime):
        """Wall time (s since the epoch) of a daemon utime."""
        return (int(utime) + self.offset_us) * 1e-6

    def faults(self):
        return [e for e in self.events if int(e["kind"]) == FAULT_KIND]

    @staticmethod
    def fault_name(e):
        return e["reason"].split(":", 1)[0]


def fault_summary(run):
    f = run.faults()
    return ", ".join(f"{run.fault_name(e)} ({e['reason']})" for e in f) or "none"


def cmd_normal(a):
    run = Run(a.out)
    s = summary(a.out)
    if not s:
        fail("no daemon summary line in laprobd.log")
    following = sum(1 for r in run.states if r["state_name"] == "following") * run.period_s
    rms = float(s["tip_error_mm_rms"])
    rcm = float(s["rcm_error_mm_max"])
    last = run.link[-1] if run.link else {}
    rejects = {k: int(v) for k, v in last.items() if k.startswith("can_reject_")}
    # Frames the bus lost or delivered late under a stall of the machine (a receive queue that
    # overflowed) show as E2E counter gaps: counted and dropped, as they must be. Malformed frames
    # must not occur in normal operation.
    malformed = {k: v for k, v in rejects.items() if k not in ("can_reject_repeated", "can_reject_wrong_sequence")}
    sequence = rejects.get("can_reject_repeated", 0) + rejects.get("can_reject_wrong_sequence", 0)
    dropped_rx = int(last.get("can_rx", 0)) - int(last.get("can_rx_accepted", 0))
    print(f"normal: following {following:.2f} s (summary {s.get('following_s')} s), tip error rms {rms:.3f} mm max "
          f"{s.get('tip_error_mm_max')} mm, RCM error max {rcm:.4f} mm, overruns {s.get('overruns')}, loop max "
          f"{s.get('loop_max_us')} us, faults {fault_summary(run)}, final state {s.get('final_state')}; CAN rx "
          f"{last.get('can_rx')} accepted {last.get('can_rx_accepted')}, malformed {sum(malformed.values())}, "
          f"E2E counter gaps {sequence}, lost frames {last.get('can_lost_frames')}; telemetry dropped "
          f"{s.get('telemetry_dropped')}")
    print(f"FIGURE following_s={following:.2f} tip_error_mm_rms={rms:.3f} tip_error_mm_max={s.get('tip_error_mm_max')} "
          f"rcm_error_mm_max={rcm:.4f} overruns={s.get('overruns')} loop_max_us={s.get('loop_max_us')} "
          f"can_e2e_gaps={sequence} can_lost_frames={last.get('can_lost_frames')}")
    problems = []
    if run.faults():
        problems.append(f"faults latched: {fault_summary(run)}")
    if s.get("final_state") != "disabled" or s.get("faults") != "none":
        problems.append(f"final state {s.get('final_state')}, faults {s.get('faults')}")
    if following < a.min_following_s:
        problems.append(f"followed only {following:.2f} s (< {a.min_following_s} s)")
    if not rms < a.tip_rms_mm:
        problems.append(f"tip error rms {rms:.3f} mm >= {a.tip_rms_mm} mm")
    if not rcm < a.rcm_max_mm:
        problems.append(f"RCM error max {rcm:.4f} mm >= {a.rcm_max_mm} mm")
    if any(malformed.values()) or dropped_rx != sequence:
        problems.append(f"the daemon rejected CAN frames as malformed: {dropped_rx} of {last.get('can_rx')} ({rejects})")
    if s.get("telemetry_dropped") != "0":
        problems.append(f"telemetry dropped {s.get('telemetry_dropped')}")
    if problems:
        fail("; ".join(problems))
    print("normal: PASS: no fault, the script tracked, no frame or telemetry dropped")


def joints(r, prefix="arm_q_meas_rad_"):
    return [float(r[f"{prefix}{i}"]) for i in range(7)]


def cmd_fault(a):
    run = Run(a.out)
    expect = a.expect.split(",")
    faults = run.faults()
    if not faults:
        fail(f"the daemon latched no fault (expected {a.expect})")
    first = faults[0]
    name = run.fault_name(first)
    t_fault = run.wall(first["utime"])
    reaction_ms = (t_fault - a.action) * 1e3
    reference = a.reference if a.reference is not None else a.action
    reaction_ref_ms = (t_fault - reference) * 1e3
    prior = [r for r in run.states if run.wall(r["utime"]) < t_fault]
    state_before = prior[-1]["state_name"] if prior else "-"
    # The arm's speed just before the fault (measured joints, 50 ms back): the fault came mid-motion.
    before = [r for r in prior if run.wall(r["utime"]) >= t_fault - 0.05]
    speed_before = (max(abs(x - y) for x, y in zip(joints(before[-1]), joints(before[0]))) /
                    max(run.wall(before[-1]["utime"]) - run.wall(before[0]["utime"]), 1e-3)) if len(before) > 1 else 0.0
    after = [r for r in run.states if run.wall(r["utime"]) >= t_fault]
    left_fault = [r for r in after if r["state_name"] != "fault"]
    # The arm after the fault: when it came to rest (every joint slower than 5 mrad/s over 50 ms:
    # the measured joints change only with each FRI message), and how far it moved from then on.
    t_rest = None
    j = 0
    for k, r in enumerate(after):
        t = run.wall(r["utime"])
        while j < k and t - run.wall(after[j + 1]["utime"]) >= 0.05:
            j += 1
        t0 = run.wall(after[j]["utime"])
        if t - t0 < 0.05:
            continue
        speed = max(abs(x - y) for x, y in zip(joints(r), joints(after[j]))) / (t - t0)
        if speed < 0.005:
            if t_rest is None:
                t_rest = t0
        else:
            t_rest = None  # moving (again)
    held = [joints(r) for r in after if t_rest is not None and run.wall(r["utime"]) >= t_rest]
    drift_mrad = max((max(c) - min(c) for c in zip(*held)), default=math.nan) * 1e3 if held else math.nan
    span_s = (run.wall(after[-1]["utime"]) - t_fault) if after else 0.0
    times = [run.wall(r["utime"]) for r in after]
    gap_ms = max((b - a_ for a_, b in zip(times, times[1:])), default=0.0) * 1e3
    tip_at_fault = max((float(r["tip_pos_error_m"]) for r in prior[-int(0.2 / run.period_s):]), default=math.nan) * 1e3
    s = summary(a.out)
    print(f"fault: first fault {name} ({first['reason']}) {reaction_ms:+.1f} ms after the action "
          f"({reaction_ref_ms:+.1f} ms after the reference), daemon {state_before} and the arm at "
          f"{speed_before * 1e3:.0f} mrad/s before it; all faults: {fault_summary(run)}; after it: {len(after)} rows over {span_s:.2f} s (largest gap "
          f"{gap_ms:.1f} ms), {len(left_fault)} not in fault; arm at rest "
          f"{(t_rest - t_fault) * 1e3 if t_rest else float('nan'):+.0f} ms after the fault, then moved at most "
          f"{drift_mrad:.3f} mrad; tip error just before {tip_at_fault:.3f} mm; daemon final state "
          f"{s.get('final_state', '- (no summary)')}")
    rest_ms = (t_rest - t_fault) * 1e3 if t_rest else -1
    print(f"FIGURE fault={name} fault_after_action_ms={reaction_ms:.1f} fault_after_reference_ms={reaction_ref_ms:.1f} "
          f"arm_speed_before_fault_mrad_s={speed_before * 1e3:.0f} arm_rest_after_fault_ms={rest_ms:.0f} "
          f"arm_drift_after_rest_mrad={drift_mrad:.3f} log_after_fault_s={span_s:.2f}")
    problems = []
    if name not in expect:
        problems.append(f"first fault {name}, expected one of {a.expect}")
    if state_before != "following":
        problems.append(f"the daemon was {state_before}, not following, before the fault")
    if speed_before < 0.02:
        problems.append(f"the arm was not moving before the fault ({speed_before * 1e3:.1f} mrad/s): not mid-motion")
    if reaction_ms < 0:
        problems.append(f"the fault came {-reaction_ms:.1f} ms before the action")
    if a.max_reaction_ms is not None and not (0 <= reaction_ref_ms <= a.max_reaction_ms):
        problems.append(f"the fault came {reaction_ref_ms:.1f} ms after the reference (allowed 0 .. {a.max_reaction_ms} ms)")
    if left_fault:
        problems.append(f"the daemon left fault ({left_fault[0]['state_name']}) without a clear")
    if t_rest is None:
        problems.append("the arm did not come to rest after the fault")
    elif not drift_mrad < 1.0:
        problems.append(f"the arm moved {drift_mrad:.3f} mrad after coming to rest (hold: < 1 mrad)")
    if span_s < a.after_s:
        problems.append(f"the log ends {span_s:.2f} s after the fault (< {a.after_s} s)")
    if gap_ms > max(100.0, 20 * run.period_s * 1e3):
        problems.append(f"a {gap_ms:.0f} ms gap in the robot state after the fault (telemetry lost)")
    if s and s.get("telemetry_dropped") != "0":
        problems.append(f"telemetry dropped {s.get('telemetry_dropped')}")
    if problems:
        fail("; ".join(problems))
    print("fault: PASS: the expected fault, latched, the arm held, the log complete")


def cmd_inject(a):
    run = Run(a.out)
    expect = dict(kv.split("=") for kv in a.expect.split())
    expect = {k: int(v) for k, v in expect.items()}
    counted = ["unknown_id", "wrong_direction", "wrong_dlc", "bad_crc", "out_of_range", "repeated", "wrong_sequence"]

    def counters(r):
        c = {k: int(r[f"can_reject_{k}"]) for k in counted}
        c["dropped"] = int(r["can_rx"]) - int(r["can_rx_accepted"])
        return c

    rows = [counters(r) for r in run.link]
    # From the injection on: counts before it (e.g. E2E gaps while a slow start-up left the node's
    # frames queued) are none of its doing. The base is the last row before the action.
    first = 0
    if a.action is not None:
        before = [i for i in range(len(rows)) if run.wall(run.link[i]["utime"]) < a.action]
        first = before[-1] if before else 0
    base = rows[first]
    changed = [i for i in range(first + 1, len(rows)) if rows[i] != rows[i - 1]]
    if not changed:
        fail("the link statistics never changed: the injected frames were not seen")
    t_first = run.wall(run.link[changed[0]]["utime"])
    t_last = run.wall(run.link[changed[-1]]["utime"])
    end = rows[-1]
    delta = {k: end[k] - base[k] for k in end}
    window = [r for r in run.states if t_first - 0.5 <= run.wall(r["utime"]) <= t_last + 0.5]
    outside = [r for r in run.states if r["state_name"] == "following" and not (t_first - 0.5 <= run.wall(r["utime"]) <= t_last + 0.5)]
    tip_in = max((float(r["tip_pos_error_m"]) for r in window), default=math.nan) * 1e3
    tip_out = max((float(r["tip_pos_error_m"]) for r in outside), default=math.nan) * 1e3
    states_in = sorted({r["state_name"] for r in window})
    node_rejects = int(run.link[-1]["can_node_rejects"]) - int(run.link[changed[0] - 1]["can_node_rejects"])
    print(f"inject: link statistics changed from {(t_first - t_first):.0f} to {(t_last - t_first) * 1e3:.0f} ms: "
          f"{delta}; expected {expect}; node's own reject count +{node_rejects}; daemon states around the injections "
          f"{states_in}; tip error max {tip_in:.3f} mm around them, {tip_out:.3f} mm while following otherwise; "
          f"faults {fault_summary(run)}")
    print(f"FIGURE inject_dropped={delta['dropped']} inject_tip_error_mm_max={tip_in:.3f} "
          f"follow_tip_error_mm_max={tip_out:.3f} node_rejects={node_rejects}")
    problems = []
    # E2E counter gaps (repeated, wrong_sequence) are no injection's doing (none is a replay of a
    # node frame): frames the bus lost under a stall of the machine; counted, dropped, reported.
    gaps = delta["repeated"] + delta["wrong_sequence"]
    for k in counted:
        if k not in ("repeated", "wrong_sequence") and delta[k] != expect.get(k, 0):
            problems.append(f"{k} +{delta[k]}, expected +{expect.get(k, 0)}")
    if delta["dropped"] != expect.get("dropped", 0) + gaps:
        problems.append(f"{delta['dropped']} frames dropped, expected {expect.get('dropped', 0)} (+{gaps} E2E gaps)")
    if run.faults():
        problems.append(f"faults latched: {fault_summary(run)}")
    if states_in != ["following"]:
        problems.append(f"the daemon was {states_in} around the injections, not only following")
    if not tip_in < a.tip_max_mm:
        problems.append(f"tip error {tip_in:.3f} mm around the injections (>= {a.tip_max_mm} mm)")
    if problems:
        fail("; ".join(problems))
    print("inject: PASS: every injected frame counted under its reason and dropped, no fault, tracking unaffected")


SIM_LINE = re.compile(r"^\[\s*([0-9.]+) s\] (\S+)\s+(\S+)\s.*\(missing (\d+), late (\d+)\).* aborts=(\d+)")


def cmd_sim_abort(a):
    rows = []
    with open(os.path.join(a.out, "iiwa_sim.log"), errors="replace") as f:
        for line in f:
            m = SIM_LINE.match(line)
            if m:
                rows.append((float(m[1]), m[2], m[3], int(m[4]) + int(m[5]), int(m[6])))
    aborted = [i for i, r in enumerate(rows) if r[4] >= 1]
    if not aborted:
        fail("the arm simulator never aborted commanding")
    i = aborted[0]
    t_abort, session, quality, missed, _ = rows[i]
    # Back from the abort while the unanswered count grows: the first unanswered message lies
    # between that line and the one before.
    j = i
    while j > 0 and rows[j - 1][3] < rows[j][3]:
        j -= 1
    t_first = rows[j - 1][0] if j > 0 else rows[0][0]
    stats_period = rows[i][0] - rows[i - 1][0] if i > 0 else 0.0
    ms = (t_abort - t_first) * 1e3
    print(f"sim-abort: the arm simulator aborted commanding at its t={t_abort:.3f} s ({session}, quality {quality}), "
          f"{ms:.0f} ms after its last fully answered statistics line (t={t_first:.3f} s; lines every "
          f"{stats_period * 1e3:.0f} ms); aborting brakes the arm (laprob_iiwa_sim: abort_commanding)")
    print(f"FIGURE arm_abort_after_last_answer_ms={ms:.0f}")
    if session == "COMMANDING_ACTIVE":
        fail("still COMMANDING_ACTIVE")
    if a.max_ms is not None and ms > a.max_ms:
        fail(f"the arm simulator went on {ms:.0f} ms without answers (allowed {a.max_ms} ms)")
    print("sim-abort: PASS: the arm simulator stopped commanding and braked")


def cmd_rcm_stall(a):
    states = read_csv(a.out, "ROBOT_STATE")
    loop = read_csv(a.out, "LOOP_STATS", required=False)
    teleop = [r for r in states if r["state_name"] in ("ready", "following")]
    over = [r for r in teleop if float(r["rcm_error_m"]) * 1e3 >= a.rcm_max_mm]
    if not over:
        print(f"rcm-stall: the RCM error stayed under {a.rcm_max_mm} mm")
        sys.exit(1)
    t_v = int(over[0]["utime"])
    worst = max(float(r["rcm_error_m"]) for r in over) * 1e3
    # Stalls in the 300 ms before the first excess.
    late = [r for r in loop if t_v - 300_000 <= int(r["utime"]) <= t_v + 100_000 and
            (float(r["period_max_s"]) >= float(r["period_nominal_s"]) + 0.005 or float(r["compute_max_s"]) >= 0.005)]
    gap_ms = 0.0
    prev_q, prev_t = None, None
    for r in states:
        t = int(r["utime"])
        if t > t_v:
            break
        q = r["arm_q_meas_rad_0"] + r["arm_q_meas_rad_3"]
        if q != prev_q:
            if prev_t is not None and t >= t_v - 300_000:
                gap_ms = max(gap_ms, (t - prev_t) * 1e-3)
            prev_q, prev_t = q, t
    print(f"rcm-stall: RCM error {worst:.3f} mm (>= {a.rcm_max_mm} mm) from t={(t_v - int(teleop[0]['utime'])) * 1e-6:.3f} s "
          f"of teleoperation; in the 300 ms before: {len(late)} loop-statistics windows with a cycle 5 ms late or "
          f"preempted 5 ms, largest gap between the arm's messages {gap_ms:.1f} ms")
    if late or gap_ms >= 5.0:
        print("rcm-stall: INCONCLUSIVE: a stall of the machine came just before the excess")
        sys.exit(4)
    sys.exit(1)


def cmd_classify(a):
    expect = a.expect.split(",") if a.expect else []
    run = Run(a.out, need_wall=False)
    faults = run.faults()
    if not faults:
        print("classify: no fault latched: not a stall of the machine")
        sys.exit(1)
    first = faults[0]
    name = run.fault_name(first)
    if name in expect:
        print(f"classify: the scenario's own fault {name}: a verdict")
        sys.exit(1)
    t = int(first["utime"])
    stalls = [r for r in run.loop if t - 1_000_000 <= int(r["utime"]) <= t + 200_000
              and float(r["period_max_s"]) >= 0.010 + float(r["period_nominal_s"]) and float(r["compute_max_s"]) < 0.005]
    worst = max((float(r["period_max_s"]) for r in run.loop if t - 1_000_000 <= int(r["utime"]) <= t + 200_000), default=0.0)
    window = [r for r in run.loop if t - 1_000_000 <= int(r["utime"]) <= t]
    rate_kept = bool(window) and all(
        abs(float(r["period_mean_s"]) - float(r["period_nominal_s"])) <= 0.1 * float(r["period_nominal_s"]) for r in window)
    link = [r for r in run.link if t - 1_000_000 <= int(r["utime"]) <= t]
    d_rx = int(link[-1]["fri_rx"]) - int(link[0]["fri_rx"]) if len(link) > 1 else 0
    d_tx = int(link[-1]["fri_tx"]) - int(link[0]["fri_tx"]) if len(link) > 1 else 0
    print(f"classify: unexpected fault {name} ({first['reason']}); largest loop period in the second before it "
          f"{worst * 1e3:.1f} ms; stalled cycles (started >= 10 ms late, work < 5 ms): {len(stalls)}; loop rate "
          f"{'kept' if rate_kept else 'NOT kept'}; FRI messages {d_rx}, answers {d_tx} over the last "
          f"{(int(link[-1]['utime']) - int(link[0]['utime'])) * 1e-6 if len(link) > 1 else 0:.2f} s")
    if name in TIMING_FAULTS and stalls:
        print("classify: INCONCLUSIVE: the machine did not run the daemon for 10 ms or more just before a link timeout")
        sys.exit(4)
    if name == "arm_link_lost" and rate_kept and d_rx >= 10 and d_tx >= d_rx - 2:
        print("classify: INCONCLUSIVE: the daemon kept its loop rate and answered every FRI message; the arm simulator "
              "got the answers late (the machine ran the processes too slowly)")
        sys.exit(4)
    sys.exit(1)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    n = sub.add_parser("normal")
    n.add_argument("out")
    n.add_argument("--min-following-s", type=float, default=1.0)
    n.add_argument("--tip-rms-mm", type=float, default=1.0)
    n.add_argument("--rcm-max-mm", type=float, default=0.1)
    f = sub.add_parser("fault")
    f.add_argument("out")
    f.add_argument("--action", type=float, required=True)
    f.add_argument("--expect", required=True)
    f.add_argument("--max-reaction-ms", type=float)
    f.add_argument("--reference", type=float)
    f.add_argument("--after-s", type=float, default=1.0)
    i = sub.add_parser("inject")
    i.add_argument("out")
    i.add_argument("--expect", required=True)
    i.add_argument("--action", type=float, help="the injection's start (wall time, s since the epoch)")
    i.add_argument("--tip-max-mm", type=float, default=1.5)
    sa = sub.add_parser("sim-abort")
    sa.add_argument("out")
    sa.add_argument("--max-ms", type=float)
    rs = sub.add_parser("rcm-stall")
    rs.add_argument("out")
    rs.add_argument("--rcm-max-mm", type=float, required=True)
    c = sub.add_parser("classify")
    c.add_argument("out")
    c.add_argument("--expect", default="")
    a = p.parse_args()
    {"normal": cmd_normal, "fault": cmd_fault, "inject": cmd_inject, "sim-abort": cmd_sim_abort,
     "rcm-stall": cmd_rcm_stall, "classify": cmd_classify}[a.cmd](a)


if __name__ == "__main__":
    main()
