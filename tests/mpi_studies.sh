#!/usr/bin/env bash
# Sweeps and tuning studies on MPI ranks (ranks oversubscribed on one machine):
# the same sweep table on 1, 2, 3 and 4 ranks as the threaded sweep; the same tuning
# best on 1, 2 and 4 ranks as the threaded study (coupled; multi-fidelity on 2); a sweep whose
# rank is killed midway resumes under a new mpirun with no run repeated and the
# same table; a diverged run on a rank is a failed run and the sweep goes on; the
# verbs that do not use ranks refuse mpirun with one line.
set -u
bin="$1"; src="$2"; work="$3"; mpirun="$4"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# Open MPI refuses root without these (CI runs as root); one core a rank is not required.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# A sanitizer build: ASan and UBSan check the ranks, but not for leaks.  Open MPI keeps
# what MPI_Init allocates to the end, in stacks the leak checker cannot name.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# Loopback only: no network interface is needed on one machine.
export OMPI_MCA_btl=self,vader
mpi() { local n=$1; shift; "$mpirun" -np "$n" "$bin" "$@"; }
sweep="$src/tests/data/sweep_small.toml"

# 1. The same table on the threads and on 1, 2 and 3 ranks.
"$bin" sweep "$sweep" --out "$work/threads" > /dev/null 2> "$work/threads.err" || fail "threaded sweep: $(cat "$work/threads.err")"
for n in 1 2 3 4; do
  mpi $n sweep "$sweep" --out "$work/ranks$n" > "$work/ranks$n.out" 2> "$work/ranks$n.err" ||
    fail "sweep on $n ranks: $(tail -5 "$work/ranks$n.err")"
  cmp -s "$work/threads/sweep.csv" "$work/ranks$n/sweep.csv" || fail "the table on $n ranks differs"
  python3 - "$work/ranks$n" "$n" <<'PY' || exit 1
import json, os, sys
d, n = sys.argv[1], int(sys.argv[2])
s = json.load(open(os.path.join(d, "summary.json")))
assert s["ranks"] == n and s["parallel"] == n, (s["ranks"], s["parallel"])
tags = [json.loads(l)["tag"] for l in open(os.path.join(d, "journal.jsonl"))]
assert len(tags) == 6 and len(set(tags)) == 6, tags
PY
  grep -q "sweep table, runs and plots in" "$work/ranks$n.out" || fail "no report on $n ranks"
  [ "$(grep -c "sweep table" "$work/ranks$n.out")" -eq 1 ] || fail "more than one rank reported on $n ranks"
done
echo "ok: the same sweep table on the threads and on 1, 2, 3, 4 ranks"

# 2. A rank killed midway (the job ends), then resumed on 2 ranks.
slow=(--set time.t_end=40)  # five times as long a run, so that the kill lands midway
"$bin" sweep "$sweep" --out "$work/slow_whole" "${slow[@]}" > /dev/null 2>&1 || fail "the uninterrupted slow sweep"
mpi 2 sweep "$sweep" --out "$work/part" "${slow[@]}" > /dev/null 2> "$work/part.err" &
job=$!
for _ in $(seq 1 1200); do
  n=$(cat "$work/part/journal.jsonl" 2> /dev/null | wc -l)
  [ "$n" -ge 1 ] && break
  sleep 0.05
done
# The rank above 0: its environment names its rank.
victim=""
for p in $(pgrep -f -- "--out $work/part"); do
  tr '\0' '\n' < "/proc/$p/environ" 2> /dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && victim=$p
done
[ -n "$victim" ] || fail "rank 1 not found"
kill -9 "$victim"
wait "$job"
rc=$?
[ $rc -ne 0 ] || fail "the job whose rank was killed exited 0"
killed_at=$(wc -l < "$work/part/journal.jsonl")
[ "$killed_at" -lt 6 ] || fail "the sweep finished before its rank was killed"
mpi 2 sweep "$sweep" --out "$work/part" "${slow[@]}" > /dev/null 2>&1 && fail "an existing journal was overwritten without --resume"
mpi 2 sweep "$sweep" --out "$work/part" "${slow[@]}" --resume > /dev/null 2> "$work/resume.err" ||
  fail "resume: $(tail -5 "$work/resume.err")"
python3 - "$work/slow_whole" "$work/part" "$killed_at" <<'PY' || exit 1
import json, os, sys
tags = [json.loads(l)["tag"] for l in open(os.path.join(sys.argv[2], "journal.jsonl"))]
assert len(tags) == 6 and len(set(tags)) == 6, "a run was redone: %s" % tags
s = json.load(open(os.path.join(sys.argv[2], "summary.json")))
assert s["runs_reused_from_journal"] == int(sys.argv[3]), s["runs_reused_from_journal"]
a = open(os.path.join(sys.argv[1], "sweep.csv")).read()
b = open(os.path.join(sys.argv[2], "sweep.csv")).read()
assert a == b, "the resumed table differs"
print("ok: rank 1 killed after %s runs (exit %s); resumed on 2 ranks, none redone, the same table" % (sys.argv[3], "non-zero"))
PY

