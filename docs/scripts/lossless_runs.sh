#!/usr/bin/env bash
# The three ways to lose work of docs/validation.md section 27, run with the default
# study (about 3 minutes on two cores):  bash docs/scripts/lossless_runs.sh [FOLDER]
set -u
root="$(cd "$(dirname "$0")/../.." && pwd)"
work="${1:-$(mktemp -d)}"
mkdir -p "$work" && cd "$work" && rm -rf runs ref
echo "in $work"
W="$root/wingrock"
digest() { (cd "$1" && find . -type f | sort | xargs sha1sum | sha1sum); }
echo "== a finished default run"; /usr/bin/time -f "%e s" $W run > a.out 2> a.err; tail -1 a.err; grep "result:" a.out
d0=$(digest runs/conical_rock_free_short); echo "digest $d0"
echo "== reproduction 1: --set dynamics.damping=0.01 into the same folder, interrupted after 12 s"
$W run --set dynamics.damping=0.01 > b.out 2> b.err & pid=$!; sleep 12; kill -INT $pid; wait $pid; echo "exit $?"; tail -1 b.err
echo "digest after: $(digest runs/conical_rock_free_short) (unchanged: $([ "$(digest runs/conical_rock_free_short)" = "$d0" ] && echo yes || echo NO))"
line=$(grep -o "continue with: .*" b.err | sed 's/^continue with: //'); echo "running: $line"
eval "$line" > c.out 2> c.err; echo "exit $?"; grep "result:\|results and" c.out
grep "^damping" runs/conical_rock_free_short/study.toml; ls runs
$W run --set dynamics.damping=0.01 --out ref > /dev/null 2>&1
cmp runs/conical_rock_free_short/history.csv ref/history.csv && echo "history equals the uninterrupted damped run byte for byte"
/usr/bin/python3 -c "import json; d=json.load(open('runs/conical_rock_free_short/summary.json')); print('steps', d['steps'], 'pieces', [(p['t_start'], p['t_end'], p['steps']) for p in d['pieces']])"
echo "== reproduction 2: re-run of the finished study, Ctrl-C after 8 s"
d1=$(digest runs/conical_rock_free_short)
$W run > e.out 2> e.err & pid=$!; sleep 8; kill -INT $pid; wait $pid; echo "exit $?"; tail -1 e.err
echo "finished folder unchanged: $([ "$(digest runs/conical_rock_free_short)" = "$d1" ] && echo yes || echo NO); history rows $(wc -l < runs/conical_rock_free_short/history.csv), partial rows $(wc -l < runs/conical_rock_free_short.partial/history.csv)"
