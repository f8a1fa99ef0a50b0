#!/usr/bin/env bash
# A run stopped by SIGINT (mid-epoch, wherever the signal lands) and resumed with --resume ends
# with the same scores.csv (every column but the wall-clock seconds) and the same checkpoint as a
# run never stopped. Usage: train_resume_test.sh SIM DIR [TASK FLAGS...] (default --grid 5).
set -euo pipefail
sim=$1
dir=$2
shift 2
task=("$@")
[ ${#task[@]} -gt 0 ] || task=(--grid 5)
rm -rf "$dir"
mkdir -p "$dir"
flags=("${task[@]}" --epochs 3 --steps-per-epoch 400 --replay-start 100 --eps-decay-steps 800
  --quiet)
"$sim" train "${flags[@]}" --out "$dir/straight"

"$sim" train "${flags[@]}" --out "$dir/stopped" &
pid=$!
# Stop it once the first epoch is written, so the signal lands inside a later epoch.
for _ in $(seq 1 600); do
  [ -f "$dir/stopped/scores.csv" ] && [ "$(wc -l < "$dir/stopped/scores.csv")" -ge 2 ] && break
  sleep 0.1
done
kill -INT "$pid"
set +e
wait "$pid"
code=$?
set -e
if [ "$code" -eq 0 ]; then
  echo "the run finished before the signal arrived; the test did not exercise a stop" >&2
  exit 1
fi
[ "$code" -eq 130 ] || { echo "expected exit 130 after SIGINT, got $code"; exit 1; }
grep -q '"interrupted": true' "$dir/stopped/summary.json" || { echo "summary does not say interrupted"; exit 1; }
"$sim" train --out "$dir/stopped" --resume --quiet
cut -d, -f1-8 "$dir/straight/scores.csv" > "$dir/a.csv"
cut -d, -f1-8 "$dir/stopped/scores.csv" > "$dir/b.csv"
diff "$dir/a.csv" "$dir/b.csv" || { echo "resumed scores differ"; exit 1; }
cmp "$dir/straight/checkpoint" "$dir/stopped/checkpoint" || { echo "checkpoints differ"; exit 1; }
[ "$(wc -l < "$dir/a.csv")" -eq 4 ] || { echo "expected 3 epochs"; exit 1; }
echo "sigint resume: ok"
