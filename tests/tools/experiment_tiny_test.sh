#!/usr/bin/env bash
# A tiny fig4 experiment (1 seed, 2 epochs of 300 steps): the CSV has the expected columns and a
# row per epoch and curve, the SVG is well-formed XML with one line per curve, and a second call
# runs nothing again. Then the same figure on a 3x3 grid and `experiment overview` of both: one
# SVG with the two grids side by side, smallest first, each panel the experiment's own plot. Last,
# --emit-commands prepares its directory and prints absolute, resumable command lines.
set -euo pipefail
sim=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
dir=$root/fig4
"$sim" experiment fig4 --grid 5 --seeds 1 --epochs 2 --steps-per-epoch 300 --replay-start 100 \
  --jobs 2 --out "$dir" > "$dir.log"
[ "$(head -1 "$dir/fig4.csv")" = 'epoch,curve,runs,mean,min,max' ] || { echo "bad CSV header"; exit 1; }
rows=$(tail -n +2 "$dir/fig4.csv" | wc -l)
[ "$rows" -eq 4 ] || { echo "expected 4 rows (2 epochs x 2 curves), got $rows"; exit 1; }
grep -q '^2,shaping,1,' "$dir/fig4.csv" && grep -q '^2,plain,1,' "$dir/fig4.csv" || {
  echo "missing a curve's last epoch"; cat "$dir/fig4.csv"; exit 1; }
python3 - "$dir/fig4.svg" <<'PY'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
lines = root.findall('{http://www.w3.org/2000/svg}polyline')
assert len(lines) == 2, f"expected one polyline per curve, got {len(lines)}"
texts = ''.join(t.text or '' for t in root.iter('{http://www.w3.org/2000/svg}text'))
assert 'shaping' in texts and 'plain DQN' in texts and 'epoch' in texts, texts
PY
# Captured first: grep -q closing the pipe early would SIGPIPE the program under pipefail.
again=$("$sim" experiment fig4 --grid 5 --seeds 1 --epochs 2 --steps-per-epoch 300 \
  --replay-start 100 --out "$dir")
grep -q '2 runs (2 already finished, 0 reused' <<< "$again" || { echo "finished runs ran again: $again"; exit 1; }
"$sim" experiment fig4 --grid 3 --seeds 1 --epochs 1 --steps-per-epoch 300 --replay-start 100 \
  --jobs 2 --out "$root/fig4-3" > "$root/fig4-3.log"
(cd "$root" && "$sim" experiment overview fig4 fig4-3 --out overview.svg > overview.log)
python3 - "$root/overview.svg" "$root/fig4-3/fig4.svg" "$dir/fig4.svg" <<'PY'
import sys, xml.etree.ElementTree as ET
ns = '{http://www.w3.org/2000/svg}'
root = ET.parse(sys.argv[1]).getroot()
panels = root.findall(ns + 'g')
assert len(panels) == 2, f"expected 2 panels, got {len(panels)}"
offsets = [float(g.get('transform').split('(')[1].split(',')[0]) for g in panels]
assert offsets[0] < offsets[1], offsets
titles = [[t.text for t in g.iter(ns + 'text')][0] for g in panels]
# Each panel names its task and the train flags its runs were given.
assert titles == ['3x3 grid (--replay-start 100)', '5x5 grid (--replay-start 100)'], titles
assert 'Fig. 4' in root.find(ns + 'text').text
for panel, own in zip(panels, sys.argv[2:]):
    mine = [p.get('points') for p in panel.iter(ns + 'polyline')]
    theirs = [p.get('points') for p in ET.parse(own).getroot().iter(ns + 'polyline')]
    assert len(mine) == 2 and mine == theirs, (own, mine, theirs)
PY
# --emit-commands: one line per run (5 curves x 2 seeds for fig3), nothing run, DIR made ready
# (manifest, curve folders, commands.txt), absolute paths, resumable lines.
emit=$root/emit/fig3
emitted=$(cd "$root" && "$sim" experiment fig3 --grid 5 --seeds 2 --epochs 3 --emit-commands \
  --out emit/fig3)
lines=$(grep -c ' train ' <<< "$emitted")
[ "$lines" -eq 10 ] || { echo "expected 10 command lines, got $lines"; exit 1; }
diff <(echo "$emitted") "$emit/commands.txt" || { echo "commands.txt differs from stdout"; exit 1; }
grep -q '^figure=fig3$' "$emit/experiment.txt" || { echo "no manifest"; exit 1; }
for curve in adaptive static-10000 static-2500 static-500 static-100; do
  [ -d "$emit/$curve" ] && [ ! -e "$emit/$curve/seed1" ] || { echo "curve folder $curve"; exit 1; }
done
while read -r program rest; do
  [[ "$program" = /* ]] || { echo "program path not absolute: $program"; exit 1; }
  [[ "$rest" = *"--resume-or-start --quiet --out $emit/"* ]] || { echo "bad line: $rest"; exit 1; }
done <<< "$emitted"
echo "experiment tiny: ok"
