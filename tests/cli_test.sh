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
# the monitor CSV header: the frames' component names, with units
if head -1 run1/monitors/centre.csv | grep -q '^time \[s\],step,u_x \[m\],u_y \[m\],T \[degC\]$'; then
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
# The run-time SIMD path: reported by --version and in the result file, forced by HTMSPH_SIMD;
# a path this build or CPU lacks is bad input.
expect "version names the SIMD path" 0 "^simd: [a-z0-9]+ \(available: scalar" -- "$HTMSPH" --version
expect "HTMSPH_SIMD=scalar is taken" 0 "^simd: scalar " -- env HTMSPH_SIMD=scalar "$HTMSPH" --version
expect "an unknown HTMSPH_SIMD exits 2 naming the paths" 2 "HTMSPH_SIMD = 'vector9'.*allowed: scalar" -- env HTMSPH_SIMD=vector9 "$HTMSPH" run "$scene" --out badsimd
expect "run under HTMSPH_SIMD=scalar" 0 "" -- env HTMSPH_SIMD=scalar "$HTMSPH" run "$scene" --out scalar_run --quiet
expect "the result file names the path taken" 0 "simd: +scalar" -- "$HTMSPH" info scalar_run/run.h5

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
  # The borehole report (tools/borehole.py, docs/CASES.md) on the cold shock at 2.5 cm: the
  # axis table and the wall row at every angle.
  expect "borehole cold shock at 2.5 cm runs" 0 "wrote bore/run.h5" -- "$HTMSPH" run "$SRC/scenarios/borehole_cold_shock.toml" --out bore --threads 2 --set 'discretisation.spacing="0.025 m"'
  expect "borehole report: the wall row at every angle" 0 "^\| 1000 \| [0-9.]+ / [0-9.]+ / [0-9.]+ MPa \| 45.60 MPa \|" -- /usr/bin/python3 "$SRC/tools/borehole.py" bore/run.h5 bore/borehole.png --report bore/borehole.md
else
  echo "skip   plot_cracks (no python3 h5py / matplotlib)"
fi

# A sweep: 2 x 2 cases, two at a time, into one folder per case and a summary table; a
# rerun skips the finished cases; a sweep killed midway goes on where it stopped.
expect "sweep --help" 0 "--jobs N" -- "$HTMSPH" sweep --help
cp "$scene" sweep_base.toml
cat >tiny_sweep.toml <<'END'
scene = "sweep_base.toml"
set = ["stage[0].steps=40", "output.every=20"]
[[axis]]
key = "materials.rock.poisson_ratio"
values = [0.2, 0.3]
[[axis]]
key = "initial.temperature"
range = { start = "100 degC", stop = "200 degC", count = 2 }
[[summary]]
name = "T_centre"
monitor = "centre"
column = "T"
END
expect "sweep runs 4 cases, 2 at a time" 0 "4 cases, 4 done, 0 failed \(0 finished before, 4 run now" -- "$HTMSPH" sweep tiny_sweep.toml --out sw --jobs 2
rows=$(grep -c ',done,' sw/sweep.csv)
if [ "$rows" -eq 4 ] && head -1 sw/sweep.csv | grep -q '^case,status,materials.rock.poisson_ratio,initial.temperature \[degC\],wall_s,T_centre \[degC\],error$'; then
  ok "sweep.csv: header and a done row per case"
else
  bad "sweep.csv: header and a done row per case" "$(cat sw/sweep.csv)"
fi
for f in sw/sweep.h5 sw/cases/0003/run.h5 sw/cases/0003/scene.toml sw/cases/0003/case.toml sw/cases/0003/monitors/centre.csv; do
  if [ -s "$f" ]; then ok "sweep writes $f"; else bad "sweep writes $f" "missing or empty"; fi
