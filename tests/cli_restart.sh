#!/usr/bin/env bash
# Restart and interrupt: a run restarted from a checkpoint writes the same
# history.csv, byte for byte, as the uninterrupted run; SIGINT leaves a loadable
# checkpoint and a history that ends at it.
set -u
bin="$1"; src="$2"; work="$3"
study="$src/tests/data/free_roll_delta_small.toml"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$bin" run "$study" --out "$work/full" > /dev/null || fail "uninterrupted run"
[ -f "$work/full/checkpoints/t0.3000.ckpt" ] || fail "no checkpoint at t = 0.3"
"$bin" run "$study" --restart "$work/full/checkpoints/t0.3000.ckpt" --out "$work/restarted" > /dev/null || fail "restart"
cmp -s "$work/full/history.csv" "$work/restarted/history.csv" || fail "restarted history differs"
echo "ok: restart from t = 0.3 reproduces history.csv byte for byte ($(wc -l < "$work/full/history.csv") rows)"

# Interrupt a long run, then continue it and compare with an uninterrupted run.
"$bin" run "$study" --set time.t_end=500 --set 'output.checkpoints=[]' --out "$work/long" > /dev/null 2> "$work/long.err" &
pid=$!
for _ in $(seq 1 100); do
  sleep 0.2
  [ -d "$work/long" ] && break
done
sleep 2
# A background job starts with SIGINT ignored until the run installs its handler,
# so signal until the run stops (slow builds may still be in the steady start).
for _ in $(seq 1 120); do
  kill -INT "$pid" 2> /dev/null || break
  sleep 1
done
wait "$pid"; rc=$?
[ "$rc" -eq 130 ] || fail "interrupted run exited with $rc: $(cat "$work/long.err")"
ck="$work/long/checkpoints/interrupted.ckpt"
[ -f "$ck" ] || fail "no checkpoint after SIGINT"
[ -f "$work/long/summary.json" ] && fail "summary.json written by an interrupted run"
t_last=$(tail -n 1 "$work/long/history.csv" | cut -d, -f1)
t_more=$(python3 -c "print(round($t_last + 0.05, 6))")
echo "interrupted at t = $t_last"
"$bin" run "$study" --set time.t_end="$t_more" --set "output.checkpoints=[]" --restart "$ck" --out "$work/cont" > /dev/null || fail "restart after SIGINT"
"$bin" run "$study" --set time.t_end="$t_more" --set 'output.checkpoints=[]' --out "$work/ref" > /dev/null || fail "reference run"
cmp -s "$work/cont/history.csv" "$work/ref/history.csv" || fail "history after SIGINT and restart differs"
echo "ok: SIGINT checkpoint at t = $t_last continues bit for bit to t = $t_more"

# SIGTERM (a scheduler's time limit) is treated as SIGINT: checkpoint, history, exit 130.
"$bin" run "$study" --set time.t_end=500 --set 'output.checkpoints=[]' --out "$work/term" > /dev/null 2> "$work/term.err" &
pid=$!
for _ in $(seq 1 100); do sleep 0.2; [ -d "$work/term" ] && break; done
sleep 2
for _ in $(seq 1 120); do kill -TERM "$pid" 2> /dev/null || break; sleep 1; done
wait "$pid"; rc=$?
[ "$rc" -eq 130 ] || fail "SIGTERM: exit $rc: $(cat "$work/term.err")"
[ -f "$work/term/checkpoints/interrupted.ckpt" ] || fail "no checkpoint after SIGTERM"
grep -q "terminated at t" "$work/term.err" || fail "SIGTERM message: $(cat "$work/term.err")"
ls -a "$work/term" | grep -q staging && fail "staging folder left after SIGTERM"
echo "ok: SIGTERM leaves a checkpoint and the history"

# A staging folder of a process that no longer exists is removed by the next run.
mkdir -p "$work/stale/.staging-999999999"
"$bin" run "$study" --set time.t_end=0.05 --set "output.checkpoints=[]" --out "$work/stale" > /dev/null || fail "run into a folder with a stale staging folder"
[ -d "$work/stale/.staging-999999999" ] && fail "stale staging folder kept"
echo "ok: stale staging folder removed"

# Periodic checkpoints: every 25 steps the file is replaced; it restarts bit for bit.
"$bin" run "$study" --set output.checkpoint_every_steps=25 --out "$work/periodic" > /dev/null || fail "periodic run"
[ -f "$work/periodic/checkpoints/periodic.ckpt" ] || fail "no periodic checkpoint"
"$bin" run "$study" --restart "$work/periodic/checkpoints/periodic.ckpt" --out "$work/periodic_restart" > /dev/null || fail "restart from the periodic checkpoint"
cmp -s "$work/full/history.csv" "$work/periodic_restart/history.csv" || fail "restart from the periodic checkpoint differs"
echo "ok: periodic checkpoint (step 50) restarts bit for bit"
