#!/usr/bin/python3
"""Daqiang roadway hydro-thermal case (scenarios/daqiang_hydro_thermal.toml): figures and report.

usage: daqiang.py RUN.h5 OUTDIR [--line-y 10]

Writes OUTDIR/daqiang_T.png (temperature at 278, 1111, 5000, 10,000, 30,000 and 50,000 h,
the paper's Fig. 21 / 25), OUTDIR/daqiang_p.png (pore pressure at 0.28, 1.11, 5, 10, 15 and
25 h, Fig. 23), OUTDIR/daqiang_line.png (T at 50,000 h and p at 10 h along the monitoring
line 6 m below the top, Figs. 28 and 30) and OUTDIR/daqiang.md (the figures of the line:
the temperature trough's position and value, the left-right asymmetry about the roadway's
centre line, the pore pressure 2 m in front of the roadway). Frames are taken at the
paper's times (the stage ends; within 0.1%). Several runs (a sweep over the left boundary's
water pressure) can be compared with --compare RUN2.h5 ...; uncoupled runs given with
--uncoupled U1.h5 ... are the references of Fig. 30b: each run's pore pressure at 10 h is
set against the uncoupled run with the same left-boundary pressure (the line's first
point, on the held boundary row), the largest difference and where. With --coupled C.h5
(the coupled run at RUN.h5's boundary pressure) it also writes OUTDIR/daqiang_T_coupled.png
(Fig. 25: the coupled temperature at the six heat times), OUTDIR/daqiang_T_50000h.png
(Fig. 27: the temperature at 50,000 h of RUN.h5 and each --compare run) and
OUTDIR/daqiang_p_kappa.png (Fig. 29: pore pressure and hydraulic conductivity at 10 h,
uncoupled and coupled; the conductivity needs `kappa` among the scene's output fields).
Uses Debian's python3-h5py, numpy and matplotlib.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HOUR = 3600.0
T_TIMES = [278, 1111, 5000, 10000, 30000, 50000]
P_TIMES = [0.28, 1.11, 5, 10, 15, 25]


def frame_at(f, hours):
    t = hours * HOUR
    best = None
    for name, g in f["frames"].items():
        ft = float(g.attrs["time"])
        if abs(ft - t) <= 1e-3 * t and (best is None or abs(ft - t) < best[0]):
            best = (abs(ft - t), name)
    if best is None:
        sys.exit(f"no frame at t = {hours:g} h")
    return f["frames"][best[1]]


def marker_size(X):
    """Scatter marker area (pt^2) that tiles the panels at the run's spacing."""
    dx = np.min(np.diff(np.unique(np.round(X[:, 0], 9))))
    return max(1.5, 150.0 * dx ** 2)