done
before=$(stat -c %Y.%s sw/cases/0000/run.h5)
expect "sweep rerun skips the finished cases" 0 "4 finished before, 0 run now" -- "$HTMSPH" sweep tiny_sweep.toml --out sw --jobs 2
if [ "$(stat -c %Y.%s sw/cases/0000/run.h5)" = "$before" ]; then ok "rerun leaves finished cases alone"; else bad "rerun leaves finished cases alone" "run.h5 rewritten"; fi

# A job array: two shards at once into one folder, then --merge; the summary is the plain
# sweep's (but for the wall times).
"$HTMSPH" sweep tiny_sweep.toml --out swsh --shard 0/2 --jobs 1 --threads 1 --quiet &
shard_pid=$!
expect "shard 1/2 runs its two cases beside shard 0/2" 0 "wrote swsh/shards/1-of-2/sweep.csv: 4 cases, 2 done" -- "$HTMSPH" sweep tiny_sweep.toml --out swsh --shard 1/2 --jobs 1 --threads 1
wait "$shard_pid"
expect "merge of the shards: every case" 0 "wrote swsh/sweep.csv: 4 cases, 4 done, 0 failed, 0 not run \(merged\)" -- "$HTMSPH" sweep tiny_sweep.toml --out swsh --merge
if diff <(cut -d, -f1-4,6- sw/sweep.csv) <(cut -d, -f1-4,6- swsh/sweep.csv) >/dev/null; then
  ok "merged summary equals the plain sweep's (wall_s aside)"
else
  bad "merged summary equals the plain sweep's (wall_s aside)" "$(diff <(cut -d, -f1-4,6- sw/sweep.csv) <(cut -d, -f1-4,6- swsh/sweep.csv))"
fi
expect "merge of a folder with one shard done: empty rows for the rest" 0 "4 cases, 2 done, 0 failed, 2 not run \(merged\)" -- bash -c '"$1" sweep tiny_sweep.toml --out swsh2 --shard 1/2 --quiet && "$1" sweep tiny_sweep.toml --out swsh2 --merge' sh "$HTMSPH"
expect "--shard out of range exits 2" 2 "--shard: found '2/2'; allowed: I/N with 0 <= I < N" -- "$HTMSPH" sweep tiny_sweep.toml --out swsh --shard 2/2
expect "--merge with --jobs exits 2" 2 "sweep --merge: runs no case" -- "$HTMSPH" sweep tiny_sweep.toml --out swsh --merge --jobs 2
expect "--shard on run exits 2" 2 "--shard and --merge are options of sweep" -- "$HTMSPH" run "$scene" --shard 0/2

"$HTMSPH" sweep tiny_sweep.toml --out swk --jobs 1 --set "stage[0].steps=600" --quiet &
sweep_pid=$!
for _ in $(seq 600); do [ -e swk/cases/0000/case.toml ] && [ -e swk/cases/0001.partial/log.txt ] && break; sleep 0.05; done
{ kill -KILL "$sweep_pid" && wait "$sweep_pid"; } 2>/dev/null
sleep 0.3
if pgrep -f -- "--out swk/cases/" >/dev/null; then
  bad "a killed sweep takes its running case with it" "$(pgrep -af -- '--out swk/cases/')"
else
  ok "a killed sweep takes its running case with it"
