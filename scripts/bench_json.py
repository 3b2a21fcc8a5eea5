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
