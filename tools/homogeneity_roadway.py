#!/usr/bin/python3
"""Homogeneity on the roadway: the figures and table of scenarios/study_homogeneity_roadway.toml.

usage: homogeneity_roadway.py SWEEP_DIR OUTDIR [--report OUT.md]

SWEEP_DIR is the folder `htmsph sweep scenarios/study_homogeneity_roadway.toml --out SWEEP_DIR`
wrote. Per Weibull modulus m (over its seeds, mean and sample standard deviation): the damage
ratio (broken / all pairs at the end), the crack length, the share of the broken links that
broke in shear, the crown's settlement (minus u_y of the vertical line's first point, just
above the crown), the mean damage of the rock within 5 m of the roadway centre, and when the
rock starts to fail: the excavation step of the first broken pair and the pairs broken by
80% of the support's relief (the excavation starts at the frame that ends the steady-flow
stage, the first with seepage time > 0; the relief's length is the resolved scene's). Writes
OUTDIR/homogeneity_roadway.png (those and the first break against m, each seed and the mean
+- sd) and
OUTDIR/homogeneity_roadway_cracks.png (the damage around the roadway at the end of the first
seed's run for the lowest, a middle and the highest m), and prints the table (markdown;
--report writes it too). Cases not done are left out and counted. Uses Debian's
python3-matplotlib and python3-h5py.
"""
import argparse
import math
import tomllib
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tool_support import emit_report, open_result, read_csv_table  # noqa: E402

NEAR = 5.0       # m: the ring around the roadway centre whose mean damage is reported
CENTRE = (0.0, -0.5)  # m: mid-height of the roadway (floor at -2.5, crown at 2.5)
WINDOW = 9.0     # m: half the side of the crack figure's window


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read(sweep_dir):
    path = os.path.join(sweep_dir, "sweep.csv")
    try:
        names, _, rows = read_csv_table(path)
    except (OSError, ValueError) as e:
        sys.exit(f"homogeneity_roadway.py: {e}")
    for need in ("heterogeneity.modulus", "heterogeneity.seed", "damage_ratio", "crack_length",
                 "tension_links", "shear_links", "crown_uy"):
        if need not in names:
            sys.exit(f"homogeneity_roadway.py: {path} has no column '{need}' "
                     "(a sweep of scenarios/study_homogeneity_roadway.toml?)")
    cases, skipped = [], 0
    for r in rows:
        if r["status"] != "done":
            skipped += 1
            continue
        tension, shear = number(r["tension_links"]), number(r["shear_links"])
        cases.append({"case": r["case"], "m": number(r["heterogeneity.modulus"]),
                      "seed": int(number(r["heterogeneity.seed"])),
                      "damage": number(r["damage_ratio"]),
                      "crack_m": number(r["crack_length"]),
                      "shear_share": shear / (tension + shear) if tension + shear > 0 else math.nan,
                      "crown_mm": -1e3 * number(r["crown_uy"]),
                      "wall_s": number(r.get("wall_s"))})
    if not cases:
        sys.exit(f"homogeneity_roadway.py: {path}: no finished case")
    return cases, skipped


def case_result(sweep_dir, case):
    """From the case's result file: X, D and whether each particle is rock (not excavated) at
    the last frame, and the failure onset: the excavation step of the first broken pair and
    the pairs broken by 80% of the relief."""
    with open_result(os.path.join(sweep_dir, "cases", case, "run.h5"), "homogeneity_roadway.py") as f:
        X = f["particles/X"][...]
        frames = sorted(f["frames"].values(), key=lambda g: int(g.attrs["step"]))
        g = frames[-1]
        D = g["D"][...]
        if "active" in g:
            rock = g["active"][...] > 0.5
        elif "regions" in f["particles"] and "hole:roadway" in f["particles/regions"]:
            rock = f["particles/regions/hole:roadway"][...] == 0
        else:
            rock = np.ones(len(D), bool)
        start = next((int(g.attrs["step"]) for g in frames if float(g.attrs.get("seepage_time", 0)) > 0), 0)
        text = f["meta"].attrs["resolved_scene"]
        scene = tomllib.loads(text.decode() if isinstance(text, bytes) else text)
        relief = next((int(st["relief_steps"]) for st in scene.get("stage", []) if "relief_steps" in st), 0)
        mode, step = f["links/mode"][...], f["links/broken_step"][...].astype(np.int64)
        broke = step[(mode == 1) | (mode == 2)] - start
        first, early = ((float(broke.min()), float(np.count_nonzero(broke < 0.8 * relief)))
                        if broke.size else (math.nan, 0.0))
        return {"X": X, "D": D, "rock": rock, "first_break": first, "early": early}


def by_modulus(cases):
    def stats(values):
        v = np.array(values, float)
        return float(np.mean(v)), (float(np.std(v, ddof=1)) if len(v) > 1 else math.nan)

    out = []
    for m in sorted({c["m"] for c in cases}):
        cs = [c for c in cases if c["m"] == m]
        row = {"m": m, "n": len(cs)}
        for key in ("damage", "crack_m", "shear_share", "crown_mm", "D_near", "first_break", "early"):
            row[key], row[key + "_sd"] = stats([c[key] for c in cs])
        out.append(row)
    return out


