#!/usr/bin/env bash
# Free roll through the coupled runner: a circular cone at zero incidence has no
# rolling moment, so theta(t) must be the exact damped oscillator (RK4 error only).
set -eu
bin="$1"; src="$2"; work="$3"
rm -rf "$work"
"$bin" run "$src/tests/data/free_roll_cone.toml" --out "$work" > /dev/null
python3 - "$work/history.csv" <<'PY'
import csv, math, sys
I, lam, k, th0 = 0.02, 0.2, 0.74, 10.0
z = lam / (2 * I); wd = math.sqrt(k / I - z * z)
worst = 0.0; worst_cr = 0.0
for row in csv.DictReader(open(sys.argv[1])):
    t = float(row["t"])
    exact = th0 * math.exp(-z * t) * (math.cos(wd * t) + z / wd * math.sin(wd * t))
    worst = max(worst, abs(float(row["theta_deg"]) - exact))
    worst_cr = max(worst_cr, abs(float(row["Cr"])))
print("max |theta - exact| = %.3e deg, max |Cr| = %.3e" % (worst, worst_cr))
assert worst_cr < 1e-12, worst_cr
assert worst < 1e-5, worst
PY
