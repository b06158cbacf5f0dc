#!/usr/bin/env bash
# Study (label study, about 2 minutes on two cores): the symmetry-breaking bifurcation
# of the paper's conical wing on 64 x 64 (docs/validation.md section 31).  Held
# symmetric, the steady flow's least-stable antisymmetric mode decays at alpha 40.5 and
# grows at 40.6, and it is real (a pitchfork); past it the asymmetric state converges
# with C_r of about 0.0048 at 42 and all its modes decaying.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
sym="--set solver.impose_symmetry=true --set solver.continuation_from_deg=40.0"
for a in 40.5 40.6; do
  "$bin" run "$src/studies/conical_stability.toml" $sym --set flow.alpha_deg=$a --out "$work/a$a" > /dev/null 2> "$work/a$a.err" ||
    fail "alpha $a: $(tail -1 "$work/a$a.err")"
done
"$bin" run "$src/studies/conical_stability.toml" --set flow.alpha_deg=42 --set solver.continuation_from_deg=40.0 \
  --set solver.perturbation=-0.01 --set solver.max_iters=20000 --set 'stability.symmetry="all"' --out "$work/asym" \
  > /dev/null 2> "$work/asym.err" || fail "asymmetric state: $(tail -1 "$work/asym.err")"
python3 - "$work" <<'PY' || exit 1
import json, os, sys
w = sys.argv[1]
lo = json.load(open(os.path.join(w, "a40.5", "summary.json")))
hi = json.load(open(os.path.join(w, "a40.6", "summary.json")))
for s in (lo, hi):
    assert s["stability"]["converged"] and s["residual_drop"] > 6.9, s["stability"]
    assert s["stability_frequency"] == 0.0, s["stability_frequency"]
assert lo["stability_growth_rate"] < 0.0 < hi["stability_growth_rate"], (lo["stability_growth_rate"], hi["stability_growth_rate"])
ac = 40.5 + 0.1 * -lo["stability_growth_rate"] / (hi["stability_growth_rate"] - lo["stability_growth_rate"])
a = json.load(open(os.path.join(w, "asym", "summary.json")))
assert a["residual_drop"] > 6.9, a["residual_drop"]
assert 0.004 < abs(a["Cr"]) < 0.006, a["Cr"]
assert a["stability_growth_rate"] < 0.0, a["stability_growth_rate"]
print("alpha_c %.3f; asymmetric state at 42: C_r %.5f, least-stable mode %.3f" % (ac, a["Cr"], a["stability_growth_rate"]))
PY
