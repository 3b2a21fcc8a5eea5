#!/usr/bin/env python3
"""Work-precision comparison of `unidyn sim`'s integrators (CVODE Adams, CVODE BDF, fixed-step RK4) on a scenario.

    .venv/bin/python scripts/work-precision.py build/src/unidyn bench/results [--scenario NAME] [--duration T] [--repeats N]

Writes OUTDIR/work-precision.md (a markdown table, one row per run) and OUTDIR/work-precision.png (error against
right-hand-side evaluations and against wall time, log-log, one line per method).

 - reference: Adams at rtol 1e-13, atol 1e-15; its own uncertainty is the larger of its distance to BDF at the
   same tolerances and to RK4 at the smallest step of the sweep (both reported in the table's caption);
 - sweeps: Adams and BDF at rtol 1e-4 ... 1e-11 with atol = rtol * 1e-2; RK4 at steps 1e-1 ... 1e-4 (steps that
   divide the output step 0.1, so RK4 takes exactly the step it is given: `unidyn sim` shortens RK4's step to fit
   the output grid; 1e-1 ... 2e-2 because RK4 is already within 100x of round-off at 1e-2 on this scenario);
 - error: the max-norm of the difference of [q; v] from the reference's at the final time (q and v also apart;
   quaternions compared up to sign), and the largest such difference over the shared output grid (--output-step
   0.1); mixed units (m, rad, m/s, rad/s), absolute;
 - work: CVODE's right-hand-side evaluations plus, for BDF, those for its difference-quotient Jacobians
   (rhs_evals + rhs_evals_jacobian of `unidyn sim --json`); wall time: the median over --repeats runs (default 3)
   of the JSON's wall_time_s (the integrator driver's own clock: no process start, scenario set-up or CSV); a run
   whose first wall time exceeds --max-run-time (default 5 s) is timed once (marked in the table), to keep the
   whole script near 2 minutes on a loaded machine. The process CPU time (user + sys, median) is given beside it.

A run that fails (exit status 1) is recorded as failed in the table and left out of the plot. Needs numpy and
matplotlib (scripts/setup.sh installs them into the project's venv: .venv/bin/python).
"""
import argparse
import csv
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

OUTPUT_STEP = 0.1
REF = dict(method="adams", rtol=1e-13, atol=1e-15)
ATOL_FACTOR = 1e-2
RTOLS = [10.0 ** -k for k in range(4, 12)]
RK4_STEPS = [1e-1, 5e-2, 2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 1e-4]
STYLE = {"adams": dict(color="C0", marker="o", label="CVODE Adams (rtol 1e-4 … 1e-11)"),
         "bdf": dict(color="C1", marker="s", label="CVODE BDF (rtol 1e-4 … 1e-11)"),
         "rk4": dict(color="C2", marker="^", label="RK4 (step 1e-1 … 1e-4 s)")}


def fail(message):
    print(f"work-precision.py: error: {message}", file=sys.stderr)
    sys.exit(1)


class Run:
    """One configuration: its JSON summary (first run), wall times of all repeats, trajectory from its CSV."""

    def __init__(self, method, rtol=None, atol=None, step=None):
        self.method, self.rtol, self.atol, self.step = method, rtol, atol, step
        self.summary, self.walls, self.cpus, self.t, self.q, self.v = None, [], [], None, None, None
        self.ok, self.status = False, "not run"
        self.err = None  # dict: final, final_q, final_v, traj

    def label(self):
        if self.method == "rk4":
            return f"h = {self.step:g} s"
        return f"rtol {self.rtol:.0e}, atol {self.atol:.0e}"

    def args(self):
        a = ["--method", self.method]
        if self.method == "rk4":
            a += ["--step", repr(self.step)]
        else:
            a += ["--rtol", repr(self.rtol), "--atol", repr(self.atol)]
        return a


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return None
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float)
    qi = [i for i, h in enumerate(header) if h.startswith("q") and h[1:].isdigit()]
    vi = [i for i, h in enumerate(header) if h.startswith("v") and h[1:].isdigit()]
    qi.sort(key=lambda i: int(header[i][1:]))
    vi.sort(key=lambda i: int(header[i][1:]))
    return data[:, header.index("t")], data[:, qi], data[:, vi]


