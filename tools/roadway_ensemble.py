#!/usr/bin/python3
"""The roadway's coupling conditions over an ensemble of strength fields: means, scatter
and orderings.

usage: roadway_ensemble.py SWEEP.csv [--report OUT.md]

SWEEP.csv is DIR/sweep.csv of `htmsph sweep scenarios/roadway_coupling_ensemble.toml`
(axes physics.coupling and heterogeneity.seed; summaries damage_ratio, crown_uy,
left_wall_ux; docs/CASES.md, section 2). Per condition: the mean, the standard deviation
between seeds and the range of each summary (settlement and wall displacement as
magnitudes, mm), the ordering of the means (largest first) beside the paper's HTM > HM >
TM > none, and per pair of conditions in the paper's order the number of seeds in which the
paper's order holds (a paired comparison: the same strength field under two conditions).
Cases that did not end well are left out and counted. Standard library only.
"""
import argparse
import csv
import math
import statistics
import sys

from tool_support import emit_report, split_header_cell

PAPER = ["HTM", "HM", "TM", "none"]
QUANTITIES = [("damage_ratio", "broken pairs / pairs", 1.0, "{:.4f}"),
              ("crown_uy", "crown settlement (mm)", -1e3, "{:.1f}"),
              ("left_wall_ux", "left wall, horizontal (mm)", 1e3, "{:.1f}")]


def column(header, name, path):
    for i, h in enumerate(header):
        if h == name or split_header_cell(h)[0] == name:
            return i
    sys.exit(f"{path}: no column '{name}' (the header has: {', '.join(header)})")


def read(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    if not rows:
        sys.exit(f"{path}: empty file (expected a sweep.csv with a header line)")
    header, body = rows[0], rows[1:]
    status = column(header, "status", path)
    cond = column(header, "physics.coupling", path)
    seed = column(header, "heterogeneity.seed", path)
    cols = {q: column(header, q, path) for q, *_ in QUANTITIES}
    data, skipped = {}, 0
    for line_no, r in enumerate(body, start=2):
        if len(r) != len(header):
            sys.exit(f"{path}:{line_no}: {len(r)} fields, the header has {len(header)}")
        if r[status] != "done" or any(r[c] == "" for c in cols.values()):
            skipped += 1
            continue
        try:
            values = {q: float(r[c]) * scale for (q, _, scale, _), c in
                      zip(QUANTITIES, cols.values())}
        except ValueError as e:
            sys.exit(f"{path}:{line_no}: not a number ({e})")
        data.setdefault(r[cond], {})[r[seed]] = values
    return data, skipped


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--report")
    args = ap.parse_args(argv)
    data, skipped = read(args.csv)
    conds = [c for c in PAPER if c in data] + sorted(c for c in data if c not in PAPER)
    if not conds:
        sys.exit(f"{args.csv}: no finished case")
    lines = [f"Ensemble of {args.csv}: " +
             ", ".join(f"{c} {len(data[c])} seeds" for c in conds) +
             (f"; {skipped} cases left out (not done)" if skipped else "") + ".", "",
             "| quantity | " + " | ".join(conds) + " | means, largest first |",
             "|---|" + "---|" * (len(conds) + 1)]
    for q, label, _, fmt in QUANTITIES:
        cells, means = [], {}
        for c in conds:
            v = [d[q] for d in data[c].values()]
            means[c] = statistics.fmean(v)
            sd = statistics.stdev(v) if len(v) > 1 else math.nan
            cells.append(f"{fmt.format(means[c])} +- {fmt.format(sd)} "
                         f"({fmt.format(min(v))} to {fmt.format(max(v))})")
        order = " > ".join(sorted(conds, key=lambda c: -means[c]))
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {order} |")
    lines += ["", "Paired seeds (the same strength field) in which the paper's order holds:", "",
              "| quantity | " + " | ".join(f"{a} > {b}" for a, b in zip(PAPER, PAPER[1:])) + " |",
              "|---|" + "---|" * (len(PAPER) - 1)]
    for q, label, _, _ in QUANTITIES:
        cells = []
        for a, b in zip(PAPER, PAPER[1:]):
            if a not in data or b not in data:
                cells.append("-")
                continue
            seeds = sorted(set(data[a]) & set(data[b]))
            wins = sum(data[a][s][q] > data[b][s][q] for s in seeds)
            cells.append(f"{wins} of {len(seeds)}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    emit_report(text, args.report)


if __name__ == "__main__":
    main(sys.argv[1:])
