#!/usr/bin/python3
"""Plot monitors' time histories from a run: one panel a quantity, one line a column.

usage: plot_monitors.py RUN OUT.png [--monitor NAME ...] [--quantity Q ...] [--time-unit U]
                        [--steps]

RUN is a run directory or its run.h5. Every monitor is drawn unless --monitor names some;
every quantity of them unless --quantity does (u_x, sigma_yy, T, ...; the short names ux,
syy, ... are taken too). A line monitor's samples (T[0], T[1], ...) share their quantity's
panel. Values are drawn in the units users read: stresses and pore pressure in MPa (tension
positive, as in the result file: compression is negative), displacements in mm, velocities
in m/s, temperatures in degC; time in s, min, h or d, whichever reads best (--time-unit
forces one), or the step with --steps. Uses Debian's python3-matplotlib and python3-h5py.
Exit status 2 for a missing file, monitor or quantity.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tool_support import PLOT_UNITS, canonical_column, monitor_table, open_result  # noqa: E402

TIME_UNITS = {"ms": 1e-3, "s": 1.0, "min": 60.0, "h": 3600.0, "d": 86400.0}
LEGEND_MAX = 12  # more lines in a panel than this: the legend names the first and the last


def time_unit(span, forced):
    if forced:
        return forced
    for unit in ("d", "h", "min"):
        if span >= 2 * TIME_UNITS[unit]:
            return unit
    return "ms" if 0 < span < 0.1 else "s"


def panel_label(quantity, si_unit):
    scale_label = PLOT_UNITS.get(si_unit, (1.0, si_unit))[1]
    label = f"{quantity} [{scale_label}]" if scale_label else quantity
    if si_unit == "Pa" and quantity != "p":
        label += "\n(tension positive)"
    return label


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("out_png")
    ap.add_argument("--monitor", action="append", default=[])
    ap.add_argument("--quantity", action="append", default=[])
    ap.add_argument("--time-unit", choices=sorted(TIME_UNITS))
    ap.add_argument("--steps", action="store_true", help="the step on the x axis, not the time")
    a = ap.parse_args(argv)

    path = os.path.join(a.run, "run.h5") if os.path.isdir(a.run) else a.run
    if not os.path.isfile(path):
        print(f"plot_monitors: {path}: no such file", file=sys.stderr)
        return 2
    with open_result(path, "plot_monitors") as f:
        held = sorted(f["monitors"].keys()) if "monitors" in f else []
        names = a.monitor or held
        for m in names:
            if m not in held:
                print(f"plot_monitors: {path} has no monitor '{m}' (it has: "
                      f"{', '.join(held) or 'none'})", file=sys.stderr)
                return 2
        tables = {m: monitor_table(f, m) for m in names}
    wanted = [canonical_column(q) for q in a.quantity]
    panels = {}  # quantity -> [(monitor, column, unit)]
    for m, (data, units) in tables.items():
        for col in data:
            if col in ("time", "step"):
                continue
            q = col.partition("[")[0]
            if wanted and q not in wanted:
                continue
            panels.setdefault(q, []).append((m, col, units.get(col, "")))
    missing = [q for q in wanted if q not in panels]
    if missing or not panels:
        print(f"plot_monitors: no column of {', '.join(missing) or 'any quantity'} in the "
              f"monitors {', '.join(names)}", file=sys.stderr)
        return 2

    t_all = np.concatenate([d["time"] for d, _ in tables.values() if len(d["time"])] or [[0.0]])
    tu = time_unit(float(np.nanmax(t_all) - np.nanmin(t_all)), a.time_unit)
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels) + 0.6),
                             sharex=True, squeeze=False)
    for ax, (q, cols) in zip(axes[:, 0], panels.items()):
        for k, (m, col, unit) in enumerate(cols):
            data = tables[m][0]
            scale = PLOT_UNITS.get(unit, (1.0, unit))[0]
            x = data["step"] if a.steps else data["time"] / TIME_UNITS[tu]
            label = f"{m}: {col}" if len(tables) > 1 or len(cols) > 1 else m
            if len(cols) > LEGEND_MAX and 0 < k < len(cols) - 1:
                label = None
            ax.plot(x, data[col] * scale, lw=1.2, label=label)
        ax.set_ylabel(panel_label(q, cols[0][2]))
        ax.grid(alpha=0.3)
        if len(cols) > 1:
            title = f"{len(cols)} columns" if len(cols) > LEGEND_MAX else None
            ax.legend(fontsize=7, ncol=min(4, len(cols)), loc="best", title=title,
                      title_fontsize=7)
    axes[-1, 0].set_xlabel("step" if a.steps else f"time [{tu}]")
    fig.suptitle(f"monitors of {path}", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out_png, dpi=110)
    print(f"wrote {a.out_png}: {len(panels)} quantities of {len(tables)} monitor(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
