#!/usr/bin/python3
"""Kirsch validation: a run's stresses and wall displacement against the analytic solution.

usage: kirsch.py RUN.h5 OUT.png [--frame K] [--hole NAME]

Reads the last frame (or frame K) of a run of scenarios/kirsch_hole.toml (or any scene with
one circular hole far from the edges), takes the hole's centre and radius a, Young's
modulus E and Poisson's ratio nu of the base material, and the far field from the resolved
scene in /meta, and writes a PNG: the hoop stress along the x and y axes (r/a from 1 to 5),
computed and analytic, and the radial displacement of the wall particles against the angle.
It prints a table of errors.

Reference: G. Kirsch (1898), Die Theorie der Elastizitaet und die Beduerfnisse der
Festigkeitslehre, Z. VDI 42, 797-807; an infinite plate, plane strain, linear elastic.
Tension positive; far field sigma_xx = Sx, sigma_yy = Sy, sigma_xy = 0 (here Sx = -sigma_h,
Sy = -sigma_v); theta from +x, counter-clockwise; G = E / (2 (1 + nu)), kappa = 3 - 4 nu
(plane strain); m = (Sx + Sy) / 2, d = (Sx - Sy) / 2:

  sigma_rr = m (1 - a^2/r^2) + d (1 - 4 a^2/r^2 + 3 a^4/r^4) cos 2theta
  sigma_tt = m (1 + a^2/r^2) - d (1 + 3 a^4/r^4) cos 2theta
  sigma_rt = -d (1 + 2 a^2/r^2 - 3 a^4/r^4) sin 2theta

  at the wall: sigma_tt(a, 0) = 3 Sy - Sx,  sigma_tt(a, 90 deg) = 3 Sx - Sy

Displacement of the plate with the hole, measured from the unloaded, unstressed plate
(from the Airy function of the uniaxial case, e.g. J. R. Barber, Elasticity, the circular
hole, and superposition of Sx and Sy; checked against a plane-strain finite-element
solution of a plate loaded by the Kirsch tractions, to 1e-4):

  u_r = [ m ((kappa - 1) r^2 + 2 a^2) + d (r^2 + (kappa + 1) a^2 - a^4/r^2) 2 cos 2theta ] / (4 G r)

The same plate without the hole under the same far field has the uniform strain
(e_xx + e_yy) / 2 = (1 - 2 nu) m / (2 G), (e_xx - e_yy) / 2 = d / (2 G), so that

  u_r0 = [ m (kappa - 1) r^2 + 2 d r^2 cos 2theta ] / (4 G r)

A run that starts from the far field as a prestress (sigma = sigma_0 at u = 0) and then
excavates the hole (or zeroes the displacements after a geostatic stage) measures only the
excavation-induced part, the difference of the two:

  du_r = u_r - u_r0 = [ 2 m a^2 + 2 d ((kappa + 1) a^2 - a^4/r^2) cos 2theta ] / (4 G r)
  at the wall:  du_r(a) = a [ (Sx + Sy) + kappa (Sx - Sy) cos 2theta ] / (4 G)

(negative: the wall moves into the hole). A run whose hole is open from the start, loaded
from zero stress by pressures on the outer boundary, is compared with the full u_r.

The far field: [initial] vertical_stress sv and lateral_coefficient K0 (Sy = -sv,
Sx = -K0 sv) when given; else the normal_pressure on the left/right (sigma_h) and
bottom/top (sigma_v) boundaries. Polar components at a particle at angle theta:
  sigma_rr = sxx c^2 + syy s^2 + 2 sxy s c
  sigma_tt = sxx s^2 + syy c^2 - 2 sxy s c
  sigma_rt = (syy - sxx) s c + sxy (c^2 - s^2),   u_r = ux c + uy s,  c = cos, s = sin.
Every particle is compared with the analytic value at its own (r, theta): the particles
nearest the axes sit half a spacing off them, and the wall particles up to one spacing
outside r = a.

Uses Debian's python3-h5py, numpy and matplotlib.
"""
import argparse
import math
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tool_support import open_result, text_attr  # noqa: E402

LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3}
PRESSURE = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "bar": 1e5}
NONE = {"": 1.0, "%": 0.01}