PANELS = (("damage", "damage ratio (broken / all pairs)", 1.0),
          ("crack_m", "crack length [m]", 1.0),
          ("crown_mm", "crown settlement [mm]", 1.0),
          ("D_near", f"mean D within {NEAR:.0f} m of the centre", 1.0),
          ("first_break", "first broken pair [excavation step]", 1.0))


def spacing(X):
    xs = np.unique(np.round(X[:, 0], 9))
    return float(np.min(np.diff(xs))) if len(xs) > 1 else math.nan


def study_figure(cases, rows, png):
    fig, ax = plt.subplots(1, len(PANELS), figsize=(3.6 * len(PANELS), 3.9), dpi=110)
    ms = np.array([r["m"] for r in rows])
    for a, (key, label, _) in zip(ax, PANELS):
        a.plot([c["m"] for c in cases], [c[key] for c in cases], "o", ms=3.5, alpha=0.5,
               color="tab:blue", label="each seed")
        a.errorbar(ms, [r[key] for r in rows], yerr=[r[key + "_sd"] for r in rows], fmt="-",
                   color="tab:blue", capsize=3, label="mean +- sd")
        a.set_xscale("log")
        a.set_xlabel("Weibull modulus m")
        a.set_ylabel(label)
        a.grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=7)
    fig.suptitle(f"deep roadway ({spacing(cases[0]['X']):.2g} m spacing, HTM) over cohesion "
                 f"homogeneity: {len(cases)} cases",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png)


def cracks_figure(cases, rows, png):
    ms = [r["m"] for r in rows]
    picks = sorted({ms[0], ms[len(ms) // 2], ms[-1]})
    seed = min(c["seed"] for c in cases)
    fig, ax = plt.subplots(1, len(picks), figsize=(4.4 * len(picks), 4.6), dpi=110)
    ax = np.atleast_1d(ax)
    sc = None
    for a, m in zip(ax, picks):
        case = next((c for c in cases if c["m"] == m and c["seed"] == seed), None)
        if case is None:
            a.set_axis_off()
            continue
        X, D, rock = case["X"], case["D"], case["rock"]
        win = rock & (np.abs(X[:, 0] - CENTRE[0]) < WINDOW) & (np.abs(X[:, 1] - CENTRE[1]) < WINDOW)
        dx = spacing(X)
        size = (0.9 * dx * 3.4 * 72 / (2 * WINDOW)) ** 2  # a marker of about one spacing (pt^2)
        sc = a.scatter(X[win, 0], X[win, 1], c=D[win], s=size, marker="s", cmap="Reds", vmin=0,
                       vmax=1, linewidths=0)
        a.set_aspect("equal")
        a.set_title(f"m = {m:.3g}, seed {seed}: damage ratio {case['damage']:.4f}\n"
                    f"crown {case['crown_mm']:.1f} mm, cracks {case['crack_m']:.0f} m", fontsize=9)
        a.set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    if sc is not None:
        fig.colorbar(sc, ax=list(ax), label="damage D", shrink=0.8)
    fig.suptitle("damage around the roadway at the end of the excavation", fontsize=10)
    fig.savefig(png)


def report(rows, skipped):
    lines = ["| m | cases | damage ratio | crack length [m] | shear share of the broken | "
             "crown settlement [mm] | mean D within 5 m | first break [step] | broken by 80% relief |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        def pm(key, fmt):
            sd = r[key + "_sd"]
            return f"{r[key]:{fmt}} +- {sd:{fmt}}" if math.isfinite(sd) else f"{r[key]:{fmt}}"
        lines.append(f"| {r['m']:.3g} | {r['n']} | {pm('damage', '.4f')} | {pm('crack_m', '.0f')} | "
                     f"{pm('shear_share', '.2f')} | {pm('crown_mm', '.1f')} | {pm('D_near', '.3f')} | "
                     f"{pm('first_break', '.0f')} | {pm('early', '.0f')} |")
    if skipped:
        lines.append(f"\n{skipped} case(s) not done: left out.")
    return "\n".join(lines) + "\n"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("outdir")
    ap.add_argument("--report")
    a = ap.parse_args(argv)
    cases, skipped = read(a.sweep_dir)
    for c in cases:
        c.update(case_result(a.sweep_dir, c["case"]))
        r = np.hypot(c["X"][:, 0] - CENTRE[0], c["X"][:, 1] - CENTRE[1])
        near = c["rock"] & (r < NEAR)
        c["D_near"] = float(np.mean(c["D"][near])) if near.any() else math.nan
    rows = by_modulus(cases)
    os.makedirs(a.outdir, exist_ok=True)
    study_figure(cases, rows, os.path.join(a.outdir, "homogeneity_roadway.png"))
    cracks_figure(cases, rows, os.path.join(a.outdir, "homogeneity_roadway_cracks.png"))
    emit_report(report(rows, skipped), a.report)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
