#!/usr/bin/env python3
"""Plot a `unidyn sim` run from its CSV: joint angles, base attitude, momentum drift and constraint drift.

    unidyn sim --csv run.csv --plot run.png          (unidyn sim calls this script)
    python3 scripts/plot-sim.py run.csv run.png [--first-joint-q K] [--title TEXT]

Needs matplotlib (scripts/setup.sh installs it into the project's venv: .venv/bin/python). Reads the columns by
their names: t, q0.., the base attitude base_roll/pitch/yaw, momentum_ang_*/momentum_lin_*, energy and
constraint_error when present. --first-joint-q K: the q columns from qK on are joint angles (K = the base
joint's nq: 7 for a 6-DoF base, 0 for a fixed one).
"""
import argparse
import csv
import math
import sys


def fail(message):
    print(f"plot-sim.py: error: {message}", file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--first-joint-q", type=int, default=0)
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        fail(f"matplotlib is not importable from {sys.executable} ({e}); use the venv's Python (UNIDYN_PLOT_PYTHON)")
    try:
        with open(args.csv, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{args.csv}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{args.csv}: no data rows")
    header = rows[0]
    col = {name: k for k, name in enumerate(header)}
    if "t" not in col:
        fail(f"{args.csv}: no column 't' (not a unidyn sim CSV?)")
    try:
        data = [[float(x) for x in r] for r in rows[1:]]
    except ValueError as e:
        fail(f"{args.csv}: {e}")

    def column(name):
        return [r[col[name]] for r in data]

    t = column("t")
    joints = [n for n in header if n.startswith("q") and n[1:].isdigit() and int(n[1:]) >= args.first_joint_q]
    has_base = "base_roll" in col
    closed = "constraint_error" in col

    fig, ax = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    for n in joints:
        ax[0][0].plot(t, column(n), lw=1, label=n)
    ax[0][0].set_title("joint positions")
    ax[0][0].set_ylabel("rad (or m)")
    if len(joints) <= 16:
        ax[0][0].legend(fontsize=6, ncol=2)
    if has_base:
        for n in ("base_roll", "base_pitch", "base_yaw"):
            ax[0][1].plot(t, [math.degrees(x) for x in column(n)], label=n.replace("base_", ""))
        ax[0][1].set_title("base attitude")
        ax[0][1].set_ylabel("deg")
        ax[0][1].legend(fontsize=8)
    else:
        ax[0][1].text(0.5, 0.5, "fixed base", ha="center", va="center", transform=ax[0][1].transAxes)
        ax[0][1].set_title("base attitude")

    def drift(names):
        first = [column(n)[0] for n in names]
        cols = [column(n) for n in names]
        return [math.sqrt(sum((c[i] - f0) ** 2 for c, f0 in zip(cols, first))) for i in range(len(t))]

    def positive(xs):  # a log axis: exact zeros (t = 0, a fixed base's quaternions) are left out, not clamped
        return [x if x > 0 else float("nan") for x in xs]

    for label, names in (("angular (N m s)", ["momentum_ang_x", "momentum_ang_y", "momentum_ang_z"]),
                         ("linear (N s)", ["momentum_lin_x", "momentum_lin_y", "momentum_lin_z"])):
        ax[1][0].semilogy(t, positive(drift(names)), label=label)
    ax[1][0].set_title("total momentum drift |h(t) - h(0)|")
    ax[1][0].set_xlabel("t (s)")
    ax[1][0].legend(fontsize=8)
    if closed:
        ax[1][1].semilogy(t, positive(column("constraint_error")), label="grasp pose mismatch (m, rad)")
    ax[1][1].semilogy(t, positive(column("quaternion_norm_error")), label="quaternion norm error")
    ax[1][1].set_title("constraint drift")
    ax[1][1].set_xlabel("t (s)")
    ax[1][1].legend(fontsize=8)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
    if args.title:
        fig.suptitle(args.title, fontsize=10)
    fig.tight_layout()
    try:
        fig.savefig(args.png, dpi=110)
    except OSError as e:
        fail(f"{args.png}: {e.strerror}")


if __name__ == "__main__":
    main()
