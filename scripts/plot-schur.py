#!/usr/bin/env python3
"""Plot the Schur-complement benchmark: time per call against active DoFs, one line per method.

    unidyn bench --schur --json > schur.json        (or UNIDYN_BENCH_JSON=schur.json unidyn_benchmarks --schur)
    python3 scripts/plot-schur.py schur.json docs/schur-benchmark.png

Needs matplotlib (scripts/setup.sh installs it into the project's venv: .venv/bin/python). Reads the JSON that
`unidyn bench --json` prints: rows of model, algorithm, active_dofs, unidyn_ns and pinocchio_urdf_ns (Pinocchio
loaded by its own URDF parser; pinocchio_ns, the mirror, where that is missing), medians in ns. The lines run over
the space robots; the other models (Baxter, the Taloses) are the table's.
"""
import sys

import bench_json  # beside this script

# (algorithm, library, legend, style): unidyn's lines solid, Pinocchio's dashed
LINES = [
    ("SCHUR", "unidyn", "form M, recursive (unidyn)", dict(color="C0", marker="o")),
    ("SCHUR_EXPLICIT", "unidyn", "form M, explicit dense products (unidyn reference)", dict(color="C7", marker="s")),
    ("SCHUR", "pinocchio", "form M, Pinocchio CRBA + LLT of Mp, M = Ma − YᵀY (Eigen)", dict(color="C0", marker="o", ls="--", mfc="none")),
    ("FD_REDUCED", "unidyn", "forward dynamics, reduced M + Cholesky (unidyn)", dict(color="C1", marker="^")),
    ("FD_CRBA", "unidyn", "forward dynamics, full CRBA + Cholesky (unidyn)", dict(color="C2", marker="v")),
    ("ABA", "unidyn", "forward dynamics, ABA (unidyn)", dict(color="C3", marker="D")),
    ("FD_REDUCED", "pinocchio", "forward dynamics, reduced M + Cholesky (Pinocchio CRBA)", dict(color="C1", marker="^", ls="--", mfc="none")),
    ("FD_CRBA", "pinocchio", "forward dynamics, CRBA + sparse Cholesky (Pinocchio)", dict(color="C2", marker="v", ls="--", mfc="none")),
    ("ABA", "pinocchio", "forward dynamics, ABA (Pinocchio)", dict(color="C3", marker="D", ls="--", mfc="none")),
    ("GJAC", "unidyn", "generalized Jacobians of all end-effectors (unidyn)", dict(color="C4", marker="x")),
    ("GJAC", "pinocchio", "computeJointJacobians (Pinocchio)", dict(color="C4", marker="x", ls="--")),
]


def fail(message):
    bench_json.fail("plot-schur.py", message)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    source, target = argv[1], argv[2]
    doc, rows = bench_json.read_results("plot-schur.py", source)

    series = {}
    for k, row in enumerate(rows):
        try:
            algo, d = row["algorithm"], row["active_dofs"]
            pinocchio = row.get("pinocchio_urdf_ns")
            values = {"unidyn": row["unidyn_ns"], "pinocchio": row["pinocchio_ns"] if pinocchio is None else pinocchio}
        except (KeyError, TypeError, AttributeError):
            fail(f"{source}: results[{k}] lacks algorithm, active_dofs, unidyn_ns or pinocchio_ns")
        if d is None or not str(row.get("model", "space_robot_")).startswith("space_robot_"):
            continue
        for library, ns in values.items():
            if ns is not None:
                series.setdefault((algo, library), []).append((d, ns / 1000.0))
    if ("SCHUR", "unidyn") not in series:
        fail(f"{source}: no SCHUR rows (run `unidyn bench --schur --json`)")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6), dpi=120)
    for algo, library, label, style in LINES:
        points = sorted(series.get((algo, library), []))
        if points:
            ax.plot([p[0] for p in points], [p[1] for p in points], label=label, **style)
    ax.set_xlabel("active DoFs d (space robots with 1 to 8 arms of 7 joints, free-floating base)")
    ax.set_ylabel("median time per call (µs)")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    title = "Schur-complement solve: unidyn and Pinocchio " + str(doc.get("pinocchio") or "(not built)")
    ax.set_title(title, fontsize=11)
    ax.legend(fontsize=7.5, loc="upper left")
    bench_json.save_figure("plot-schur.py", fig, doc, target)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
