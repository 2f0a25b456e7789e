#!/usr/bin/env python3
"""LAMMPS PERI (peri/pmb, peri/lps), LAMMPS MACHDYN (smd/tlsph) and the htmsph mechanics step
on the same plate, side by side: same particles, same links (bond family and smd partners =
htmsph links), same timed steps, same number of cores (LAMMPS: MPI ranks; htmsph: TBB
threads in one process).

  bench/peers/run.py [--build DIR] [--lmp LMP] [--side 200] [--steps 100] [--threads 1,2]
                     [--styles pmb,lps,tlsph] [--repeat 3] [--json FILE]
                     [--link-precision double|float]

Each measurement runs --repeat times, the codes interleaved (htmsph, pmb, lps, tlsph,
htmsph, ...), and the fastest run of each is kept: on a shared machine the least disturbed
figure. Prints, per thread count, each code's time per step, its link-updates/s and the
ratio of htmsph's link-update rate to LAMMPS's: against smd/tlsph, whose force has
artificial viscosity and hourglass control, htmsph's step with both (bench_steps'
step/mechanics_hourglass); against PERI's bonds, its step with viscosity alone. Needs `lmp` (--lmp, else $LMP, else `lmp`
on PATH; Debian: apt-get install lammps) and, for more than one rank, `mpirun` (apt-get
install openmpi-bin); installs nothing itself. Without --styles it runs every style the
`lmp` has: Debian's has PERI but not MACHDYN, so smd/tlsph needs a LAMMPS built with it
(docs/PERFORMANCE.md, "Peer side by side", says how and lists the fairness choices).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SIDES = (100, 200, 400, 1000)  # the sizes bench_steps registers


def die(msg):
    print(f"peers: {msg}", file=sys.stderr)
    sys.exit(2)


# Each style: the pair style `lmp -h` must list, its deck, and whether the htmsph step it is
# compared with has hourglass control (smd/tlsph's force has it; PERI's bonds have neither
# viscosity nor hourglass control, and htmsph's step for them keeps the viscosity).
STYLES = {"pmb": ("peri/pmb", "plate.lmp", False), "lps": ("peri/lps", "plate.lmp", False),
          "tlsph": ("smd/tlsph", "plate_tlsph.lmp", True)}


def lammps_help(lmp):
    """What this LAMMPS says of itself in `lmp -h`: its pair styles (a set) and its version
    (e.g. "29 Sep 2021 - Update 2")."""
    r = subprocess.run([lmp, "-h"], capture_output=True, text=True, check=False)
    m = re.search(r"\* Pair styles:\s*\n(.*?)\n\s*\n\* ", r.stdout, re.S)
    if r.returncode != 0 or not m:
        die(f"cannot read the pair styles from `{lmp} -h` (exit {r.returncode})")
    v = re.search(r"Massively Parallel Simulator - (.*)$", r.stdout, re.M)
    return set(m.group(1).split()), v.group(1).strip() if v else "unknown"


def machine():
    """The CPU model and core count, for the record."""
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            m = re.search(r"^model name\s*:\s*(.*)$", f.read(), re.M)
            model = m.group(1) if m else model
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count()}


def revision():
    """htmsph's git revision (short), or "unknown" outside a checkout."""
    r = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"],
                       capture_output=True, text=True, check=False)
    return r.stdout.strip() if r.returncode == 0 else "unknown"


def run_lammps(lmp, mpirun, style, side, steps, ranks, tmp):
    cmd = [lmp, "-in", os.path.join(HERE, STYLES[style][1]), "-var", "side", str(side),
           "-var", "steps", str(steps), "-var", "style", style, "-log", "none", "-nocite"]
    if ranks > 1:
        cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp, env=env, check=False)
    if r.returncode != 0:
        die(f"LAMMPS failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stdout[-2000:]}"
            f"{r.stderr[-2000:]}")
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) "
                       r"atoms", r.stdout)
    if style == "tlsph":
        # smd's partners, counted from both ends by the deck.
        count = re.findall(r"^partners ([0-9.eE+-]+)", r.stdout, re.M)
        links = int(round(float(count[-1]))) if count else None
    else:
        # The last run's list is the half list of the pair (newton on): each bond once.
        neigh = re.findall(r"Total # of neighbors = (\d+)", r.stdout)
        links = 2 * int(neigh[-1]) if neigh else None
    if not loops or links is None:
        die(f"cannot read LAMMPS's timing or links from its output:\n{r.stdout[-2000:]}")
    seconds, procs, nsteps, atoms = loops[-1]
    sec = float(seconds) / int(nsteps)
    return {"code": f"lammps {STYLES[style][0]}", "ranks": int(procs), "particles": int(atoms),
            "links": links, "steps": int(nsteps), "seconds_per_step": sec,
            "link_updates_per_s": links / sec}