def execute(binary, base_args, run, csv_path):
    cmd = [binary, "sim"] + base_args + run.args() + ["--output-step", repr(OUTPUT_STEP), "--json", "--quiet"]
    if csv_path:
        cmd += ["--csv", csv_path]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if p.returncode == 2:
        fail(f"{' '.join(cmd)}: wrong command line: {p.stderr.strip()}")
    try:
        summary = json.loads(p.stdout)
    except json.JSONDecodeError:
        summary = None
    return p.returncode, summary, p.stderr, cpu


def perform(binary, base_args, run, repeats, tmpdir, max_run_time):
    csv_path = os.path.join(tmpdir, f"{run.method}-{run.rtol or run.step}.csv")
    for k in range(repeats):
        if k == 1 and run.walls and run.walls[0] > max_run_time:
            break  # a long run is timed once
        rc, summary, stderr, cpu = execute(binary, base_args, run, csv_path if k == 0 else None)
        run.cpus.append(cpu)
        if k == 0:
            run.summary = summary
            if rc != 0 or summary is None or summary.get("status") != "ok":
                run.status = (summary or {}).get("status") or f"failed (exit {rc}): {stderr.strip()[-200:]}"
                if rc not in (0, 1):
                    run.status = f"crashed (exit {rc}): {stderr.strip()[-200:]}"
                run.ok = False
                if summary and summary.get("wall_time_s") is not None:
                    run.walls.append(summary["wall_time_s"])
                return run  # a failed run is not timed again
            run.ok, run.status = True, "ok"
            traj = read_csv(csv_path)
            if traj is None:
                run.ok, run.status = False, "no trajectory"
                return run
            run.t, run.q, run.v = traj
        if summary is not None and summary.get("wall_time_s") is not None:
            run.walls.append(summary["wall_time_s"])
    return run


def quaternion_blocks(q, nv):
    """Start indices of the unit quaternions in q: nq - nv of them, found as 4 consecutive columns of unit norm
    at every output time (the free base's q3..q6 in the built-in scenarios)."""
    k = q.shape[1] - nv
    blocks, i = [], 0
    while i + 4 <= q.shape[1] and len(blocks) < k:
        if np.all(np.abs(np.linalg.norm(q[:, i:i + 4], axis=1) - 1) < 1e-6):
            blocks.append(i)
            i += 4
        else:
            i += 1
    if len(blocks) != k:
        fail(f"found {len(blocks)} unit quaternions in q, expected nq - nv = {k}")
    return blocks


def difference(a, b, quats):
    """Row-wise max-norm of (q_a - q_b), quaternion blocks up to sign, and of (v_a - v_b)."""
    dq = a.q - b.q
    for i in quats:
        minus = a.q[:, i:i + 4] + b.q[:, i:i + 4]
        flip = np.max(np.abs(minus), axis=1) < np.max(np.abs(dq[:, i:i + 4]), axis=1)
        dq[flip, i:i + 4] = minus[flip]
    eq = np.max(np.abs(dq), axis=1)
    ev = np.max(np.abs(a.v - b.v), axis=1)
    return eq, ev


def compare(run, ref, quats):
    n = min(len(run.t), len(ref.t))
    if n != len(ref.t) or not np.allclose(run.t[:n], ref.t[:n], atol=1e-9):
        fail(f"{run.method} {run.label()}: output grid differs from the reference's")
    eq, ev = difference(run, ref, quats)
    e = np.maximum(eq, ev)
    return dict(final=e[-1], final_q=eq[-1], final_v=ev[-1], traj=float(np.max(e)))


def work(run):
    s = run.summary or {}
    return (s.get("rhs_evals") or 0) + (s.get("rhs_evals_jacobian") or 0)


Run.work = work
Run.wall = lambda r: statistics.median(r.walls) if r.walls else float("nan")
Run.cpu = lambda r: statistics.median(r.cpus) if r.cpus else float("nan")


def fit(points):
    """Least-squares slope of log10(y) against log10(x)."""
    if len(points) < 2:
        return None
    x, y = np.log10(np.array(points, dtype=float)).T
    return float(np.polyfit(x, y, 1)[0])


