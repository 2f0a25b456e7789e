#!/usr/bin/env python3
"""bench/peers/run.py against a stand-in `lmp` (a script that answers `-h` with a pair-style
list and a deck with LAMMPS's timing lines) and the real bench_steps at side 100, 2 steps:
the styles chosen from the list, the link counts read from both decks' output (PERI's half
list doubled, smd's partner sum), the ratio htmsph rate / peer rate, the refusals (a style
the lmp lacks, plates that differ) and the JSON record.

  check_peers.py BUILD_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
LINKS_100 = 272836  # bench_steps' plate at side 100: directed links

FAKE = r'''#!/usr/bin/env python3
import os, sys
styles = os.environ["FAKE_STYLES"].split()
if "-h" in sys.argv:
    print("\nLarge-scale Atomic/Molecular Massively Parallel Simulator - 1 Jan 2000 - Fake\n")
    print("* Pair styles:\n\n" + "  ".join(styles) + "\n\n* Bond styles:\n\nnone\n")
    sys.exit(0)
deck = os.path.basename(sys.argv[sys.argv.index("-in") + 1])
steps = int(sys.argv[sys.argv.index("steps") + 1])
links = int(os.environ.get("FAKE_LINKS", "%d"))
sec = {"plate.lmp": 0.5, "plate_tlsph.lmp": 2.0}[deck] * steps
print("Loop time of 0.1 on 1 procs for 2 steps with 10000 atoms")
print("Loop time of %%g on 1 procs for %%d steps with 10000 atoms" %% (sec, steps))
if deck == "plate.lmp":
    print("Total # of neighbors = %%d" %% (links // 2))
else:
    print("partners %%d" %% links)
''' % LINKS_100


def run(build, tmp, styles, extra, links=LINKS_100):
    env = dict(os.environ, FAKE_STYLES=styles, FAKE_LINKS=str(links))
    env.pop("LMP", None)
    cmd = [sys.executable, os.path.join(HERE, "run.py"), "--build", build, "--lmp",
           os.path.join(tmp, "lmp"), "--side", "100", "--steps", "2", "--repeat", "1",
           "--threads", "1"] + extra
    return subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)


def main():
    build = sys.argv[1]
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)

    with tempfile.TemporaryDirectory() as tmp:
        lmp = os.path.join(tmp, "lmp")
        with open(lmp, "w") as f:
            f.write(FAKE)
        os.chmod(lmp, 0o755)
        out = os.path.join(tmp, "peers.json")
        # Every style the lmp lists; the rates and ratios from the stand-in's times.
        r = run(build, tmp, "peri/pmb peri/lps smd/tlsph lj/cut", ["--json", out])
        check(r.returncode == 0, f"all styles: exit {r.returncode}: {r.stderr}")
        if r.returncode == 0:
            d = json.load(open(out))
            codes = [row["code"] for row in d["rows"]]
            # PERI against the step with viscosity alone, smd/tlsph against the one with
            # hourglass control too
            check(codes == ["htmsph mechanics step", "lammps peri/pmb", "lammps peri/lps",
                            "htmsph mechanics step with hourglass control", "lammps smd/tlsph"],
                  f"rows {codes}")
            check(all(row["links"] == LINKS_100 for row in d["rows"]), "link counts")
            if len(d["rows"]) == 5:
                plain = d["rows"][0]["link_updates_per_s"]
                hg = d["rows"][3]["link_updates_per_s"]
                check(d["rows"][3]["hourglass"] and not d["rows"][0]["hourglass"], "hourglass flags")
                for row, sec, ours in ((d["rows"][1], 0.5, plain), (d["rows"][2], 0.5, plain),
                                       (d["rows"][4], 2.0, hg)):
                    check(abs(row["seconds_per_step"] - sec) < 1e-12, f"{row['code']} time")
                    want = ours / (LINKS_100 / sec)
                    check(abs(row["ratio"] - want) < 1e-9 * want, f"{row['code']} ratio")
            check(d["lmp"]["version"] == "1 Jan 2000 - Fake", f"version {d['lmp']}")
            check("machine" in d and "revision" in d, "machine and revision recorded")
        # Without MACHDYN: tlsph is skipped with a note; asked for, it is refused.
        r = run(build, tmp, "peri/pmb peri/lps", [])
        check(r.returncode == 0 and "smd/tlsph" in r.stderr and "tlsph not run" in r.stderr,
              f"skip note: exit {r.returncode}: {r.stderr}")
        check("lammps smd/tlsph" not in r.stdout, "tlsph row without MACHDYN")
        r = run(build, tmp, "peri/pmb", ["--styles", "tlsph"])
        check(r.returncode == 2 and "no pair style smd/tlsph" in r.stderr,
              f"refusal: exit {r.returncode}: {r.stderr}")
        r = run(build, tmp, "peri/pmb", ["--styles", "pmb,abc"])
        check(r.returncode == 2 and "'abc'" in r.stderr and "allowed pmb, lps, tlsph" in r.stderr,
              f"bad style: exit {r.returncode}: {r.stderr}")
        # A plate that differs is not compared.
        r = run(build, tmp, "smd/tlsph", [], links=LINKS_100 - 2)
        check(r.returncode == 2 and "the plates differ" in r.stderr,
              f"plates differ: exit {r.returncode}: {r.stderr}")
    for f in failures:
        print(f"check_peers: FAILED: {f}", file=sys.stderr)
    if not failures:
        print("check_peers: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