def run_htmsph(build, side, steps, threads, tmp, link_precision="double", hourglass=False):
    exe = os.path.join(build, "bench", "bench_steps")
    out = os.path.join(tmp, f"htmsph-{threads}.json")
    kind = ("mechanics" + ("_hourglass" if hourglass else "") +
            ("" if link_precision == "double" else "_float"))
    cmd = [exe, f"--steps={steps}", f"--threads={threads}",
           f"--benchmark_filter=step/{kind}/side:{side}/threads:{threads}/",
           f"--benchmark_out={out}", "--benchmark_out_format=json"]
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        die(f"bench_steps failed (exit {r.returncode}): {r.stderr[-2000:]}")
    with open(out) as f:
        b = json.load(f)["benchmarks"][0]
    if b.get("error_occurred"):
        die(f"bench_steps: {b.get('error_message')}")
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
    sec = b["real_time"] * scale
    return {"code": "htmsph mechanics step" + (" with hourglass control" if hourglass else "") +
                    ("" if link_precision == "double" else " (float links)"),
            "hourglass": hourglass,
            "threads": threads,
            "particles": int(b["particles"]), "links": int(b["links"]),
            "steps": int(b["iterations"]), "seconds_per_step": sec,
            "link_updates_per_s": b["links"] / sec}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.environ.get("HTMSPH_BUILD",
                                                      os.path.join(ROOT, "build", "release")))
    ap.add_argument("--side", type=int, default=200)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--threads", default=",".join(str(t) for t in sorted({1, os.cpu_count() or 1})))
    ap.add_argument("--lmp", default=os.environ.get("LMP"),
                    help="the LAMMPS executable (default $LMP, else lmp on PATH)")
    ap.add_argument("--styles", help="of pmb, lps, tlsph (default: those the lmp has)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each, fastest kept")
    ap.add_argument("--json", help="write the rows to this file")
    ap.add_argument("--link-precision", choices=("double", "float"), default="double",
                    help="htmsph's link data (discretisation.link_precision; bench_steps' "
                         "step/mechanics or step/mechanics_float)")
    a = ap.parse_args()
    if a.side not in SIDES:
        die(f"--side {a.side}: allowed {', '.join(map(str, SIDES))} (the sizes of bench_steps)")
    if a.repeat < 1:
        die(f"--repeat {a.repeat}: allowed an integer >= 1")
    if a.steps < 1:
        die(f"--steps {a.steps}: allowed an integer >= 1")
    try:
        threads = [int(t) for t in a.threads.split(",")]
        if any(t < 1 for t in threads):
            raise ValueError
    except ValueError:
        die(f"--threads {a.threads}: allowed a comma-separated list of integers >= 1")
    lmp = shutil.which(a.lmp) if a.lmp else shutil.which("lmp")
    if a.lmp and not lmp:
        die(f"--lmp {a.lmp}: not an executable")
    if not lmp:
        die("LAMMPS's `lmp` is not on PATH: install it (Debian: apt-get install lammps), "
            "or name one with --lmp, then run this again")
    have, version = lammps_help(lmp)
    if a.styles is None:
        styles = [s for s in STYLES if STYLES[s][0] in have]
        for s in STYLES:
            if s not in styles:
                print(f"peers: {lmp} has no pair style {STYLES[s][0]}: {s} not run",
                      file=sys.stderr)
        if not styles:
            die(f"{lmp} has none of the pair styles {', '.join(v[0] for v in STYLES.values())}")
    else:
        styles = a.styles.split(",")
        for s in styles:
            if s not in STYLES:
                die(f"--styles: '{s}'; allowed {', '.join(STYLES)}")
            if STYLES[s][0] not in have:
                die(f"--styles {s}: {lmp} has no pair style {STYLES[s][0]} (Debian's LAMMPS "
                    "has no MACHDYN; docs/PERFORMANCE.md says how to build one that has)")
    mpirun = shutil.which("mpirun")
    if any(t > 1 for t in threads) and not mpirun:
        die("`mpirun` is not on PATH, needed for LAMMPS on more than one rank: install it "
            "(Debian: apt-get install openmpi-bin), or pass --threads 1")
    if not os.access(os.path.join(a.build, "bench", "bench_steps"), os.X_OK):
        die(f"{a.build}/bench/bench_steps not found: build it (cmake --build {a.build} "
            "--target bench_steps) or name the build with --build DIR")
    def faster(old, new):
        if old is not None and old["seconds_per_step"] <= new["seconds_per_step"]:
            old["runs"] += 1
            return old
        new["runs"] = (old["runs"] if old else 0) + 1
        return new

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for t in threads:
            best = {}
            # the htmsph steps the styles are compared with: without and with hourglass control
            steps_needed = sorted({STYLES[s][2] for s in styles})
            for _ in range(a.repeat):
                for hg in steps_needed:
                    best[("htmsph", hg)] = faster(best.get(("htmsph", hg)),
                                                  run_htmsph(a.build, a.side, a.steps, t, tmp,
                                                             a.link_precision, hg))
                for s in styles:
                    best[s] = faster(best.get(s),
                                     run_lammps(lmp, mpirun, s, a.side, a.steps, t, tmp))
            for hg in steps_needed:
                ours = best[("htmsph", hg)]
                rows.append(ours)
                for s in (s for s in styles if STYLES[s][2] == hg):
                    theirs = best[s]
                    if (theirs["particles"], theirs["links"]) != (ours["particles"], ours["links"]):
                        die(f"the plates differ: LAMMPS {theirs['particles']} particles, "
                            f"{theirs['links']} links; htmsph {ours['particles']}, {ours['links']}")
                    theirs["ratio"] = ours["link_updates_per_s"] / theirs["link_updates_per_s"]
                    rows.append(theirs)
    load = open("/proc/loadavg").read().split()[:3] if os.path.exists("/proc/loadavg") else []
    print(f"plate {a.side} x {a.side}: {rows[0]['particles']} particles, {rows[0]['links']} "
          f"links, {a.steps} timed steps, fastest of {a.repeat}; load average {' '.join(load)}")
    print(f"{'code':<46} {'cores':>5} {'ms/step':>9} {'Mlink/s':>9} {'htmsph rate / this':>19}")
    for r in rows:
        cores = r.get("threads", r.get("ranks"))
        ratio = f"{r['ratio']:.2f}" if "ratio" in r else ""
        print(f"{r['code']:<46} {cores:>5} {r['seconds_per_step'] * 1e3:9.3f} "
              f"{r['link_updates_per_s'] / 1e6:9.1f} {ratio:>19}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"load": load, "machine": machine(), "revision": revision(),
                       "lmp": {"path": lmp, "version": version}, "rows": rows},
                      f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