fi
if [ -d swk/cases/0001.partial ]; then ok "a killed sweep leaves its running case as .partial"; else bad "a killed sweep leaves its running case as .partial" "$(ls swk/cases)"; fi
expect "a killed sweep goes on where it stopped" 0 "[1-3] finished before" -- "$HTMSPH" sweep tiny_sweep.toml --out swk --jobs 2 --set "stage[0].steps=600"
rows=$(grep -c ',done,' swk/sweep.csv)
if [ "$rows" -eq 4 ] && ! ls -d swk/cases/*.partial >/dev/null 2>&1; then
  ok "the restarted sweep finishes every case"
else
  bad "the restarted sweep finishes every case" "$(cat swk/sweep.csv)"
fi

sed 's/poisson_ratio/poisson_ratoi/' tiny_sweep.toml >bad_sweep.toml
expect "sweep over an unknown key exits 2 naming the sweep file, line and key" 2 "bad_sweep.toml:3: key 'materials.rock.poisson_ratoi': found an unknown key" -- "$HTMSPH" sweep bad_sweep.toml --out swbad
if [ ! -e swbad ]; then ok "a refused sweep writes nothing"; else bad "a refused sweep writes nothing" "swbad exists"; fi
expect "sweep beyond the cores exits 2" 2 "allowed --jobs from 1 to" -- "$HTMSPH" sweep tiny_sweep.toml --out sw --jobs "$(($(nproc) + 1))"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  expect "plot_sweep draws a summary against two axes" 0 "wrote sw/T.png" -- /usr/bin/python3 "$SRC/tools/plot_sweep.py" sw/sweep.csv sw/T.png --y T_centre --x initial.temperature --by materials.rock.poisson_ratio
  expect "plot_monitors draws every monitor's quantities" 0 "wrote run1/monitors.png: 3 quantities of 2 monitor\(s\)" -- /usr/bin/python3 "$SRC/tools/plot_monitors.py" run1 run1/monitors.png
  expect "plot_monitors takes a short name" 0 "wrote run1/uy.png: 1 quantities of 1 monitor\(s\)" -- /usr/bin/python3 "$SRC/tools/plot_monitors.py" run1/run.h5 run1/uy.png --monitor centre --quantity uy
  # a result file from before the units and the component names (columns ux, uy, T)
  expect "plot_monitors reads an older file's short names" 0 "wrote old.png: 2 quantities of 1 monitor\(s\)" -- /usr/bin/python3 "$SRC/tools/plot_monitors.py" "$SRC/tests/fuzz/corpus/result/small_block.h5" old.png --monitor centre --quantity u_x --quantity T
  expect "plot_monitors: an unknown monitor exits 2" 2 "has no monitor 'crown' \(it has: centre, profile\)" -- /usr/bin/python3 "$SRC/tools/plot_monitors.py" run1 x.png --monitor crown
fi
expect "tools/cases without arguments exits 2" 2 "tools/cases run OUT" -- bash "$SRC/tools/cases"
expect "tools/cases report without results exits 2" 2 "no result file \(run 'tools/cases run" -- bash "$SRC/tools/cases" report no_cases
expect "tools/cases with an unknown option exits 2" 2 "unknown option '--fast' \(allowed: --quick\)" -- bash "$SRC/tools/cases" no_cases --fast

# Checkpoints and resume (docs/CHECKPOINT.md): a run killed with SIGKILL midway and resumed
# gives bitwise the frames, monitors and links of an uninterrupted run; SIGTERM stops a run
# with a checkpoint and exit 3; bad resumes exit 2 naming the file.
roadway="$SRC/scenarios/roadway_excavation.toml"
ck_sets=(--set "stage[0].steps=20" --set "stage[2].steps=200" --set "stage[2].relief_steps=80"
         --set output.every=25 --set "discretisation.spacing=0.4 m" --set "monitor[0].every=5")
same_results() {  # NAME DIR_A DIR_B
  local g diffs=""
  for g in /frames /monitors /links /particles; do
    h5diff "$2/run.h5" "$3/run.h5" "$g" "$g" >/dev/null 2>&1 || diffs="$diffs $g"
  done
  for f in "$2"/monitors/*.csv; do
    cmp -s "$f" "$3/monitors/$(basename "$f")" || diffs="$diffs $(basename "$f")"
  done
  if [ -z "$diffs" ]; then ok "$1"; else bad "$1" "differs:$diffs"; fi
}
# wait_for_checkpoint DIR STEP PID: until DIR holds a checkpoint of at least STEP (or PID ends)
wait_for_checkpoint() {
  local i f
  for i in $(seq 1 600); do
    for f in "$1"/checkpoints/ckpt_*.h5; do
      [ -e "$f" ] || continue
      f=${f##*/ckpt_}; f=${f%.h5}
      [ "$((10#$f))" -ge "$2" ] && return 0
    done
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.05
  done
  return 1
}
if command -v h5diff >/dev/null; then
  expect "uninterrupted reference run" 0 "wrote ck_ref/run.h5" -- "$HTMSPH" run "$roadway" --out ck_ref --threads 2 "${ck_sets[@]}"

  "$HTMSPH" run "$roadway" --out ck_kill --threads 1 --quiet "${ck_sets[@]}" --set checkpoint.every_steps=10 --set checkpoint.keep=2 &
  pid=$!
  if wait_for_checkpoint ck_kill 90 "$pid"; then
    kill -KILL "$pid"
    wait "$pid" 2>/dev/null
    killed_at=$(ls ck_kill/checkpoints | tail -1)
    expect "resume after SIGKILL ($killed_at)" 0 "resuming from ck_kill/checkpoints/ckpt_" -- "$HTMSPH" run --resume ck_kill --threads 2
    same_results "SIGKILL + resume gives the uninterrupted frames, monitors and links bitwise" ck_ref ck_kill
  else
    wait "$pid" 2>/dev/null
    bad "SIGKILL + resume" "the run ended before its checkpoint at step 90"
  fi

  # Killed before its first checkpoint (the default interval is 10 minutes of wall-clock
  # time): --resume starts it again from the scene its run.h5 holds, with a notice.
  "$HTMSPH" run "$roadway" --out ck_none --threads 1 --quiet "${ck_sets[@]}" &
  pid=$!
  for i in $(seq 1 200); do [ -s ck_none/run.h5 ] && break; sleep 0.05; done
  sleep 0.2
  if kill -KILL "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null
    expect "resume without a checkpoint starts again from the stored scene" 0 "ck_none/checkpoints: no checkpoint to resume from; the run starts again from step 0 with the scene stored in ck_none/run.h5" -- "$HTMSPH" run --resume ck_none --threads 2
    same_results "a run started again by --resume gives the uninterrupted results bitwise" ck_ref ck_none
    if [ -z "$(ls ck_none/checkpoints 2>/dev/null)" ]; then
      ok "a finished run leaves no default checkpoint behind"
    else
      bad "a finished run leaves no default checkpoint behind" "$(ls ck_none/checkpoints)"
    fi
    expect "resume of a finished run exits 2, leaving it as it is" 2 "ck_none/run.h5: the run finished \(step [0-9]+\); nothing to resume" -- "$HTMSPH" run --resume ck_none
  else
    wait "$pid" 2>/dev/null
    bad "resume without a checkpoint" "the run ended before it was killed"
  fi

  "$HTMSPH" run "$roadway" --out ck_term --threads 2 --quiet "${ck_sets[@]}" --set checkpoint.every_steps=50 2>term.log &
  pid=$!
  if wait_for_checkpoint ck_term 50 "$pid"; then
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    if [ "$rc" -eq 3 ] && grep -q "stopped by signal 15 at step [0-9]*; wrote ck_term/checkpoints/ckpt_[0-9]*\.h5.*continue with: htmsph run --resume ck_term" term.log; then
      ok "SIGTERM exits 3 and says how to continue"
    else
      bad "SIGTERM exits 3 and says how to continue" "exit code $rc" "$(cat term.log)"
    fi
    newest=$(ls ck_term/checkpoints | tail -1)  # the signal came after step 50's checkpoint
    if [ "$newest" \> "ckpt_000000000050.h5" ]; then
      ok "SIGTERM wrote a checkpoint ($newest)"
    else
      bad "SIGTERM wrote a checkpoint" "newest is $newest"
    fi
    expect "resume after SIGTERM" 0 "wrote ck_term/run.h5" -- "$HTMSPH" run "$roadway" --resume ck_term --threads 1 "${ck_sets[@]}"
    same_results "SIGTERM + resume gives the uninterrupted results bitwise" ck_ref ck_term
  else
    wait "$pid" 2>/dev/null
    bad "SIGTERM" "no checkpoint at step 50"
  fi

  # SIGINT (Ctrl-C) does the same. A shell starts background jobs ignoring SIGINT, which
  # htmsph keeps; python3 starts it with the default action instead.
  /usr/bin/python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execv(sys.argv[1], sys.argv[1:])' \
    "$HTMSPH" run "$roadway" --out ck_int --threads 2 --quiet "${ck_sets[@]}" --set checkpoint.every_steps=20 2>int.log &
  pid=$!
  if wait_for_checkpoint ck_int 20 "$pid"; then
    kill -INT "$pid"
    wait "$pid"
    rc=$?
    newest=$(ls ck_int/checkpoints | tail -1)
    if [ "$rc" -eq 3 ] && [ "$newest" \> "ckpt_000000000020.h5" ] && grep -q "stopped by signal 2" int.log; then
      ok "SIGINT writes a checkpoint ($newest) and exits 3"
    else
      bad "SIGINT writes a checkpoint and exits 3" "exit code $rc, newest $newest" "$(cat int.log)"
    fi
  else
    wait "$pid" 2>/dev/null
    bad "SIGINT" "no checkpoint at step 20"
  fi

  # A damaged newest checkpoint falls back to the one before, with a warning.
  cp -r ck_term ck_dmg
  ls ck_dmg/checkpoints | sort | tail -1 | while read -r f; do
    printf 'garbage%.0s' $(seq 1 2000) | dd of="ck_dmg/checkpoints/$f" bs=1 seek=20000 conv=notrunc 2>/dev/null
  done
  expect "damaged newest checkpoint: warning and fallback" 0 "warning: .*ckpt_[0-9]+\.h5: damaged checkpoint.*skipped" -- "$HTMSPH" run --resume ck_dmg --threads 2
  same_results "fallback resume gives the uninterrupted results bitwise" ck_ref ck_dmg

  # Bad resumes: exit 2, the file named, nothing written.
  expect "resume a changed scene exits 2" 2 "ckpt_[0-9]+\.h5: the scene differs from the one this checkpoint was written with" -- "$HTMSPH" run "$roadway" --resume ck_term "${ck_sets[@]}" --set "stage[2].steps=201"
  expect "resume may change [checkpoint]" 0 "wrote ck_term/run.h5" -- "$HTMSPH" run --resume ck_term --set checkpoint.keep=5
  expect "resume a finished run without checkpoints exits 2" 2 "run1/run.h5: the run finished \(step 120\); nothing to resume" -- "$HTMSPH" run --resume run1
  mkdir -p empty_run
  expect "resume a directory with neither checkpoint nor run.h5 exits 2" 2 "empty_run/checkpoints: no checkpoint to resume from" -- "$HTMSPH" run --resume empty_run
  mkdir -p ck_foreign/checkpoints && cp run1/run.h5 ck_foreign/checkpoints/ckpt_000000000010.h5
  expect "resume a foreign HDF5 file exits 2" 2 "ckpt_000000000010.h5: not an htmsph checkpoint" -- "$HTMSPH" run --resume ck_foreign
  expect "resume a missing directory exits 2" 2 "nowhere: no such run directory" -- "$HTMSPH" run --resume nowhere
  expect "--resume with --out exits 2" 2 "--out cannot be given with it" -- "$HTMSPH" run --resume ck_term --out x
