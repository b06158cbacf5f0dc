#!/usr/bin/env bash
# The cone study end to end: every output lands, and summary.json carries the
# cone keys measured from the field beside the Taylor-Maccoll values.
set -eu
bin="$1"; src="$2"; work="$3"
rm -rf "$work"
"$bin" run "$src/studies/cone.toml" --out "$work" > "$work.log"
for f in summary.json history.csv surface_cp.csv crossflow.vtk; do
  [ -s "$work/$f" ] || { echo "missing $f"; exit 1; }
done
if command -v gnuplot > /dev/null; then
  for f in surface_cp.png crossflow.png residual.png; do [ -s "$work/$f" ] || { echo "missing $f"; exit 1; }; done
fi
python3 - "$work/summary.json" "$src/CMakeLists.txt" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
tm = s["taylor_maccoll"]
for k in ("steps", "cells", "wall_s", "cell_steps_per_s", "CN", "Cr", "residual_drop", "cone_surface_cp", "shock_angle_deg"):
    assert k in s, k
assert abs(s["cone_surface_cp"] / tm["surface_cp"] - 1) < 0.01, (s["cone_surface_cp"], tm)
assert abs(s["shock_angle_deg"] - tm["shock_angle_deg"]) < 0.5
assert s["residual_drop"] > 7.9
assert s["shock_at_far_field"] is False and s["warnings"] == [], s["warnings"]
# What produced it: the program (the CMake project's version) and the case.
import re
cm = open(sys.argv[2]).read()
version = re.search(r"project\(wingrock VERSION ([0-9.]+)", cm).group(1)
p = s["program"]
assert p["version"] == version, (p["version"], version)
assert p["build_type"] and p["threads"] >= 1 and p["ranks"] >= 1, p
assert "cone.toml" in p["command"] and re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$", p["started"]), p
assert p["commit"] == "" or re.match(r"[0-9a-f]{40}(-dirty)?$", p["commit"]), p["commit"]
c = s["case"]
assert c["geometry"]["body"] == "cone" and c["flow"]["mach"] > 1.0 and c["motion"]["kind"] == "fixed", c
print("cone study ok:", s["cone_surface_cp"], tm["surface_cp"], s["shock_angle_deg"], tm["shock_angle_deg"], "version", p["version"])
PY

# A far field inside the shock (M 1.4, 20-degree cone, outer radius 1): a warning on
# stderr and in summary.json; at radius 2 none.
"$bin" run "$src/studies/cone.toml" --set flow.mach=1.4 --set geometry.cone_half_angle_deg=20 \
  --set grid.outer_radius=1 --set solver.max_iters=300 --set output.plots=false --out "$work-near" > /dev/null 2> "$work-near.err"
grep -q "warning: the shock reaches the far field" "$work-near.err" || { echo "no far-field warning: $(cat "$work-near.err")"; exit 1; }
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['shock_at_far_field'] and len(s['warnings'])==1" "$work-near/summary.json"
"$bin" run "$src/studies/cone.toml" --set flow.mach=1.4 --set geometry.cone_half_angle_deg=20 \
  --set grid.outer_radius=2 --set solver.max_iters=300 --set output.plots=false --out "$work-far" > /dev/null 2> "$work-far.err"
grep -q "warning" "$work-far.err" && { echo "a warning at radius 2: $(cat "$work-far.err")"; exit 1; }
echo "far-field warning ok"