def number(v, units, default):
    """A scene value: a number (SI) or "value unit" with a unit from `units`."""
    if isinstance(v, (int, float)):
        return float(v)
    value, _, unit = str(v).strip().partition(" ")
    unit = unit.strip() or default
    if unit not in units:
        sys.exit(f"kirsch: cannot read '{v}' (unit '{unit}' not one of {', '.join(units)})")
    return float(value) * units[unit]


class Setup:
    """What the analytic solution needs, from the resolved scene."""

    def __init__(self, scene, hole_name=None):
        holes = [h for h in scene.get("domain", {}).get("hole", []) if h.get("shape") == "circle"]
        if hole_name:
            holes = [h for h in holes if h.get("name") == hole_name]
        if not holes:
            sys.exit("kirsch: the scene has no circular hole" + (f" '{hole_name}'" if hole_name else ""))
        h = holes[0]
        self.hole = h["name"]
        self.xc, self.yc = (number(c, LENGTH, "m") for c in h["centre"])
        self.a = number(h["radius"], LENGTH, "m")
        self.dx = number(scene["discretisation"]["spacing"], LENGTH, "m")
        mats = scene["materials"]
        base = next((m for m in mats.values() if m.get("region", "all") == "all"),
                    next(iter(mats.values())))
        self.E = number(base["youngs_modulus"], PRESSURE, "Pa")
        self.nu = number(base["poisson_ratio"], NONE, "")
        stages = scene.get("stage", [])
        self.excavated = any(self.hole in s.get("excavate", []) for s in stages)
        self.zeroed = any(s.get("zero_displacement", False) for s in stages)
        ini = scene.get("initial", {})
        if "vertical_stress" in ini:
            sv = number(ini["vertical_stress"], PRESSURE, "Pa")
            k0 = number(ini.get("lateral_coefficient", 1.0), NONE, "")
            self.Sx, self.Sy = -k0 * sv, -sv
            self.prestressed = True
        elif "stress" in ini:
            s = [number(c, PRESSURE, "Pa") for c in ini["stress"]]
            if s[2] != 0:
                sys.exit("kirsch: an initial shear stress is not a Kirsch far field")
            self.Sx, self.Sy = s[0], s[1]
            self.prestressed = True
        else:
            p = {}
            for b in scene.get("boundary", []):
                if b.get("field") == "normal_pressure" and b.get("region") in ("left", "right", "bottom", "top"):
                    p[b["region"]] = number(b["value"], PRESSURE, "Pa")
            if len(p) < 4:
                sys.exit("kirsch: no [initial] stress and no normal_pressure on all four sides")
            self.Sx = -0.5 * (p["left"] + p["right"])
            self.Sy = -0.5 * (p["bottom"] + p["top"])
            self.prestressed = False
        # The run measures the excavation-induced displacement when it starts from the
        # far field as a prestress (or zeroes u after a geostatic stage); else the total.
        self.induced = self.prestressed or self.zeroed
        self.G = self.E / (2 * (1 + self.nu))
        self.kappa = 3 - 4 * self.nu

    def stresses(self, r, th):
        a2, a4 = (self.a / r) ** 2, (self.a / r) ** 4
        m, d = 0.5 * (self.Sx + self.Sy), 0.5 * (self.Sx - self.Sy)
        c2, s2 = np.cos(2 * th), np.sin(2 * th)
        srr = m * (1 - a2) + d * (1 - 4 * a2 + 3 * a4) * c2
        stt = m * (1 + a2) - d * (1 + 3 * a4) * c2
        srt = -d * (1 + 2 * a2 - 3 * a4) * s2
        return srr, stt, srt

    def radial_displacement(self, r, th):
        a, k, G = self.a, self.kappa, self.G
        m, d = 0.5 * (self.Sx + self.Sy), 0.5 * (self.Sx - self.Sy)
        c2 = np.cos(2 * th)
        if self.induced:
            return (2 * m * a * a + 2 * d * ((k + 1) * a * a - a ** 4 / r ** 2) * c2) / (4 * G * r)
        return (m * ((k - 1) * r * r + 2 * a * a)
                + 2 * d * (r * r + (k + 1) * a * a - a ** 4 / r ** 2) * c2) / (4 * G * r)