def slopes(runs, floor):
    """Per method: slopes of the final and the trajectory error against work, and (CVODE) against rtol, RK4
    against the step; over the runs whose error is above 10x the reference's uncertainty."""
    out = {}
    for m in ("adams", "bdf", "rk4"):
        rs = [r for r in runs if r.method == m and r.ok]
        fin = [r for r in rs if r.err["final"] > 10 * floor]
        trj = [r for r in rs if r.err["traj"] > 10 * floor]
        knob = (lambda r: r.step) if m == "rk4" else (lambda r: r.rtol)
        out[m] = dict(
            n_final=len(fin), n_traj=len(trj),
            final_work=fit([(r.work(), r.err["final"]) for r in fin]),
            traj_work=fit([(r.work(), r.err["traj"]) for r in trj]),
            final_wall=fit([(r.wall(), r.err["final"]) for r in fin]),
            final_knob=fit([(knob(r), r.err["final"]) for r in fin]),
            traj_knob=fit([(knob(r), r.err["traj"]) for r in trj]))
    return out


def fmt(x, digits=2):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}e}"


def row(r, duration, uncertainty, repeats, is_reference=False):
    s = r.summary or {}
    if not r.ok:
        return (f"| {r.method} | {r.label()} | {s.get('steps', '–')} | {s.get('rhs_evals', '–')} | – | – | – | – "
                f"| **{r.status}** | – | – | – |")
    jac = s.get("rhs_evals_jacobian") or 0
    evals = f"{s['rhs_evals']}" + (f" + {jac}" if jac else "")
    wall = r.wall()
    per = 1e6 * wall / work(r) if work(r) else float("nan")
    rtf = duration / wall if wall > 0 else float("nan")
    once = "" if len(r.walls) >= repeats else " ¹"

    def e(x):
        return fmt(x) + (" (≤ ref.)" if x <= uncertainty and not is_reference else "")

    if is_reference:
        errs = "| reference | – | – | – |"
    else:
        errs = f"| {e(r.err['final'])} | {fmt(r.err['final_q'])} | {fmt(r.err['final_v'])} | {fmt(r.err['traj'])} |"
    return (f"| {r.method} | {r.label()} | {s['steps']} | {evals} | {wall:.4f}{once} | {r.cpu():.3f} | {per:.1f} "
            f"| {rtf:.1f} " + errs)


