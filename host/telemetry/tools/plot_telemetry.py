#!/usr/bin/env python3
"""Plots laprob telemetry from the CSVs of laprob_log2csv.

  plot-telemetry [--robot-state CSV] [--wrench CSV] [--title TEXT] CSV_DIR OUT_DIR

Reads CSV_DIR/LAPROB_ROBOT_STATE.csv and CSV_DIR/LAPROB_WRENCH.csv (or the files given) and writes
into OUT_DIR (created if needed):
  tracking.png   commanded vs measured tip position per axis (trocar frame, mm) and the tip error
  rcm_error.png  RCM error (mm)
  force.png      the wrist's tip force estimate per axis and its norm (N); invalid samples left out
Time is seconds since the first sample (from utime). Exit status 0, 2 on missing, empty or malformed
input (with a message naming the file).
"""

import argparse
import csv
import math
import os
import sys

plt = None  # matplotlib.pyplot, imported once the input is known to be good (the import is slow)


def import_matplotlib():
    global plt
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as pyplot
    except ImportError as e:
        raise InputError(f"{sys.executable} cannot import matplotlib ({e}): install python3-matplotlib "
                         "(scripts/install-deps.sh) or set LAPROB_PYTHON") from None
    plt = pyplot


class InputError(Exception):
    pass


def read_columns(path, wanted, optional=()):
    """Reads the columns `wanted` (required) and `optional` of a CSV as floats."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file (convert a log first: laprob_log2csv LOG CSV_DIR)")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError(f"{path}: empty file (no header row)") from None
        index = {name: i for i, name in enumerate(header)}
        missing = [c for c in wanted if c not in index]
        if missing:
            raise InputError(f"{path}: missing column(s) {', '.join(missing)}")
        cols = [c for c in list(wanted) + list(optional) if c in index]
        data = {c: [] for c in cols}
        for lineno, row in enumerate(reader, start=2):
            if not row:
                continue
            try:
                for c in cols:
                    data[c].append(float(row[index[c]]))
            except (ValueError, IndexError):
                raise InputError(f"{path}:{lineno}: not a number in column {c!r}") from None
    n = len(data[cols[0]]) if cols else 0
    if n == 0:
        raise InputError(f"{path}: no data rows")
    return data


def seconds(utime):
    t0 = utime[0]
    return [(u - t0) * 1e-6 for u in utime]


def plot_tracking(rs, out, title):
    t = seconds(rs["utime"])
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(10, 9))
    for i, axis in enumerate("xyz"):
        ax = axes[i]
        ax.plot(t, [v * 1e3 for v in rs[f"tip_pos_cmd_m_{i}"]], label="commanded", lw=1.2)
        ax.plot(t, [v * 1e3 for v in rs[f"tip_pos_meas_m_{i}"]], label="measured", lw=1.0, ls="--")
        ax.set_ylabel(f"tip {axis} (mm)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    ax = axes[3]
    ax.plot(t, [v * 1e3 for v in rs["tip_pos_error_m"]], color="tab:red", lw=1.0, label="position error")
    ax.set_ylabel("tip error (mm)")
    ax.grid(True, alpha=0.3)
    if "tip_rot_error_rad" in rs:
        ax2 = ax.twinx()
        ax2.plot(t, [v * 1e3 for v in rs["tip_rot_error_rad"]], color="tab:purple", lw=0.8,
                 label="rotation error")
        ax2.set_ylabel("rotation error (mrad)")
        lines = ax.get_lines() + ax2.get_lines()
        ax.legend(lines, [ln.get_label() for ln in lines], loc="upper right", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"{title}tip tracking (trocar frame)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_rcm(rs, out, title):
    t = seconds(rs["utime"])
    e = [v * 1e3 for v in rs["rcm_error_m"]]
    rms = math.sqrt(sum(v * v for v in e) / len(e))
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, e, lw=1.0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("RCM error (mm)")
    ax.set_title(f"{title}RCM error: max {max(e):.3f} mm, rms {rms:.3f} mm")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_force(w, out, title):
    t = seconds(w["utime"])
    valid = w.get("wrist_force_valid", [1.0] * len(t))
    f = [[v if ok else math.nan for v, ok in zip(w[f"wrist_tip_force_N_{i}"], valid)] for i in range(3)]
    norm = [math.sqrt(a * a + b * b + c * c) for a, b, c in zip(*f)]
    fig, ax = plt.subplots(figsize=(10, 5))
    for i, axis in enumerate("xyz"):
        ax.plot(t, f[i], lw=1.0, label=f"F{axis}")
    ax.plot(t, norm, lw=1.2, color="k", label="|F|")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip force (N)")
    n_invalid = sum(1 for ok in valid if not ok)
    ax.set_title(f"{title}wrist tip force estimate (wrist frame)"
                 + (f", {n_invalid} invalid samples left out" if n_invalid else ""))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="plot-telemetry", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv_dir", help="directory of laprob_log2csv's CSVs")
    ap.add_argument("out_dir", help="directory for the PNGs")
    ap.add_argument("--robot-state", help="robot state CSV (default CSV_DIR/LAPROB_ROBOT_STATE.csv)")
    ap.add_argument("--wrench", help="wrench CSV (default CSV_DIR/LAPROB_WRENCH.csv)")
    ap.add_argument("--title", default="", help="prefix of the plot titles")
    args = ap.parse_args(argv)

    rs_path = args.robot_state or os.path.join(args.csv_dir, "LAPROB_ROBOT_STATE.csv")
    w_path = args.wrench or os.path.join(args.csv_dir, "LAPROB_WRENCH.csv")
    title = f"{args.title}: " if args.title else ""
    try:
        if not os.path.isdir(args.csv_dir) and not (args.robot_state and args.wrench):
            raise InputError(f"{args.csv_dir}: no such directory")
        pos = [f"tip_pos_{k}_m_{i}" for k in ("cmd", "meas") for i in range(3)]
        rs = read_columns(rs_path, ["utime", "tip_pos_error_m", "rcm_error_m"] + pos,
                          optional=["tip_rot_error_rad"])
        w = read_columns(w_path, ["utime"] + [f"wrist_tip_force_N_{i}" for i in range(3)],
                         optional=["wrist_force_valid"])
        import_matplotlib()
    except InputError as e:
        print(f"plot-telemetry: {e}", file=sys.stderr)
        return 2
    os.makedirs(args.out_dir, exist_ok=True)
    outputs = [os.path.join(args.out_dir, n) for n in ("tracking.png", "rcm_error.png", "force.png")]
    plot_tracking(rs, outputs[0], title)
    plot_rcm(rs, outputs[1], title)
    plot_force(w, outputs[2], title)
    for p in outputs:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
