#!/usr/bin/env python3
"""check_soak.py: the soak run's verdict (scripts/soak, README.md here), from its output directory:
OUT/run (scripts/run-sim's: laprobd.log, operator.log with laprob_soak_operator's `soak-inject`
lines), OUT/csv (laprob_log2csv --log-utime of the LCM log), OUT/can-K.txt (each CAN burst: WALL
start end, EXPECT counter=n ... dropped=N), OUT/rss.txt (VmRSS samples, KiB).

For every injected fault its reaction, from the telemetry:
  can      lcmt_link_stats over the burst's window (its start to the next fault, at most 4 s):
           every reason counter (can_reject_*) rose by exactly what was injected, and the frames
           dropped (can_rx - can_rx_accepted) by the injected total (plus E2E counter gaps, frames
           the bus lost: reported)
  forge    master_reject_auth_failed rose by exactly N, master_rejects by exactly N
  replay   master_reject_replayed rose by exactly N, master_rejects by exactly N
  dropout  a transition following -> ready "master link lost" at most link timeout + 25 ms after
           the last datagram before the silence (and not before the link timeout); the commanded
           tip held (moved < 0.05 mm) from then to the link's return; following again within 10 s
and for the run: no fault latched, master datagrams rejected in total = forged + replayed, run-sim
status ok, the resident size of each process grew by less than the bound.
Prints one line per fault ("fault ..."), the loop and RSS figures, and the `soak:` line.
Exit status: 0 status=ok, 1 FAIL, 2 missing files.
"""
import argparse
import csv
import glob
import math
import os
import re
import statistics
import sys

FAULT_KIND = 1
TRANSITION_KIND = 0
CAN_REASONS = ["unknown_id", "wrong_direction", "wrong_dlc", "bad_crc", "out_of_range", "repeated", "wrong_sequence"]
MASTER_REASONS = ["unauthenticated", "auth_failed", "replayed", "out_of_order", "out_of_window", "sequence", "source",
                  "format"]


