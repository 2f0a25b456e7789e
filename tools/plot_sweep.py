#!/usr/bin/python3
"""Draw a summary figure of a sweep against one or two of its axes.

usage: plot_sweep.py SWEEP.csv OUT.png --y NAME --x KEY [--by KEY] [--logx] [--logy]

SWEEP.csv is DIR/sweep.csv of `htmsph sweep` (docs/SWEEP.md). NAME is a summary column
(or wall_s); KEY an axis column, named by its scene key (a unit in the header, as in
"boundary[4].value [MPa]", may be left out). With --by, one line per value of that second
axis; without it, the cases that share an x (repeated seeds, other axes) are drawn as
points with their mean as a line. Cases that did not end well, or have no value, are left
out and counted in the title. A column in Pa is drawn in MPa (stresses tension positive, as
in the result files), one in m in mm. Uses Debian's python3-matplotlib.
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tool_support import PLOT_UNITS, split_header_cell  # noqa: E402


def axis_of(cell):
    """(scale, label) of a header cell: "syy_max [Pa]" -> (1e-6, "syy_max [MPa]")."""
    name, unit = split_header_cell(cell)
    if unit in ("Pa", "m"):
        scale, shown = PLOT_UNITS[unit]
        return scale, f"{name} [{shown}]"
    return 1.0, cell


def column(header, name):
    """Index of the column called `name`, with or without its " [unit]"."""
    for i, h in enumerate(header):
        if h == name or split_header_cell(h)[0] == name:
            return i
    raise KeyError(name)


def number(text):
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--y", required=True, help="summary column")
    ap.add_argument("--x", required=True, help="axis column (scene key)")
    ap.add_argument("--by", help="a second axis: one line per value")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--logy", action="store_true")
    a = ap.parse_args()

    try:
        with open(a.csv, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        print(f"plot_sweep: {a.csv}: {e.strerror}", file=sys.stderr)
        return 2
    if not rows or "status" not in rows[0]:
        print(f"plot_sweep: {a.csv}: not a sweep.csv (no status column)", file=sys.stderr)
        return 2
    header, body = rows[0], rows[1:]
    try:
        ix, iy = column(header, a.x), column(header, a.y)
        iby = column(header, a.by) if a.by else None
    except KeyError as e:
        print(f"plot_sweep: {a.csv} has no column {e}; columns: {', '.join(header)}", file=sys.stderr)
        return 2
    istatus = header.index("status")

    (sx, xlabel), (sy, ylabel) = axis_of(header[ix]), axis_of(header[iy])
    groups = {}
    left_out = 0
    for r in body:
        x, y = number(r[ix]), number(r[iy])
        x = x * sx if x is not None else None
        y = y * sy if y is not None else None
        if r[istatus] != "done" or y is None or x is None:
            left_out += 1
            continue
        key = r[iby] if iby is not None else ""
        groups.setdefault(key, []).append((x, y))
    if not groups:
        print(f"plot_sweep: {a.csv}: no finished case with numbers in {a.x} and {a.y}", file=sys.stderr)
        return 2

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    def order(k):
        v = number(k)
        return (0, v, "") if v is not None else (1, 0.0, k)
    for key in sorted(groups, key=order):
        pts = sorted(groups[key])
        xs = sorted({p[0] for p in pts})
        means = [sum(p[1] for p in pts if p[0] == x) / sum(1 for p in pts if p[0] == x) for x in xs]
        label = f"{header[iby]} = {key}" if iby is not None else "mean"
        line, = ax.plot(xs, means, "-", label=label)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", ms=4, color=line.get_color(), alpha=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if a.logx:
        ax.set_xscale("log")
    if a.logy:
        ax.set_yscale("log")
    title = f"{ylabel} against {xlabel}"
    if left_out:
        title += f" ({left_out} case{'s' if left_out != 1 else ''} left out: not done or no value)"
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png)
    print(f"wrote {a.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
