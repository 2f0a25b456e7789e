#!/usr/bin/python3
"""Borehole cold shock (scenarios/borehole_cold_shock.toml) against the analytic solution.

usage: borehole.py RUN.h5 OUT.png [--report OUT.md] [--times 1,10,100,1000]

Reference (docs/CASES.md): radial conduction from a wall held at T_w into an infinite medium
at T_0, with the Laplace-domain solution

    dT(r, s) = (T_w - T_0) K0(q r) / (s K0(q a)),   q = sqrt(s / a_T)

inverted by the Gaver-Stehfest formula (N = 14), and the quasi-static plane-strain
thermoelastic stresses it induces around a traction-free hole in an unloaded infinite plate

    sigma_rr = -E beta / (1 - nu) * I(r) / r^2
    sigma_tt =  E beta / (1 - nu) * (I(r) / r^2 - dT(r)),   I(r) = int_a^r dT(r') r' dr'

(tension positive; I(r) has the Laplace transform (T_w - T_0)(a K1(q a) - r K1(q r)) /
(q s K0(q a)) and is inverted with the same formula). The computed profiles are the
particles along the +x axis of the frame closest after each time t whose clock
is within 1% of t (the end of the equilibrium stage that follows each cooling stage); the row on the axis, or
the first above it, with the stresses rotated to polar components.

With seepage in the scene (physics.seepage) the pore-pressure change joins: the
thermoporoelastic solution of a cooled, drained wall (class Analytic; docs/CASES.md), and the
stresses above gain the pore pressure's share (the engine's stress is the total one).

The report gives, per field and time, the error of the wall row against the wall values
(T_w; sigma_rr = 0; sigma_tt = E beta |T_w - T_0| / (1 - nu)) and the maximum error over
a + dx <= r <= 4a (the wall row is held at T_w and stands for the wall) relative to the
field's analytic scale (|T_w - T_0| for T; the wall hoop stress
E beta |T_w - T_0| / (1 - nu) for the stresses; the largest analytic drop for p); then
the wall row at every angle (every particle within dx of the wall: its hoop stress's least,
mean and largest value against the analytic wall value, with the cooled skin's depth
sqrt(a_T t) in spacings); and sets the paper's t = 100 s figures beside ours. Uses Debian's python3-h5py, numpy, scipy and matplotlib.
"""
import argparse
import math
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.special import k0, k1  # noqa: E402
from tool_support import emit_report  # noqa: E402

STEHFEST_N = 14