else
  echo "skip   checkpoint tests (no h5diff)"
fi

# validate: one quick case passes (0), a tolerance it cannot meet fails (1), bad options (2).
expect "validate --help" 0 "--case NAME" -- "$HTMSPH" validate --help
expect "validate a quick case exits 0" 0 "conduction_erfc +T .* pass" -- "$HTMSPH" validate --quick --case conduction_erfc --csv val.csv --quiet
if head -1 val.csv | grep -q '^case,field,size,l2_rel,max_rel,norm,tolerance,bound,pass,wall_s,particles$' &&
   [ "$(wc -l <val.csv)" -eq 3 ]; then  # the header and conduction_erfc's two rows
  ok "validate --csv writes the table"
else
  bad "validate --csv writes the table" "$(cat val.csv)"
fi
expect "validate a failing tolerance exits 1" 1 "FAIL" -- "$HTMSPH" validate --quick --case conduction_erfc --tolerance-factor 0.01 --quiet
expect "validate an unknown case exits 2" 2 "--case: found 'kirsh'; allowed: conduction_erfc, .*kirsch" -- "$HTMSPH" validate --quick --case kirsh
expect "validate with a file argument exits 2" 2 "validate: takes no file argument" -- "$HTMSPH" validate "$scene"
expect "validate bad --tolerance-factor exits 2" 2 "allowed: a number in" -- "$HTMSPH" validate --tolerance-factor -1
expect "--quick outside validate exits 2" 2 "options of validate" -- "$HTMSPH" run "$scene" --quick
# validate --convergence: the CSV files of a small study (0), a bad --out or --case (2).
expect "validate --convergence --quick writes the CSV" 0 "patch_test +default" -- "$HTMSPH" validate --convergence --quick --case patch_test --out conv_out --quiet
if head -1 conv_out/convergence.csv | grep -q '^case,method,dx,particles,field,l2,max,wall_s$' &&
   [ "$(wc -l <conv_out/convergence.csv)" -eq 5 ] &&
   head -1 conv_out/orders.csv | grep -q '^case,method,field,order_l2,order_max,points,finest_l2,wall_s$'; then
  ok "validate --convergence writes convergence.csv and orders.csv"
