#!/usr/bin/python3
"""Draw a result file as a picture: particles of the last frame coloured by a field.

usage: plot_run.py RUN.h5 OUT.png [--field NAME] [--frame K]

NAME is a frame dataset (u, v, sigma, p, T, D, vw, kappa; for vectors the magnitude,
for sigma the component given as sigma.xx / sigma.yy / sigma.xy / sigma.zz) or "group"
(the region bitmask). By default the first of D, T, p, u, sigma that varies, else the
regions. Uses Debian's python3-h5py, numpy and matplotlib.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SIGMA = {"xx": 0, "yy": 1, "xy": 2, "zz": 3}
UNITS = {"u": "m", "v": "m/s", "sigma": "Pa", "p": "Pa", "T": "degC", "D": "-",
         "vw": "m/s", "kappa": "m/s", "group": ""}


def values_of(frame, name):
    base, _, comp = name.partition(".")
    data = frame[base][...]
    if base == "sigma":
        return data[:, SIGMA.get(comp or "yy", 1)]
    if data.ndim == 2:
        return np.hypot(data[:, 0], data[:, 1])
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result")
    ap.add_argument("png")
    ap.add_argument("--field")
    ap.add_argument("--frame", type=int, default=-1)
    a = ap.parse_args()
    try:
        f = h5py.File(a.result, "r")
    except OSError as e:
        sys.exit(f"plot_run: cannot open {a.result}: {e}")
    with f:
        X = f["particles/X"][...]
        frames = sorted(f["frames"].keys()) if "frames" in f else []
        frame = f["frames"][frames[a.frame]] if frames else None
        name = a.field
        if name is None:
            name = "group"
            for cand in ("D", "T", "p", "u", "sigma"):
                if frame is not None and cand in frame and np.ptp(values_of(frame, cand)) > 0:
                    name = cand
                    break
        if name == "group":
            groups = f["particles/group"][...].astype(np.uint64)
            names = f["particles/group"].attrs.get("group_names", "")
            if isinstance(names, bytes):
                names = names.decode()
            # colour by the highest region bit a particle belongs to
            values = np.floor(np.log2(np.maximum(groups, 1).astype(float)))
            label = "region (highest bit)"
            title_extra = ""
        else:
            if frame is None:
                sys.exit(f"plot_run: {a.result} has no frames")
            base = name.partition(".")[0]
            if base not in frame:
                sys.exit(f"plot_run: frame has no '{base}'; it has {', '.join(frame.keys())}")
            values = values_of(frame, name)
            label = f"{name} ({UNITS.get(base, '')})"
            title_extra = f"  step {frame.attrs['step']}, t = {frame.attrs['time']:.4g} s"
        title = f.get("meta").attrs.get("scene_path", "") if "meta" in f else ""
        if isinstance(title, bytes):
            title = title.decode()

    fig, ax = plt.subplots(figsize=(7, 6), dpi=120)
    size = max(0.2, 2.0e5 / max(len(X), 1) / 40.0)
    sc = ax.scatter(X[:, 0], X[:, 1], c=values, s=size, marker="s", linewidths=0, cmap="viridis")
    fig.colorbar(sc, ax=ax, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{title}{title_extra}\n{len(X)} particles", fontsize=9)
    ax.margins(0.02)
    fig.tight_layout()
    fig.savefig(a.png)
    print(f"plot_run: wrote {a.png} ({label})")


if __name__ == "__main__":
    main()
