#!/usr/bin/python3
"""Boundary water pressure on the Daqiang roadway: the study's curves and table.

usage: boundary_pressure.py SWEEP_DIR OUTDIR [--report OUT.md] [--line-y 10]

SWEEP_DIR is the folder `htmsph sweep scenarios/study_boundary_pressure.toml --out SWEEP_DIR`
wrote (coupled HTM and uncoupled none, the left boundary's pore pressure p0 from 0 to
15 MPa). On the line 6 m below the top (y = 10 m), for each p0: the temperature trough at
50,000 h (its position and value, coupled and uncoupled), the temperatures 4 m left and
right of the roadway's centre line, and at 10 h the coupled - uncoupled pore pressure (its
largest value and where). Writes OUTDIR/boundary_pressure.png (those against p0: the
paper's Figs. 27-30 as curves over the whole range) and OUTDIR/boundary_pressure_lines.png
(T at 50,000 h and the coupled - uncoupled p at 10 h along the line for every third p0),
and prints the table (markdown; --report writes it too). Uses Debian's python3-h5py, numpy
and matplotlib; the line profiles are tools/daqiang.py's.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from daqiang import summary  # noqa: E402
from tool_support import emit_report, read_csv_table  # noqa: E402


def read(sweep_dir, line_y):
    path = os.path.join(sweep_dir, "sweep.csv")
    try:
        names, units, rows = read_csv_table(path)
    except (OSError, ValueError) as e:
        sys.exit(f"boundary_pressure.py: {e}")
    for need in ("physics.coupling", "boundary[0].value"):
        if need not in names:
            sys.exit(f"boundary_pressure.py: {path} has no column '{need}' "
                     "(a sweep of scenarios/study_boundary_pressure.toml?)")
    unit = units[names.index("boundary[0].value")]
    scale = {"MPa": 1.0, "kPa": 1e-3, "Pa": 1e-6, "": 1e-6}.get(unit, math.nan)
    runs, skipped = {}, 0
    for r in rows:
        if r["status"] != "done":
            skipped += 1
            continue
        p0 = float(r["boundary[0].value"]) * scale
        s = summary(os.path.join(sweep_dir, "cases", r["case"], "run.h5"), line_y)
        runs[(r["physics.coupling"], round(p0, 9))] = s
    if not runs:
        sys.exit(f"boundary_pressure.py: {path}: no finished case")
    return runs, skipped


def table_rows(runs):
    out = []
    for p0 in sorted({p for _, p in runs}):
        c, u = runs.get(("HTM", p0)), runs.get(("none", p0))
        row = {"p0": p0, "c": c, "u": u, "dp": math.nan, "dp_x": math.nan}
        if c is not None and u is not None and len(c["p"]) == len(u["p"]):
            d = (c["p"] - u["p"]) / 1e6  # MPa
            k = int(np.argmax(d))
            row["dp"], row["dp_curve"] = d[k], d
            row["dp_x"] = c["x"][k] if d[k] > 0 else math.nan  # none where they do not differ
        out.append(row)
    return out


def curves_figure(rows, png):
    p0 = np.array([r["p0"] for r in rows])

    def col(run, key):
        return np.array([r[run][key] if r[run] is not None else math.nan for r in rows])

    fig, ax = plt.subplots(1, 3, figsize=(13, 4.0), dpi=110)
    for run, style, label in (("c", "o-", "coupled (HTM)"), ("u", "s--", "uncoupled")):
        ax[0].plot(p0, col(run, "trough_x"), style, ms=4, label=label)
        ax[1].plot(p0, col(run, "trough_T"), style, ms=4, label=f"trough, {label}")
    ax[0].axhline(12.0, color="gray", lw=0.8)
    ax[0].text(0.2, 12.02, "roadway centre line", fontsize=7, color="gray")
    ax[0].set_ylabel("temperature trough x [m] at 50,000 h")
    ax[1].plot(p0, col("c", "T_left4"), "^-", ms=4, label="x = 8 m, coupled")
    ax[1].plot(p0, col("c", "T_right4"), "v-", ms=4, label="x = 16 m, coupled")
    ax[1].set_ylabel("T [degC] at 50,000 h, y = 10 m")
    ax[2].plot(p0, [r["dp"] for r in rows], "o-", ms=4, color="tab:red")
    ax[2].set_ylabel("largest p(HTM) - p(none) at 10 h [MPa]")
    for a in ax:
        a.set_xlabel("left boundary water pressure p0 [MPa]")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    fig.suptitle("Daqiang roadway against the boundary water pressure, 0.08 m "
                 "(the line 6 m below the top)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png)


def lines_figure(rows, png):
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2), dpi=110)
    picks = [r for r in rows if r["c"] is not None][::3]
    for r in picks:
        line, = ax[0].plot(r["c"]["x"], r["c"]["T"], lw=1.2, label=f"p0 = {r['p0']:g} MPa")
        if "dp_curve" in r:
            ax[1].plot(r["c"]["x"], r["dp_curve"], lw=1.2, color=line.get_color(),
                       label=f"p0 = {r['p0']:g} MPa")
    u = next((r["u"] for r in rows if r["u"] is not None), None)
    if u is not None:
        ax[0].plot(u["x"], u["T"], "k--", lw=1, label="uncoupled (any p0)")
    ax[0].set_ylabel("T [degC] at 50,000 h (coupled)")
    ax[1].set_ylabel("p(HTM) - p(none) at 10 h [MPa]")
    for a in ax:
        a.set_xlabel("x [m] along y = 10 m")
        a.axvline(12.0, color="gray", lw=0.8)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png)


def report(rows, skipped):
    lines = ["| p0 [MPa] | trough x coupled [m] | trough T coupled [degC] | trough x uncoupled [m] | "
             "trough T uncoupled [degC] | T at 8 m / 16 m coupled [degC] | "
             "largest p(HTM) - p(none) at 10 h [MPa] | at x [m] |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, u = r["c"], r["u"]
        cx = f"{c['trough_x']:.2f} | {c['trough_T']:.2f}" if c else "| "
        ux = f"{u['trough_x']:.2f} | {u['trough_T']:.2f}" if u else "| "
        lr = f"{c['T_left4']:.2f} / {c['T_right4']:.2f}" if c else ""
        at = f"{r['dp_x']:.2f}" if math.isfinite(r["dp_x"]) else "-"
        lines.append(f"| {r['p0']:g} | {cx} | {ux} | {lr} | {r['dp']:.3f} | {at} |")
    if skipped:
        lines.append(f"\n{skipped} case(s) not done: left out.")
    return "\n".join(lines) + "\n"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("outdir")
    ap.add_argument("--report")
    ap.add_argument("--line-y", type=float, default=10.0)
    a = ap.parse_args(argv)
    runs, skipped = read(a.sweep_dir, a.line_y)
    rows = table_rows(runs)
    os.makedirs(a.outdir, exist_ok=True)
    curves_figure(rows, os.path.join(a.outdir, "boundary_pressure.png"))
    lines_figure(rows, os.path.join(a.outdir, "boundary_pressure_lines.png"))
    emit_report(report(rows, skipped), a.report)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