# 3. A run that diverges on a rank is a failed run; the others finish.
cat > "$work/diverge.toml" <<EOF
[sweep]
study = "$src/tests/data/forced_roll_small.toml"
columns = ["Cr_thetadot"]
[[sweep.vary]]
key = "motion.amplitude_deg"
values = [2.0, 80.0, 3.0]
EOF
mpi 2 sweep "$work/diverge.toml" --out "$work/diverge" > /dev/null 2> "$work/diverge.err" || fail "diverging sweep: $(tail -3 "$work/diverge.err")"
python3 - "$work/diverge" <<'PY' || exit 1
import csv, json, os, sys
rows = list(csv.DictReader(open(os.path.join(sys.argv[1], "sweep.csv"))))
assert [r["status"] for r in rows] == ["ok", "failed", "ok"], [r["status"] for r in rows]
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
assert s["runs_failed"] == 1
assert "diverged" in s["table"][1]["message"], s["table"][1]
print("ok: the diverged run on a rank is failed (%s), the sweep went on" % s["table"][1]["message"][:40])
PY
grep -q "1 of 3 runs failed" "$work/diverge.err" || fail "no warning of the failed run: $(cat "$work/diverge.err")"

# 4. Tuning on 2 ranks: the same best as the threaded study.
study="$src/tests/data/tune_small.toml"
compare_tune() {  # label, ranks, then options
  local label=$1 n=$2; shift 2
  [ -e "$work/tune_$label" ] || "$bin" tune "$study" --out "$work/tune_$label" "$@" > /dev/null 2> "$work/tune_$label.err" ||
    fail "threaded tune $label: $(tail -3 "$work/tune_$label.err")"
  mpi $n tune "$study" --out "$work/tune_${label}_$n" "$@" > /dev/null 2> "$work/tune_${label}_$n.err" ||
    fail "tune $label on $n ranks: $(tail -3 "$work/tune_${label}_$n.err")"
  python3 - "$work/tune_$label" "$work/tune_${label}_$n" "$label" "$n" "${tune_tol:-0}" <<'PY' || exit 1
import json, os, sys
a = json.load(open(os.path.join(sys.argv[1], "summary.json")))
b = json.load(open(os.path.join(sys.argv[2], "summary.json")))
tol = float(sys.argv[5])  # relative, in the objectives: 0 is the same bits
same = lambda x, y: abs(x - y) <= tol * max(abs(x), abs(y))
assert b["ranks"] == int(sys.argv[4]), b["ranks"]
assert a["best"] == b["best"], (a["best"], b["best"])
assert same(a["objective"], b["objective"]) and a["evaluations"] == b["evaluations"], (a["objective"], b["objective"])
ka = sorted((json.loads(l)["tag"], tuple(json.loads(l)["x"]), json.loads(l)["objective"]) for l in open(os.path.join(sys.argv[1], "journal.jsonl")))
kb = sorted((json.loads(l)["tag"], tuple(json.loads(l)["x"]), json.loads(l)["objective"]) for l in open(os.path.join(sys.argv[2], "journal.jsonl")))
assert [k[:2] for k in ka] == [k[:2] for k in kb] and all(same(x[2], y[2]) for x, y in zip(ka, kb)), "the evaluations differ"
print("ok: tune %s on %s ranks: best %s, objective %.6f, %d evaluations, as threaded" % (sys.argv[3], sys.argv[4], b["best"]["tag"], b["objective"], b["evaluations"]))
PY
}
for n in 1 2 4; do compare_tune coupled $n --set tune.fidelity=coupled --set tune.max_evaluations=5; done
compare_tune multi 2
# A harmonic-balance tuning study (each law scored on its limit cycle): no start
# checkpoint to share, the same evaluations on two ranks (one thread each) as threaded
# (two), bit for bit: the Anderson acceleration's sums are formed in fixed chunks in the
# same order on any team.  At Kd -0.3 this grid's wing has no cycle (scored 0, the wing
# at rest).
study="$src/studies/tune_rock_feedback_hb.toml"
compare_tune hb 2 --set grid.ni=32 --set grid.nj=32 --set solver.harmonics=1 --set solver.impose_symmetry=false \
  --set solver.harmonic_balance_drop=5 --set 'tune.bounds={kp = [0.0, 0.0], kd = [-0.3, 0.0]}' --set tune.max_evaluations=2

# 5. The verbs that do not use ranks refuse mpirun, with one line from rank 0.
mpi 2 run "$src/tests/data/forced_roll_small.toml" --out "$work/run2" > /dev/null 2> "$work/run2.err" && fail "run under mpirun exited 0"
grep -q "only sweep and tune run on MPI ranks" "$work/run2.err" || fail "run under mpirun: $(cat "$work/run2.err")"
[ ! -e "$work/run2" ] || fail "run under mpirun wrote output"
# A bad sweep file under mpirun: rank 0's one line, no rank left waiting.
printf '[sweep]\nstudy = "%s"\n' "$src/tests/data/forced_roll_small.toml" > "$work/bad.toml"
timeout 60 "$mpirun" -np 2 "$bin" sweep "$work/bad.toml" --out "$work/bad" > /dev/null 2> "$work/bad.err"
rc=$?
[ $rc -ne 124 ] || fail "a bad sweep file left the ranks waiting"
[ $rc -ne 0 ] || fail "a bad sweep file exited 0"
[ "$(grep -c "nothing varies" "$work/bad.err")" -eq 1 ] || fail "bad sweep under mpirun: $(cat "$work/bad.err")"
echo "mpi_studies ok"
