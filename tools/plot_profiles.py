#!/usr/bin/python3
"""Plot computed temperature profiles of a heat run against their analytic solutions.

usage: plot_profiles.py erfc RUN.h5 OUT.png [--frame K] [--diffusivity A]
       plot_profiles.py borehole RUN.h5 OUT.png [--frame K] [--diffusivity A] [--hole NAME]
                        [--wall-radius R]

erfc      1D conduction into a strip whose leftmost column is held at T1 from t = 0 and
          whose far end is insulated (tests/test_heat.cpp HalfSpaceErfc...): T against x with
          T0 + (T1 - T0) erfc(x / 2 sqrt(a t)) and its images (Carslaw & Jaeger 2.5, 3.3);
          x from the fixed column's centres.
borehole  radial cooling or heating of a hole wall held at T_w from t = 0 in a large medium
          at T0 (tests/test_heat.cpp BoreholeWallCoolingStehfest): T against r with the
          Stehfest inverse (N = 14) of (T_w - T0) K0(r q) / (s K0(r_w q)), q = sqrt(s / a),
          r_w the mean radius of the wall:HOLE particles or --wall-radius (Carslaw & Jaeger
          13.5).

T1, T_w and T0 come from the run: the fixed particles of the plotted frame and frame 0. The
diffusivity a (m^2/s) is read from the scene (thermal_diffusivity, or thermal_conductivity /
(density specific_heat) with the porosity mixture of docs/HEAT.md) when its values are plain
SI numbers; else give --diffusivity. The file layout: engine/io/result_file.hpp. Uses
Debian's python3-h5py, numpy and matplotlib; K0 and the Stehfest inversion are written here.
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


# ---------------------------------------------------------------- analytic references
def stehfest_weights(n=14):
    """V_k, k = 1..n (n even), of the Gaver-Stehfest inversion."""
    h = n // 2
    v = [0.0] * (n + 1)
    for k in range(1, n + 1):
        s = 0.0
        for j in range((k + 1) // 2, min(k, h) + 1):
            s += (j ** h * math.factorial(2 * j)) / (
                math.factorial(h - j) * math.factorial(j) * math.factorial(j - 1)
                * math.factorial(k - j) * math.factorial(2 * j - k))
        v[k] = (-1) ** (k + h) * s
    return v


V14 = stehfest_weights(14)


def stehfest(transform, t):
    """f(t) from its Laplace transform: (ln 2 / t) sum_k V_k F(k ln 2 / t)."""
    l2 = math.log(2.0) / t
    return l2 * sum(V14[k] * transform(k * l2) for k in range(1, 15))


def k0_scaled(x):
    """exp(x) K0(x) = int_0^inf exp(-x (cosh t - 1)) dt (x > 0), by the trapezoidal rule with
    step 0.05: the integrand is analytic and decays doubly exponentially, so the rule is
    accurate to round-off (1e-15 relative), as Stehfest's weights (up to 1e6 for N = 14)
    need; a polynomial fit (1e-7) is not enough for them."""
    h = 0.05
    total = 0.5
    k = 1
    while True:
        v = math.exp(-x * (math.cosh(k * h) - 1.0))
        total += v
        if v < 1e-17 * total:
            return h * total
        k += 1


def borehole_step(r, rw, a, t):
    """(T - T0) / (T_w - T0) at radius r >= rw, time t."""
    def transform(s):
        q = math.sqrt(s / a)
        return k0_scaled(r * q) / k0_scaled(rw * q) * math.exp(-(r - rw) * q) / s
    return stehfest(transform, t)


def erfc_strip(x, length, at):
    """erfc(x / 2 sqrt(a t)) with the images of an insulated end at `length`."""
    s = 2.0 * math.sqrt(at)
    total = 0.0
    for n in range(4):
        sign = 1.0 if n % 2 == 0 else -1.0
        total += sign * (math.erfc((2 * n * length + x) / s)
                         + math.erfc((2 * (n + 1) * length - x) / s))
    return total


# ---------------------------------------------------------------- the run
def si(v):
    """A scene value as an SI number: a number, or "value UNIT" with an SI unit."""
    if isinstance(v, (int, float)):
        return float(v)
    value, _, unit = str(v).strip().partition(" ")
    known = {"", "kg/m^3", "J/(kg K)", "W/(m K)", "m^2/s", "-"}
    if unit.strip() not in known:
        raise ValueError(f"{v!r}: give --diffusivity")
    return float(value)


def scene_diffusivity(scene_text):
    """a = lambda_f / (rho_f c_f) of the base material (docs/HEAT.md), or None."""
    try:
        scene = tomllib.loads(scene_text)
        mats = scene["materials"]
        base = next(m for m in mats.values() if m.get("region", "all") == "all")
        if "thermal_diffusivity" in base:
            return si(base["thermal_diffusivity"])
        n = si(base.get("porosity", 0.0))
        rho = n * si(base.get("water_density", 1000.0)) + (1 - n) * si(base["density"])
        c = n * si(base.get("water_specific_heat", 4186.0)) + (1 - n) * si(base["specific_heat"])
        lam = (n * si(base.get("water_thermal_conductivity", 0.6))
               + (1 - n) * si(base["thermal_conductivity"]))
        return lam / (rho * c)
    except (KeyError, StopIteration, ValueError, tomllib.TOMLDecodeError, TypeError):
        return None


LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3}


def hole_centre(scene_text, name):
    """The centre (m) of the scene's hole `name`, or None."""
    try:
        for h in tomllib.loads(scene_text).get("domain", {}).get("hole", []):
            if h.get("name") == name and "centre" in h:
                out = []
                for c in h["centre"]:
                    if isinstance(c, (int, float)):
                        out.append(float(c))
                    else:
                        value, _, unit = str(c).strip().partition(" ")
                        out.append(float(value) * LENGTH[unit.strip() or "m"])
                return np.array(out)
    except (tomllib.TOMLDecodeError, TypeError, KeyError, ValueError):
        return None
    return None


