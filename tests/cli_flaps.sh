#!/usr/bin/env bash
# Forced flap oscillation with the wing held fixed (32 x 32 x 2, alpha 35, M 1.4):
# C_r against theta21 is linear at small amplitude (0.5 and 1 degree, k_f 6.7);
# the slope is reported.  Bad flap input fails before any step.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
study="$src/tests/data/forced_flap_small.toml"
for a in 0.5 1.0; do
  "$bin" run "$study" --set flaps.amplitude_deg=$a --out "$work/a$a" > /dev/null || fail "run at $a deg"
done
python3 - "$work" <<'PY'
import csv, math, sys
w = sys.argv[1]
def harmonic(d, k=6.7, t_from=1.0):
    S = [[0.0] * 3 for _ in range(3)]; b = [0.0] * 3; fmax = 0.0
    for r in csv.DictReader(open(d + "/history.csv")):
        t = float(r["t"]); fmax = max(fmax, abs(float(r["theta21_deg"])))
        if t < t_from: continue
        x = [1.0, math.sin(k * t), math.cos(k * t)]; y = float(r["Cr"])
        for i in range(3):
            b[i] += x[i] * y
            for j in range(3): S[i][j] += x[i] * x[j]
    M = [S[i] + [b[i]] for i in range(3)]
    for i in range(3):
        p = M[i][i]
        M[i] = [v / p for v in M[i]]
        for q in range(3):
            if q != i:
                f = M[q][i]; M[q] = [M[q][j] - f * M[i][j] for j in range(4)]
    c = [M[i][3] for i in range(3)]
    return math.hypot(c[1], c[2]), math.degrees(math.atan2(c[2], c[1])), fmax
a1, p1, f1 = harmonic(w + "/a0.5"); a2, p2, f2 = harmonic(w + "/a1.0")
print("theta21 %.2f deg: C_r amplitude %.4e, phase %.1f deg" % (f1, a1, p1))
print("theta21 %.2f deg: C_r amplitude %.4e, phase %.1f deg" % (f2, a2, p2))
print("ratio %.4f (linear: 2), slope %.4f per rad of flap" % (a2 / a1, a2 / math.radians(f2)))
assert abs(a2 / a1 / 2.0 - 1.0) < 0.05, a2 / a1
assert abs(p2 - p1) < 5.0
PY
[ $? -eq 0 ] || fail "linearity"
check() {
  local name="$1" want="$2"; shift 2
  "$bin" run "$study" --out "$work/bad_$name" "$@" > /dev/null 2> "$work/$name.err" && fail "$name accepted"
  [ "$(wc -l < "$work/$name.err")" -eq 1 ] || fail "$name: $(cat "$work/$name.err")"
  grep -q -- "$want" "$work/$name.err" || fail "$name: $(cat "$work/$name.err")"
  [ -e "$work/bad_$name/history.csv" ] && fail "$name wrote a history"
  echo "ok $name: $(cat "$work/$name.err")"
}
check hinge "flaps.hinge_fraction" --set flaps.hinge_fraction=1.3
check t0 "flaps.t0" --set flaps.t0=5.0
check fold "folds the grid" --set flaps.amplitude_deg=30 --set flaps.hinge_fraction=0.3
# Trigger: with the wing free to roll, the law starts at the first C_r sign change
# after flaps.trigger_after, and the flaps are still before it.
"$bin" run "$study" --set motion.kind=free-roll --set dynamics.theta_dot0_deg=60 --set flaps.trigger_after=0.3 \
  --set time.t_end=1.5 --out "$work/trigger" > /dev/null || fail "trigger run"
python3 - "$work/trigger" <<'PY'
import csv, json, sys
d = sys.argv[1]
t0 = json.load(open(d + "/summary.json"))["flap_t0"]
rows = list(csv.DictReader(open(d + "/history.csv")))
assert t0 > 0.3, t0
before = [r for r in rows if float(r["t"]) <= t0]
after = [r for r in rows if float(r["t"]) > t0 + 0.05]
assert all(float(r["theta21_deg"]) == 0.0 for r in before)
assert any(abs(float(r["theta21_deg"])) > 0.1 for r in after)
i = next(k for k, r in enumerate(rows) if abs(float(r["t"]) - t0) < 1e-9)
assert float(rows[i]["Cr"]) * float(rows[i - 1]["Cr"]) <= 0.0
print("ok trigger: flaps started at t = %.4f, where C_r changed sign" % t0)
PY
[ $? -eq 0 ] || fail "trigger"
# Checkpoints of a controlled run: restarted midway, the free-rolling wing with
# moving flaps (deformed grid, ND state, law) gives the same history byte for byte.
ctl=(--set motion.kind=free-roll --set dynamics.theta_dot0_deg=60 --set flaps.t0=0.2 --set time.t_end=0.8)
"$bin" run "$study" "${ctl[@]}" --set 'output.checkpoints=[0.5]' --out "$work/ctl_full" > /dev/null || fail "controlled run"
"$bin" run "$study" "${ctl[@]}" --restart "$work/ctl_full/checkpoints/t0.5000.ckpt" --out "$work/ctl_rest" > /dev/null ||
  fail "controlled restart"
cmp -s "$work/ctl_full/history.csv" "$work/ctl_rest/history.csv" || fail "controlled restart history differs"
echo "ok: a controlled run restarted at t = 0.5 reproduces its history byte for byte"
"$bin" run "$study" --set flaps.enabled=false --restart "$work/ctl_full/checkpoints/t0.5000.ckpt" --out "$work/ctl_bad" \
  > /dev/null 2> "$work/ctl_bad.err" && fail "flap checkpoint accepted by a study without flaps"
grep -q "moving flaps" "$work/ctl_bad.err" || fail "message: $(cat "$work/ctl_bad.err")"
echo "ok: forced flap oscillation, trigger, checkpoints and bad flap input"
