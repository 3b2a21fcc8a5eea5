"""The JSON that `unidyn bench --json` prints, read for the plot scripts (plot-dynamics.py, plot-schur.py)."""
import json
import sys


def fail(prog, message):
    """Print `prog: error: message` on stderr and exit with status 1."""
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(1)


def read_results(prog, source):
    """The document at `source` and its 'results' list; fails (status 1) naming the file when it has none."""
    try:
        with open(source) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        fail(prog, f"{source}: {e}")
    rows = doc.get("results") if isinstance(doc, dict) else None
    if not isinstance(rows, list):
        fail(prog, f"{source}: no 'results' list (is it the output of `unidyn bench --json`?)")
    return doc, rows


def save_figure(prog, fig, doc, target):
    """Sign `fig` with the run's flags and CPU (from `doc`), lay it out and write it to `target`; fails naming it."""
    fig.text(0.01, 0.005, "flags: " + (doc.get("flags") or "") + "   " + (doc.get("cpu") or ""), fontsize=6, color="0.4")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    try:
        fig.savefig(target)
    except OSError as e:
        fail(prog, f"{target}: {e}")
    print(f"{prog}: wrote {target}")