def field_panels(f, X, name, times, unit, scale, path, title):
    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5))
    for ax, t in zip(axes.flat, times):
        v = frame_at(f, t)[name][...] / scale
        sc = ax.scatter(X[:, 0], X[:, 1], c=v, s=marker_size(X),
                        cmap="coolwarm" if name == "T" else "viridis", linewidths=0, marker="s")
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:g} h")
        fig.colorbar(sc, ax=ax, label=unit, shrink=0.8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def label_of(path):
    """A run's name: its folder (out/daqiang_HTM_10/run.h5 -> daqiang_HTM_10)."""
    return os.path.basename(os.path.dirname(os.path.abspath(path))) or path


def grid_panels(cells, X, path, title, ncols):
    """One scatter panel per (frame field values, label, unit, cmap, shared colour key)."""
    rows = (len(cells) + ncols - 1) // ncols
    fig, axes = plt.subplots(rows, ncols, figsize=(5 * ncols, 3.9 * rows), squeeze=False)
    ranges = {}
    for v, _, _, _, key in cells:
        lo, hi = np.nanmin(v), np.nanmax(v)
        a, b = ranges.get(key, (lo, hi))
        ranges[key] = (min(a, lo), max(b, hi))
    for ax, (v, label, unit, cmap, key) in zip(axes.flat, cells):
        lo, hi = ranges[key]
        sc = ax.scatter(X[:, 0], X[:, 1], c=v, s=marker_size(X), cmap=cmap, vmin=lo, vmax=hi,
                        linewidths=0, marker="s")
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=9)
        fig.colorbar(sc, ax=ax, label=unit, shrink=0.8)
    for ax in list(axes.flat)[len(cells):]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def coupled_figures(args, X):
    """Figs. 25, 27 and 29 from the coupled run beside the uncoupled RUN.h5."""
    with h5py.File(args.coupled, "r") as f:
        field_panels(f, X, "T", T_TIMES, "degC", 1.0,
                     os.path.join(args.outdir, "daqiang_T_coupled.png"),
                     f"temperature, coupled ({label_of(args.coupled)}; Fig. 25)")
    cells = []
    for r in [args.run] + args.compare:
        with h5py.File(r, "r") as f:
            cells.append((frame_at(f, 50000)["T"][...], f"{label_of(r)}, 50,000 h", "degC",
                          "coolwarm", "T"))
    grid_panels(cells, X, os.path.join(args.outdir, "daqiang_T_50000h.png"),
                "temperature at 50,000 h: uncoupled and coupled (Fig. 27)", min(len(cells), 4))
    cells = []
    for r in [args.run, args.coupled]:
        with h5py.File(r, "r") as f:
            g = frame_at(f, 10)
            cells.append((g["p"][...] / 1e6, f"p, {label_of(r)}, 10 h", "MPa", "viridis", "p"))
            if "kappa" in g:
                cells.append((g["kappa"][...], f"hydraulic conductivity, {label_of(r)}, 10 h",
                              "m/s", "magma", "kappa"))
    grid_panels(cells, X, os.path.join(args.outdir, "daqiang_p_kappa.png"),
                "pore pressure and conductivity at 10 h, uncoupled and coupled (Fig. 29)",
                len(cells) // 2)


def line_profile(X, values, y, dx):
    """The particle row nearest y (the first at or above it), sorted by x."""
    dy = X[:, 1] - y
    row = np.min(dy[dy >= -1e-9])
    sel = np.where(np.abs(dy - row) < 1e-6 * dx + 1e-9)[0]
    sel = sel[np.argsort(X[sel, 0])]
    return X[sel, 0], values[sel]


def summary(path, line_y):
    with h5py.File(path, "r") as f:
        X = f["particles/X"][...]
        dx = np.min(np.diff(np.unique(np.round(X[:, 0], 9))))
        xs, T = line_profile(X, frame_at(f, 50000)["T"][...], line_y, dx)
        _, p = line_profile(X, frame_at(f, 10)["p"][...], line_y, dx)
    k = int(np.argmin(T))
    centre = 12.0
    left = np.interp(centre - 4, xs, T)
    right = np.interp(centre + 4, xs, T)
    return {"x": xs, "T": T, "p": p, "trough_x": xs[k], "trough_T": T[k],
            "T_left4": left, "T_right4": right, "p_front2": np.interp(centre - 1.9 - 2, xs, p)}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("outdir")
    ap.add_argument("--line-y", type=float, default=10.0)
    ap.add_argument("--compare", nargs="*", default=[])
    ap.add_argument("--uncoupled", nargs="*", default=[])
    ap.add_argument("--coupled", default=None)
    args = ap.parse_args(argv)
    os.makedirs(args.outdir, exist_ok=True)
    with h5py.File(args.run, "r") as f:
        X = f["particles/X"][...]
        field_panels(f, X, "T", T_TIMES, "degC", 1.0, os.path.join(args.outdir, "daqiang_T.png"),
                     "temperature (Fig. 21 / 25)")
        field_panels(f, X, "p", P_TIMES, "MPa", 1e6, os.path.join(args.outdir, "daqiang_p.png"),
                     "pore pressure (Fig. 23)")
    if args.coupled:
        coupled_figures(args, X)
    runs = [args.run] + args.compare
    rows = [(r, summary(r, args.line_y)) for r in runs]
    refs = [summary(r, args.line_y) for r in args.uncoupled]

    def reference(s):
        """The uncoupled run at the same left-boundary pressure, or None."""
        for q in refs:
            if q is not s and len(q["p"]) == len(s["p"]) and \
                    abs(q["p"][0] - s["p"][0]) <= 1e-6 * abs(s["p"][0]):
                return q
        return None

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(19, 4.5))
    for r, s in rows:
        label = label_of(r)
        a.plot(s["x"], s["T"], label=label)
        b.plot(s["x"], s["p"] / 1e6, label=label)
        q = reference(s)
        if q is not None:
            c.plot(s["x"], np.abs(s["p"] - q["p"]) / 1e6, label=label)
    a.set_title(f"T at 50,000 h, y = {args.line_y:g} m (Fig. 28)")
    a.set_xlabel("x (m)")
    a.set_ylabel("degC")
    b.set_title(f"p at 10 h, y = {args.line_y:g} m (Fig. 30)")
    b.set_xlabel("x (m)")
    b.set_ylabel("MPa")
    c.set_title("|p - p(uncoupled)| at 10 h (Fig. 30b)")
    c.set_xlabel("x (m)")
    c.set_ylabel("MPa")
    for ax in (a, b, c):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.outdir, "daqiang_line.png"), dpi=110)
    lines = [f"Monitoring line y = {args.line_y:g} m (6 m below the top).", "",
             "| run | T trough x (m) | T trough (degC) | T at x = 8 m | T at x = 16 m | p at 10 h, 2 m in front of the left wall (MPa) | largest p - p(uncoupled) at 10 h (MPa) | at x (m) |",
             "|---|---|---|---|---|---|---|---|"]
    for r, s in rows:
        q = reference(s)
        diff = "- | -"
        if q is not None:
            d = s["p"] - q["p"]
            k = int(np.argmax(np.abs(d)))
            diff = f"{d[k] / 1e6:.3f} | {s['x'][k]:.2f}"
        lines.append(f"| {r} | {s['trough_x']:.2f} | {s['trough_T']:.2f} | {s['T_left4']:.2f} | "
                     f"{s['T_right4']:.2f} | {s['p_front2'] / 1e6:.3f} | {diff} |")
    lines += ["", "The paper (Sect. 3.3): without coupling the temperature is symmetric about the "
              "roadway (T(8 m) = T(16 m)); with coupling warmer on the left, increasingly with the "
              "boundary pressure, the trough moving right (Fig. 28); at 10 h the coupled pore "
              "pressure is above the uncoupled, the difference largest about 2 m in front of the "
              "roadway (x = 8.1 m) and small right of its centre line x = 12 m (Fig. 30)."]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.outdir, "daqiang.md"), "w") as out:
        out.write(text)
    print(text)


if __name__ == "__main__":
    main(sys.argv[1:])
