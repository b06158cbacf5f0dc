#!/usr/bin/env bash
# The load benchmark of docs/performance.md "Threads on a busy machine": 400 steps of
# the default study (the march's wall time, summary.json march_wall_s) on one and two
# threads, on an idle machine and with one core kept busy by a synthetic load (a shell
# loop), with the thread governor on (the default) and off (WINGROCK_ADAPTIVE_THREADS=0:
# the whole team at every step, as before the governor).  The median of REPS runs each.
#   bash docs/scripts/load_bench.sh [BIN] [REPS]
set -u
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${1:-$root/build/release/studies/wingrock}"
reps="${2:-5}"
work="$(mktemp -d)"
trap 'rm -rf "$work"; kill $load 2> /dev/null' EXIT
load=""
one() {  # env... -> march wall time
  env "$@" "$bin" run "$root/studies/conical_rock_free_short.toml" --set time.t_end=1.0 --set output.plots=false \
    --set output.vtk=false --set 'output.snapshots=[]' --out "$work/run" > /dev/null 2>&1 || { echo nan; return; }
  /usr/bin/python3 -c "import json; print(json.load(open('$work/run/summary.json'))['march_wall_s'])"
}
median() { /usr/bin/python3 -c "import sys, statistics; v=[float(x) for x in sys.argv[1:]]; print('%.2f' % statistics.median(v))" "$@"; }
row() {  # label env...
  local label="$1"; shift
  local v=()
  for _ in $(seq 1 "$reps"); do v+=("$(one "$@")"); done
  printf '| %s | %s |\n' "$label" "$(median "${v[@]}")"
}
for state in idle busy; do
  if [ "$state" = busy ]; then
    sh -c 'while :; do :; done' &
    load=$!
    sleep 1
  fi
  echo "| $state: case | march wall (s), median of $reps |"
  echo "|---|---|"
  row "1 thread" OMP_NUM_THREADS=1
  row "2 threads, governor off (before)" OMP_NUM_THREADS=2 WINGROCK_ADAPTIVE_THREADS=0
  row "2 threads, governor on" OMP_NUM_THREADS=2
  echo
done