else
  bad "validate --convergence writes convergence.csv and orders.csv" "$(cat conv_out/convergence.csv)"
fi
touch conv_file
expect "validate --convergence --out a file exits 2" 2 "--out: 'conv_file' is a file; allowed: a directory" -- "$HTMSPH" validate --convergence --out conv_file --case patch_test
expect "validate --convergence an unknown case exits 2" 2 "--case: found 'patch'; allowed: conduction_erfc, " -- "$HTMSPH" validate --convergence --case patch --out conv_out
expect "validate --out without --convergence exits 2" 2 "with --convergence: --out DIR" -- "$HTMSPH" validate --out conv_out
expect "validate --convergence with --csv exits 2" 2 "--csv and --tolerance-factor are options of the table run" -- "$HTMSPH" validate --convergence --csv x.csv
expect "validate --stability writes stability.csv" 0 "mechanics_explicit +default" -- "$HTMSPH" validate --stability --case default --out stab_out --quiet
if head -1 stab_out/stability.csv | grep -q '^case,method,predicted_dt,largest_stable_dt,ratio,fails_by,wall_s$'; then
  ok "validate --stability CSV header"
else
  bad "validate --stability CSV header" "$(cat stab_out/stability.csv)"
fi
expect "validate --stability an unknown method exits 2" 2 "allowed \(with --stability\): mechanics_explicit, heat_explicit, seepage_explicit .* a method: default, nu_0.4" -- "$HTMSPH" validate --stability --case nu_0.6
expect "validate --stability with --convergence exits 2" 2 "separate studies" -- "$HTMSPH" validate --stability --convergence

