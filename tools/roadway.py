#!/usr/bin/python3
"""Deep roadway under four coupling conditions (scenarios/roadway_htm.toml, the paper's
Sect. 3.2): figures and a report beside the paper's numbers.

usage: roadway.py RUN [RUN ...] OUTDIR

Each RUN is a run.h5 or a folder: a sweep's folder (its cases/*/run.h5, as
`htmsph sweep scenarios/roadway_coupling.toml` writes them) or a run's folder. A run's
coupling condition is read from its resolved scene (`physics.coupling`).

The figure steps are the ends of the excavation stage and the stages after it: the paper's
steps 1000, 11,000, 24,000 and 34,600 counted from the excavation (a reduced run's stage ends
stand for them, labelled with both counts). Writes, per coupling condition C:
OUTDIR/roadway_C_fields.png (damage, maximum shear stress, horizontal and vertical
displacement at the four steps: Figs. 12-13, 16), OUTDIR/roadway_C_flow.png (pore pressure,
temperature and vertical seepage velocity at the four steps, labelled with the seepage and
heat times after the excavation: Figs. 14-15); for all runs OUTDIR/roadway_model.png (the
model with its flaws and monitoring points before and after the excavation, and the
initial vertical stress: Figs. 8-10), OUTDIR/roadway_seepage.png (the pre-excavation
transient: pore pressure and vertical seepage velocity at the ends of the steady_flow
stages, 0.04, 4 and 42 h: Fig. 11), OUTDIR/roadway_monitors.png (1#: minimum principal stress and vertical
displacement, Fig. 17; 2#, 3#: horizontal and vertical seepage velocity, Fig. 18) and
OUTDIR/roadway.md, the report. Uses Debian's python3-h5py, numpy and matplotlib.
"""
import glob
import os
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tool_support import monitor_table, text_attr  # noqa: E402

PAPER_STEPS = [1000, 11000, 24000, 34600]
ORDER = ["none", "TM", "HM", "HTM"]
MONITORS = {"1#": "m1", "2#": "m2", "3#": "m3"}
# A particle faster than this between the last two frames (m/s) is in flight: at the paper's
# spacing the rock mass creeps below 0.01 m/s at the end (37,900 of 40,000 particles below
# 0.003 m/s); a fragment that left the wall moves faster.
IN_FLIGHT = 0.01


def run_files(args):
    out = []
    for a in args:
        if os.path.isdir(a):
            found = sorted(glob.glob(os.path.join(a, "cases", "*", "run.h5")))
            if not found and os.path.exists(os.path.join(a, "run.h5")):
                found = [os.path.join(a, "run.h5")]
            if not found:
                sys.exit(f"{a}: no run.h5 and no cases/*/run.h5")
            out += found
        else:
            out.append(a)
    return out