def table(runs, ref, check_runs, checks, uncertainty, sl, meta):
    L = []
    L.append(f"# Work–precision: `unidyn sim` integrators on the `{meta['scenario']}` scenario")
    L.append("")
    L.append(f"{meta['label']}; simulated {meta['duration']:g} s. Generated by `{meta['command']}` "
             f"({meta['date']}, {meta['elapsed']:.0f} s in all) — see the script's docstring.")
    L.append("")
    L.append(
        f"**Reference**: CVODE Adams at rtol {REF['rtol']:g}, atol {REF['atol']:g} "
        f"({ref.summary['steps']} steps, {work(ref)} RHS evaluations). Its uncertainty, from its distance to two "
        "independent tight runs (max-norm of Δ[q; v] at the final time; over the whole output grid in brackets): "
        + "; ".join(f"{name}: {fmt(c['final'])} ({fmt(c['traj'])})" for name, c in checks)
        + f". Taken as the larger, ≈ {fmt(uncertainty, 1)}: errors below it are not resolved (marked ≤ ref.) and "
        "runs below 10× it are left out of the slopes."
        + (" The RK4 check is the closer by far: the BDF check's distance is mostly BDF's own error, and the "
           "reference is likely better than the figure taken."
           if math.isfinite(checks[1][1]["final"]) and checks[1][1]["final"] < 0.5 * checks[0][1]["final"] else ""))
    L.append("")
    L.append(
        "**Columns**: Adams and BDF with atol = rtol × 1e-2; RK4's step divides the output step (0.1 s) and so is "
        "the step taken. *RHS evals*: CVODE's `nfe` (Adams: including its fixed-point iterations); after the +, "
        "BDF's evaluations for difference-quotient Jacobians (`nfeLS`, the JSON's `rhs_evals_jacobian`); *work* in "
        "the plot is the sum. *Wall*: the median over "
        f"{meta['repeats']} runs of the JSON's `wall_time_s` (¹: timed once, its first run took over "
        f"{meta['max_run_time']:g} s) — the integrator driver's own clock: it leaves out process start, model and "
        "scenario set-up and the CSV, and includes CVODE's allocation and set-up (negligible here). The machine is "
        f"shared and noisy ({meta['host']}, load average {meta['load0']:.1f} at the start, {meta['load1']:.1f} at "
        "the end): wall times scatter by a factor of up to 2 between runs, and under a load above the core count "
        "they run ≈ 2 × the CPU time; "
        "*CPU*: the process's user + sys time (median; includes start-up, a few ms), less sensitive to the load. "
        "*µs/RHS*: wall / work. *RTF*: simulated time / wall. *Final error*: max-norm of the difference of [q; v] "
        "from the reference at the final time (quaternion up to sign), absolute, mixed units (m, rad, m/s, rad/s); "
        f"q and v apart; *max over traj.*: the largest over the {len(ref.t)}-point output grid (every 0.1 s).")
    L.append("")
    L.append("| method | tolerance / step | steps | RHS evals (+ Jacobian) | wall (median) [s] | CPU [s] | µs / RHS "
             "| RTF | final error [q; v] | final error q | final error v | max error over traj. |")
    L.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    L.append(row(ref, meta["duration"], uncertainty, meta["repeats"], is_reference=True))
    for r in check_runs:
        L.append(row(r, meta["duration"], uncertainty, meta["repeats"]))
    for r in runs:
        L.append(row(r, meta["duration"], uncertainty, meta["repeats"]))
    L.append("")
    L.append("**Observed slopes** (least squares in log-log, over the runs above 10 × the reference's uncertainty; "
             "error against work, and against rtol for CVODE or the step for RK4, whose theoretical slopes are −4 "
             "against work and 4 against the step):")
    L.append("")
    L.append("| method | runs used (final / traj.) | final error vs work | max traj. error vs work | final error vs "
             "wall | final error vs rtol or step | max traj. error vs rtol or step |")
    L.append("|---|---:|---:|---:|---:|---:|---:|")

    def f(x):
        return "–" if x is None else f"{x:.2f}"

    for m, d in sl.items():
        L.append(f"| {m} | {d['n_final']} / {d['n_traj']} | {f(d['final_work'])} | {f(d['traj_work'])} "
                 f"| {f(d['final_wall'])} | {f(d['final_knob'])} | {f(d['traj_knob'])} |")
    L.append("")
    L.append("**Cheapest run reaching an error level** (RHS evaluations incl. Jacobian ones, and wall time; – none of "
             "the sweep's runs reaches it):")
    L.append("")
    L.append("| error ≤ | metric | " + " | ".join(sl) + " |")
    L.append("|---|---|" + "---|" * len(sl))
    for level in (1e-6, 1e-8, 1e-10, 1e-12):
        for metric, key in (("final", "final"), ("max over traj.", "traj")):
            cells = []
            for m in sl:
                ok = [r for r in runs if r.method == m and r.ok and r.err[key] <= level]
                if not ok:
                    cells.append("–")
                    continue
                best = min(ok, key=lambda r: r.work())
                cells.append(f"{best.work()} ({best.wall():.3f} s; {best.label()})")
            L.append(f"| {level:.0e} | {metric} | " + " | ".join(cells) + " |")
    L.append("")
    L.append("![work-precision](work-precision.png)")
    L.append("")
    return "\n".join(L)