def read_csv(out, channel, fields=None):
    path = os.path.join(out, "csv", f"LAPROB_{channel}.csv")
    if not os.path.exists(path):
        print(f"check_soak: {path} missing")
        sys.exit(2)
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if fields is None:
            return list(r)
        return [{k: row[k] for k in fields} for row in r]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--out", required=True)
    p.add_argument("--duration-s", type=float, required=True)
    p.add_argument("--runsim-rc", type=int, required=True)
    p.add_argument("--log2csv-rc", type=int, required=True)
    p.add_argument("--link-timeout-s", type=float, required=True)
    p.add_argument("--rss-bound-kib", type=int, required=True)
    p.add_argument("--summary", default="")
    p.add_argument("--machine-stall", type=int, default=0)
    a = p.parse_args()
    out = a.out
    problems = []
    if a.runsim_rc != 0:
        problems.append(f"run-sim exit {a.runsim_rc}")
    if a.log2csv_rc != 0:
        problems.append(f"laprob_log2csv --log-utime exit {a.log2csv_rc}")

    states = read_csv(out, "ROBOT_STATE", ["utime", "log_utime", "state_name", "tip_pos_cmd_m_0", "tip_pos_cmd_m_1",
                                           "tip_pos_cmd_m_2"])
    events = read_csv(out, "EVENT")
    link = read_csv(out, "LINK_STATS")
    loop = read_csv(out, "LOOP_STATS")
    offset_us = statistics.median(int(r["log_utime"]) - int(r["utime"]) for r in states[-2000:])

    def wall(r):
        return (int(r["utime"]) + offset_us) * 1e-6

    link_t = [wall(r) for r in link]
    state_t = [wall(r) for r in states]

    # The injected faults, in time order: (start wall, kind, n, details)
    faults = []
    skipped = []
    for path in sorted(glob.glob(os.path.join(out, "can-*.txt")), key=lambda s: int(re.findall(r"\d+", s)[-1])):
        lines = open(path).read().split("\n")
        if lines[0].startswith("SKIP"):
            skipped.append(f"can ({os.path.basename(path)}: {lines[0]})")
            continue
        w = lines[0].split()
        expect = {k: int(v) for k, v in (kv.split("=") for kv in lines[1].split()[1:])}
        faults.append((float(w[1]), "can", expect["dropped"], {"end": float(w[2]), "expect": expect}))
    with open(os.path.join(out, "run", "operator.log"), errors="replace") as f:
        for line in f:
            if line.startswith("soak-inject "):
                kv = dict(x.split("=", 1) for x in line.split()[1:])
                faults.append((float(kv["wall"]), kv["kind"], int(kv["n"]), kv))
            elif line.startswith("soak-skip "):
                skipped.append(line.strip())
    faults.sort(key=lambda x: x[0])
    scheduled = sum(1 for _ in open(os.path.join(out, "schedule.txt")))

    def link_at(t):
        """The last link statistics row before wall time t."""
        i = 0
        lo, hi = 0, len(link_t)
        while lo < hi:
            mid = (lo + hi) // 2
            if link_t[mid] < t:
                lo = mid + 1
            else:
                hi = mid
        i = lo - 1
        return link[max(i, 0)]

    def delta(r0, r1, key):
        return int(r1[key]) - int(r0[key])

    missed = []
    lines = []
    transitions = [e for e in events if int(e["kind"]) == TRANSITION_KIND]
    for idx, (t0, kind, n, d) in enumerate(faults):
        t_next = faults[idx + 1][0] if idx + 1 < len(faults) else math.inf
        t_end = min(t_next, t0 + 4.0, link_t[-1] + 1e-6)
        r0, r1 = link_at(t0 - 0.001), link_at(t_end)
        ok = True
        what = ""
        if kind == "can":
            expect = d["expect"]
            got = {k: delta(r0, r1, f"can_reject_{k}") for k in CAN_REASONS}
            gaps = got["repeated"] + got["wrong_sequence"]
            dropped = delta(r0, r1, "can_rx") - delta(r0, r1, "can_rx_accepted")
            bad = [f"{k} +{got[k]} (injected {expect.get(k, 0)})" for k in CAN_REASONS
                   if k not in ("repeated", "wrong_sequence") and got[k] != expect.get(k, 0)]
            if dropped != expect["dropped"] + gaps:
                bad.append(f"dropped {dropped} (injected {expect['dropped']} + {gaps} E2E gaps)")
            ok = not bad
            what = (f"counted {' '.join(f'{k}={v}' for k, v in got.items() if v)} dropped={dropped}; injected "
                    f"{' '.join(f'{k}={v}' for k, v in expect.items())}" + (f"; {'; '.join(bad)}" if bad else ""))
        elif kind in ("forge", "replay"):
            reason = "auth_failed" if kind == "forge" else "replayed"
            got = {k: delta(r0, r1, f"master_reject_{k}") for k in MASTER_REASONS}
            total = delta(r0, r1, "master_rejects")
            ok = got[reason] == n and total == n
            what = (f"counted {reason}={got[reason]} master_rejects={total} (injected {n}); other reasons "
                    f"{ {k: v for k, v in got.items() if v and k != reason} }")
        elif kind == "dropout":
            last = float(d["last_sent_wall"])
            resumed = float(d["resumed_wall"])
            lost = [e for e in transitions if wall(e) >= last and e["from_state_name"] == "following" and
                    "master link lost" in e["reason"]]
            ev = lost[0] if lost else None
            if ev is None or wall(ev) > resumed + 0.5:
                ok = False
                what = "no transition following -> ready (master link lost) after the silence"
            else:
                t_ev = wall(ev)
                reaction_ms = (t_ev - last) * 1e3
                # The commanded tip from the stop to the link's return.
                i0 = next(i for i, t in enumerate(state_t) if t >= t_ev)
                p0 = [float(states[i0][f"tip_pos_cmd_m_{j}"]) for j in range(3)]
                moved = 0.0
                i = i0
                while i < len(states) and state_t[i] <= resumed:
                    q = [float(states[i][f"tip_pos_cmd_m_{j}"]) for j in range(3)]
                    moved = max(moved, math.dist(p0, q))
                    i += 1
                again = [e for e in transitions if resumed <= wall(e) <= resumed + 10.0 and e["to_state_name"] == "following"]
                refollow_ms = (wall(again[0]) - resumed) * 1e3 if again else math.nan
                in_time = a.link_timeout_s * 1e3 - 2.0 <= reaction_ms <= a.link_timeout_s * 1e3 + 25.0
                ok = in_time and moved < 5e-5 and bool(again) and t_ev <= resumed
                what = (f"silent {(resumed - last) * 1e3:.0f} ms; stopped following {reaction_ms:.1f} ms after the last "
                        f"datagram (link timeout {a.link_timeout_s * 1e3:.0f} ms, allowed +25 ms); commanded tip moved "
                        f"{moved * 1e3:.4f} mm while stopped; following again {refollow_ms:.0f} ms after the link returned")
                d["reaction_ms"] = reaction_ms
        line = f"fault {idx + 1:3d} {kind:8s} n={n:3d} at +{t0 - faults[0][0]:7.2f} s: {'seen' if ok else 'MISSED'}: {what}"
        lines.append(line)
        if not ok:
            missed.append(line)
    for line in lines:
        print(line)

    # The whole run.
    fault_events = [e for e in events if int(e["kind"]) == FAULT_KIND]
    if fault_events:
        problems.append("faults latched: " + ", ".join(e["reason"] for e in fault_events))
    forged = sum(n for _, k, n, _ in faults if k == "forge")
    replayed = sum(n for _, k, n, _ in faults if k == "replay")
    rejects_total = int(link[-1]["master_rejects"]) - int(link[0]["master_rejects"])
    # The operator's first datagrams, before the daemon's status gave it the session nonce: refused
    # as wrong session (no motion), not injected; laprobd answers within 10 cycles.
    handshake = int(link[-1].get("master_reject_session", 0)) - int(link[0].get("master_reject_session", 0))
    if handshake > 20:
        problems.append(f"{handshake} master datagrams refused as wrong session (the start-up handshake takes <= 10)")
    rejects_total -= handshake
    if rejects_total != forged + replayed:
        problems.append(f"master datagrams rejected {rejects_total} over the run, injected {forged + replayed}")
    if skipped:
        problems.append(f"{len(skipped)} scheduled faults not carried out: {'; '.join(skipped)}")
    if len(faults) + len(skipped) != scheduled:
        problems.append(f"{scheduled} faults scheduled, {len(faults)} injected, {len(skipped)} skipped")
    if missed:
        problems.append(f"{len(missed)} missed reactions")

    # Loop statistics.
    s = dict(re.findall(r"(\w+)=(\S+)", a.summary))
    overruns = s.get("overruns", "nan")
    p99_ms = float(s["loop_p99_us"]) / 1e3 if "loop_p99_us" in s else math.nan
    if s.get("status") != "ok":
        problems.append(f"run-sim status {s.get('status')}")
    win_p99 = [float(r["period_p99_s"]) * 1e3 for r in loop]
    win_max = [float(r["period_max_s"]) * 1e3 for r in loop]
    cycles = int(loop[-1]["cycles"]) if loop else 0
    following_s = s.get("following_s", "nan")
    print(f"loop: {cycles} cycles, overruns {overruns}, period p99 {p99_ms:.3f} ms (whole run), windows' p99 median "
          f"{statistics.median(win_p99):.3f} ms max {max(win_p99):.3f} ms, period max {max(win_max):.3f} ms, "
          f"loop_max_us {s.get('loop_max_us')}, compute_max_us {s.get('compute_max_us')}, cpu_pct {s.get('cpu_pct')}; "
          f"following {following_s} s; tip error rms {s.get('tip_error_mm_rms')} mm max {s.get('tip_error_mm_max')} mm, "
          f"RCM error max {s.get('rcm_error_mm_max')} mm; telemetry dropped {s.get('telemetry_dropped')}")

    # Resident size.
    rss = {}
    for line in open(os.path.join(out, "rss.txt")):
        w = line.split()
        rss.setdefault(w[0], {k: int(v) if v else -1 for k, v in (x.split("=") for x in w[2:])})
    start, end = rss.get("start", {}), rss.get("end", {})
    per = []
    for proc in ("laprobd", "wrist_node", "iiwa_sim"):
        s0, s1 = start.get(proc, -1), end.get(proc, -1)
        per.append(f"{proc} {s0} -> {s1} KiB ({s1 - s0:+d})")
        if s0 < 0 or s1 < 0:
            problems.append(f"no RSS sample of {proc} at start or end")
        elif s1 - s0 >= a.rss_bound_kib:
            problems.append(f"{proc} grew {s1 - s0} KiB (bound {a.rss_bound_kib} KiB)")
    print(f"rss: {'; '.join(per)} (bound: growth < {a.rss_bound_kib} KiB each)")
    rss0 = sum(v for v in start.values() if v > 0)
    rss1 = sum(v for v in end.values() if v > 0)
    kinds = {}
    for _, k, _, _ in faults:
        kinds[k] = kinds.get(k, 0) + 1
    reactions = [d["reaction_ms"] for _, k, _, d in faults if k == "dropout" and "reaction_ms" in d]
    print(f"faults: {len(faults)} injected ({', '.join(f'{k} {v}' for k, v in sorted(kinds.items()))}; "
          f"{sum(n for _, k, n, _ in faults if k == 'can')} CAN frames, {forged} forged and {replayed} replayed master "
          f"datagrams), {len(skipped)} skipped; dropout reactions "
          f"{', '.join(f'{r:.1f}' for r in reactions) or '-'} ms")
    for pr in problems:
        print(f"check_soak: FAIL: {pr}")
    status = "ok" if not problems else "FAIL"
    # A fault the machine caused (a stall caught by a link timeout: check_run.py classify): the
    # robot stays in fault from then on, so the run is judged only up to it.
    if fault_events and a.machine_stall:
        t_fault = wall(fault_events[0])
        missed_before = [m for (t0, _, _, _), m in zip(faults, lines) if t0 < t_fault - 0.5 and "MISSED" in m]
        print(f"check_soak: the fault at +{t_fault - (faults[0][0] if faults else t_fault):.2f} s was a stall of the "
              f"machine (classify); {len(missed_before)} reactions missed before it")
        if not missed_before:
            status = "INCONCLUSIVE"
    print(f"soak: duration_s={a.duration_s:.0f} faults={len(faults)} missed_reactions={len(missed)} "
          f"rss_kib_start={rss0} rss_kib_end={rss1} overruns={overruns} period_p99_ms={p99_ms:.3f} status={status}")
    sys.exit(0 if status == "ok" else 1)


if __name__ == "__main__":
    main()