# Bad input catalogue (docs/ROBUSTNESS.md): output that cannot be written, a full disk,
# truncated files given to --resume.
expect "roadway outside the domain exits 2" 2 "key 'domain\.hole\[0\]\.centre': found a hole reaching x in \[-3, 3\], y in \[30, 35\]" -- "$HTMSPH" run "$SRC/scenarios/roadway_excavation.toml" --set "domain.hole[0].centre=[0.0, 30.0]" --out rw_out
touch not_a_dir
expect "--out a regular file exits 2 naming it" 2 "htmsph run: --out not_a_dir: exists and is not a directory; allowed: a directory this user can create and write" -- "$HTMSPH" run "$scene" --out not_a_dir --quiet
expect "--out below a regular file exits 2 naming it" 2 "--out not_a_dir/run: cannot create it \(Not a directory\)" -- "$HTMSPH" run "$scene" --out not_a_dir/run --quiet
expect "sweep --out below a regular file exits 2 naming it" 2 "htmsph sweep: --out not_a_dir/sweep: cannot create it" -- "$HTMSPH" sweep tiny_sweep.toml --out not_a_dir/sweep --quiet
expect "a directory as the scene exits 2 naming it" 2 "run1: a directory, not a scene file; allowed a scene file \(TOML\)" -- "$HTMSPH" run run1 --out dir_scene --quiet
expect "a directory as the sweep file exits 2 naming it" 2 "run1: a directory, not a sweep file" -- "$HTMSPH" sweep run1 --out dir_sweep --quiet
expect "run under mpirun with 2 ranks exits 2 pointing to sweep" 2 "started by mpirun with 2 ranks.*htmsph sweep SWEEP.toml" -- env OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0 "$HTMSPH" run "$scene" --out mpi_run --quiet
if [ ! -e mpi_run/run.h5 ]; then ok "run under mpirun writes nothing"; else bad "run under mpirun writes nothing" "mpi_run/run.h5 exists"; fi
cores=$(nproc)
expect "more threads than cores warns, runs" 0 "warning: --threads $((cores + 1)) on a machine with $cores cores" -- "$HTMSPH" run "$scene" --out many_threads --threads $((cores + 1)) --quiet
# A full disk mid-run: a 1 MiB tmpfs where this runs as root and may mount, else a file-size
# limit (ulimit -f, SIGXFSZ ignored: writes past it fail with EFBIG as a full disk's with
# ENOSPC). The run exits 1 naming the file and the reason; the frames so far stay readable.
if [ "$(id -u)" -eq 0 ] && mkdir -p tiny && mount -t tmpfs -o size=1m tmpfs tiny 2>/dev/null; then
  expect "a full disk mid-run exits 1 naming the file and the reason" 1 "tiny/run/run\.(h5|xdmf\.tmp): cannot write.*No space left on device" -- "$HTMSPH" run "$scene" --out tiny/run --quiet --set output.every=1
  full=tiny/run