def plot(runs, uncertainty, meta, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.2), sharey=True)
    for m in ("adams", "bdf", "rk4"):
        rs = [r for r in runs if r.method == m and r.ok]
        if not rs:
            continue
        final = [max(r.err["final"], 1e-300) for r in rs]
        traj = [max(r.err["traj"], 1e-300) for r in rs]
        st = STYLE[m]
        for ax, x in ((axes[0], [r.work() for r in rs]), (axes[1], [r.wall() for r in rs])):
            ax.loglog(x, final, color=st["color"], marker=st["marker"], label=st["label"] + ": final error")
            ax.loglog(x, traj, color=st["color"], marker=st["marker"], ls="--", lw=0.8, mfc="none", alpha=0.7,
                      label=st["label"] + ": max over trajectory")
    for ax in axes:
        ax.axhline(uncertainty, color="0.5", ls=":", lw=1, label="reference's uncertainty")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_xlabel("RHS evaluations (BDF: + those for difference-quotient Jacobians)")
    axes[1].set_xlabel(f"wall time [s] (median of {meta['repeats']} runs; shared, loaded machine)")
    axes[0].set_ylabel(f"max-norm of Δ[q; v] against the reference")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"work–precision, `{meta['scenario']}` scenario, {meta['duration']:g} s "
                 f"(reference: Adams rtol {REF['rtol']:g}, atol {REF['atol']:g}; CVODE atol = rtol × 1e-2)")
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binary", help="the unidyn binary")
    ap.add_argument("outdir", help="where work-precision.md and work-precision.png go")
    ap.add_argument("--scenario", default="default")
    ap.add_argument("--duration", type=float, default=None, help="simulated time in s (default: the scenario's)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per configuration for the median wall time")
    ap.add_argument("--max-run-time", type=float, default=5.0,
                    help="a run whose first wall time exceeds this (s) is timed once")
    args = ap.parse_args()
    if not os.access(args.binary, os.X_OK):
        fail(f"{args.binary}: not an executable")
    if args.repeats < 1:
        fail("--repeats must be >= 1")
    os.makedirs(args.outdir, exist_ok=True)
    base = ["--scenario", args.scenario]
    if args.duration is not None:
        base += ["--duration", repr(args.duration)]
    start = time.time()
    load0 = os.getloadavg()[0]

    with tempfile.TemporaryDirectory(prefix="work-precision-") as tmp:
        def go(r):
            perform(args.binary, base, r, args.repeats, tmp, args.max_run_time)
            print(f"  {r.method:5s} {r.label():24s} {r.status:6s} wall {r.wall():.4f} s ({len(r.walls)} runs)",
                  file=sys.stderr, flush=True)
            return r

        print("work-precision.py: reference and its check", file=sys.stderr)
        ref = go(Run(**REF))
        if not ref.ok:
            fail(f"the reference run failed: {ref.status}")
        check_bdf = go(Run("bdf", REF["rtol"], REF["atol"]))
        print("work-precision.py: sweeps", file=sys.stderr)
        runs = [go(Run("adams", r, r * ATOL_FACTOR)) for r in RTOLS]
        runs += [go(Run("bdf", r, r * ATOL_FACTOR)) for r in RTOLS]
        runs += [go(Run("rk4", step=h)) for h in RK4_STEPS]

    quats = quaternion_blocks(ref.q, ref.v.shape[1])
    rk4_small = [x for x in runs if x.method == "rk4"][-1]
    checks = []
    for name, r in [("BDF at the same tolerances", check_bdf), (f"RK4 at h = {rk4_small.step:g} s", rk4_small)]:
        checks.append((name, compare(r, ref, quats) if r.ok else dict(final=float("nan"), traj=float("nan"))))
    if check_bdf.ok:
        check_bdf.err = checks[0][1]
    finite = [c["final"] for _, c in checks if math.isfinite(c["final"])]
    uncertainty = max(finite) if finite else float("nan")
    for r in runs:
        if r.ok:
            r.err = compare(r, ref, quats)
    sl = slopes(runs, uncertainty)
    binary = os.path.relpath(args.binary) if not os.path.isabs(args.binary) else args.binary
    cmdline = " ".join(["scripts/work-precision.py", binary, args.outdir]
                       + (["--scenario", args.scenario] if args.scenario != "default" else [])
                       + (["--duration", f"{args.duration:g}"] if args.duration is not None else [])
                       + (["--repeats", str(args.repeats)] if args.repeats != 3 else [])
                       + (["--max-run-time", f"{args.max_run_time:g}"] if args.max_run_time != 5.0 else []))
    meta = dict(scenario=args.scenario, label=ref.summary.get("scenario", args.scenario),
                duration=float(ref.summary.get("final_time", ref.t[-1])), repeats=args.repeats,
                max_run_time=args.max_run_time, load0=load0, load1=os.getloadavg()[0], command=".venv/bin/python " + cmdline, elapsed=time.time() - start,
                date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), host=f"{os.cpu_count()} CPUs")
    md = table(runs, ref, [check_bdf], checks, uncertainty, sl, meta)
    with open(os.path.join(args.outdir, "work-precision.md"), "w") as f:
        f.write(md)
    plot(runs, uncertainty, meta, os.path.join(args.outdir, "work-precision.png"))
    print(md)
    print(f"work-precision.py: wrote {args.outdir}/work-precision.md and work-precision.png in "
          f"{time.time() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