def stehfest_weights(n=STEHFEST_N):
    half = n // 2
    v = np.zeros(n)
    for i in range(1, n + 1):
        s = 0.0
        for k in range((i + 1) // 2, min(i, half) + 1):
            s += (k ** half * math.factorial(2 * k)
                  / (math.factorial(half - k) * math.factorial(k) * math.factorial(k - 1)
                     * math.factorial(i - k) * math.factorial(2 * k - i)))
        v[i - 1] = (-1) ** (i + half) * s
    return v


def stehfest(fbar, t):
    """f(t) from its Laplace transform fbar(s) (vectorised over the other arguments)."""
    w = stehfest_weights()
    ln2 = math.log(2.0)
    total = 0.0
    for i in range(1, STEHFEST_N + 1):
        total = total + w[i - 1] * fbar(i * ln2 / t)
    return total * ln2 / t


class Analytic:
    """Plane-strain thermo(poro)elastic solution around a traction-free hole.

    Without pore pressure (poro=None) the thermoelastic one of the module docstring. With
    it, the one-way thermal / two-way hydro-mechanical solution: the temperature does not
    depend on the flow (conduction only), the displacement is irrotational, so
    (lambda + 2G) eps = alpha p + 3 K beta dT and the fluid balance becomes a diffusion
    equation for p with a source from dT/dt:

        S' dp/dt = (k / mu) lap p + B' dT/dt,
        S' = 1/M + alpha^2 / (lambda + 2G),
        B' = n beta_w + (alpha - n) 3 beta - alpha 3 K beta / (lambda + 2G),

    whose Laplace solution with p(a) = p_w held at the wall is
    p = D (T - dT_w K0(q_p r) / (s K0(q_p a))) + p_w K0(q_p r) / (s K0(q_p a)),
    D = B' / (S' (1 - c_h / a_T)), q_p = sqrt(s / c_h), c_h = k / (mu S'); the stresses are
    sigma_rr = -(2G / (lambda + 2G)) (alpha I_p + 3 K beta I_T) / r^2 and
    sigma_tt = -(2G / (lambda + 2G)) (alpha p + 3 K beta dT) - sigma_rr.
    """

    def __init__(self, a, diffusivity, d_t, youngs, nu, beta, poro=None):
        self.a, self.kappa, self.d_t = a, diffusivity, d_t
        self.scale = youngs * beta / (1 - nu)
        g = youngs / (2 * (1 + nu))
        bulk = youngs / (3 * (1 - 2 * nu))
        constrained = bulk + 4 * g / 3
        self.poro = poro
        if poro is None:
            return
        alpha, n = poro["alpha"], poro["n"]
        inv_m = n * poro["cw"] + ((alpha - n) / poro["Ks"] if poro["Ks"] else 0.0)
        storage = inv_m + alpha ** 2 / constrained
        source = n * poro["beta_w"] + (alpha - n) * 3 * beta - alpha * 3 * bulk * beta / constrained
        self.c_h = poro["mobility"] / storage
        self.D = source / (storage * (1 - self.c_h / diffusivity))
        self.p_w = poro["p_w"]
        # 2G / (lambda + 2G) times alpha: the pore pressure's share of the stresses.
        self.p_stress = 2 * g / constrained * alpha

    def _p_parts(self, s, r):
        """Laplace transforms of p(r) and int_a^r p r' dr'."""
        a, d_t = self.a, self.d_t
        q_t, q_p = math.sqrt(s / self.kappa), math.sqrt(s / self.c_h)
        t_bar = d_t * k0(q_t * r) / (s * k0(q_t * a))
        i_t = d_t * (a * k1(q_t * a) - r * k1(q_t * r)) / (q_t * s * k0(q_t * a))
        h_bar = k0(q_p * r) / (s * k0(q_p * a))
        i_h = (a * k1(q_p * a) - r * k1(q_p * r)) / (q_p * s * k0(q_p * a))
        p = self.D * (t_bar - d_t * h_bar) + self.p_w * h_bar
        i_p = self.D * (i_t - d_t * i_h) + self.p_w * i_h
        return p, i_p

    def temperature_change(self, r, t):
        a, kappa, d_t = self.a, self.kappa, self.d_t

        def fbar(s):
            q = math.sqrt(s / kappa)
            return d_t * k0(q * r) / (s * k0(q * a))
        return stehfest(fbar, t)

    def integral(self, r, t):
        a, kappa, d_t = self.a, self.kappa, self.d_t

        def fbar(s):
            q = math.sqrt(s / kappa)
            return d_t * (a * k1(q * a) - r * k1(q * r)) / (q * s * k0(q * a))
        return stehfest(fbar, t)

    def pore_pressure(self, r, t):
        """p - p_0 (Pa); 0 without pore pressure."""
        if self.poro is None:
            return 0.0
        return stehfest(lambda s: self._p_parts(s, r)[0], t)

    def stresses(self, r, t):
        i_r = self.integral(r, t) / r ** 2
        srr = -self.scale * i_r
        stt = self.scale * (i_r - self.temperature_change(r, t))
        if self.poro is not None:
            i_p = stehfest(lambda s: self._p_parts(s, r)[1], t) / r ** 2
            srr -= self.p_stress * i_p
            stt += self.p_stress * (i_p - self.pore_pressure(r, t))
        return srr, stt


LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2}


def number(v, unit_scale=None):
    if isinstance(v, (int, float)):
        return float(v)
    text = str(v).strip().split(" ")
    value = float(text[0])
    unit = text[1] if len(text) > 1 else ""
    if unit_scale:
        value *= unit_scale.get(unit, 1.0)
    elif unit.startswith("GPa"):
        value *= 1e9
    elif unit.startswith("MPa"):
        value *= 1e6
    return value