def polar(sxx, syy, sxy, th):
    c, s = np.cos(th), np.sin(th)
    srr = sxx * c * c + syy * s * s + 2 * sxy * s * c
    stt = sxx * s * s + syy * c * c - 2 * sxy * s * c
    srt = (syy - sxx) * s * c + sxy * (c * c - s * s)
    return srr, stt, srt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result")
    ap.add_argument("png")
    ap.add_argument("--frame", type=int, default=-1)
    ap.add_argument("--hole", help="the circular hole to compare (default: the first)")
    ap.add_argument("--rmax", type=float, default=4.0,
                    help="largest r/a in the error table (default 4; the plot goes to 5)")
    a = ap.parse_args()
    with open_result(a.result, "kirsch") as f:
        X = f["particles/X"][...]
        groups = f["particles/group"][...].astype(np.uint64)
        names = text_attr(f["particles/group"], "group_names").split("\n")
        frames = sorted(f["frames"].keys()) if "frames" in f else []
        if not frames:
            sys.exit(f"kirsch: {a.result} has no frames")
        fr = f["frames"][frames[a.frame]]
        for need in ("sigma", "u"):
            if need not in fr:
                sys.exit(f"kirsch: frame has no '{need}'; the scene's [output] fields need u and sigma")
        sig = fr["sigma"][...]
        u = fr["u"][...]
        active = fr["active"][...] > 0.5 if "active" in fr else np.ones(len(X), bool)
        step, time = int(fr.attrs["step"]), float(fr.attrs["time"])
        scene = tomllib.loads(text_attr(f["meta"], "resolved_scene"))
        scene_path = text_attr(f["meta"], "scene_path")
    S = Setup(scene, a.hole)
    wall_name = f"wall:{S.hole}"
    wall = np.zeros(len(X), bool)
    if wall_name in names:
        wall = ((groups >> np.uint64(names.index(wall_name))) & np.uint64(1)) == 1
    x, y = X[:, 0] - S.xc, X[:, 1] - S.yc
    r, th = np.hypot(x, y), np.arctan2(y, x)
    rock = active & (r >= S.a)
    srr, stt, srt = polar(sig[:, 0], sig[:, 1], sig[:, 2], th)
    ur = u[:, 0] * np.cos(th) + u[:, 1] * np.sin(th)
    _, stt_a, _ = S.stresses(np.maximum(r, S.a), th)
    ur_a = S.radial_displacement(np.maximum(r, S.a), th)

    # The rows of particles nearest each half-axis (the lattice sits half a spacing off them).
    band = 0.5 * S.dx * (1 + 1e-6)
    axes = {
        "x": rock & (np.abs(y) <= band),
        "y": rock & (np.abs(x) <= band),
    }
    print(f"kirsch: {scene_path}, step {step}, t = {time:.4g} s; a = {S.a:g} m, dx = {S.dx:g} m "
          f"(a/dx = {S.a / S.dx:.3g}), E = {S.E:.4g} Pa, nu = {S.nu:g}; "
          f"far field sxx = {S.Sx / 1e6:g} MPa, syy = {S.Sy / 1e6:g} MPa; "
          f"{'excavation-induced' if S.induced else 'total'} displacement")
    print(f"{'quantity':48s} {'computed':>10s} {'analytic':>10s} {'error':>8s}")
    print("  error = (computed - analytic) / analytic, analytic at each particle's own (r, theta)")

    def row(label, comp, ana, unit, scale):
        err = (comp - ana) / ana
        print(f"{label:48s} {comp / scale:10.4f} {ana / scale:10.4f} {100 * err:+7.2f}%  [{unit}]")
        return err

    errors = {}
    for key, sel in axes.items():
        idx = np.flatnonzero(sel)
        # the particle rows from the wall outwards, on both half-axes (and both rows beside
        # the axis): distinct radii in order
        radii = np.unique(np.round(r[idx] / S.dx, 6)) * S.dx
        for k, name in ((0, "wall row"), (1, "second row")):
            w = idx[np.abs(r[idx] - radii[k]) < 1e-6 * S.dx]
            errors[(key, k)] = row(f"hoop stress, {name}, {key[0]} axis (r = {radii[k] / S.a:.3f} a)",
                                   stt[w].mean(), stt_a[w].mean(), "MPa", 1e6)
        for lo, label in ((radii[0], "wall row"), (radii[1], "second row")):
            near = idx[(r[idx] >= lo - 1e-9) & (r[idx] <= a.rmax * S.a)]
            rel = np.abs(stt[near] - stt_a[near]) / np.abs(stt_a[near])
            k = near[np.argmax(rel)]
            lab = f"max |error|, {label} to r = {a.rmax:g} a"
            print(f"  {lab:46s} {'':21s}{100 * rel.max():8.2f}%  at r = {r[k] / S.a:.3f} a, "
                  f"theta = {math.degrees(th[k]):.1f} deg (mean {100 * rel.mean():.2f}%)")
    wi = np.flatnonzero(wall & rock)
    if len(wi):
        for ang in (0.0, 90.0):
            t0 = math.radians(ang)
            # the wall particles within 10 deg of the axis, on both sides of the hole
            dth = np.abs(np.angle(np.exp(2j * (th[wi] - t0)))) / 2
            near = wi[dth <= math.radians(10)]
            row(f"wall u_r, theta = {ang:g} deg (+-10 deg, {len(near)} particles)", ur[near].mean(),
                ur_a[near].mean(), "mm", 1e-3)
        scale = np.abs(ur_a[wi]).max()
        err = np.abs(ur[wi] - ur_a[wi])
        lab = "max |error| of wall u_r / max |u_r|"
        print(f"  {lab:46s} {'':21s}{100 * err.max() / scale:8.2f}%  "
              f"(rms {100 * math.sqrt(np.mean(err ** 2)) / scale:.2f}%, {len(wi)} wall particles)")

    # ---- the picture
    fig, axs = plt.subplots(2, 2, figsize=(12, 9), dpi=110)
    axs = axs.ravel()
    rline = np.linspace(1, 5, 400)
    for ax, (name, sel), t0, col in zip(axs[:2], axes.items(), (0.0, math.pi / 2), ("C0", "C2")):
        sel = sel & (r <= 5.05 * S.a)
        _, line, _ = S.stresses(rline * S.a, np.full_like(rline, t0))
        ax.plot(rline, -line / 1e6, "k-", lw=1.2, label="Kirsch, on the axis")
        ax.plot(r[sel] / S.a, -stt_a[sel] / 1e6, "x", color="0.5", ms=4,
                label="Kirsch, at each particle")
        ax.plot(r[sel] / S.a, -stt[sel] / 1e6, "o", mfc="none", color=col, ms=4, label="htmsph")
        ax.set_xlabel("r / a")
        ax.set_ylabel("compressive hoop stress  -sigma_tt (MPa)")
        ax.set_title(f"hoop stress along the {name} axis", fontsize=9)
        ax.set_xlim(1, 5)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axs[2]
    for (name, sel), col in zip(axes.items(), ("C0", "C2")):
        sel = sel & (r <= 5.05 * S.a)
        ax.plot(r[sel] / S.a, 100 * (stt[sel] - stt_a[sel]) / stt_a[sel], "o", mfc="none",
                color=col, ms=4, label=f"{name} axis")
    ax.axhspan(-5, 5, color="0.9", zorder=0, label="+-5%")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlim(1, 5)
    ax.set_xlabel("r / a")
    ax.set_ylabel("hoop stress error (computed - Kirsch) / Kirsch (%)")
    ax.set_title("hoop stress error at each particle (negative: below Kirsch)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax = axs[3]
    if len(wi):
        order = np.argsort(th[wi])
        deg = np.degrees(th[wi][order])
        tl = np.linspace(-math.pi, math.pi, 721)
        ax.plot(np.degrees(tl), S.radial_displacement(np.full_like(tl, S.a), tl) * 1e3, "k-",
                lw=1.2, label="Kirsch, r = a")
        ax.plot(deg, ur_a[wi][order] * 1e3, "x", color="0.5", ms=4, label="Kirsch, at each particle")
        ax.plot(deg, ur[wi][order] * 1e3, "o", mfc="none", color="C3", ms=4, label="htmsph")
        ax.set_xlim(-180, 180)
        ax.set_xticks(range(-180, 181, 45))
    ax.set_xlabel("theta (deg)")
    what = "excavation-induced" if S.induced else "total"
    ax.set_ylabel(f"{what} radial displacement u_r (mm)")
    ax.set_title(f"wall particles ({wall_name}), 0 to dx outside r = a", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center")
    fig.suptitle(f"Kirsch: {scene_path}, step {step}; a = {S.a:g} m, a/dx = {S.a / S.dx:.3g}, "
                 f"sigma_h = {-S.Sx / 1e6:g} MPa, sigma_v = {-S.Sy / 1e6:g} MPa, E = {S.E / 1e9:g} GPa, "
                 f"nu = {S.nu:g}, plane strain", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.png)
    print(f"kirsch: wrote {a.png}")


if __name__ == "__main__":
    main()
