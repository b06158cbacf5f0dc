#!/usr/bin/env bash
# Harmonic balance end to end: the shipped study on a small grid writes the summary keys
# of a time-marched forced roll, one reconstructed period, and each instance's field;
# a sweep takes harmonic-balance runs unchanged.
set -eu
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
small=(--set grid.ni=20 --set grid.nj=16 --set solver.harmonics=1 --set solver.harmonic_balance_drop=5
       --set output.plots=false)
"$bin" run "$src/studies/conical_forced_hb.toml" "${small[@]}" --out "$work/hb" > "$work/hb.log"
for f in summary.json history.csv study.toml instance0_crossflow.vtk instance2_surface_cp.csv; do
  [ -s "$work/hb/$f" ] || { echo "FAIL: missing $f"; exit 1; }
done
[ -e "$work/hb/instance3_crossflow.vtk" ] && { echo "FAIL: K = 1 has three instances"; exit 1; }
# The plots, drawn together by a gnuplot a core: every one of them, and no log left behind.
if command -v gnuplot > /dev/null; then
  "$bin" run "$src/studies/conical_forced_hb.toml" "${small[@]}" --set output.plots=true --out "$work/plots" > /dev/null
  for f in surface_cp crossflow history phase loop instance0_surface_cp instance0_crossflow \
           instance1_crossflow instance2_surface_cp instance2_crossflow; do
    [ -s "$work/plots/$f.png" ] || { echo "FAIL: missing $f.png"; exit 1; }
  done
  ls "$work/plots" | grep -q "^gnuplot" && { echo "FAIL: a gnuplot log was left"; exit 1; }
fi
python3 - "$work/hb" <<'PY'
import csv, json, math, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
for k in ("Cr_theta", "Cr_thetadot", "Cr_mean", "energy_per_cycle", "harmonic_balance_drop", "harmonic_balance_iterations"):
    assert k in s, k
assert s["harmonic_balance_instances"] == 3 and s["harmonic_balance_drop"] >= 5.0, s
assert s["case"]["time"]["method"] == "harmonic-balance" and s["case"]["time"]["harmonics"] == 1, s["case"]
rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
w = 6.08
assert len(rows) == 65 and abs(float(rows[-1]["t"]) - 2 * math.pi / w) < 1e-9, (len(rows), rows[-1]["t"])
# the energy per cycle is the integral of C_r dtheta over the reconstructed period
e = 0.0
for a, b in zip(rows, rows[1:]):
    e += 0.5 * (float(a["Cr"]) + float(b["Cr"])) * math.radians(float(b["theta_deg"]) - float(a["theta_deg"]))
assert abs(e / s["energy_per_cycle"] - 1) < 0.01, (e, s["energy_per_cycle"])
print("harmonic balance ok: Cr_theta %.5f, Cr_thetadot %.5f, %d iterations" % (s["Cr_theta"], s["Cr_thetadot"], s["harmonic_balance_iterations"]))
PY
"$bin" sweep "$src/tests/data/sweep_small.toml" --set 'solver.time_method="harmonic-balance"' --set solver.harmonics=1 \
  --out "$work/sweep" > "$work/sweep.log"
python3 - "$work/sweep" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "sweep.csv"))))
assert len(rows) == 6 and all(r["status"] == "ok" for r in rows), rows
for r in rows:
    s = json.load(open(os.path.join(d, "runs", r["run"], "summary.json")))
    assert s["harmonic_balance_instances"] == 3, s
print("sweep of harmonic-balance runs ok:", [round(float(r["Cr_thetadot"]), 5) for r in rows])
PY
# The free wing's cycle at a given amplitude: its frequency and the damping that holds
# it, with the roll's first harmonic balanced (I w^2 - k + Cr_theta = 0, lambda = Cr_thetadot).
"$bin" run "$src/studies/conical_rock_free.toml" --set grid.ni=20 --set grid.nj=16 --set 'solver.time_method="harmonic-balance"' \
  --set solver.harmonics=1 --set solver.harmonic_balance_drop=6 --set dynamics.cycle_amplitude_deg=15 \
  --set output.plots=false --set 'output.checkpoints=[]' --out "$work/free" > "$work/free.log"
python3 - "$work/free/summary.json" <<'PY'
import json, math, sys
s = json.load(open(sys.argv[1]))
I, k = 0.02, 0.0
w = s["frequency"]
assert s["limit_cycle"] is True and abs(s["amplitude_deg"] - 15.0) < 1e-12, s
assert abs(s["period"] - 2 * math.pi / w) < 1e-12
assert abs(I * w * w - k + s["Cr_theta"]) < 1e-4 * abs(s["Cr_theta"]) + 1e-7, (w, s["Cr_theta"])
assert s["cycle_damping"] == s["Cr_thetadot"] and s["cycle_evaluations"] >= 2, s
print("free cycle at 15 deg: frequency %.4f (period %.3f), damping %.5f, %d flow solves"
      % (w, s["period"], s["cycle_damping"], s["cycle_evaluations"]))
