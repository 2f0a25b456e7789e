#!/usr/bin/env python3
"""CTest: tools/bench-report --quick --json FILE writes the documented list, and
tools/roofline measures a bandwidth and puts a benchmark file on the roofline.

  check_report_json.py BUILD_DIR

Runs the smoke subset only (side 20, a few steps: about a second), writes nothing to
bench/history (--no-history).
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REQUIRED = {"name": str, "particles": int, "links": int, "seconds_per_step": float,
            "link_updates_per_s": float, "particle_steps_per_s": float}


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def main():
    build = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "quick.json")
        r = subprocess.run([os.path.join(ROOT, "tools", "bench-report"), "--build", build,
                            "--quick", "--json", out, "--no-history", "--no-stream",
                            "--filter", "/smoke/"], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"bench-report exit {r.returncode}: {r.stderr}")
        with open(out) as f:
            data = json.load(f)
        if not isinstance(data, list) or not data:
            fail("the JSON is not a non-empty list")
        names = set()
        for e in data:
            for key, kind in REQUIRED.items():
                if key not in e:
                    fail(f"entry {e.get('name')} lacks '{key}'")
                if not isinstance(e[key], kind) or isinstance(e[key], bool):
                    fail(f"entry {e.get('name')}: '{key}' is {type(e[key]).__name__}, "
                         f"not {kind.__name__}")
            if e["name"] in names:
                fail(f"duplicate entry {e['name']}")
            names.add(e["name"])
            if not (e["particles"] > 0 and e["links"] > e["particles"] and
                    e["seconds_per_step"] > 0):
                fail(f"entry {e['name']}: particles, links, seconds_per_step not positive "
                     f"(links > particles)")
            for rate, count in (("link_updates_per_s", "links"),
                                ("particle_steps_per_s", "particles")):
                want = e[count] / e["seconds_per_step"]
                if abs(e[rate] - want) > 1e-9 * want:
                    fail(f"entry {e['name']}: {rate} {e[rate]} != {count} / seconds_per_step "
                         f"{want}")
        for kind in ("mechanics", "hm", "tm", "htm", "ht"):
            if not any(n.startswith(f"step/{kind}/") for n in names):
                fail(f"no whole-step benchmark of kind {kind}: {sorted(names)}")
        for node in ("deformation_gradient", "stress", "link_failure", "momentum", "seepage",
                     "heat"):
            if not any(n.startswith(f"node/{node}/") for n in names):
                fail(f"no benchmark of node {node}")
        # The roofline of that file, with a small triad.
        r = subprocess.run([os.path.join(ROOT, "tools", "roofline"), "--build", build, "--mib",
                            "8", "--from", out, "--json"], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"roofline exit {r.returncode}: {r.stderr}")
        roof = json.loads(r.stdout)
        if not all(v["gb_per_s"] > 0 for v in roof["stream"]["by_threads"].values()):
            fail("roofline: a bandwidth is not positive")
        if len(roof["roofline"]) != len(data):
            fail("roofline: not one row per benchmark")
        for row in roof["roofline"]:
            if not (row["bound_seconds"] > 0 and row["fraction"] > 0):
                fail(f"roofline row {row['name']}: bound or fraction not positive")
    print(f"ok: {len(data)} entries")
    return 0


if __name__ == "__main__":
    sys.exit(main())
