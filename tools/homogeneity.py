#!/usr/bin/python3
"""Strength against homogeneity: the figures and table of the homogeneity studies.

usage: homogeneity.py SWEEP_DIR OUTDIR [--test ucs|bts] [--report OUT.md]

SWEEP_DIR is the folder `htmsph sweep scenarios/study_homogeneity_ucs.toml --out SWEEP_DIR`
(--test ucs, the default) or `scenarios/study_homogeneity_bts.toml` (--test bts) wrote. Per
Weibull modulus m (over its seeds): the strength, its mean, standard deviation and
coefficient of variation, the damage ratio and the share of the broken links that broke in
shear. The strength is, in uniaxial compression, the UCS: minus the most compressive mean
sigma_yy of the load section; of the Brazilian disc, the splitting tensile strength
BTS = 2 P / (pi D t) at the peak load P = -t dx sum(sigma_yy) over the row through the centre,
that is 2 / pi times minus the row's most compressive mean sigma_yy (its particles span the
diameter, N dx = D). Writes OUTDIR/homogeneity_ucs.png (the strength and its
scatter against m, the broken links' modes against m) and OUTDIR/homogeneity_cracks.png
(the damage of the first seed's specimen on its deformed configuration, at the first frame
where the load has fallen to 70% of its peak, for the lowest, a middle and the highest m; for bts: homogeneity_bts.png, homogeneity_bts_cracks.png), and prints the table
(markdown; --report writes it too). Cases not done are left out and counted. Uses Debian's
python3-matplotlib and python3-h5py.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tool_support import emit_report, monitor_table, open_result, read_csv_table  # noqa: E402

TESTS = {
    "ucs": {"what": "uniaxial compression", "strength": "UCS", "factor": 1.0,
            "reference": 165.0,  # MPa: 2 c cos(phi) / (1 - sin(phi)) of the mean c, phi
            "reference_label": "2c cos(phi)/(1-sin(phi)) of the mean",
            "ylabel": "UCS [MPa] (peak axial stress, compression)",
            "files": ("homogeneity_ucs.png", "homogeneity_cracks.png"), "width": 3.2},
    "bts": {"what": "the Brazilian disc", "strength": "BTS", "factor": 2.0 / math.pi,
            "reference": 10.0,  # MPa: the scene's mean tensile strength
            "reference_label": "the mean tensile strength",
            "ylabel": "BTS = 2P / (pi D t) [MPa]",
            "files": ("homogeneity_bts.png", "homogeneity_bts_cracks.png"), "width": 4.2},
}


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def read(sweep_dir, factor):
    path = os.path.join(sweep_dir, "sweep.csv")
    try:
        names, _, rows = read_csv_table(path)
    except (OSError, ValueError) as e:
        sys.exit(f"homogeneity.py: {e}")
    for need in ("heterogeneity.modulus", "heterogeneity.seed", "peak_stress", "damage_ratio",
                 "tension_links", "shear_links"):
        if need not in names:
            sys.exit(f"homogeneity.py: {path} has no column '{need}' "
                     "(a sweep of scenarios/study_homogeneity_ucs.toml?)")
    cases, skipped = [], 0
    for r in rows:
        ucs = -factor * number(r["peak_stress"]) / 1e6
        if r["status"] != "done" or not math.isfinite(ucs):
            skipped += 1
            continue
        tension, shear = number(r["tension_links"]), number(r["shear_links"])
        cases.append({"case": r["case"], "m": number(r["heterogeneity.modulus"]),
                      "seed": int(number(r["heterogeneity.seed"])), "ucs": ucs,
                      "residual": -factor * number(r.get("final_stress", "nan")) / 1e6,
                      "damage": number(r["damage_ratio"]),
                      "shear_share": shear / (tension + shear) if tension + shear > 0 else math.nan})
    if not cases:
        sys.exit(f"homogeneity.py: {path}: no finished case")
    return cases, skipped


def peak_state(sweep_dir, case):
    """The case's specimen at its peak: (X + u, D) of the last frame at or before the peak of
    the section's mean stress, that frame's time, and the time from the peak until the load
    has fallen below 30% of it (s; NaN when it never does)."""
    with open_result(os.path.join(sweep_dir, "cases", case, "run.h5"), "homogeneity.py") as f:
        X = f["particles/X"][...]
        section = monitor_table(f, "load_section")[0]
        stress = np.mean([v for k, v in section.items() if k.startswith("sigma_yy[")], axis=0)
        peak = int(np.argmin(stress))
        t_peak = section["time"][peak]
        fallen = np.nonzero(stress[peak:] > 0.3 * stress[peak])[0]
        drop = section["time"][peak + fallen[0]] - t_peak if len(fallen) else math.nan
        frames = sorted(f["frames"].values(), key=lambda g: float(g.attrs["time"]))
        before = [g for g in frames if float(g.attrs["time"]) <= t_peak] or frames[:1]
        g = before[-1]
        return X + g["u"][...], g["D"][...], float(g.attrs["time"]), drop


def by_modulus(cases):
    out = []
    for m in sorted({c["m"] for c in cases}):
        cs = [c for c in cases if c["m"] == m]
        ucs = np.array([c["ucs"] for c in cs])
        sd = float(np.std(ucs, ddof=1)) if len(ucs) > 1 else math.nan
        out.append({"m": m, "n": len(cs), "ucs": float(np.mean(ucs)), "sd": sd,
                    "cv": sd / float(np.mean(ucs)), "min": float(ucs.min()), "max": float(ucs.max()),
                    "damage": float(np.mean([c["damage"] for c in cs])),
                    "shear_share": float(np.nanmean([c["shear_share"] for c in cs])),
                    "D_peak": float(np.mean([c["D_peak"] for c in cs])),
                    "drop_ms": 1e3 * float(np.nanmean([c["drop"] for c in cs])),
                    "residual": float(np.nanmean([c["residual"] for c in cs]))})
    return out


def strength_figure(cases, rows, png, test):
    fig, ax = plt.subplots(1, 3, figsize=(13, 4.2), dpi=110)
    ms = np.array([r["m"] for r in rows])
    ax[0].plot([c["m"] for c in cases], [c["ucs"] for c in cases], "o", ms=3.5, alpha=0.5,
               color="tab:blue", label="each seed")
    ax[0].errorbar(ms, [r["ucs"] for r in rows], yerr=[r["sd"] for r in rows], fmt="-",
                   color="tab:blue", capsize=3, label="mean +- sd")
    ax[0].axhline(test["reference"], ls="--", color="gray",
                  label=f"{test['reference_label']}: {test['reference']:.0f} MPa")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("Weibull modulus m")
    ax[0].set_ylabel(test["ylabel"])
    ax[0].legend(fontsize=7)
    ax[1].plot(ms, [100 * r["cv"] for r in rows], "o-", color="tab:red")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("Weibull modulus m")
    ax[1].set_ylabel(f"{test['strength']} scatter: sd / mean [%]")
    ax[2].plot(ms, [r["damage"] for r in rows], "o-", label="damage ratio at the end")
    ax[2].plot(ms, [r["D_peak"] for r in rows], "^-", label="mean D at the peak")
    ax[2].plot(ms, [r["shear_share"] for r in rows], "s-", label="shear share of the broken")
    ax[2].set_xscale("log")
    ax[2].set_xlabel("Weibull modulus m")
    ax[2].set_ylim(0, 1)
    ax[2].legend(fontsize=7)
    for a in ax:
        a.grid(alpha=0.3, which="both")
    fig.suptitle(f"{test['what']} over homogeneity: {len(cases)} cases", fontsize=10)
    fig.tight_layout()
    fig.savefig(png)


def cracks_figure(cases, rows, png, test):
    ms = [r["m"] for r in rows]
    picks = sorted({ms[0], ms[len(ms) // 2], ms[-1]})
    seed = min(c["seed"] for c in cases)
    fig, ax = plt.subplots(1, len(picks), figsize=(test["width"] * len(picks), 5.6), dpi=110)
    ax = np.atleast_1d(ax)
    for a, m in zip(ax, picks):
        case = next((c for c in cases if c["m"] == m and c["seed"] == seed), None)
        if case is None:
            a.set_axis_off()
            continue
        xy, D, t = case["peak_xy"], case["peak_D"], case["peak_t"]
        sc = a.scatter(1e3 * xy[:, 0], 1e3 * xy[:, 1], c=D, s=9, marker="s", cmap="Reds",
                       vmin=0, vmax=1, linewidths=0)
        a.set_aspect("equal")
        a.set_title(f"m = {m:.3g}: {test['strength']} {case['ucs']:.3g} MPa\nt = {1e3 * t:.2f} ms, "
                    f"mean D {D.mean():.2f}", fontsize=9)
        a.set_xlabel("x [mm]")
    ax[0].set_ylabel("y [mm]")
    fig.colorbar(sc, ax=list(ax), label="damage D", shrink=0.8)
    fig.suptitle(f"damage at the peak (the last frame before it), seed {seed}", fontsize=10)
    fig.savefig(png)


def report(rows, skipped, test):
    lines = [f"| m | cases | {test['strength']} mean [MPa] | sd [MPa] | sd / mean | min - max [MPa] | "
             "mean D at the peak | peak to 30% load [ms] | damage ratio at the end | "
             "shear share |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['m']:.3g} | {r['n']} | {r['ucs']:.4g} | {r['sd']:.2g} | "
                     f"{100 * r['cv']:.1f}% | {r['min']:.3g} - {r['max']:.3g} | "
                     f"{r['D_peak']:.3f} | {r['drop_ms']:.2f} | {r['damage']:.3f} | "
                     f"{r['shear_share']:.2f} |")
    if skipped:
        lines.append(f"\n{skipped} case(s) not done or without a peak: left out.")
    return "\n".join(lines) + "\n"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("outdir")
    ap.add_argument("--test", choices=sorted(TESTS), default="ucs")
    ap.add_argument("--report")
    a = ap.parse_args(argv)
    test = TESTS[a.test]
    cases, skipped = read(a.sweep_dir, test["factor"])
    for c in cases:
        c["peak_xy"], c["peak_D"], c["peak_t"], c["drop"] = peak_state(a.sweep_dir, c["case"])
        c["D_peak"] = float(np.mean(c["peak_D"]))
    rows = by_modulus(cases)
    os.makedirs(a.outdir, exist_ok=True)
    strength_figure(cases, rows, os.path.join(a.outdir, test["files"][0]), test)
    cracks_figure(cases, rows, os.path.join(a.outdir, test["files"][1]), test)
    emit_report(report(rows, skipped, test), a.report)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