PY
# The cycle of a given damping (amplitude and frequency unknown, Broyden's method): on
# 40 x 40 (where the wing rocks: on 20 x 16 every cycle needs a negative damping), the
# damping that holds the 10-degree cycle, from a 6-degree guess, gives the same cycle back.
hb40=(--set grid.ni=40 --set grid.nj=40 --set 'solver.time_method="harmonic-balance"' --set solver.harmonics=1
  --set solver.harmonic_balance_drop=6 --set solver.harmonic_balance_anderson=5 --set output.plots=false
  --set 'output.checkpoints=[]')
"$bin" run "$src/studies/conical_rock_free.toml" "${hb40[@]}" --set dynamics.cycle_amplitude_deg=10 --out "$work/free10" > /dev/null
lambda10=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["cycle_damping"]))' "$work/free10/summary.json")
"$bin" run "$src/studies/conical_rock_free.toml" "${hb40[@]}" --set dynamics.damping="$lambda10" \
  --set dynamics.cycle_amplitude_guess_deg=6 --out "$work/free_damping" > "$work/free_damping.log"
python3 - "$work/free10/summary.json" "$work/free_damping/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert b["limit_cycle"] is True, b
assert a["cycle_damping"] > 0.0, a
assert abs(b["amplitude_deg"] - 10.0) < 0.01 * 10.0, (b["amplitude_deg"], b["cycle_amplitudes_deg"])
assert abs(b["frequency"] - a["frequency"]) < 0.005 * a["frequency"], (a["frequency"], b["frequency"])
assert abs(b["cycle_damping"] - a["cycle_damping"]) < 1e-3 * abs(a["cycle_damping"]) + 1e-7, b
assert b["cycle_amplitudes_deg"][0] == 6.0 and len(b["cycle_amplitudes_deg"]) == b["cycle_evaluations"] <= 12, b
print("cycle of damping %.5f: %.3f deg (10 sought), frequency %.4f, %d flow solves"
      % (b["cycle_damping"], b["amplitude_deg"], b["frequency"], b["cycle_evaluations"]))
PY
# A damping above the onset value has no cycle: one line naming dynamics.damping, exit 2.
set +e
"$bin" run "$src/studies/conical_rock_free.toml" "${hb40[@]}" --set solver.harmonic_balance_drop=4 --set dynamics.damping=0.05 \
  --set dynamics.cycle_amplitude_guess_deg=6 --out "$work/free_none" > /dev/null 2> "$work/free_none.err"
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "dynamics.damping: no limit cycle" "$work/free_none.err" ||
  { echo "FAIL: a damping with no cycle: rc $rc, $(cat "$work/free_none.err")"; exit 1; }
# phase --bifurcation --cfd takes a harmonic-balance branch's sweep folder: its
# cycle_damping and dynamics.cycle_amplitude_deg columns, the failed rows left out.
mkdir -p "$work/branch"
printf 'run,dynamics.cycle_amplitude_deg,cycle_damping,period,status\nrun-0000,4,0.0233,3.83,ok\nrun-0001,26,,,failed\nrun-0002,15,0.0098,3.98,ok\n' \
  > "$work/branch/sweep.csv"
"$bin" phase "$src/docs/models/rock_free_model.json" --hopf damping --hopf-range 0,0.03 --bifurcation 4 \
  --cfd "$work/branch" --out "$work/phase" > /dev/null
[ "$(cat "$work/phase/bifurcation_cfd.csv")" = "$(printf 'parameter,amplitude_deg\n0.0233,4\n0.0098,15')" ] ||
  { echo "FAIL: the branch's cycles: $(cat "$work/phase/bifurcation_cfd.csv")"; exit 1; }
echo "phase --cfd of a harmonic-balance branch ok"
# The held wing's flaps by harmonic balance (32 x 28, K = 1): the flap derivatives in the
# summary, the reconstructed period with its flap columns, an instance field on its own
# (deformed) grid; and tune refuses a harmonic-balance study in one line, writing nothing.
"$bin" run "$src/studies/conical_flap_forced_hb.toml" --set grid.ni=32 --set grid.nj=28 --set solver.harmonics=1 \
  --set output.plots=false --out "$work/flaps" > "$work/flaps.log"
python3 - "$work/flaps" <<'PY'
import csv, json, math, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
f = s["flap_derivatives"]
assert f["Cr_delta"] < 0.0 and f["cycles_used"] == 1 and s["harmonic_balance_instances"] == 3, s
assert "Cr_theta" not in s and s["flap_max_deg"] == 2.0 and s["grid_min_volume_ratio"] < 1.0, s
rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
k, A = 2.0, 2.0
for r in rows:
    assert abs(float(r["theta21_deg"]) - A * math.sin(k * float(r["t"]))) < 1e-9, r
