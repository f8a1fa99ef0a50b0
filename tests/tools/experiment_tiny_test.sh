#!/usr/bin/env bash
# A tiny fig4 experiment (1 seed, 2 epochs of 300 steps): the CSV has the expected columns and a
# row per epoch and curve, the SVG is well-formed XML with one line per curve, and a second call
# runs nothing again.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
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
grep -q '2 runs (2 already finished)' <<< "$again" || { echo "finished runs ran again: $again"; exit 1; }
# --emit-commands: one line per run (5 curves x 2 seeds for fig3), and nothing run.
emitted=$("$sim" experiment fig3 --grid 5 --seeds 2 --epochs 3 --emit-commands --out "$dir-emit")
lines=$(grep -c ' train ' <<< "$emitted")
[ "$lines" -eq 10 ] || { echo "expected 10 command lines, got $lines"; exit 1; }
[ ! -e "$dir-emit" ] || { echo "--emit-commands created $dir-emit"; exit 1; }
echo "experiment tiny: ok"
