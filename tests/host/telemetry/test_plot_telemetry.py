#!/usr/bin/env python3
"""scripts/plot-telemetry: draws non-empty PNGs from small CSVs written here (the columns
laprob_log2csv writes), and refuses missing, empty and malformed input with a message and exit 2.

  test_plot_telemetry.py SCRIPT
"""

import csv
import math
import os
import subprocess
import sys
import tempfile

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def write_csv(path, header, rows):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def robot_state_csv(path, n=400, extra_columns=True):
    header = ["utime", "cycle", "state", "state_name"]
    header += [f"tip_pos_cmd_m_{i}" for i in range(3)] + [f"tip_pos_meas_m_{i}" for i in range(3)]
    header += ["tip_pos_error_m", "tip_rot_error_rad", "rcm_error_m"]
    rows = []
    for k in range(n):
        t = k * 1e-3
        cmd = [0.02 * math.cos(math.pi * t), 0.02 * math.sin(math.pi * t), 0.12]
        meas = [0.02 * math.cos(math.pi * (t - 0.005)), 0.02 * math.sin(math.pi * (t - 0.005)), 0.12]
        err = math.dist(cmd, meas)
        rows.append([1_700_000_000_000_000 + 1000 * k, k, 4, "TELEOP, teleop"] + cmd + meas
                    + [err, 1e-3 * abs(math.sin(t)), 1e-4 * (1 + math.sin(2 * t))])
    if not extra_columns:
        header = header[:-2] + header[-1:]
        rows = [r[:-2] + r[-1:] for r in rows]
    write_csv(path, header, rows)


def wrench_csv(path, n=400):
    header = ["utime", "wrist_force_valid", "wrist_force_status"] + [f"wrist_tip_force_N_{i}" for i in range(3)]
    rows = []
    for k in range(n):
        t = k * 1e-3
        valid = 0 if 100 <= k < 120 else 1
        rows.append([1_700_000_000_000_000 + 1000 * k, valid, 0 if valid else 1,
                     0.5 * math.sin(2 * math.pi * t), 0.3 * math.cos(2 * math.pi * t), -1.0])
    write_csv(path, header, rows)


failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(script, *args):
    return subprocess.run([script, *args], capture_output=True, text=True, timeout=120)


def main():
    script = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        csv_dir = os.path.join(tmp, "csv")
        out_dir = os.path.join(tmp, "png", "nested")
        os.makedirs(csv_dir)
        robot_state_csv(os.path.join(csv_dir, "LAPROB_ROBOT_STATE.csv"))
        wrench_csv(os.path.join(csv_dir, "LAPROB_WRENCH.csv"))

        r = run(script, "--title", "test", csv_dir, out_dir)
        check(r.returncode == 0, f"plots drawn (exit {r.returncode}: {r.stderr.strip()})")
        for name in ("tracking.png", "rcm_error.png", "force.png"):
            p = os.path.join(out_dir, name)
            ok = os.path.isfile(p) and os.path.getsize(p) > 10_000
            if ok:
                with open(p, "rb") as fh:
                    ok = fh.read(8) == PNG_MAGIC
            check(ok, f"{name} is a non-empty PNG")
            check(p in r.stdout, f"{name} is printed")

        # explicit files, optional columns absent
        robot_state_csv(os.path.join(tmp, "rs_min.csv"), n=3, extra_columns=False)
        r = run(script, "--robot-state", os.path.join(tmp, "rs_min.csv"),
                "--wrench", os.path.join(csv_dir, "LAPROB_WRENCH.csv"), os.path.join(tmp, "nodir"),
                os.path.join(tmp, "png2"))
        check(r.returncode == 0, f"explicit files, 3 rows, no rotation error column ({r.stderr.strip()})")

        def refused(args, needle, what):
            r = run(script, *args)
            check(r.returncode == 2 and needle in r.stderr,
                  f"{what}: exit {r.returncode}, message {r.stderr.strip()!r}")

        refused([os.path.join(tmp, "missing"), out_dir], "no such directory", "missing directory")
        empty_dir = os.path.join(tmp, "empty")
        os.makedirs(empty_dir)
        refused([empty_dir, out_dir], "LAPROB_ROBOT_STATE.csv: no such file", "no CSVs")
        open(os.path.join(empty_dir, "LAPROB_ROBOT_STATE.csv"), "w").close()
        refused([empty_dir, out_dir], "empty file", "empty robot state CSV")
        robot_state_csv(os.path.join(empty_dir, "LAPROB_ROBOT_STATE.csv"), n=0)
        refused([empty_dir, out_dir], "no data rows", "header only")
        robot_state_csv(os.path.join(empty_dir, "LAPROB_ROBOT_STATE.csv"), n=5)
        refused([empty_dir, out_dir], "LAPROB_WRENCH.csv: no such file", "no wrench CSV")
        write_csv(os.path.join(empty_dir, "LAPROB_WRENCH.csv"), ["utime", "other"], [[1, 2]])
        refused([empty_dir, out_dir], "missing column(s) wrist_tip_force_N_0", "wrong columns")
        write_csv(os.path.join(empty_dir, "LAPROB_WRENCH.csv"),
                  ["utime", "wrist_tip_force_N_0", "wrist_tip_force_N_1", "wrist_tip_force_N_2"],
                  [[1, 0, 0, 0], [2, "x", 0, 0]])
        refused([empty_dir, out_dir], "LAPROB_WRENCH.csv:3: not a number", "malformed value")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
