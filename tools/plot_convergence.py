#!/usr/bin/python3
"""Charts of `htmsph validate --convergence`: error against dx with the fitted order, and
error against wall time (the Pareto chart: which method reaches an accuracy fastest).

usage: plot_convergence.py DIR [--out OUTDIR] [--case NAME ...] [--field NAME] [--norm l2|max]
                           [--dpi N] [--stability]

DIR holds convergence.csv (case,method,dx,particles,field,l2,max,wall_s). For each case one
PNG, OUTDIR/convergence_CASE.png (default OUTDIR: DIR): left the error of the case's first
field (or --field) against dx per method, log-log, with the least-squares order in the
legend; right the same errors against the wall seconds of each run, the Pareto front (the
runs no other run beats in both error and time) drawn as a line. It prints, per case, the
Pareto front: for each accuracy reached, the fastest method. Runs that failed (no finite
error) are left out and counted in the title.

With --stability DIR holds stability.csv (case,method,predicted_dt,largest_stable_dt,ratio)
of the stability map: one bar chart, OUTDIR/stability.png.
Uses Debian's python3-matplotlib.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fit_order(dx, err):
    """Least-squares slope of log(err) against log(dx) over finite, positive points."""
    pts = [(math.log(d), math.log(e)) for d, e in zip(dx, err) if d > 0 and e > 0 and math.isfinite(e)]
    if len(pts) < 2:
        return float("nan")
    n = len(pts)
    sx = sum(p[0] for p in pts)
    sy = sum(p[1] for p in pts)
    sxx = sum(p[0] * p[0] for p in pts)
    sxy = sum(p[0] * p[1] for p in pts)
    den = n * sxx - sx * sx
    return (n * sxy - sx * sy) / den if abs(den) > 1e-12 else float("nan")


def number(s):
    try:
        v = float(s)
    except ValueError:
        return float("nan")
    return v


def pareto(points):
    """The points (time, error, label) that no other point beats in both, by time."""
    front = []
    for p in sorted(points, key=lambda q: (q[0], q[1])):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    return front


def plot_case(case, rows, field, norm, out, dpi):
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(9.0, 3.6))
    failed = 0
    allpts = []
    for m in methods:
        mine = [r for r in rows if r["method"] == m and r["field"] == field]
        bad = [r for r in rows if r["method"] == m and r["field"].startswith("run failed")]
        failed += len(bad)
        dx = [number(r["dx"]) for r in mine]
        err = [number(r[norm]) for r in mine]
        wall = [number(r["wall_s"]) for r in mine]
        ok = [(d, e, w) for d, e, w in zip(dx, err, wall) if math.isfinite(e) and e > 0]
        failed += len(mine) - len(ok)
        if not ok:
            continue
        order = fit_order([p[0] for p in ok], [p[1] for p in ok])
        label = f"{m} (order {order:.2f})" if math.isfinite(order) else m
        a.loglog([p[0] for p in ok], [p[1] for p in ok], "o-", label=label, ms=4)
        b.loglog([max(p[2], 1e-3) for p in ok], [p[1] for p in ok], "o", label=m, ms=4)
        allpts += [(max(p[2], 1e-3), p[1], m) for p in ok]
    front = pareto(allpts)
    if front:
        b.loglog([p[0] for p in front], [p[1] for p in front], "k--", lw=0.8, label="Pareto front")
    for ax in (a, b):
        ax.xaxis.set_minor_formatter(NullFormatter())
    a.set_xlabel("dx (m)")
    a.set_ylabel(f"relative {norm} error")
    a.set_title(f"{case}: {field}", fontsize=9)
    a.grid(True, which="both", lw=0.3)
    a.legend(fontsize=7)
    b.set_xlabel("wall time per run (s)")
    b.set_ylabel(f"relative {norm} error")
    b.set_title("error against cost" + (f" ({failed} failed runs left out)" if failed else ""), fontsize=9)
    b.grid(True, which="both", lw=0.3)
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return front


def plot_stability(path, out, dpi):
    rows = read_rows(path)
    cases = list(dict.fromkeys(r["case"] for r in rows))
    colours = dict(zip(cases, ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]))
    ratio = [number(r["ratio"]) for r in rows]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.32 * len(rows) + 1.5), 4.0))
    ax.bar(range(len(rows)), ratio, color=[colours[r["case"]] if 1.0 <= v else "tab:red"
                                           for r, v in zip(rows, ratio)])
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_yscale("log")
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels([r["method"] for r in rows], fontsize=7, rotation=60, ha="right")
    ax.set_ylabel("largest stable dt / predicted limit")
    ax.set_title("stability of the explicit integrators (red: below the predicted limit)", fontsize=9)
    ax.grid(True, axis="y", lw=0.3, which="both")
    if len(cases) > 1:
        from matplotlib.patches import Patch
        ax.legend(handles=[Patch(color=colours[c], label=c) for c in cases], fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    plt.close(fig)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--out")
    ap.add_argument("--case", nargs="*")
    ap.add_argument("--field")
    ap.add_argument("--norm", choices=["l2", "max"], default="l2")
    ap.add_argument("--dpi", type=int, default=80)
    ap.add_argument("--stability", action="store_true")
    a = ap.parse_args(argv)
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    if a.stability:
        path = os.path.join(a.dir, "stability.csv")
        if not os.path.exists(path):
            print(f"plot_convergence.py: no {path}", file=sys.stderr)
            return 2
        plot_stability(path, os.path.join(out, "stability.png"), a.dpi)
        print(f"wrote {os.path.join(out, 'stability.png')}")
        return 0
    path = os.path.join(a.dir, "convergence.csv")
    if not os.path.exists(path):
        print(f"plot_convergence.py: no {path} (run htmsph validate --convergence --out {a.dir})", file=sys.stderr)
        return 2
    rows = read_rows(path)
    cases = []
    for r in rows:
        if r["case"] not in cases:
            cases.append(r["case"])
    if a.case:
        unknown = [c for c in a.case if c not in cases]
        if unknown:
            print(f"plot_convergence.py: --case {unknown[0]}: not in {path}; allowed: {', '.join(cases)}",
                  file=sys.stderr)
            return 2
        cases = a.case
    for c in cases:
        mine = [r for r in rows if r["case"] == c]
        fields = [r["field"] for r in mine if not r["field"].startswith("run failed")]
        if not fields:
            print(f"{c}: every run failed")
            continue
        field = a.field if a.field in fields else fields[0]
        png = os.path.join(out, f"convergence_{c}.png")
        front = plot_case(c, mine, field, a.norm, png, a.dpi)
        print(f"{c} ({field}, {a.norm}): Pareto front " +
              "; ".join(f"{p[2]} {p[1]:.2e} in {p[0]:.2f} s" for p in front))
        print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
