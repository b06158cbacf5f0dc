#!/usr/bin/env bash
# Study (ctest -L study, about 3 minutes on two cores): the lag model identified from
# forced-roll runs alone predicts the free wing's onset in bearing damping inside the
# CFD bracket [0.024, 0.032] and its small-amplitude growth rate within 10 % of the
# measured 0.324 (docs/validation.md section 28); the 12-term model's onset was 0.0122.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$bin" sweep "$src/studies/sweep_lag_training.toml" --out train > /dev/null 2> sweep.err || true
R=train/runs
for r in 0000 0001 0003 0005 0006 0008 0009 0010 0012 0014 0015; do
  [ -f "$R/run-$r/summary.json" ] || fail "training run $r missing: $(tail -3 sweep.err)"
done
"$bin" fit $R/run-0000 $R/run-0001 $R/run-0003 $R/run-0005 $R/run-0006 $R/run-0008 $R/run-0009 $R/run-0010 \
  $R/run-0012 $R/run-0014 $R/run-0015 --model lag --terms a1,a2,a3,a4,a5 --lag-terms 1,3 --added-inertia \
  --inertia 0.02 --damping 0 --stiffness 0 --cycle-damping 0.01 --out lag > /dev/null 2> fit.err || fail "fit: $(cat fit.err)"
python3 - lag/summary.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
lin = s["linear"]
onset, growth, freq = lin["onset_damping"], lin["growth_rate"], lin["frequency"]
cycle = s["cycles"][0]["amplitude_deg"]
print("lag model: onset %.4f (CFD 0.0258), growth %.3f (0.324), frequency %.3f (1.69-1.72), cycle at 0.010: %s deg (15.00)" % (onset, growth, freq, cycle))
assert 0.024 <= onset <= 0.032, onset
assert abs(growth - 0.324) <= 0.1 * 0.324, growth
assert cycle is not None and abs(cycle - 15.0) <= 0.05 * 15.0, cycle
PY
