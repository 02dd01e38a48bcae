"""Shared by the result plots: one-line failures for missing or malformed inputs, CSV and JSON
readers that check the columns and keys a script needs, saving PNG and SVG."""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# One colour per optimizer and per metric, the same in every figure.
OPTIMIZER_COLORS = {
    "paper-cg": "#1b6ca8",
    "nlopt:LD_LBFGS": "#f28e2b",
    "lbfgs": "#ff9d9a",
    "worst-cg": "#59a14f",
    "laplace": "#e15759",
    "smart-laplace": "#b07aa1",
    "untangle": "#9c755f",
}
METRIC_COLORS = {
    "condition": "#1b6ca8",
    "mean-ratio": "#f28e2b",
    "modified-winslow": "#59a14f",
    "inverse-condition": "#b07aa1",
}
EXTRA_COLORS = ["#76b7b2", "#edc948", "#9c755f", "#bab0ac", "#ff9d9a", "#86bcb6"]


class InputProblem(Exception):
    pass


def fail(message):
    """Prints `<script>: error: message` on one line and exits 1."""
    script = os.path.basename(sys.argv[0])
    print(f"{script}: error: {' '.join(str(message).split())}", file=sys.stderr)
    sys.exit(1)


def run_main(main):
    """Runs main(); any InputProblem or unreadable input becomes one line and exit 1."""
    try:
        main()
    except InputProblem as e:
        fail(e)
    except (OSError, ValueError, KeyError, TypeError, IndexError) as e:
        if os.environ.get("HEXSHAPE_PLOTS_DEBUG"):
            raise
        fail(f"{type(e).__name__}: {e} (a malformed input? HEXSHAPE_PLOTS_DEBUG=1 shows the traceback)")
    except Exception as e:  # noqa: BLE001 - one line, not a traceback, whatever went wrong
        if os.environ.get("HEXSHAPE_PLOTS_DEBUG"):
            raise
        fail(f"unexpected {type(e).__name__}: {e} (HEXSHAPE_PLOTS_DEBUG=1 shows the traceback)")


def load_json(path, what="JSON file"):
    if not os.path.isfile(path):
        raise InputProblem(f"{path}: no such {what}")
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputProblem(f"{path}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})")
    except UnicodeDecodeError:
        raise InputProblem(f"{path}: not a text file")


def require(obj, path, where):
    """obj[k1][k2]... for a dotted path; InputProblem naming the file and the key when absent."""
    cur = obj
    for key in path.split("."):
        if isinstance(cur, dict) and key in cur:
            cur = cur[key]
        elif isinstance(cur, list) and key.isdigit() and int(key) < len(cur):
            cur = cur[int(key)]
        else:
            raise InputProblem(f"{where}: missing '{path}'")
    return cur


def number(text):
    """A CSV or JSON number; empty, null, 'inf' and 'nan' are NaN or inf as written."""
    if text is None or text == "":
        return math.nan
    return float(text)


def read_csv(path, columns, what="CSV file"):
    """The rows of a CSV as dicts, after checking that the header has `columns`."""
    if not os.path.isfile(path):
        raise InputProblem(f"{path}: no such {what}")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        missing = [c for c in columns if c not in header]
        if missing:
            raise InputProblem(f"{path}: not a {what}: missing column(s) {', '.join(missing)}")
        rows = list(reader)
    for i, row in enumerate(rows):
        if None in row or any(row[c] is None for c in columns):
            raise InputProblem(f"{path}:{i + 2}: wrong number of fields")
    return rows


def csv_numbers(path, rows, column):
    out = []
    for i, row in enumerate(rows):
        try:
            out.append(number(row[column]))
        except ValueError:
            raise InputProblem(f"{path}:{i + 2}: column {column}: not a number: {row[column]!r}")
    return out


def save(fig, out_dir, stem, dpi=120):
    os.makedirs(out_dir, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"{stem}.{ext}"), dpi=dpi)
    plt.close(fig)
    print(f"wrote {os.path.join(out_dir, stem)}.png/.svg")


def color_for(name, table, used):
    if name in table:
        return table[name]
    if name not in used:
        used[name] = EXTRA_COLORS[len(used) % len(EXTRA_COLORS)]
    return used[name]