def group_mask(f, name):
    names = text_attr(f["particles/group"], "group_names")
    names = names.split("\n") if "\n" in names else names.split(",")
    if name not in names:
        sys.exit(f"plot_profiles: no region {name!r} in the run (regions: {', '.join(names)})")
    bits = f["particles/group"][...].astype(np.uint64)
    return (bits >> np.uint64(names.index(name))) & np.uint64(1) == 1, names


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case", choices=["erfc", "borehole"])
    ap.add_argument("result")
    ap.add_argument("out")
    ap.add_argument("--frame", type=int, default=-1, help="frame index (default: the last)")
    ap.add_argument("--diffusivity", type=float, help="a (m^2/s), else from the scene")
    ap.add_argument("--hole", help="the hole whose wall is held (default: the first)")
    ap.add_argument("--wall-radius", type=float,
                    help="r_w (m) of the reference, e.g. the wall's equivalent radius from a "
                         "steady fit (default: the wall particles' mean radius)")
    a = ap.parse_args()
    with open_result(a.result, "plot_profiles") as f:
        frames = sorted(f["frames"].keys()) if "frames" in f else []
        if not frames or "T" not in f["frames"][frames[0]]:
            sys.exit(f"plot_profiles: {a.result} has no frames with T")
        frame = f["frames"][frames[a.frame]]
        t = float(frame.attrs["time"])
        if t <= 0:
            sys.exit("plot_profiles: the frame is at t = 0; pick a later one with --frame")
        T = frame["T"][...]
        T0 = float(np.median(f["frames"][frames[0]]["T"][...]))
        X = f["particles/X"][...]
        diff = a.diffusivity or scene_diffusivity(text_attr(f["meta"], "resolved_scene"))
        if diff is None:
            sys.exit("plot_profiles: the scene's heat properties are not plain SI numbers; "
                     "give --diffusivity A (m^2/s)")
        fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
        if a.case == "erfc":
            x = X[:, 0]
            left = np.isclose(x, x.min())
            T1 = float(np.mean(T[left]))
            xs = np.unique(np.round(x, 12))
            dx = float(np.min(np.diff(xs))) if len(xs) > 1 else 1.0
            x0 = x.min()
            length = x.max() + 0.5 * dx - x0
            ref = np.array([T0 + (T1 - T0) * erfc_strip(v - x0, length, diff * t) for v in xs])
            ax.plot(x - x0, T, ".", ms=2, color="tab:blue", label="htmsph, every particle")
            ax.plot(xs - x0, ref, "-", color="black", lw=1.2,
                    label="erfc with images (Carslaw & Jaeger)")
            ax.set_xlabel("x from the fixed column (m)")
            err = np.max(np.abs(T - np.interp(x, xs, ref))) / abs(T1 - T0)
            title = f"1D conduction, t = {t:.4g} s, a = {diff:.3g} m^2/s"
        else:
            holes = [n for n in group_mask(f, "all")[1] if n.startswith("wall:")]
            if not holes:
                sys.exit("plot_profiles: the run has no hole wall region")
            wall_name = f"wall:{a.hole}" if a.hole else holes[0]
            wall, _ = group_mask(f, wall_name)
            centre = hole_centre(text_attr(f["meta"], "resolved_scene"), wall_name[5:])
            if centre is None:  # the wall particles' mean: off centre on a hexagonal lattice
                centre = np.mean(X[wall], axis=0)
            r = np.hypot(X[:, 0] - centre[0], X[:, 1] - centre[1])
            rw = a.wall_radius or float(np.mean(r[wall]))
            Tw = float(np.mean(T[wall]))
            # dense near the wall, where the profile is steep
            rs = rw + (min(r.max(), 6 * rw) - rw) * np.linspace(0.0, 1.0, 400) ** 2
            ref = np.array([T0 + (Tw - T0) * borehole_step(v, rw, diff, t) for v in rs])
            near = r <= rs[-1]
            ax.plot(r[near], T[near], ".", ms=2, color="tab:blue", label="htmsph, every particle")
            ax.plot(rs, ref, "-", color="black", lw=1.2,
                    label="K0 solution, Stehfest N = 14 (Carslaw & Jaeger 13.5)")
            ax.axvline(4 * rw, color="grey", lw=0.6, ls=":")
            ax.set_xlabel("r from the hole centre (m)")
            inside = near & (r <= 4 * rw) & ~wall
            err = np.max(np.abs(T[inside] - np.interp(r[inside], rs, ref))) / abs(Tw - T0)
            title = f"borehole wall at {Tw:.4g} degC, r_w = {rw:.4g} m, t = {t:.4g} s"
        ax.set_ylabel("T (degC)")
        ax.set_title(f"{title}\nmax |T - T_ref| = {100 * err:.2f}% of the difference",
                     fontsize=9)
        ax.legend(fontsize=8)
        fig.savefig(a.out, dpi=150)
        print(f"plot_profiles: {a.out}: max |T - T_ref| = {100 * err:.3f}% of the difference")


if __name__ == "__main__":
    main()
