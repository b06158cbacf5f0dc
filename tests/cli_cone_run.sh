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
python3 - "$work/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
tm = s["taylor_maccoll"]
for k in ("steps", "cells", "wall_s", "cell_steps_per_s", "CN", "Cr", "residual_drop", "cone_surface_cp", "shock_angle_deg"):
    assert k in s, k
assert abs(s["cone_surface_cp"] / tm["surface_cp"] - 1) < 0.01, (s["cone_surface_cp"], tm)
assert abs(s["shock_angle_deg"] - tm["shock_angle_deg"]) < 0.5
assert s["residual_drop"] > 7.9
print("cone study ok:", s["cone_surface_cp"], tm["surface_cp"], s["shock_angle_deg"], tm["shock_angle_deg"])
PY
