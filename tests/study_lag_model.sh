#!/usr/bin/env bash
# Study (ctest -L study, about 2 minutes on two cores): the lag model identified from
# forced-roll runs and forced-flap runs on the fixed wing (no free and no controlled run
# in the fit) predicts the free wing's onset in bearing damping inside the CFD bracket
# [0.024, 0.032], its small-amplitude growth rate within 10 % of the measured 0.324 and
# frequency within 3 % of 1.69-1.72, and the tuned feedback law's closed-loop decay
# within 20 % of the coupled 0.222-0.235 at a frequency within 10 % of 2.07
# (docs/validation.md sections 28-29); the 12-term model's onset was 0.0122 and its
# closed-loop decay 0.92.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$bin" sweep "$src/studies/sweep_lag_training.toml" --out train > /dev/null 2> sweep.err || true
"$bin" sweep "$src/studies/sweep_flap_training.toml" --out flaps > /dev/null 2> flaps.err || fail "flap sweep: $(tail -3 flaps.err)"
R=train/runs F=flaps/runs
for r in 0000 0001 0003 0005 0006 0008 0009 0010 0012 0014 0015; do
  [ -f "$R/run-$r/summary.json" ] || fail "training run $r missing: $(tail -3 sweep.err)"
done
"$bin" fit $R/run-0000 $R/run-0001 $R/run-0003 $R/run-0005 $R/run-0006 $R/run-0008 $R/run-0009 $R/run-0010 \
  $R/run-0012 $R/run-0014 $R/run-0015 $F/k0.5 $F/k1 $F/k1.5 $F/k2 $F/k3 $F/k4 $F/k6 --model lag \
  --terms a1,a2,a3,a4,a5 --lag-terms 1,3 --added-inertia --flap-terms f1,f2,f3 --flap-lag --equal-weights \
  --inertia 0.02 --damping 0 --stiffness 0 --cycle-damping 0.01 --out lag > /dev/null 2> fit.err || fail "fit: $(cat fit.err)"
"$bin" loop "$src/studies/conical_rock_control_feedback.toml" --model lag/model.json --out loop > /dev/null 2> loop.err ||
  fail "loop: $(cat loop.err)"
python3 - lag/summary.json loop/summary.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); l = json.load(open(sys.argv[2]))
lin = s["linear"]
onset, growth, freq = lin["onset_damping"], lin["growth_rate"], lin["frequency"]
cycle = s["cycles"][0]["amplitude_deg"]
decay, cfreq = -l["closed_loop_growth_rate"], l["closed_loop_frequency"]
print("lag model: onset %.4f (CFD 0.0258), growth %.3f (0.324), frequency %.3f (1.69-1.72), cycle at 0.010: %s deg (15.00); "
      "closed loop: decay %.3f at %.3f (CFD 0.222-0.235 at 2.07)" % (onset, growth, freq, cycle, decay, cfreq))
assert not s["warnings"], s["warnings"]
assert 0.024 <= onset <= 0.032, onset
assert abs(growth - 0.324) <= 0.1 * 0.324, growth
assert 0.97 * 1.69 <= freq <= 1.03 * 1.72, freq
assert cycle is not None and abs(cycle - 15.0) <= 0.05 * 15.0, cycle
assert 0.8 * 0.222 <= decay <= 1.2 * 0.235, decay
assert abs(cfreq - 2.07) <= 0.1 * 2.07, cfreq
PY
