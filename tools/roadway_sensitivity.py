#!/usr/bin/python3
"""What sets the deep roadway's settlement: the tornado chart of the one-at-a-time sweep
scenarios/roadway_sensitivity.toml (docs/CASES.md, section 2).

usage: roadway_sensitivity.py SWEEP_DIR OUT.png [--report OUT.md]

SWEEP_DIR is the folder `htmsph sweep scenarios/roadway_sensitivity.toml --out SWEEP_DIR`
wrote. Case 0 is the base scene, cases 1-14 the factors at their low and high values (in the
sweep file's order), cases 15-16 the base scene with two other Weibull seeds. For the crown
settlement and the left wall's horizontal displacement at the end, the chart draws each
factor's change from the base, low and high, against the band the three seeds span (the
strength field's scatter: a factor inside it is not resolved by one field). Prints the table
(markdown); --report writes it to a file too. Uses Debian's python3-matplotlib.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tool_support import read_csv_table  # noqa: E402

FACTORS = [  # (label, low, high): the sweep file's order
    ("local damping", "0.5", "0.85"),
    ("relief length", "250 steps", "1000 steps"),
    ("contact k_t / k_n", "0.25", "1.0"),
    ("tensile strength", "0.75 MPa", "3 MPa"),
    ("mean cohesion", "4 MPa", "9 MPa"),
    ("friction angle", "25 deg", "35 deg"),
    ("aperture b0", "0.1 um", "10 um"),
]
SEEDS = (0, 15, 16)


def read(path):
    rows = read_csv_table(path)[2]  # by column name, less the units ("crown_uy [m]")
    if len(rows) != 1 + 2 * len(FACTORS) + len(SEEDS) - 1:
        sys.exit(f"{path}: {len(rows)} cases; expected {1 + 2 * len(FACTORS) + 2} "
                 "(scenarios/roadway_sensitivity.toml)")
    out = []
    for r in rows:
        if r["status"] != "done" or not r["crown_uy"] or not r["left_wall_ux"]:
            out.append(None)
            continue
        out.append({"crown": -1e3 * float(r["crown_uy"]), "wall": 1e3 * float(r["left_wall_ux"]),
                    "broken": float(r["broken"]) if r["broken"] else float("nan")})
    if out[0] is None:
        sys.exit(f"{path}: the base case (0000) did not finish")
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("out_png")
    ap.add_argument("--report")
    a = ap.parse_args(argv)
    cases = read(os.path.join(a.sweep_dir, "sweep.csv"))
    base = cases[0]
    seeds = [cases[k] for k in SEEDS if cases[k] is not None]
    measures = [("crown", "crown settlement (mm)"), ("wall", "left wall, horizontal (mm)")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    lines = ["| factor (low / high) | crown settlement (mm) | left wall (mm) | broken pairs |",
             "|---|---|---|---|",
             f"| base | {base['crown']:.1f} | {base['wall']:.1f} | {base['broken']:.0f} |"]
    for ax, (m, title) in zip(axes, measures):
        lo_band = min(s[m] for s in seeds) - base[m]
        hi_band = max(s[m] for s in seeds) - base[m]
        ax.axvspan(lo_band, hi_band, color="0.85", label="three Weibull seeds")
        for k, (name, lo, hi) in enumerate(FACTORS):
            y = len(FACTORS) - 1 - k
            for case, colour, lab in ((cases[1 + 2 * k], "tab:blue", "low"),
                                      (cases[2 + 2 * k], "tab:red", "high")):
                if case is None:
                    continue
                ax.barh(y, case[m] - base[m], color=colour, alpha=0.8, height=0.6,
                        label=lab if k == 0 else None)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_yticks(range(len(FACTORS)))
        ax.set_yticklabels([f"{n} ({lo} / {hi})" for n, lo, hi in reversed(FACTORS)], fontsize=8)
        ax.set_xlabel(f"change from the base ({base[m]:.1f} mm)")
        ax.set_title(title, fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("Deep roadway (0.8 m, reduced steps): one factor at a time", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out_png, dpi=90)
    for k, (name, lo, hi) in enumerate(FACTORS):
        cl, ch = cases[1 + 2 * k], cases[2 + 2 * k]
        cell = lambda c, m: "failed" if c is None else f"{c[m]:.1f}"  # noqa: E731
        br = lambda c: "-" if c is None else f"{c['broken']:.0f}"  # noqa: E731
        lines.append(f"| {name} ({lo} / {hi}) | {cell(cl, 'crown')} / {cell(ch, 'crown')} | "
                     f"{cell(cl, 'wall')} / {cell(ch, 'wall')} | {br(cl)} / {br(ch)} |")
    def joined(m, fmt):
        return " / ".join(format(s[m], fmt) for s in seeds)

    lines.append(f"| seeds 7 / 8 / 9 | {joined('crown', '.1f')} | {joined('wall', '.1f')} | "
                 f"{joined('broken', '.0f')} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.report:
        with open(a.report, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main(sys.argv[1:])
