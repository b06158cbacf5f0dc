#!/usr/bin/env bash
# wingrock sweep: a 3 x 2 forced-roll sweep gives its table and plots; killed
# midway (SIGKILL) it resumes without redoing finished runs and gives the same
# table; bad sweep files end with one line before any run.
set -u
bin="$1"; src="$2"; work="$3"
sweep="$src/tests/data/sweep_small.toml"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$bin" sweep "$sweep" --out "$work/whole" > /dev/null 2> "$work/whole.err" || fail "sweep: $(cat "$work/whole.err")"
python3 - "$work/whole" <<'PY' || exit 1
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "sweep.csv"))))
assert len(rows) == 6, len(rows)
for r in rows:
    assert r["status"] == "ok", r
    assert r["Cr_thetadot"] != "", r
    assert float(r["cycles_used"]) >= 1, r
    assert float(r["grid.ni"]) == 16, r  # a column reaching into a summary object
# the first key varies fastest
assert [float(r["motion.frequency"]) for r in rows] == [2, 4, 6, 2, 4, 6]
assert [float(r["flow.alpha_deg"]) for r in rows] == [25, 25, 25, 35, 35, 35]
lines = [json.loads(l) for l in open(os.path.join(d, "journal.jsonl"))]
assert len(lines) == 6 and len({l["tag"] for l in lines}) == 6
s = json.load(open(os.path.join(d, "summary.json")))
assert s["runs"] == 6 and s["runs_failed"] == 0
# what produced it: the program, the command, the sweep file and its base study
assert " sweep " in s["program"]["command"] and s["program"]["version"], s["program"]
assert [os.path.basename(i["path"]) for i in s["inputs"]][1:] == ["forced_roll_small.toml"] and s["inputs"][0]["bytes"] > 0, s["inputs"]
for r in rows:
    assert os.path.exists(os.path.join(d, "runs", r["run"], "history.csv"))
print("sweep ok: 6 runs, Cr_thetadot", [r["Cr_thetadot"] for r in rows])
PY
if command -v gnuplot > /dev/null; then
  for f in sweep.png sweep_map.png; do [ -s "$work/whole/$f" ] || fail "no $f"; done
fi

# Killed midway, then resumed.
"$bin" sweep "$sweep" --out "$work/part" --set sweep.parallel=1 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  n=$(cat "$work/part/journal.jsonl" 2> /dev/null | wc -l)
  [ "$n" -ge 2 ] && break
  sleep 0.05
done
kill -9 "$pid" 2> /dev/null; wait "$pid" 2> /dev/null
killed_at=$(wc -l < "$work/part/journal.jsonl")
[ "$killed_at" -lt 6 ] || fail "the sweep finished before it was killed"
"$bin" sweep "$sweep" --out "$work/part" > /dev/null 2>&1 && fail "an existing journal was overwritten without --resume"
"$bin" sweep "$sweep" --out "$work/part" --resume > /dev/null 2> "$work/resume.err" || fail "resume: $(cat "$work/resume.err")"
python3 - "$work/whole" "$work/part" "$killed_at" <<'PY' || exit 1
import json, os, sys
lines = [json.loads(l) for l in open(os.path.join(sys.argv[2], "journal.jsonl"))]
tags = [l["tag"] for l in lines]
assert len(tags) == 6 and len(set(tags)) == 6, "a run was redone: %s" % tags
s = json.load(open(os.path.join(sys.argv[2], "summary.json")))
assert s["runs_reused_from_journal"] == int(sys.argv[3]), s["runs_reused_from_journal"]
a = open(os.path.join(sys.argv[1], "sweep.csv")).read()
b = open(os.path.join(sys.argv[2], "sweep.csv")).read()
assert a == b, "the resumed table differs"
print("resume ok: killed after %s runs, none redone, same table" % sys.argv[3])
PY

# Named cases over one varied key: the runs are the same as the grid's.
cat > "$work/cases.toml" <<EOF
[sweep]
study = "$src/tests/data/forced_roll_small.toml"
columns = ["Cr_thetadot"]

[[sweep.vary]]
key = "motion.frequency"
values = [2.0, 6.0]

[[sweep.case]]
name = "a25"
set = ["flow.alpha_deg=25"]

[[sweep.case]]
name = "a35"
set = ["flow.alpha_deg=35"]
EOF
"$bin" sweep "$work/cases.toml" --out "$work/cases" > /dev/null 2> "$work/cases.err" || fail "cases: $(cat "$work/cases.err")"
python3 - "$work/whole" "$work/cases" <<'PY' || exit 1
import csv, os, sys
grid = {(float(r["flow.alpha_deg"]), float(r["motion.frequency"])): r["Cr_thetadot"]
        for r in csv.DictReader(open(os.path.join(sys.argv[1], "sweep.csv")))}
rows = list(csv.DictReader(open(os.path.join(sys.argv[2], "sweep.csv"))))
assert [r["run"] for r in rows] == ["a25-00", "a25-01", "a35-00", "a35-01"], [r["run"] for r in rows]
for r in rows:
    a = 25.0 if r["case"] == "a25" else 35.0
    assert r["Cr_thetadot"] == grid[(a, float(r["motion.frequency"]))], (r, grid)
