#!/usr/bin/env python3
"""Plot the tree algorithms' cost per degree of freedom against the model's size, unidyn and Pinocchio.

    unidyn bench --json > dynamics.json        (or UNIDYN_BENCH_JSON=dynamics.json unidyn_benchmarks)
    python3 scripts/plot-dynamics.py dynamics.json bench/results/dynamics.png

Needs matplotlib (scripts/setup.sh installs it into the project's venv: .venv/bin/python). Reads the JSON that
`unidyn bench --json` prints: rows of model, algorithm (ABA, RNEA, CRBA), nv, unidyn_ns and pinocchio_urdf_ns
(Pinocchio loaded by its own URDF parser; pinocchio_ns, the mirror, where that is missing). One panel per
algorithm: ns per DoF against nv, a point per model, unidyn filled, Pinocchio open.
"""
import sys

import bench_json  # beside this script

ALGORITHMS = ["ABA", "RNEA", "CRBA"]


def fail(message):
    bench_json.fail("plot-dynamics.py", message)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    source, target = argv[1], argv[2]
    doc, rows = bench_json.read_results("plot-dynamics.py", source)

    points = {}  # algorithm -> list of (nv, model, unidyn ns/DoF, pinocchio ns/DoF or None, which)
    for k, row in enumerate(rows):
        try:
            algo, nv, model, ours = row["algorithm"], row["nv"], row["model"], row["unidyn_ns"]
        except (KeyError, TypeError):
            fail(f"{source}: results[{k}] lacks algorithm, nv, model or unidyn_ns")
        if algo not in ALGORITHMS or not nv or ours is None:
            continue
        theirs, which = row.get("pinocchio_urdf_ns"), "URDF"
        if theirs is None:
            theirs, which = row.get("pinocchio_ns"), "mirror"
        points.setdefault(algo, []).append((nv, model, ours / nv, None if theirs is None else theirs / nv, which))
    if not points:
        fail(f"{source}: no ABA, RNEA or CRBA rows (run `unidyn bench --json`)")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    algos = [a for a in ALGORITHMS if a in points]
    fig, axes = plt.subplots(1, len(algos), figsize=(5 * len(algos), 4.6), dpi=120, squeeze=False)
    for ax, algo, color in zip(axes[0], algos, ["C0", "C1", "C2"]):
        pts = sorted(points[algo])
        ax.plot([p[0] for p in pts], [p[2] for p in pts], "o", color=color, label="unidyn")
        pin = [p for p in pts if p[3] is not None]
        if pin:
            which = "by its URDF parser" if all(p[4] == "URDF" for p in pin) else "(some mirrored)"
            ax.plot([p[0] for p in pin], [p[3] for p in pin], "o", color=color, mfc="none", label=f"Pinocchio {which}")
        for nv, model, ours, _, _ in pts:
            ax.annotate(model.replace("space_robot_", "space "), (nv, ours), fontsize=6, xytext=(3, -9),
                        textcoords="offset points", color="0.35")
        ax.set_title(algo, fontsize=11)
        ax.set_xlabel("nv (degrees of freedom)")
        ax.set_ylabel("median ns per call per DoF")
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("unidyn and Pinocchio " + str(doc.get("pinocchio") or "(not built)") + ": cost per DoF", fontsize=11)
    bench_json.save_figure("plot-dynamics.py", fig, doc, target)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