else
  expect "a write failure mid-run (ulimit -f) exits 1 naming the file and the reason" 1 "fsz/run\.h5: cannot write /frames/[0-9]+: File too large" -- bash -c 'trap "" XFSZ; ulimit -f 1024; exec "$@"' sh "$HTMSPH" run "$scene" --out fsz --quiet --set output.every=1
  full=fsz
fi
expect "the frames written before the disk filled stay readable" 0 "frames: +[1-9][0-9]" -- "$HTMSPH" info "$full/run.h5"
if h5dump -d /frames/000000/T "$full/run.h5" >/dev/null 2>&1 && [ ! -e "$full/run.xdmf.tmp" ]; then
  ok "first frame reads back after the disk filled, no temporary left"
else
  bad "first frame reads back after the disk filled, no temporary left" "$(ls "$full")"
fi
mountpoint -q tiny 2>/dev/null && umount tiny
if [ -d ck_term ]; then
  cp -r ck_term ck_cut
  for f in ck_cut/checkpoints/ckpt_*.h5; do truncate -s 3000 "$f"; done
  expect "resume with every checkpoint truncated exits 2 naming each" 2 "ck_cut/checkpoints/ckpt_[0-9]+\.h5: damaged checkpoint: cannot open it \(truncated file" -- "$HTMSPH" run --resume ck_cut
  cp -r ck_term ck_h5cut
  truncate -s 5000 ck_h5cut/run.h5
  expect "resume with a truncated run.h5 exits 2 naming it" 2 "ck_h5cut/run\.h5: " -- "$HTMSPH" run --resume ck_h5cut
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