def scene_parameters(scene):
    hole = scene["domain"]["hole"][0]
    mat = next(iter(scene["materials"].values()))
    wall = next(b for b in scene["boundary"] if b.get("field") == "temperature")
    poro = None
    if scene.get("physics", {}).get("seepage", False):
        pw = next(b for b in scene["boundary"] if b.get("field") == "pore_pressure")
        p0 = number(scene["initial"].get("pore_pressure", 0.0))
        poro = {"alpha": float(mat.get("biot_coefficient", 1.0)), "n": float(mat["porosity"]),
                "Ks": number(mat["grain_bulk_modulus"]) if "grain_bulk_modulus" in mat else 0.0,
                "cw": number(mat.get("water_compressibility", 4.4e-10)),
                "beta_w": number(mat.get("water_thermal_expansion", 0.0)),
                "mobility": number(mat["permeability"]) / number(mat.get("water_viscosity", 1e-3)),
                "p_w": number(pw["value"]) - p0, "p0": p0}
    return {
        "poro": poro,
        "a": number(hole["radius"], LENGTH),
        "centre": [number(c, LENGTH) for c in hole["centre"]],
        "dx": number(scene["discretisation"]["spacing"], LENGTH),
        "E": number(mat["youngs_modulus"]),
        "nu": float(mat["poisson_ratio"]),
        "beta": number(mat["thermal_expansion"]),
        "kappa": number(mat["thermal_diffusivity"]),
        "T0": number(scene["initial"]["temperature"]),
        "Tw": number(wall["value"]),
    }


