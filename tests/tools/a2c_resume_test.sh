#!/usr/bin/env bash
# An A2C run stopped by SIGINT (mid-epoch, mid-rollout, wherever the signal lands) and resumed
# with --resume ends with the same scores.csv (every column but the wall-clock seconds) and the
# same checkpoint as a run never stopped, with no heap after startup; a resume that changes the actors is refused by name.
# Usage: a2c_resume_test.sh SIM DIR
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
flags=(--algo a2c --grid 5 --actors 3 --rollout 4 --epochs 3 --steps-per-epoch 600 --p-epochs 5
  --quiet)
"$sim" train "${flags[@]}" --out "$dir/straight"

"$sim" train "${flags[@]}" --out "$dir/stopped" &
pid=$!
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
cp "$dir/stopped/checkpoint" "$dir/before-refusal"
set +e
message=$("$sim" train --out "$dir/stopped" --resume --actors 4 --quiet 2>&1)
code=$?
set -e
[ "$code" -eq 1 ] || { echo "a changed --actors resumed (exit $code)"; exit 1; }
echo "$message" | grep -q "actors is 3 in the file but 4 in this run" ||
  { echo "unexpected refusal: $message"; exit 1; }
cmp "$dir/before-refusal" "$dir/stopped/checkpoint" || { echo "the refusal touched the checkpoint"; exit 1; }
"$sim" train --out "$dir/stopped" --resume --quiet
cut -d, -f1-12 "$dir/straight/scores.csv" > "$dir/a.csv"
cut -d, -f1-12 "$dir/stopped/scores.csv" > "$dir/b.csv"
diff "$dir/a.csv" "$dir/b.csv" || { echo "resumed scores differ"; exit 1; }
cmp "$dir/straight/checkpoint" "$dir/stopped/checkpoint" || { echo "checkpoints differ"; exit 1; }
[ "$(wc -l < "$dir/a.csv")" -eq 4 ] || { echo "expected 3 epochs"; exit 1; }
grep -q '"resumed": true' "$dir/stopped/summary.json" || { echo "summary does not say resumed"; exit 1; }
grep -q '"heap_allocations_after_startup": 0,' "$dir/stopped/summary.json" ||
  { echo "the resumed run allocated after startup"; exit 1; }
echo "a2c sigint resume: ok"
