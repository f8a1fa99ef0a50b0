#!/usr/bin/env bash
# The external task against `rlshape-sim serve`: a run on the 5x5 grid served over the protocol
# gives the in-process grid run's scores.csv (every column but the seconds), checkpoint and
# exported rlsw bytes, bit for bit; so does a run resumed at an epoch's end; record writes the
# same demonstration files and eval the same test session.
# Usage: external_serve_test.sh SIM EXPORT DIR
set -euo pipefail
sim=$1
export_tool=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
serve="$sim serve --task grid --grid 5"
flags=(--steps-per-epoch 300 --replay-start 100 --eps-decay-steps 600 --quiet)

same_run() {  # same_run A B: scores (but seconds) and checkpoint
  cut -d, -f1-8 "$1/scores.csv" > "$dir/a.csv"
  cut -d, -f1-8 "$2/scores.csv" > "$dir/b.csv"
  diff "$dir/a.csv" "$dir/b.csv" || { echo "scores differ: $1 $2"; exit 1; }
  cmp "$1/checkpoint" "$2/checkpoint" || { echo "checkpoints differ: $1 $2"; exit 1; }
}

"$sim" train --task grid --grid 5 "${flags[@]}" --epochs 2 --out "$dir/grid"
"$sim" train --task external --env-cmd "$serve" "${flags[@]}" --epochs 2 --out "$dir/external"
same_run "$dir/grid" "$dir/external"
[ "$(wc -l < "$dir/a.csv")" -eq 3 ] || { echo "expected 2 epochs"; exit 1; }
grep -q '"heap_allocations_after_startup": 0' "$dir/external/summary.json" ||
  { echo "the external run allocated after startup"; exit 1; }

# Resumed at an epoch's end: one epoch, then --resume to two.
"$sim" train --task external --env-cmd "$serve" "${flags[@]}" --epochs 1 --out "$dir/resumed"
"$sim" train --out "$dir/resumed" --resume --epochs 2 --quiet
same_run "$dir/grid" "$dir/resumed"

# Plain DQN (no P) too.
"$sim" train --task grid --grid 5 "${flags[@]}" --epochs 2 --shaping off --out "$dir/grid-plain"
"$sim" train --task external --env-cmd "$serve" "${flags[@]}" --epochs 2 --shaping off --out "$dir/ext-plain"
same_run "$dir/grid-plain" "$dir/ext-plain"

"$export_tool" --from "$dir/grid" --net q --dtype f32 --out "$dir/grid.rlsw" > /dev/null
"$export_tool" --from "$dir/external" --net q --dtype f32 --out "$dir/external.rlsw" > /dev/null
cmp "$dir/grid.rlsw" "$dir/external.rlsw" || { echo "rlsw files differ"; exit 1; }
"$export_tool" --from "$dir/external" --net p --dtype f32 --out "$dir/external-p.rlsw" > /dev/null
"$export_tool" --from "$dir/grid" --net p --dtype f32 --out "$dir/grid-p.rlsw" > /dev/null
cmp "$dir/grid-p.rlsw" "$dir/external-p.rlsw" || { echo "P's rlsw files differ"; exit 1; }

"$sim" record --task grid --grid 5 --out "$dir/demos-grid" > /dev/null
"$sim" record --task external --env-cmd "$serve" --out "$dir/demos-external" > /dev/null
for f in frames.npy actions.npy episode_starts.npy; do
  cmp "$dir/demos-grid/$f" "$dir/demos-external/$f" || { echo "record: $f differs"; exit 1; }
done
# A run from the recorded folder is the teacher's run.
"$sim" train --task external --env-cmd "$serve" "${flags[@]}" --epochs 2 --demos "$dir/demos-external" \
  --out "$dir/from-demos"
cut -d, -f1-8 "$dir/grid/scores.csv" > "$dir/a.csv"
cut -d, -f1-8 "$dir/from-demos/scores.csv" > "$dir/b.csv"
diff "$dir/a.csv" "$dir/b.csv" || { echo "the run from recorded demonstrations differs"; exit 1; }

"$sim" eval --weights "$dir/grid.rlsw" --grid 5 > "$dir/eval-grid.txt"
"$sim" eval --weights "$dir/external.rlsw" --task external --env-cmd "$serve" > "$dir/eval-ext.txt"
session() { sed -e 's/.*test session/test session/' -e 's/; arena.*//' "$1"; }
[ "$(session "$dir/eval-grid.txt")" = "$(session "$dir/eval-ext.txt")" ] ||
  { echo "eval differs:"; cat "$dir/eval-grid.txt" "$dir/eval-ext.txt"; exit 1; }
echo "external against serve: ok"
