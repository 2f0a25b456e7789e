#!/usr/bin/python3
"""Draw a run's damage and cracks: the damage map D and the broken links of /links.

usage: plot_cracks.py RUN.h5 OUT.png [--frame K]

Panels: the damage D of the last frame (or frame K, counted from 0; negative counts from
the end) at the reference positions, a particle one square sized to the spacing, hiding
particles whose frame field `active` is 0; the crack faces of /links/segments (one per pair
broken by tension, red, or shear, blue; at the end of the run, in the current positions)
over the domain; and the rose of crack-face orientations (/links/orientation, bins of equal
width over [0, 180) deg). Flaws from the scene are drawn in black. A file without /links (a
run without fracture, or one that did not finish) gives the damage map alone. RUN may be a
run directory. Exit status 2 when the file cannot be read or the frame has no D. Uses
Debian's python3-h5py, numpy and matplotlib.
"""
import argparse
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402  (sets the Agg backend)
import matplotlib  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

TENSION, SHEAR = 1, 2  # LinkFailureMode values in /links/mode
COLOURS = {TENSION: "tab:red", SHEAR: "tab:blue"}


def fail(message):
    print(f"plot_cracks: {message}", file=sys.stderr)
    sys.exit(2)


def read_links(f, where):
    """The /links group as a dict, or None when the file has none."""
    if "links" not in f:
        return None
    g = f["links"]
    out = {}
    for name in ("mode", "segments", "orientation"):
        out[name] = g[name][...] if name in g else None
    if out["segments"] is None:
        out["segments"] = np.zeros((0, 4))
    out["segments"] = np.asarray(out["segments"], dtype=float).reshape(-1, 4)
    mode = out["mode"]
    for key, value in ((TENSION, "tension"), (SHEAR, "shear")):
        if value in g.attrs:
            out[value] = int(g.attrs[value])
        else:
            out[value] = int(np.count_nonzero(mode == key)) if mode is not None else 0
    out["crack_length"] = float(g.attrs.get("crack_length", np.nan))
    # The segments belong to the pairs of mode 1 or 2, in pair order.
    out["segment_mode"] = None
    if mode is not None:
        broken = mode[(mode == TENSION) | (mode == SHEAR)]
        if len(broken) == len(out["segments"]):
            out["segment_mode"] = broken
        else:
            print(f"plot_cracks: {where}: {len(out['segments'])} segments for {len(broken)} "
                  "pairs broken by tension or shear; drawing the segments in one colour",
                  file=sys.stderr)
    return out