class Run:
    """One result file: frames at the figure steps, monitors, links, the scene."""

    def __init__(self, path):
        self.path = path
        self.f = h5py.File(path, "r")
        self.scene = tomllib.loads(text_attr(self.f["meta"], "resolved_scene"))
        self.coupling = self.scene.get("physics", {}).get("coupling", "HTM")
        self.X = self.f["particles/X"][...]
        self.dx = float(np.hypot(*(self.X[1:] - self.X[0]).T).min())
        frames = sorted(self.f["frames"].items(), key=lambda kv: int(kv[1].attrs["step"]))
        self.frames = [(int(g.attrs["step"]), float(g.attrs["time"]), g) for _, g in frames]
        stages = self.scene["stage"]
        k = next(i for i, s in enumerate(stages) if s["kind"] == "excavation")
        # The steady_flow stages before the excavation advance hours, the mechanical steps
        # after them well under a second per frame: the last frame the flow's time reaches is
        # the pre-excavation seepage state, and its step is the excavation's 0.
        times = [t for _, t, _ in self.frames]
        pre = next(i for i in range(len(times) - 1, 0, -1)
                   if times[i] - times[i - 1] > 60.0)
        self.pre = self.frames[pre][2]
        # The pre-excavation seepage's frames (one per steady_flow stage end) and, before
        # them, the end of the geostatic balance (Fig. 10's initial stress).
        first = pre
        while first > 1 and times[first - 1] - times[first - 2] > 60.0:
            first -= 1
        self.flow_frames = [g for _, _, g in self.frames[first:pre + 1]]
        self.balanced = self.frames[first - 1][2]
        self.step0 = int(self.pre.attrs["step"])
        ends = np.cumsum([s["steps"] for s in stages[k:]])
        self.steps = [int(e) for e in ends[:len(PAPER_STEPS)]]
        self.figure = [self.frame_at(self.step0 + s) for s in self.steps]

    def frame_at(self, step):
        for s, _, g in self.frames:
            if s == step:
                return g
        sys.exit(f"{self.path}: no frame at step {step}")

    def active(self, g):
        """Particles in the rock: not in the excavated roadway (region hole:NAME)."""
        names = text_attr(self.f["particles/group"], "group_names").split("\n")
        group = self.f["particles/group"][...]
        hole = np.zeros(len(self.X), dtype=bool)
        for bit, name in enumerate(names):
            if name.startswith("hole:"):
                hole |= (group >> np.uint64(bit)) & np.uint64(1) == 1
        return ~hole

    def monitor(self, name):
        return monitor_table(self.f, name)[0]

    def damage_ratio(self):
        mode = self.f["links/mode"][...]
        broken = np.count_nonzero((mode == 1) | (mode == 2))
        return broken / max(np.count_nonzero(mode != 3), 1)

    def nearest(self, point):
        return int(np.argmin(np.hypot(self.X[:, 0] - point[0], self.X[:, 1] - point[1])))

    def monitor_point(self, name):
        names = [m["name"] for m in self.scene["monitor"]]
        return self.scene["monitor"][names.index(name)]["point"]

    def band_median(self, name, column, radius=0.5):
        """The median displacement component (0: x, 1: y) at the end over the rock particles
        within `radius` of monitor `name`'s point that keep links (D < 1): the wall's own
        movement, which one particle of a fragment that broke loose does not stand for."""
        g = self.figure[-1]
        px, py = self.monitor_point(name)
        near = np.hypot(self.X[:, 0] - px, self.X[:, 1] - py) <= radius
        sel = near & self.active(None) & (g["D"][...] < 1.0)
        if not np.any(sel):
            return float("nan")
        return float(np.median(g["u"][...][sel, column]))


    def speed_at_end(self):
        """Each particle's mean speed (m/s) between the last two frames."""
        (_, t1, g1), (_, t2, g2) = self.frames[-2], self.frames[-1]
        return np.hypot(*((g2["u"][...] - g1["u"][...]) / (t2 - t1)).T)

    def rest_median(self, name, column, radius=0.5, speed=IN_FLIGHT):
        """The median displacement component at the end over the rock particles within
        `radius` of monitor `name`'s point that are at rest: slower than `speed` between the
        last two frames. A fragment that broke loose of the wall keeps the speed it left with
        (no force acts on it, the local damping acts on the net force and the scene has no
        gravity): its path is not the rock's quasi-static displacement."""
        g = self.figure[-1]
        px, py = self.monitor_point(name)
        near = np.hypot(self.X[:, 0] - px, self.X[:, 1] - py) <= radius
        sel = near & self.active(None) & (self.speed_at_end() < speed)
        if not np.any(sel):
            return float("nan")
        return float(np.median(g["u"][...][sel, column]))

    def clocks(self, g):
        """', 10 s / 556 h': frame g's seepage and heat times after the excavation (the
        frames' seepage_time and heat_time; absent in a result file of an older revision)."""
        out = []
        for key, scale, unit in [("seepage_time", 1.0, "s"), ("heat_time", 3600.0, "h")]:
            if key in g.attrs and key in self.pre.attrs:
                out.append(f"{(g.attrs[key] - self.pre.attrs[key]) / scale:.4g} {unit}")
        return ", " + " / ".join(out) if out else ""

    def in_flight(self, speed=IN_FLIGHT):
        """Particles of the rock faster than `speed` between the last two frames."""
        return int(np.count_nonzero(self.active(None) & (self.speed_at_end() >= speed)))


def tau_max(s):
    return np.hypot(0.5 * (s[:, 0] - s[:, 1]), s[:, 2])


