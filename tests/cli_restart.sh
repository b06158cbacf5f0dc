#!/usr/bin/env bash
# Restarts and interrupts that never lose or mix results:
# - a restart from a checkpoint writes the same history.csv, byte for byte, as the
#   uninterrupted run;
# - the line an interrupted run prints is a complete command: run as printed it
#   continues the same study (its --set overrides included) into the same folder,
#   and the history equals the uninterrupted run's byte for byte;
# - a key that would change the solution already computed is refused on restart;
# - SIGINT, SIGTERM, a divergence and a failed write on a re-run leave the finished
#   result's files byte for byte as they were (the partial run in DIR.partial);
# - the threads a run uses change its cost, never its history.
set -u
bin="$1"; src="$2"; work="$3"
study="$src/tests/data/free_roll_delta_small.toml"
rm -rf "$work"; mkdir -p "$work"
cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
digest() { (cd "$1" && find . -type f | sort | xargs sha1sum); }
# Signal a background run until it stops (it ignores SIGINT until its handler is in).
stop_run() {  # pid signal
  for _ in $(seq 1 120); do kill "-$2" "$1" 2> /dev/null || break; sleep 0.5; done
  wait "$1"
}

"$bin" run "$study" --out full > /dev/null || fail "uninterrupted run"
[ -f full/checkpoints/t0.3000.ckpt ] || fail "no checkpoint at t = 0.3"
[ -f full/study.toml ] || fail "no study.toml"
"$bin" run "$study" --restart full/checkpoints/t0.3000.ckpt --out restarted > /dev/null || fail "restart"
cmp -s full/history.csv restarted/history.csv || fail "restarted history differs"
echo "ok: restart from t = 0.3 reproduces history.csv byte for byte ($(wc -l < full/history.csv) rows)"
"$bin" run full/study.toml --out again > /dev/null || fail "run of study.toml"
cmp -s full/history.csv again/history.csv || fail "the run of study.toml differs"
echo "ok: the run folder's study.toml runs the same history byte for byte"

# 1. An interrupted run with an override, continued by the printed line alone.
long=(--set time.t_end=200 --set dynamics.damping=0.01 --set 'output.checkpoints=[50]')
"$bin" run "$study" "${long[@]}" --out long > /dev/null 2> long.err &
pid=$!
sleep 2
stop_run "$pid" INT; rc=$?
[ "$rc" -eq 130 ] || fail "interrupted run exited with $rc: $(cat long.err)"
[ -e long ] && fail "an interrupted run made its result folder"
[ -f long.partial/checkpoints/interrupted.ckpt ] || fail "no checkpoint in long.partial after SIGINT"
[ -f long.partial/summary.json ] && fail "summary.json written by an interrupted run"
line=$(grep -o "continue with: .*" long.err | sed 's/^continue with: //')
[ -n "$line" ] || fail "no continue line: $(cat long.err)"
echo "interrupted: $(cat long.err)"
(cd / && eval "$line") > cont.out 2> cont.err || fail "the printed continue line failed: $(cat cont.err)"
[ -f long/history.csv ] || fail "the continued run did not write long/"
[ -e long.partial ] && fail "long.partial left after the run finished"
[ -e long/checkpoints/interrupted.ckpt ] && fail "stale interrupt checkpoint left"
grep -q '^damping = 0.01$' long/study.toml || fail "the continued run lost --set dynamics.damping=0.01"
"$bin" run "$study" "${long[@]}" --out ref > /dev/null || fail "reference run"
cmp -s long/history.csv ref/history.csv || fail "history after SIGINT and the printed restart differs"
python3 - long/summary.json <<'PY' || fail "summary of the pieces"
import json, sys
s = json.load(open(sys.argv[1]))
p = s["pieces"]
assert len(p) == 2 and s["steps"] == 20000 == sum(x["steps"] for x in p), s
assert abs(s["wall_s"] - sum(x["wall_s"] for x in p)) < 1e-9 and p[1]["t_start"] == p[0]["t_end"], s
print("ok: summary counts both pieces: steps %d (%d + %d), wall %.2f s" % (s["steps"], p[0]["steps"], p[1]["steps"], s["wall_s"]))
PY
echo "ok: the printed line continued the study with its override into long/, byte for byte as uninterrupted"

# 2. A restart may change only what leaves the computed solution as it is.
"$bin" run --restart long/checkpoints/t50.0000.ckpt --set dynamics.damping=0.02 --out bad > /dev/null 2> bad.err &&
  fail "a changed physics key was accepted on restart"
grep -q "dynamics.damping: the checkpoint's study has 0.01, this one 0.02" bad.err || fail "refusal message: $(cat bad.err)"
[ "$(wc -l < bad.err)" -eq 1 ] || fail "refusal not one line: $(cat bad.err)"
echo "ok: refused: $(cat bad.err)"
"$bin" run "$study" --restart long/checkpoints/t50.0000.ckpt --set dynamics.damping=0.01 --set grid.ni=20 --out bad > /dev/null 2> bad.err &&
  fail "a changed grid was accepted on restart"
grep -q "grid.ni" bad.err || fail "grid refusal: $(cat bad.err)"
"$bin" run --restart long/checkpoints/t50.0000.ckpt --set time.t_end=50.5 --set output.vtk=true --out short > /dev/null ||
  fail "t_end and outputs may change on restart"
cmp -s <(head -n "$(wc -l < short/history.csv)" long/history.csv) short/history.csv || fail "shortened restart differs"
echo "ok: time.t_end and output.* may change on restart"