def frames_at(f, times):
    frames = [(float(g.attrs["time"]), name) for name, g in f["frames"].items()]
    out = {}
    for t in times:
        near = [(ft, name) for ft, name in frames if t <= ft <= 1.01 * t]
        if near:
            out[t] = max(near)[1]
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("png")
    ap.add_argument("--report")
    ap.add_argument("--times", default="1,10,100,1000")
    args = ap.parse_args(argv)
    times = [float(x) for x in args.times.split(",")]

    with h5py.File(args.run, "r") as f:
        scene = tomllib.loads(f["meta"].attrs["resolved_scene"].decode()
                              if isinstance(f["meta"].attrs["resolved_scene"], bytes)
                              else f["meta"].attrs["resolved_scene"])
        par = scene_parameters(scene)
        X = f["particles/X"][...]
        cx, cy = par["centre"]
        # The particles along the +x axis: on it or above it by less than 3/4 of a spacing
        # (the lattice's row nearest the axis; on fitted walls each ring's point next to it,
        # half its arc spacing above the axis).
        dy = X[:, 1] - cy
        on_axis = (dy >= -1e-9 * par["dx"]) & (dy < 0.75 * par["dx"]) & (X[:, 0] > cx)
        idx = np.where(on_axis)[0]
        idx = idx[np.argsort(X[idx, 0])]
        r = np.hypot(X[idx, 0] - cx, X[idx, 1] - cy)
        c, s = (X[idx, 0] - cx) / r, (X[idx, 1] - cy) / r
        picked = frames_at(f, times)
        # The wall row at every angle: the particles within dx of the wall (on fitted walls
        # the first layer, one ring), their hoop stress.
        rall = np.hypot(X[:, 0] - cx, X[:, 1] - cy)
        ring = np.where(rall < par["a"] + par["dx"])[0]
        ring_c, ring_s = (X[ring, 0] - cx) / rall[ring], (X[ring, 1] - cy) / rall[ring]
        ring_stt = {}
        computed = {}
        for t, name in picked.items():
            g = f["frames"][name]
            sig = g["sigma"][...][idx]
            rs = g["sigma"][...][ring]
            ring_stt[t] = (ring_s * ring_s * rs[:, 0] + ring_c * ring_c * rs[:, 1] -
                           2 * ring_c * ring_s * rs[:, 2])
            computed[t] = {"T": g["T"][...][idx] - par["T0"],
                           "p": (g["p"][...][idx] - par["poro"]["p0"]) if par["poro"] else None,
                           "srr": c * c * sig[:, 0] + s * s * sig[:, 1] + 2 * c * s * sig[:, 2],
                           "stt": s * s * sig[:, 0] + c * c * sig[:, 1] - 2 * c * s * sig[:, 2]}

    missing = [t for t in times if t not in computed]
    if missing:
        sys.exit(f"{args.run}: no frame within 1% after t = {missing} s")
    poro = par["poro"]
    ref = Analytic(par["a"], par["kappa"], par["Tw"] - par["T0"], par["E"], par["nu"], par["beta"],
                   poro)
    d_t = abs(par["Tw"] - par["T0"])
    s_scale = ref.scale * d_t

    fine = np.linspace(par["a"], 4 * par["a"], 200)
    fig, axes = plt.subplots(1, 4 if poro else 3, figsize=(20 if poro else 15, 4.5))
    if poro:  # the pore pressure's scale: the largest analytic |p - p_0| at the times shown
        p_scale = max(abs(ref.pore_pressure(x, t)) for t in times for x in fine[::4])
    rows = []
    held = r < par["a"] + par["dx"]  # the wall row: held at T_w, it stands for the wall r = a
    near = (~held) & (r <= 4 * par["a"])
    wall_T, (wall_srr, wall_stt) = ref.d_t, (0.0, ref.scale * abs(ref.d_t))
    for t in times:
        exact_T = np.array([ref.temperature_change(x, t) for x in r])
        exact_s = np.array([ref.stresses(x, t) for x in r])
        c = computed[t]
        fields = [("T", exact_T, wall_T, d_t, "T"),
                  ("srr", exact_s[:, 0], wall_srr, s_scale, "sigma_rr"),
                  ("stt", exact_s[:, 1], wall_stt, s_scale, "sigma_tt")]
        if poro:
            exact_p = np.array([ref.pore_pressure(x, t) for x in r])
            fields.append(("p", exact_p, poro["p_w"], p_scale, "p"))
        for key, ex, wall, scale, label in fields:
            err = np.abs(c[key] - ex)[near] / scale
            k = int(np.argmax(err))
            rows.append((t, label, c[key][0], wall, (c[key][0] - wall) / scale, err.max(),
                         r[near][k]))
        ft = np.array([ref.temperature_change(x, t) for x in fine])
        fs = np.array([ref.stresses(x, t) for x in fine])
        line, = axes[0].plot(fine, ft + par["T0"], label=f"t = {t:g} s")
        show = r <= 4 * par["a"]
        axes[0].plot(r[show], c["T"][show] + par["T0"], "o", ms=3, color=line.get_color())
        axes[1].plot(fine, fs[:, 0] / 1e6, color=line.get_color())
        axes[1].plot(r[show], c["srr"][show] / 1e6, "o", ms=3, color=line.get_color())
        axes[2].plot(fine, fs[:, 1] / 1e6, color=line.get_color())
        axes[2].plot(r[show], c["stt"][show] / 1e6, "o", ms=3, color=line.get_color())
        if poro:
            fp = np.array([ref.pore_pressure(x, t) for x in fine])
            axes[3].plot(fine, fp / 1e6, color=line.get_color())
            axes[3].plot(r[show], c["p"][show] / 1e6, "o", ms=3, color=line.get_color())
    for ax, title, unit in ((axes[0], "temperature", "degC"),
                            (axes[1], "radial stress (tension +)", "MPa"),
                            (axes[2], "hoop stress (tension +)", "MPa")) + \
            (((axes[3], "pore pressure change", "MPa"),) if poro else ()):
        ax.set_title(title)
        ax.set_xlabel("r (m)")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle("borehole cold shock: lines analytic, dots htmsph")
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)

    lines = [f"Wall row: the particles within dx of the wall (r = {r[0]:.4f} m on the axis), held "
             "at T_w, compared with the analytic wall values (r = a). Interior: every other "
             "particle on the axis up to r = 4a, compared at its own radius. Errors relative to "
             f"|T_w - T_0| = {d_t:g} K (T) and E beta |T_w - T_0| / (1 - nu) = "
             f"{s_scale / 1e6:.1f} MPa (stresses)" +
             (f" and the largest analytic |p - p_0| = {p_scale / 1e6:.2f} MPa (pore pressure)"
              if poro else "") + ".", "",
             "| t (s) | field | wall row | analytic wall | wall error | interior max error | at r (m) |",
             "|---|---|---|---|---|---|---|"]
    for t, label, cw, ew, e0, emax, at in rows:
        unit, div = ("K", 1.0) if label == "T" else ("MPa", 1e6)
        label = {"T": "T", "p": "p - p_0"}.get(label, label)
        lines.append(f"| {t:g} | {label}{' - T_0' if label == 'T' else ''} | {cw / div:.2f} {unit} | "
                     f"{ew / div:.2f} {unit} | {100 * e0:+.1f}% | {100 * emax:.1f}% | {at:.3f} |")
    lines += ["", f"The wall row at every angle ({len(ring)} particles, r = {rall[ring].min():.4f} to "
              f"{rall[ring].max():.4f} m): its hoop stress against the analytic wall value, and the "
              "cooled skin's depth sqrt(a_T t) in spacings (below one spacing the skin is thinner "
              "than the held row).", "",
              "| t (s) | hoop stress min / mean / max | analytic wall | min / mean / max error | "
              "sqrt(a_T t) / dx |", "|---|---|---|---|---|"]
    wall_stt_t = ref.scale * abs(ref.d_t)
    for t in times:
        h = ring_stt[t]
        e = (np.array([h.min(), h.mean(), h.max()]) - wall_stt_t) / wall_stt_t
        lines.append(f"| {t:g} | {h.min() / 1e6:.2f} / {h.mean() / 1e6:.2f} / {h.max() / 1e6:.2f} MPa | "
                     f"{wall_stt_t / 1e6:.2f} MPa | {100 * e[0]:+.1f}% / {100 * e[1]:+.1f}% / "
                     f"{100 * e[2]:+.1f}% | {np.sqrt(par['kappa'] * t) / par['dx']:.2f} |")
    t100 = computed.get(100.0)
    if t100 is not None:
        k = int(np.argmax(t100["srr"]))
        sign_change = np.where(t100["stt"] < 0)[0]
        lines += ["", "At t = 100 s beside the paper (Sect. 3.1):", "",
                  "| quantity | paper | htmsph | analytic |", "|---|---|---|---|",
                  f"| hoop stress at the wall | 45.8 MPa | {t100['stt'][0] / 1e6:.1f} MPa (wall row, "
                  f"r = {r[0]:.3f} m) | {ref.scale * d_t / 1e6:.1f} MPa (r = a) |",
                  f"| peak radial stress | 5.58 MPa | {t100['srr'][k] / 1e6:.2f} MPa at r = {r[k]:.3f} m | "
                  f"{max(ref.stresses(x, 100.0)[0] for x in fine) / 1e6:.2f} MPa |",
                  f"| hoop stress compressive from | r = 0.15 m | r = "
                  f"{r[sign_change[0]]:.3f} m |" if len(sign_change) else "| hoop stress compressive from | r = 0.15 m | none |"]
        if len(sign_change):
            exact_stt = np.array([ref.stresses(x, 100.0)[1] for x in fine])
            lines[-1] += f" r = {fine[np.where(exact_stt < 0)[0][0]]:.3f} m |"
        else:
            lines[-1] += " |"
        if poro:
            k = int(np.argmin(t100["p"]))
            exact_p = np.array([ref.pore_pressure(x, 100.0) for x in fine])
            e = int(np.argmin(exact_p))
            lines.append(f"| largest pore-pressure drop | 2.0 MPa (\"drops to 2.0 MPa\" near the wall) | "
                         f"{-t100['p'][k] / 1e6:.2f} MPa at r = {r[k]:.3f} m | "
                         f"{-exact_p[e] / 1e6:.2f} MPa at r = {fine[e]:.3f} m |")
    text = "\n".join(lines) + "\n"
    emit_report(text, args.report)


if __name__ == "__main__":
    main(sys.argv[1:])