print("cases ok: each case over the key, the grid's numbers")
PY
if command -v gnuplot > /dev/null; then [ -s "$work/cases/sweep.png" ] || fail "no cases sweep.png"; fi

# Overrides at some values of a varied key ([[sweep.where]]): the alpha-35 runs on
# another grid, the alpha-25 runs the grid's own.
cat > "$work/where.toml" <<EOF
[sweep]
study = "$src/tests/data/forced_roll_small.toml"
columns = ["Cr_thetadot", "grid.ni"]

[[sweep.vary]]
key = "motion.frequency"
values = [2.0, 4.0]

[[sweep.vary]]
key = "flow.alpha_deg"
values = [25.0, 35.0]

[[sweep.where]]
key = "flow.alpha_deg"
values = [35.0]
set = ["grid.ni=20"]
EOF
"$bin" sweep "$work/where.toml" --out "$work/where" > /dev/null 2> "$work/where.err" || fail "where: $(cat "$work/where.err")"
python3 - "$work/whole" "$work/where" <<'PY' || exit 1
import csv, os, sys
grid = {(float(r["flow.alpha_deg"]), float(r["motion.frequency"])): r["Cr_thetadot"]
        for r in csv.DictReader(open(os.path.join(sys.argv[1], "sweep.csv")))}
rows = list(csv.DictReader(open(os.path.join(sys.argv[2], "sweep.csv"))))
assert len(rows) == 4, rows
for r in rows:
    key = (float(r["flow.alpha_deg"]), float(r["motion.frequency"]))
    if key[0] == 25.0:
        assert float(r["grid.ni"]) == 16 and r["Cr_thetadot"] == grid[key], (r, grid)
    else:
        assert float(r["grid.ni"]) == 20 and r["Cr_thetadot"] != grid[key], (r, grid)
print("where ok: the overrides at alpha 35 only")
PY

# Bad sweep files: one line, exit 2, nothing run.
bad() {  # name, expected text, file text
  printf '%s' "$3" > "$work/$1.toml"
  "$bin" sweep "$work/$1.toml" --out "$work/bad_$1" > /dev/null 2> "$work/$1.err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$1: exit $rc"
  [ "$(wc -l < "$work/$1.err")" -eq 1 ] || fail "$1: $(cat "$work/$1.err")"
  grep -q -- "$2" "$work/$1.err" || fail "$1: no '$2' in $(cat "$work/$1.err")"
  [ -e "$work/bad_$1/journal.jsonl" ] && fail "$1: a run was started"
  echo "ok $1: $(cat "$work/$1.err")"
}
head="[sweep]
study = \"$src/tests/data/forced_roll_small.toml\"
"
bad unknown_key "sweep.vary\[0\].step: unknown key" "$head[[sweep.vary]]
key = \"motion.frequency\"
values = [2.0]
step = 1
"
bad empty_list "the list of values is empty" "$head[[sweep.vary]]
key = \"motion.frequency\"
values = []
"
bad wrong_type "sweep.vary\[0\].values: expected numbers" "$head[[sweep.vary]]
key = \"motion.frequency\"
values = [\"fast\"]
"
bad no_points "number of points" "$head[[sweep.vary]]
key = \"motion.frequency\"
range = [1.0, 2.0, 0]
"
bad bad_value "in sweep run run-0001" "$head[[sweep.vary]]
key = \"flow.mach\"
values = [1.4, -3.0]
"
bad run_key "flow.speed: unknown key" "$head[[sweep.vary]]
key = \"flow.speed\"
values = [1.0]
"
bad nothing "nothing varies" "$head"
bad cases_two_keys "combines with one" "$head[[sweep.vary]]
key = \"motion.frequency\"
values = [2.0]
[[sweep.vary]]
key = \"flow.alpha_deg\"
values = [25.0]
[[sweep.case]]
name = \"x\"
"
two_keys="$head[[sweep.vary]]
key = \"motion.frequency\"
values = [2.0]
[[sweep.vary]]
key = \"flow.alpha_deg\"
values = [25.0]
"
bad where_value "40 is not one of the values of flow.alpha_deg" "$two_keys[[sweep.where]]
key = \"flow.alpha_deg\"
values = [40.0]
set = [\"grid.ni=20\"]
"
bad where_key "flow.mach is not a varied key" "$two_keys[[sweep.where]]
key = \"flow.mach\"
values = [1.4]
set = [\"grid.ni=20\"]
"
bad where_set "sweep.where\\[0\\].set" "$two_keys[[sweep.where]]
key = \"flow.alpha_deg\"
values = [25.0]
"
bad where_run_key "grid.nx: unknown key" "$two_keys[[sweep.where]]
key = \"flow.alpha_deg\"
values = [25.0]
set = [\"grid.nx=20\"]
"
echo "cli_sweep ok"