def panels(run, rows, path, title):
    fig, axes = plt.subplots(len(rows), 4, figsize=(16, 3.8 * len(rows)), squeeze=False)
    keep = run.active(None)
    for r, (label, fn, unit, cmap) in enumerate(rows):
        for c, (g, s, ps) in enumerate(zip(run.figure, run.steps, PAPER_STEPS)):
            ax = axes[r][c]
            v = fn(g)
            m = keep
            # The colour scale spans the 0.5-99.5 percentiles of the rock's values: a few loose
            # fragments (metres) would otherwise flatten a field of millimetres.
            lo, hi = np.percentile(v[m], [0.5, 99.5])
            if cmap == "RdBu_r":
                lo, hi = -max(abs(lo), abs(hi)), max(abs(lo), abs(hi))
            if not hi > lo:
                lo, hi = lo - 1e-12, hi + 1e-12
            sc = ax.scatter(run.X[m, 0], run.X[m, 1], c=np.clip(v[m], lo, hi),
                            s=max(0.3, 70 * run.dx ** 2), cmap=cmap, vmin=lo, vmax=hi,
                            linewidths=0, marker="s")
            ax.set_xlim(-12, 12)
            ax.set_ylim(-12, 12)
            ax.set_aspect("equal")
            tag = f"step {s}" + ("" if s == ps else f" (paper {ps})")
            ax.set_title(f"{label}, {tag}{run.clocks(g)}", fontsize=9)
            fig.colorbar(sc, ax=ax, label=unit, shrink=0.8, extend="both")
    fig.suptitle(title + " (colour scales: the 0.5-99.5 percentiles)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def field_figures(run, outdir):
    c = run.coupling
    panels(run, [
        ("D", lambda g: g["D"][...], "-", "inferno"),
        ("max shear stress", lambda g: tau_max(g["sigma"][...]) / 1e6, "MPa", "viridis"),
        ("u_x", lambda g: g["u"][:, 0] * 1e3, "mm", "RdBu_r"),
        ("u_y", lambda g: g["u"][:, 1] * 1e3, "mm", "RdBu_r"),
    ], os.path.join(outdir, f"roadway_{c}_fields.png"),
        f"{c}: damage, maximum shear stress, displacements (Figs. 12, 13, 16)")
    rows = []
    if "p" in run.figure[0]:
        rows.append(("p", lambda g: g["p"][...] / 1e6, "MPa", "viridis"))
    if "T" in run.figure[0]:
        rows.append(("T", lambda g: g["T"][...], "degC", "coolwarm"))
    if "vw" in run.figure[0]:
        rows.append(("v_w,y", lambda g: g["vw"][:, 1] * 1e7, "1e-7 m/s", "RdBu_r"))
    if rows:
        panels(run, rows, os.path.join(outdir, f"roadway_{c}_flow.png"),
               f"{c}: pore pressure, temperature, vertical seepage velocity (Figs. 14, 15)")


def measures(run):
    """The report's numbers of one run."""
    keep = run.active(None)
    u1 = run.figure[0]["u"][...]
    uend = run.figure[-1]["u"][...]
    crown = run.monitor("crown")
    wall = run.monitor("left_wall")
    d_end = run.figure[-1]["D"][...]
    pre_v = run.pre["vw"][:, 1] if "vw" in run.pre else np.zeros(len(run.X))
    k = int(np.argmax(np.abs(pre_v)))
    left = keep & (run.X[:, 0] < 0)
    orient = run.f["links/orientation"][...]
    peak = (np.argmax(orient) + 0.5) * 180.0 / len(orient) if orient.sum() > 0 else float("nan")
    return {
        "max_u_1000": float(np.max(np.hypot(u1[keep, 0], u1[keep, 1]))),
        "crown_uy": float(crown["u_y"][-1]),
        "max_settle": float(-np.min(uend[keep, 1])),
        "left_ux": float(wall["u_x"][-1]),
        "crown_band_uy": run.band_median("crown", 1),
        "left_band_ux": run.band_median("left_wall", 0),
        "crown_rest_uy": run.rest_median("crown", 1),
        "left_rest_ux": run.rest_median("left_wall", 0),
        "in_flight": run.in_flight(),
        "max_left_ux": float(np.max(uend[left, 0])),
        "damage_ratio": run.damage_ratio(),
        "mean_D": float(np.mean(d_end[keep])),
        "pre_vy": float(np.abs(pre_v[k])),
        "pre_vy_at": run.X[k],
        "face_peak": peak,
    }


def monitor_figure(runs, path):
    fig, axes = plt.subplots(2, 3, figsize=(16, 8))
    for run in runs:
        m1 = run.monitor("m1")
        n = m1["step"] - run.step0
        sel = n >= 0
        axes[0][0].plot(n[sel], m1["sigma_2"][sel] / 1e6, label=run.coupling)
        axes[0][1].plot(n[sel], m1["u_y"][sel] * 1e3, label=run.coupling)
        for j, name in enumerate(["2#", "3#"]):
            pt = run.scene["monitor"][[m["name"] for m in run.scene["monitor"]].index(MONITORS[name])]["point"]
            i = run.nearest(pt)
            st, vx, vy = [], [], []
            for s, _, g in run.frames:
                if s > run.step0 and "vw" in g:
                    st.append(s - run.step0)
                    vx.append(g["vw"][i, 0])
                    vy.append(g["vw"][i, 1])
            ax = axes[1][j]
            ax.plot(st, np.array(vx) * 1e7, label=f"{run.coupling} x")
            ax.plot(st, np.array(vy) * 1e7, "--", label=f"{run.coupling} y")
        m3 = run.monitor("m3")
        n3 = m3["step"] - run.step0
        axes[0][2].plot(n3[n3 >= 0], m3["sigma_2"][n3 >= 0] / 1e6, label=run.coupling)
    titles = [["1#: minimum principal stress (MPa, Fig. 17a)", "1#: vertical displacement (mm, Fig. 17b)",
               "3#: minimum principal stress (MPa)"],
              ["2#: seepage velocity (1e-7 m/s, Fig. 18a-b)", "3#: seepage velocity (1e-7 m/s, Fig. 18c-d)", ""]]
    for r in range(2):
        for c in range(3):
            ax = axes[r][c]
            if not titles[r][c]:
                ax.axis("off")
                continue
            ax.set_title(titles[r][c], fontsize=9)
            ax.set_xlabel("steps after excavation")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def seepage_figure(run, path):
    """Fig. 11: the pre-excavation seepage at the end of each steady_flow stage."""
    frames = [g for g in run.flow_frames if "p" in g and "vw" in g]
    if not frames:
        return  # a condition that runs no seepage (physics.coupling = "none", "TM")
    fig, axes = plt.subplots(2, len(frames), figsize=(5.2 * len(frames), 9), squeeze=False)
    for c, g in enumerate(frames):
        hours = (g.attrs["seepage_time"] if "seepage_time" in g.attrs
                 else g.attrs["time"] - run.balanced.attrs["time"]) / 3600.0
        for r, (v, unit, title, cmap) in enumerate([
                (g["p"][...] / 1e6, "MPa", "pore pressure", "viridis"),
                (g["vw"][:, 1] * 1e7, "1e-7 m/s", "vertical seepage velocity", "RdBu_r")]):
            ax = axes[r][c]
            lo, hi = np.percentile(v, [0.5, 99.5])
            if cmap == "RdBu_r":
                lo, hi = -max(abs(lo), abs(hi), 1e-30), max(abs(lo), abs(hi), 1e-30)
            sc = ax.scatter(run.X[:, 0], run.X[:, 1], c=np.clip(v, lo, hi),
                            s=max(0.3, 60 * run.dx ** 2), cmap=cmap, vmin=lo, vmax=hi,
                            linewidths=0, marker="s")
            draw_flaws(ax, run)
            ax.set_aspect("equal")
            ax.set_title(f"{title}, {hours:.3g} h ({run.coupling}, Fig. 11)", fontsize=9)
            fig.colorbar(sc, ax=ax, label=unit, shrink=0.8, extend="both")
    fig.suptitle("Seepage before the excavation, from the uniform 2.2 MPa "
                 "(colour scales: the 0.5-99.5 percentiles)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def length(v):
    """A scene length or angle ("2.4 m", "60 deg", 0.5) in m or rad."""
    if isinstance(v, (int, float)):
        return float(v)
    num, unit = v.split()
    return float(num) * {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3,
                         "deg": np.pi / 180.0, "rad": 1.0}[unit]


def flaw_segments(scene):
    """Each [[flaw]] of the scene as ((x0, y0), (x1, y1)) in m."""
    out = []
    for fl in scene.get("flaw", []):
        if "start" in fl:
            out.append((tuple(fl["start"]), tuple(fl["end"])))
            continue
        (cx, cy), h, a = fl["centre"], 0.5 * length(fl["length"]), length(fl["angle"])
        out.append(((cx - h * np.cos(a), cy - h * np.sin(a)),
                    (cx + h * np.cos(a), cy + h * np.sin(a))))
    return out


def draw_flaws(ax, run, **kw):
    for (x0, y0), (x1, y1) in flaw_segments(run.scene):
        ax.plot([x0, x1], [y0, y1], color=kw.get("color", "k"), lw=kw.get("lw", 1.2))


def model_figure(run, path):
    """Figs. 8-10: the model with its flaws and monitoring points before and after the
    excavation, and the vertical stress of the balanced initial state."""
    fig, axes = plt.subplots(1, 3, figsize=(18, 6))
    hole = ~run.active(None)
    size = max(0.3, 60 * run.dx ** 2)
    ax = axes[0]
    ax.scatter(run.X[~hole, 0], run.X[~hole, 1], s=size, c="0.8", linewidths=0, marker="s")
    ax.scatter(run.X[hole, 0], run.X[hole, 1], s=size, c="0.45", linewidths=0, marker="s",
               label="roadway (excavated)")
    draw_flaws(ax, run, color="r", lw=1.5)
    for m in run.scene.get("monitor", []):
        x, y = m["point"]
        label = {v: k for k, v in MONITORS.items()}.get(m["name"], m["name"])
        ax.plot(x, y, "b^", ms=6)
        ax.annotate(label, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8,
                    color="b")
    ax.set_title(f"model before excavation: {len(run.X)} particles at {run.dx:g} m, "
                 f"{len(flaw_segments(run.scene))} flaws (red), monitors (blue) (Figs. 8, 9a)",
                 fontsize=9)
    ax = axes[1]
    g = run.figure[0]
    keep = ~hole
    if "active" in g:
        keep &= g["active"][...] > 0
    d = g["D"][...] if "D" in g else np.zeros(len(run.X))
    sc = ax.scatter(run.X[keep, 0], run.X[keep, 1], s=max(0.5, 400 * run.dx ** 2), c=d[keep],
                    cmap="YlOrRd", vmin=0, vmax=1, linewidths=0, marker="s")
    draw_flaws(ax, run, color="b", lw=1.5)
    ax.set_xlim(-12, 12)
    ax.set_ylim(-12, 12)
    fig.colorbar(sc, ax=ax, label="D", shrink=0.8)
    ax.set_title(f"after excavation (step {run.steps[0]}{run.clocks(g)}): the rock and its "
                 f"damage (Fig. 9b)", fontsize=9)
    ax = axes[2]
    syy = run.balanced["sigma"][:, 1] / 1e6
    lo, hi = np.percentile(syy, [0.5, 99.5])
    sc = ax.scatter(run.X[:, 0], run.X[:, 1], s=size, c=np.clip(syy, lo, hi), cmap="viridis",
                    vmin=lo, vmax=hi, linewidths=0, marker="s")
    fig.colorbar(sc, ax=ax, label="MPa (tension positive)", shrink=0.8)
    ax.set_title(f"vertical stress after the balance, step {int(run.balanced.attrs['step'])} "
                 f"(Fig. 10)", fontsize=9)
    for ax in axes:
        ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def ordering(values):
    """'A > B > C > D' by value, largest first."""
    return " > ".join(k for k, _ in sorted(values.items(), key=lambda kv: -kv[1]))


def report(runs, ms):
    by = {r.coupling: m for r, m in zip(runs, ms)}
    r0 = runs[0]
    lines = [f"# Deep roadway, {len(runs)} coupling conditions", "",
             f"Spacing {r0.dx:g} m ({len(r0.X)} particles); figure steps after the excavation: "
             f"{', '.join(str(s) for s in r0.steps)} (the paper's {', '.join(str(s) for s in PAPER_STEPS)}).",
             "Runs: " + ", ".join(f"{r.coupling} ({r.path})" for r in runs), "",
             "| claim (paper) | paper | " + " | ".join(by) + " |",
             "|---|---|" + "---|" * len(by)]

    def row(label, paper, key, fmt):
        lines.append(f"| {label} | {paper} | " + " | ".join(fmt(by[c][key]) for c in by) + " |")

    mm = lambda v: f"{v * 1e3:.1f} mm"  # noqa: E731
    row(f"max displacement at step {r0.steps[0]} (Fig. 13a-b)", "25 mm", "max_u_1000", mm)
    row("top-arch settlement at the end, crown (Fig. 13h)", "174 mm", "crown_uy", lambda v: mm(-v))
    row("top-arch settlement, median within 0.5 m of the crown (D < 1)", "174 mm", "crown_band_uy",
        lambda v: mm(-v))
    row("largest settlement at the end, any particle", "174 mm", "max_settle", mm)
    row("left-wall horizontal displacement at the end, mid-height", "75 mm", "left_ux", mm)
    row("left-wall horizontal, median within 0.5 m of mid-height (D < 1)", "75 mm", "left_band_ux", mm)
    row(f"top-arch settlement, median within 0.5 m of the crown, at rest (< {IN_FLIGHT:g} m/s)",
        "174 mm", "crown_rest_uy", lambda v: mm(-v))
    row(f"left-wall horizontal, median within 0.5 m of mid-height, at rest (< {IN_FLIGHT:g} m/s)",
        "75 mm", "left_rest_ux", mm)
    row(f"particles in flight at the end (>= {IN_FLIGHT:g} m/s)", "-", "in_flight", lambda v: f"{v:d}")
    row("largest left-side horizontal displacement at the end", "75 mm", "max_left_ux", mm)
    row("broken pairs / pairs at the end", "-", "damage_ratio", lambda v: f"{v:.4f}")
    row("mean damage D of the rock at the end", "-", "mean_D", lambda v: f"{v:.4f}")
    row("peak of the crack-face orientation histogram", "shear bands ~45 deg at the feet", "face_peak",
        lambda v: f"{v:.0f} deg")
    row("pre-excavation max vertical seepage velocity (42 h)", "6.7e-8 m/s", "pre_vy",
        lambda v: f"{v:.2e} m/s")
    lines += ["", "Orderings (largest first); the paper: HTM > HM > TM > none for both.", ""]
    lines.append(f"- damage (broken pairs): {ordering({c: by[c]['damage_ratio'] for c in by})}")
    lines.append(f"- mean damage: {ordering({c: by[c]['mean_D'] for c in by})}")
    lines.append(f"- crown settlement: {ordering({c: -by[c]['crown_uy'] for c in by})}")
    lines.append(f"- largest settlement: {ordering({c: by[c]['max_settle'] for c in by})}")
    lines.append("")
    lines.append("The pre-excavation seepage is the transient from the uniform initial pressure; "
                 "its last frame is the 42 h state (the paper's 6.7e-8 m/s in a defect).")
    for c in by:
        x, y = by[c]["pre_vy_at"]
        lines.append(f"- {c}: the largest pre-excavation vertical velocity at ({x:.2f}, {y:.2f}) m")
        break
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    outdir = argv[-1]
    os.makedirs(outdir, exist_ok=True)
    runs = [Run(p) for p in run_files(argv[:-1])]
    runs.sort(key=lambda r: ORDER.index(r.coupling) if r.coupling in ORDER else len(ORDER))
    for r in runs:
        field_figures(r, outdir)
    monitor_figure(runs, os.path.join(outdir, "roadway_monitors.png"))
    model_figure(runs[-1], os.path.join(outdir, "roadway_model.png"))
    if "vw" in runs[-1].pre:
        seepage_figure(runs[-1], os.path.join(outdir, "roadway_seepage.png"))
    text = report(runs, [measures(r) for r in runs])
    with open(os.path.join(outdir, "roadway.md"), "w") as out:
        out.write(text)
    print(text)


if __name__ == "__main__":
    main(sys.argv[1:])
