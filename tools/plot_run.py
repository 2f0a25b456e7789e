#!/usr/bin/python3
"""Draw a result file as a picture: particles of the last frame coloured by a field.

usage: plot_run.py RUN.h5 OUT.png [--field NAME] [--frame K]

NAME is a frame field (p, T, D, kappa; u, v, vw as their magnitude), a component named as in
run.xdmf (u_x, u_y, sigma_xx, sigma_yy, sigma_xy, sigma_zz, vw_y, ...; sigma alone is
sigma_yy; sigma.yy is taken too) or "group" (the regions). By default the first of D, T, p,
u, sigma that varies, else the regions. Stresses and pressures are drawn in MPa (tension
positive, as in the result file), displacements in mm. Uses Debian's python3-h5py, numpy and
matplotlib.
"""
import argparse
import math
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tool_support import PLOT_UNITS, open_result, text_attr  # noqa: E402

SIGMA = {"xx": 0, "yy": 1, "xy": 2, "zz": 3}
UNITS = {"u": "m", "v": "m/s", "sigma": "Pa", "p": "Pa", "T": "degC", "D": "",
         "vw": "m/s", "kappa": "m/s", "x": "m", "group": ""}


def split_name(name):
    """(dataset, component or None) of a field name: "sigma_yy" -> ("sigma", "yy")."""
    name = name.replace(".", "_")
    if name == "sigma":
        return "sigma", "yy"
    for base in ("sigma", "vw", "u", "v", "x"):
        if name.startswith(base + "_"):
            return base, name[len(base) + 1:]
    return name, None


def values_of(frame, name):
    """The values to draw (SI) of field `name` in `frame`, and its SI unit."""
    base, comp = split_name(name)
    data = frame[base][...]
    unit = text_attr(frame[base], "units") or UNITS.get(base, "")
    if comp is not None:
        parts = (text_attr(frame[base], "components") or "x,y").split(",")
        if base == "sigma" and len(parts) != data.shape[1]:
            parts = list(SIGMA)
        if comp not in parts:
            sys.exit(f"plot_run: {base} has no component '{comp}' (it has {', '.join(parts)})")
        return data[:, parts.index(comp)], unit
    if data.ndim == 2:
        return np.hypot(data[:, 0], data[:, 1]), unit
    return data, unit


LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3}
ANGLE = {"rad": 1.0, "deg": math.pi / 180}


def number(v, units):
    """A scene value: a number (SI) or "value unit" with a unit from `units`."""
    if isinstance(v, (int, float)):
        return float(v)
    value, _, unit = str(v).strip().partition(" ")
    return float(value) * units.get(unit.strip() or "m", 1.0)


def flaw_segments(scene_text):
    """The scene's [[flaw]] segments as ((x0, y0), (x1, y1)) pairs."""
    try:
        scene = tomllib.loads(scene_text)
    except (tomllib.TOMLDecodeError, TypeError):
        return []
    out = []
    for f in scene.get("flaw", []):
        if "start" in f:
            a = [number(c, LENGTH) for c in f["start"]]
            b = [number(c, LENGTH) for c in f["end"]]
        else:
            c = [number(x, LENGTH) for x in f["centre"]]
            half = 0.5 * number(f["length"], LENGTH)
            ang = number(f["angle"], ANGLE)
            a = [c[0] - half * math.cos(ang), c[1] - half * math.sin(ang)]
            b = [c[0] + half * math.cos(ang), c[1] + half * math.sin(ang)]
        out.append((a, b))
    return out


def particle_spacing(X):
    """The particle spacing (m): the first particle's distance to its nearest neighbour."""
    if len(X) < 2:
        return 0.0
    return float(np.hypot(X[1:, 0] - X[0, 0], X[1:, 1] - X[0, 1]).min())