# 3. Finished results survive SIGINT, SIGTERM, a divergence and a failed write of a re-run.
before=$(digest long)
for sig in INT TERM; do
  rm -rf long.partial
  "$bin" run --restart long/checkpoints/t50.0000.ckpt --out long > /dev/null 2> rerun.err &
  pid=$!
  sleep 1
  stop_run "$pid" "$sig"; rc=$?
  [ "$rc" -eq 130 ] || fail "SIG$sig on a re-run: exit $rc: $(cat rerun.err)"
  [ "$(digest long)" = "$before" ] || fail "SIG$sig on a re-run changed the finished result"
  [ -f long.partial/checkpoints/interrupted.ckpt ] || fail "SIG$sig: no checkpoint in long.partial"
  echo "ok: SIG$sig on a re-run leaves long/ byte for byte; $(grep -o 'the partial history.*untouched)' rerun.err)"
done
# A new run into the folder is refused while long.partial holds a run to continue.
"$bin" run "$study" --out long > /dev/null 2> refuse.err && fail "a new run replaced an unfinished one"
grep -q "holds an unfinished run; continue it with" refuse.err || fail "unfinished-run message: $(cat refuse.err)"
echo "ok: refused: $(cat refuse.err)"
rm -rf long.partial
"$bin" run "$study" --set solver.max_iters=3000 --set solver.cfl=5000 --set solver.cfl_ramp=0 --set solver.k4=0 \
  --set solver.implicit_dissipation=0 --set flow.mach=3 --set flow.alpha_deg=50 --out long > /dev/null 2> div.err &&
  fail "the run did not diverge"
grep -q "diverged" div.err || fail "divergence message: $(cat div.err)"
[ "$(digest long)" = "$before" ] || fail "a diverged re-run changed the finished result"
echo "ok: a diverged re-run leaves long/ byte for byte: $(cat div.err)"
rm -rf long.partial
# A full disk, simulated by a file-size limit: writes fail with the system's reason.
(trap '' XFSZ; ulimit -f 40; exec "$bin" run --restart long/checkpoints/t50.0000.ckpt --set output.progress_every_s=1e6 --out long) > /dev/null 2> full.err
rc=$?
[ "$rc" -eq 2 ] || fail "a failed write exited $rc: $(cat full.err)"
grep -q "File too large" full.err || fail "no system reason in: $(cat full.err)"
[ "$(wc -l < full.err)" -eq 1 ] || fail "failed write not one line: $(cat full.err)"
[ "$(digest long)" = "$before" ] || fail "a failed write changed the finished result"
find long.partial -name '*.tmp.*' | grep -q . && fail "half-written temporary files left"
echo "ok: a failed write is one line with the reason, leaves long/ as it was: $(cat full.err)"
rm -rf long.partial

# SIGTERM (a scheduler's time limit) is treated as SIGINT: checkpoint, history, exit 130.
"$bin" run "$study" --set time.t_end=500 --set 'output.checkpoints=[]' --out term > /dev/null 2> term.err &
pid=$!
sleep 2
stop_run "$pid" TERM; rc=$?
[ "$rc" -eq 130 ] || fail "SIGTERM: exit $rc: $(cat term.err)"
[ -f term.partial/checkpoints/interrupted.ckpt ] || fail "no checkpoint after SIGTERM"
grep -q "terminated at t" term.err || fail "SIGTERM message: $(cat term.err)"
echo "ok: SIGTERM leaves a checkpoint and the history"

# Periodic checkpoints: every 25 steps the file is replaced; it restarts bit for bit.
"$bin" run "$study" --set output.checkpoint_every_steps=25 --out periodic > /dev/null || fail "periodic run"
[ -f periodic/checkpoints/periodic.ckpt ] || fail "no periodic checkpoint"
"$bin" run "$study" --restart periodic/checkpoints/periodic.ckpt --out periodic_restart > /dev/null ||
  fail "restart from the periodic checkpoint"
cmp -s full/history.csv periodic_restart/history.csv || fail "restart from the periodic checkpoint differs"
echo "ok: periodic checkpoint (step 50) restarts bit for bit"

# Batch output: without a terminal, progress lines at output.progress_every_s and one
# plain result line.
"$bin" run "$study" --set time.t_end=40 --set output.progress_every_s=0.3 --out batch > batch.out 2> batch.err ||
  fail "batch run"
grep -q "wingrock: free_roll_delta_small unsteady .*about .* s left" batch.err || fail "no progress lines: $(cat batch.err)"
grep -q "^wingrock: result: " batch.out || fail "no result line"
echo "ok: batch progress ($(grep -c 'left$' batch.err) lines) and: $(grep '^wingrock: result' batch.out)"

# Threads: one, two (adaptive) and two fixed give the same history.
for t in 1 2; do OMP_NUM_THREADS=$t "$bin" run "$study" --out "threads$t" > /dev/null || fail "run on $t threads"; done
WINGROCK_ADAPTIVE_THREADS=0 OMP_NUM_THREADS=2 "$bin" run "$study" --out threads2f > /dev/null || fail "fixed team"
cmp -s threads1/history.csv threads2/history.csv && cmp -s threads1/history.csv threads2f/history.csv ||
  fail "the history depends on the threads"
grep -q '"max": 2' threads2/summary.json || fail "summary.json does not say the threads"
echo "ok: 1, 2 (adaptive) and 2 (fixed) threads give the same history"