def limits(ax, X):
    lo, hi = X.min(axis=0), X.max(axis=0)
    pad = 0.02 * float(max(hi - lo))
    ax.set_aspect("equal")
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_flaws(ax, flaws):
    for (x0, y0), (x1, y1) in flaws:
        ax.plot([x0, x1], [y0, y1], color="black", linewidth=1.2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result")
    ap.add_argument("png")
    ap.add_argument("--frame", type=int, default=-1)
    a = ap.parse_args()
    path = a.result
    if os.path.isdir(path):
        path = os.path.join(path, "run.h5")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"cannot open {path}: {e}")
    with f:
        if "particles/X" not in f:
            fail(f"{path} is not an htmsph result file (no /particles/X)")
        X = f["particles/X"][...]
        frames = sorted(f["frames"].keys()) if "frames" in f else []
        if not frames:
            fail(f"{path} has no frames")
        if not -len(frames) <= a.frame < len(frames):
            fail(f"{path} has frames 0 to {len(frames) - 1}, not {a.frame}")
        name = frames[a.frame]
        frame = f["frames"][name]
        if "D" not in frame:
            fail(f"frame {name} of {path} has no damage D (a run without fracture, or D not "
                 f"among [output] fields); it has {', '.join(frame.keys()) or 'no fields'}")
        D = frame["D"][...]
        active = frame["active"][...] != 0 if "active" in frame else np.ones(len(X), bool)
        step, time = int(frame.attrs.get("step", -1)), float(frame.attrs.get("time", np.nan))
        meta = f["meta"] if "meta" in f else None
        title = plot_run.text_attr(meta, "scene_path") if meta is not None else ""
        flaws = plot_run.flaw_segments(plot_run.text_attr(meta, "resolved_scene")) if meta else []
        links = read_links(f, path)
    if links is None:
        print(f"plot_cracks: {path} has no /links (a run without fracture, or one that did "
              "not finish); drawing D only")

    if links is None:
        fig, ax_d = plt.subplots(figsize=(7, 6), dpi=120)
        ax_c = ax_r = None
    else:
        fig = plt.figure(figsize=(15, 5.6), dpi=120)
        grid = fig.add_gridspec(1, 3, width_ratios=[1.2, 1.0, 0.6])
        ax_d = fig.add_subplot(grid[0])
        ax_c = fig.add_subplot(grid[1])
        ax_r = fig.add_subplot(grid[2], projection="polar")

    Xa, Da = X[active], D[active]
    limits(ax_d, X)
    sc = ax_d.scatter(Xa[:, 0], Xa[:, 1], c=Da, s=1.0, marker="s", linewidths=0,
                      cmap="YlOrRd", vmin=0.0, vmax=max(1.0, float(Da.max(initial=0.0))))
    draw_flaws(ax_d, flaws)
    fig.colorbar(sc, ax=ax_d, label="damage D (-)", shrink=0.9)
    hidden = int(np.count_nonzero(~active))
    ax_d.set_title(f"damage D, frame {name}" + (f" ({hidden} excavated hidden)" if hidden else ""),
                   fontsize=9)
    markers = [(ax_d, sc)]

    heading = f"{title}  frame {name}: step {step}, t = {time:.4g} s"
    faces = 0
    if links is not None:
        segs = links["segments"]
        faces = len(segs)
        limits(ax_c, X)
        # the domain in light grey (edges too, so that the squares leave no seams)
        bg = ax_c.scatter(Xa[:, 0], Xa[:, 1], s=1.0, marker="s", color="0.92",
                          edgecolors="0.92", linewidths=0.3)
        markers.append((ax_c, bg))
        lines = segs.reshape(-1, 2, 2)
        # A face is often much shorter than the spacing, a dot at the scale of the domain:
        # mark the midpoints as well when the faces are under a few pixels long.
        x0, x1 = ax_c.get_xlim()
        px_per_m = 0.8 * fig.get_figwidth() * fig.dpi / 3 / abs(x1 - x0)
        lengths = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
        mark_midpoints = faces > 0 and float(np.median(lengths)) * px_per_m < 4

        def draw_faces(pick, colour):
            ax_c.add_collection(LineCollection(lines[pick], colors=colour, linewidths=0.8,
                                               capstyle="round"))
            if mark_midpoints:
                mid = 0.5 * (segs[pick, :2] + segs[pick, 2:])
                ax_c.scatter(mid[:, 0], mid[:, 1], s=1.5, color=colour, linewidths=0)

        handles = []
        if links["segment_mode"] is None:
            if faces:
                draw_faces(np.ones(faces, bool), "0.3")
            handles.append(Line2D([], [], color="0.3", label=f"crack face ({faces})"))
        else:
            for key, label in ((TENSION, "tension"), (SHEAR, "shear")):
                pick = links["segment_mode"] == key
                if np.any(pick):
                    draw_faces(pick, COLOURS[key])
                handles.append(Line2D([], [], color=COLOURS[key],
                                      label=f"{label} ({int(np.count_nonzero(pick))})"))
        draw_flaws(ax_c, flaws)
        if flaws:
            handles.append(Line2D([], [], color="black", label="flaw"))
        ax_c.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.8)
        ax_c.set_title("crack faces at the end of the run", fontsize=9)

        bins = links["orientation"]
        ax_r.set_thetamin(0)
        ax_r.set_thetamax(180)
        if bins is not None and len(bins) > 0:
            width = np.pi / len(bins)
            centres = (np.arange(len(bins)) + 0.5) * width
            ax_r.bar(centres, bins, width=width, color="0.45", edgecolor="white", linewidth=0.5)
        else:
            ax_r.text(0.5, 0.3, "no orientation histogram", transform=ax_r.transAxes,
                      ha="center", fontsize=8)
        ax_r.set_title("crack-face orientation (deg)", fontsize=9)
        ax_r.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(3, integer=True))
        ax_r.tick_params(labelsize=7)

        length = links["crack_length"]
        length_text = f"{length:.4g} m" if np.isfinite(length) else "(not recorded)"
        heading += (f"\ncrack length {length_text}; broken pairs: {links['tension']} tension "
                    f"(red), {links['shear']} shear (blue)")
    fig.suptitle(heading, fontsize=10)
    fig.tight_layout()
    dx = plot_run.particle_spacing(X)
    for ax, collection in markers:
        collection.set_sizes([plot_run.square_marker_size(fig, ax, dx)])
    fig.savefig(a.png)
    print(f"plot_cracks: wrote {a.png} (frame {name}, {faces} crack faces)")


if __name__ == "__main__":
    main()