def square_marker_size(fig, ax, dx):
    """The scatter size (points^2) of a square marker dx wide in ax's data units, so that
    particles one spacing apart tile the domain. Call once the figure's layout is done."""
    if dx <= 0:
        return 1.0
    ax.apply_aspect()
    x0, x1 = ax.get_xlim()
    side_pt = dx / abs(x1 - x0) * ax.get_window_extent().width * 72.0 / fig.dpi
    return max(side_pt, 0.3) ** 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result")
    ap.add_argument("png")
    ap.add_argument("--field")
    ap.add_argument("--frame", type=int, default=-1)
    a = ap.parse_args()
    with open_result(a.result, "plot_run") as f:
        X = f["particles/X"][...]
        frames = sorted(f["frames"].keys()) if "frames" in f else []
        frame = f["frames"][frames[a.frame]] if frames else None
        name = a.field
        if name is None:
            name = "group"
            for cand in ("D", "T", "p", "u", "sigma"):
                if frame is not None and cand in frame and np.ptp(values_of(frame, cand)[0]) > 0:
                    name = cand
                    break
        if name == "group":
            groups = f["particles/group"][...].astype(np.uint64)
            names = f["particles/group"].attrs.get("group_names", "")
            if isinstance(names, bytes):
                names = names.decode()
            # each particle coloured by the last-registered region it belongs to
            names = names.split("\n") if "\n" in names else names.split(",")
            top = np.zeros(len(groups), dtype=int)
            for b in range(len(names)):
                top[(groups >> np.uint64(b)) & np.uint64(1) == 1] = b
            present = sorted(set(top.tolist()))
            values = np.searchsorted(present, top)
            ticks = [names[b] if b < len(names) else str(b) for b in present]
            cmap = matplotlib.colormaps["tab10"].resampled(max(len(present), 1))
            norm = matplotlib.colors.BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present))
            label = "region"
            title_extra = ""
        else:
            if frame is None:
                sys.exit(f"plot_run: {a.result} has no frames")
            base = split_name(name)[0]
            if base not in frame:
                sys.exit(f"plot_run: frame has no '{base}'; it has {', '.join(frame.keys())}")
            values, unit = values_of(frame, name)
            scale, shown = PLOT_UNITS.get(unit, (1.0, unit))
            values = values * scale
            label = f"{name} [{shown}]" if shown else name
            if unit == "Pa" and base == "sigma":
                label += " (tension positive)"
            ticks, cmap, norm = None, "viridis", None
            title_extra = f"  step {frame.attrs['step']}, t = {frame.attrs['time']:.4g} s"
        meta = f["meta"] if "meta" in f else None
        title = text_attr(meta, "scene_path") if meta is not None else ""
        flaws = flaw_segments(text_attr(meta, "resolved_scene")) if meta is not None else []

    fig, ax = plt.subplots(figsize=(7, 6), dpi=120)
    ax.set_aspect("equal")
    lo, hi = X.min(axis=0), X.max(axis=0)
    pad = 0.02 * max(hi - lo)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    # Square markers one particle spacing wide, so that the particles tile the domain.
    sc = ax.scatter(X[:, 0], X[:, 1], c=values, s=1.0, marker="s", linewidths=0,
                    cmap=cmap, norm=norm)
    for (x0, y0), (x1, y1) in flaws:
        ax.plot([x0, x1], [y0, y1], color="red", linewidth=1.2)
    bar = fig.colorbar(sc, ax=ax, label=label)
    if ticks is not None:
        bar.set_ticks(range(len(ticks)))
        bar.set_ticklabels(ticks)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    flaw_note = f", {len(flaws)} flaws (red)" if flaws else ""
    ax.set_title(f"{title}{title_extra}\n{len(X)} particles{flaw_note}", fontsize=9)
    fig.tight_layout()
    sc.set_sizes([square_marker_size(fig, ax, particle_spacing(X))])
    fig.savefig(a.png)
    print(f"plot_run: wrote {a.png} ({label})")


if __name__ == "__main__":
    main()