# the moment's first harmonic against theta21 over the reconstructed period
c1 = sum(float(r["Cr"]) * math.sin(k * float(r["t"])) for r in rows[:-1]) * 2 / (len(rows) - 1)
assert abs(c1 / math.radians(A) / f["Cr_delta"] - 1) < 1e-6, (c1, f)
print("flaps by harmonic balance ok: Cr_delta %.5f, Cr_deltadot %.5f" % (f["Cr_delta"], f["Cr_deltadot"]))
PY
[ -s "$work/flaps/instance1_crossflow.vtk" ] || { echo "FAIL: no instance field"; exit 1; }
cmp -s "$work/flaps/instance0_crossflow.vtk" "$work/flaps/instance1_crossflow.vtk" && { echo "FAIL: instances alike"; exit 1; }
# tune takes a harmonic-balance study of feedback flaps: each law scored on its own limit
# cycle (40 x 40, K = 1; Kd alone over [-0.35, 0], 4 COBYLA evaluations: on this grid the
# cycle vanishes before Kd -0.425, whose law would score 0, the wing at rest).  Every score
# is the cycle that `wingrock run` of the same law finds; the tuned law beats no control.
hbt=(--set grid.ni=40 --set grid.nj=40 --set solver.harmonics=1 --set solver.impose_symmetry=false
  --set solver.harmonic_balance_drop=6 --set 'tune.bounds={kp = [0.0, 0.0], kd = [-0.35, 0.0]}'
  --set tune.max_evaluations=4 --set tune.weights.peak_flap=0.0)
"$bin" tune "$src/studies/tune_rock_feedback_hb.toml" "${hbt[@]}" --out "$work/tune_hb" > /dev/null 2> "$work/tune_hb.err" ||
  { echo "FAIL: tune of a harmonic-balance study: $(tail -3 "$work/tune_hb.err")"; exit 1; }
kd_best=$(python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["best"]["kd"]))' "$work/tune_hb/summary.json")
"$bin" run "$src/studies/conical_rock_feedback_hb.toml" "${hbt[@]:0:10}" --set flaps.kd="$kd_best" --set flaps.kp=0.0 \
  --set dynamics.cycle_amplitude_guess_deg=8 --set output.plots=false --set output.vtk=false \
  --out "$work/tune_hb_best" > /dev/null 2> "$work/tune_hb_best.err" || { echo "FAIL: run of the tuned law"; cat "$work/tune_hb_best.err"; exit 1; }
python3 - "$work/tune_hb" "$work/tune_hb_best/summary.json" <<'PY'
import json, os, sys
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
r = json.load(open(sys.argv[2]))
assert s["time_method"] == "harmonic-balance" and s["fidelity"] == "coupled", s
lines = [json.loads(l) for l in open(os.path.join(sys.argv[1], "journal.jsonl"))]
# A law whose cycle is not found (near onset the balance is flat) fails with the penalty.
for e in lines:
    assert e["status"] == "ok" or (e["objective"] == 1000.0 and "dynamics.damping" in e["message"]), e
assert sum(e["status"] == "ok" for e in lines) >= 4, lines
# The tuned law's score is its cycle: the half peak-to-peak of the reconstructed period
# sampled 512 times (within 1 - cos(pi / 512) of the peak), its largest flap angle.
p = s["best"]["parts"]
assert r["limit_cycle"] is True, r
assert abs(p["amplitude_deg"] - r["amplitude_peak_deg"]) <= 2e-3 * r["amplitude_peak_deg"], (p, r["amplitude_peak_deg"])
assert abs(p["peak_flap_deg"] - r["flap_max_deg"]) <= 2e-3 * r["flap_max_deg"] + 1e-9, (p, r["flap_max_deg"])
assert s["objective"] < s["uncontrolled_objective"] - 0.5, (s["objective"], s["uncontrolled_objective"])
print("tune on the limit cycle: Kd %.4f gives %.3f deg (run: %.3f), uncontrolled %.3f deg, %d evaluations"
      % (s["best"]["kd"], p["amplitude_deg"], r["amplitude_peak_deg"], s["uncontrolled_objective"], len(lines)))
PY
# ... and refuses, in one line writing nothing, what it cannot score on a cycle.
for bad in "tune.fidelity|--set tune.fidelity=\"multi\"" "tune.laws|--set tune.laws=[\"feedback\",\"sine\"]" \
           "flaps.kp: gains, delay, lag and limits belong to flaps.law|--set flaps.law=\"sine\""; do
  want="${bad%%|*}"; arg="${bad#*|}"
  set +e
  "$bin" tune "$src/studies/tune_rock_feedback_hb.toml" --set "${arg#--set }" --out "$work/tune_bad" > /dev/null 2> "$work/tune_bad.err"
  rc=$?
  set -e
  [ "$rc" = 2 ] && [ "$(wc -l < "$work/tune_bad.err")" = 1 ] && grep -q "$want" "$work/tune_bad.err" && [ ! -e "$work/tune_bad" ] ||
    { echo "FAIL: tune of a harmonic-balance study with $arg: rc $rc, $(cat "$work/tune_bad.err")"; exit 1; }
  echo "ok: $(cat "$work/tune_bad.err")"
done
