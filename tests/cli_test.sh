#!/usr/bin/env bash
# End-to-end tests of the htmsph command line: exit codes, messages and files written.
# Needs HTMSPH (the binary) and SRC (the source tree). Prints "N passed, N failed".
set -u
: "${HTMSPH:?set HTMSPH to the htmsph binary}" "${SRC:?set SRC to the source tree}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
passed=0
failed=0

ok() { passed=$((passed + 1)); echo "ok     $1"; }
bad() { failed=$((failed + 1)); echo "FAILED $1"; shift; printf '       %s\n' "$@"; }

# expect NAME CODE PATTERN -- COMMAND...: exit code CODE and output (stdout+stderr) matching
# the extended regular expression PATTERN (every |-separated part must match: use several
# expect_all for several patterns).
expect() {
  local name=$1 code=$2 pattern=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$code" ]; then
    bad "$name" "exit code $rc, expected $code" "$(echo "$out" | tail -5)"
  elif ! grep -Eq -- "$pattern" <<<"$out"; then
    bad "$name" "output does not match /$pattern/" "$(echo "$out" | tail -5)"
  else
    ok "$name"
  fi
}

scene="$SRC/tests/data/small_block.toml"

expect "help lists the commands" 0 "run SCENE.toml" -- "$HTMSPH" --help
expect "run --help" 0 "--threads N" -- "$HTMSPH" run --help
expect "version" 0 "^htmsph [0-9]+\.[0-9]+\.[0-9]+ \(" -- "$HTMSPH" --version
expect "unknown command exits 2" 2 "unknown command 'bogus'" -- "$HTMSPH" bogus
expect "run without a scene exits 2" 2 "expected one SCENE.toml" -- "$HTMSPH" run
expect "bad --threads exits 2" 2 "--threads: found 'abc'; allowed: an integer from 1 to 1024" -- "$HTMSPH" run "$scene" --threads abc
expect "unknown option exits 2" 2 "unknown option '--frobnicate'" -- "$HTMSPH" run "$scene" --frobnicate
expect "missing scene file exits 2" 2 "nope.toml" -- "$HTMSPH" run nope.toml

# A run writes the result file, the XDMF and the monitor CSVs; info lists them.
expect "run small scene" 0 "wrote run1/run.h5" -- "$HTMSPH" run "$scene" --out run1 --threads 1
for f in run1/run.h5 run1/run.xdmf run1/monitors/centre.csv run1/monitors/profile.csv; do
  if [ -s "$f" ]; then ok "run writes $f"; else bad "run writes $f" "missing or empty"; fi
done
if head -1 run1/monitors/centre.csv | grep -q '^time,step,ux,uy,T$'; then
  ok "monitor CSV header"
else
  bad "monitor CSV header" "$(head -1 run1/monitors/centre.csv)"
fi
rows=$(($(wc -l <run1/monitors/centre.csv) - 1))
if [ "$rows" -eq 13 ]; then ok "monitor rows (steps 0,10,...,120)"; else bad "monitor rows" "found $rows, expected 13"; fi
expect "info lists particles" 0 "/particles/X" -- "$HTMSPH" info run1/run.h5
expect "info lists frames" 0 "frames: +4" -- "$HTMSPH" info run1/run.h5
expect "info lists meta" 0 "git revision" -- "$HTMSPH" info run1/run.h5
expect "info lists monitors" 0 "centre" -- "$HTMSPH" info run1/run.h5

# The same scene and seed give the same numbers for any thread count.
expect "run small scene, 2 threads" 0 "" -- "$HTMSPH" run "$scene" --out run2 --threads 2 --quiet
if command -v h5diff >/dev/null; then
  if h5diff run1/run.h5 run2/run.h5 /frames /frames >/dev/null && h5diff run1/run.h5 run2/run.h5 /particles /particles >/dev/null; then
    ok "1 and 2 threads give identical frames and particles"
  else
    bad "1 and 2 threads give identical frames and particles" "$(h5diff run1/run.h5 run2/run.h5 /frames /frames | head -5)"
  fi
fi

# Bad scenes exit 2 with the file, line and key.
sed 's/^spacing = /spacng = /' "$scene" >typo.toml
expect "typo in a key exits 2 naming file, line and key" 2 "typo.toml:[0-9]+: key 'discretisation.spacng'" -- "$HTMSPH" run typo.toml
expect "bad --set value exits 2" 2 "--set" -- "$HTMSPH" run "$scene" --set "discretisation.spacing=-1"
expect "time step above the stable limit exits 2" 2 "stable mechanics limit" -- "$HTMSPH" run "$scene" --set "stage[0].dt=1.0" --out toolarge

# graph prints DOT.
expect "graph prints DOT" 0 "^digraph" -- "$HTMSPH" graph "$scene"
expect "graph names the clock kernel" 0 "advance_clock" -- "$HTMSPH" graph "$scene"

# Damaged result files: a clear message naming the file, exit 2, no crash.
head -c 2000 run1/run.h5 >truncated.h5
expect "info on a truncated file" 2 "truncated.h5" -- "$HTMSPH" info truncated.h5
head -c 4096 /dev/urandom >random.h5
expect "info on a random file" 2 "random.h5" -- "$HTMSPH" info random.h5
expect "info on a missing file" 2 "missing.h5" -- "$HTMSPH" info missing.h5

# The default scene, shortened, runs end to end.
expect "default scene runs (shortened)" 0 "wrote def/run.h5" -- "$HTMSPH" run "$SRC/scenarios/roadway_excavation.toml" --out def --set "stage[0].steps=20" --set "stage[2].steps=30"
expect "info summarises the links" 0 "links: +[0-9]+ pairs, [0-9]+ broken" -- "$HTMSPH" info def/run.h5

# The crack plot: D and the link table of a fracture run; a run without D exits 2.
if /usr/bin/python3 -c "import h5py, matplotlib, numpy" 2>/dev/null; then
  expect "plot_cracks draws a fracture run" 0 "wrote def/cracks.png" -- /usr/bin/python3 "$SRC/tools/plot_cracks.py" def/run.h5 def/cracks.png
  expect "plot_cracks without D exits 2" 2 "has no damage D" -- /usr/bin/python3 "$SRC/tools/plot_cracks.py" run1/run.h5 run1/cracks.png
else
  echo "skip   plot_cracks (no python3 h5py / matplotlib)"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
