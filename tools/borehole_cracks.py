#!/usr/bin/python3
"""Cracks around a cold-shocked borehole: the figure and table of scenarios/study_borehole_cracks.toml.

usage: borehole_cracks.py SWEEP_DIR OUTDIR [--report OUT.md]

SWEEP_DIR is the folder `htmsph sweep scenarios/study_borehole_cracks.toml --out SWEEP_DIR`
wrote. Per case (wall treatment x seed), from the pairs broken in tension or shear at the end
(/links): their count; the share of their crack faces (normal to the pair, reference
positions) within 11.25 degrees of the lattice's axes and diagonals, 0.5 when the faces prefer
no direction; the same share of all pairs within 2 spacings of the wall (what a crack there
can follow); the broken pairs' shares per quadrant of the circumference. Writes
OUTDIR/borehole_cracks.png (seed 1's broken pairs on each wall treatment, and the histogram
of face orientations over all seeds) and prints the table (markdown; --report writes it
too). The statistic is the one BoreholeCase.FittedWallsCrackWithoutLatticeDirections asserts.
Uses Debian's python3-matplotlib and python3-h5py.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tool_support import emit_report, open_result, read_csv_table  # noqa: E402

TENSION, SHEAR = 1, 2  # LinkFailureMode (kernels/link_failure.hpp)
BAND = 11.25           # degrees either side of a multiple of 45


def along_lattice(face_deg):
    m = np.mod(face_deg, 45.0)
    return np.minimum(m, 45.0 - m) < BAND


def case_cracks(path):
    """Reference positions and face orientations of the broken pairs, and the wall shares."""
    with open_result(path, "borehole_cracks.py") as f:
        X = f["particles/X"][...]
        links = f["links"]
        i, j, mode = links["i"][...], links["j"][...], links["mode"][...]
    d = X[j] - X[i]
    mid = 0.5 * (X[i] + X[j])
    face = np.mod(np.degrees(np.arctan2(d[:, 1], d[:, 0])) + 90.0, 180.0)
    r = np.hypot(mid[:, 0], mid[:, 1])
    broken = (mode == TENSION) | (mode == SHEAR)
    return dict(mid=mid[broken], face=face[broken], r_all=r, face_all=face,
                pairs=(X[i[broken]], X[j[broken]]), X=X)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("outdir")
    ap.add_argument("--report", default="")
    ap.add_argument("--radius", type=float, default=0.1, help="the bore's radius (m)")
    ap.add_argument("--spacing", type=float, default=0.01, help="the spacing dx (m)")
    args = ap.parse_args()
    table = os.path.join(args.sweep_dir, "sweep.csv")
    if not os.path.exists(table):
        sys.exit(f"borehole_cracks.py: {table} not found: run the sweep first (see the usage)")
    _, _, rows = read_csv_table(table)
    runs = []
    for row in rows:
        if row.get("status") != "done":
            continue
        c = case_cracks(os.path.join(args.sweep_dir, "cases", row["case"], "run.h5"))
        c["walls"] = row["discretisation.walls"]
        c["seed"] = int(float(row["heterogeneity.seed"]))
        runs.append(c)
    if not runs:
        sys.exit("borehole_cracks.py: no case done")

    lines = ["| walls | seed | pairs broken | faces along lattice directions | pairs within 2 dx of the wall along them | quadrants (share of broken pairs) |",
             "|---|---|---|---|---|---|"]
    for c in sorted(runs, key=lambda c: (c["walls"], c["seed"])):
        th = np.mod(np.arctan2(c["mid"][:, 1], c["mid"][:, 0]), 2 * np.pi)
        quad = np.histogram(th, bins=4, range=(0, 2 * np.pi))[0] / max(1, len(th))
        near = c["r_all"] < args.radius + 2 * args.spacing
        lines.append(f"| {c['walls']} | {c['seed']} | {len(c['face'])} | {along_lattice(c['face']).mean():.3f} | "
                     f"{along_lattice(c['face_all'][near]).mean():.3f} | "
                     + " / ".join(f"{q:.2f}" for q in quad) + " |")
    emit_report("\n".join(lines) + "\n", args.report)

    fig = plt.figure(figsize=(15, 5))
    shown = [c for c in runs if c["seed"] == min(r["seed"] for r in runs)]
    for k, c in enumerate(sorted(shown, key=lambda c: c["walls"])):
        ax = fig.add_subplot(1, 3, k + 1)
        X = c["X"]
        near = np.hypot(X[:, 0], X[:, 1]) < 0.17
        ax.plot(X[near, 0], X[near, 1], ".", ms=2, color="0.6")
        a, b = c["pairs"]
        on = along_lattice(c["face"])
        for sel, colour, label in ((on, "tab:red", "face along a lattice direction"),
                                   (~on, "tab:blue", "face off them")):
            segs = np.stack([a[sel], b[sel]], axis=1)
            ax.plot(segs[:, :, 0].T, segs[:, :, 1].T, "-", lw=0.7, color=colour)
            ax.plot([], [], "-", color=colour, label=label)
        ax.set_aspect("equal")
        ax.set_xlim(-0.16, 0.16)
        ax.set_ylim(-0.16, 0.16)
        ax.set_title(f"walls = \"{c['walls']}\", seed {c['seed']}: {len(c['face'])} pairs broken")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(loc="lower left", fontsize=8)
    ax = fig.add_subplot(1, 3, 3)
    bins = np.arange(0, 181, 5)
    for walls, colour in (("fitted", "tab:green"), ("lattice", "tab:purple")):
        faces = np.concatenate([c["face"] for c in runs if c["walls"] == walls] or [np.empty(0)])
        if len(faces):
            ax.hist(faces, bins=bins, histtype="step", lw=1.5, color=colour, density=True,
                    label=f"{walls} (all seeds): {along_lattice(faces).mean():.2f} along")
    for centre in range(0, 181, 45):
        ax.axvspan(centre - BAND, centre + BAND, color="0.9", zorder=0)
    ax.axhline(1 / 180, color="0.3", ls=":", label="no preferred direction")
    ax.set_xlim(0, 180)
    ax.set_xlabel("crack face orientation (degrees)")
    ax.set_title("grey: within 11.25 degrees of the lattice's axes and diagonals", fontsize=9)
    ax.set_ylabel("density (1/degree)")
    ax.legend(fontsize=8, loc="upper center")
    fig.tight_layout()
    out = os.path.join(args.outdir, "borehole_cracks.png")
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
