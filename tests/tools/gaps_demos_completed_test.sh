#!/usr/bin/env bash
# A completed --demos run reports itself on --resume without its demonstrations (the folder gone,
# or changed): exit 0, "already completed", its files untouched. A resumed run with epochs still
# to train keeps refusing a missing or changed folder (exit 2, one stderr line naming --demos, its
# files untouched) and trains once the recorded set is back.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
demos="$dir/demos"
run="$dir/run"
fail() { echo "demos completed: $*" >&2; exit 1; }
# Grid 3: routes of 3 steps, 2 episodes are 6 pairs, 3 are 9.
"$sim" record --grid 3 --episodes 2 --out "$demos" > /dev/null
cp -r "$demos" "$dir/demos.kept"
"$sim" train --grid 3 --epochs 1 --steps-per-epoch 100 --replay-start 50 --p-epochs 2 \
  --demos "$demos" --out "$run" > "$dir/train.log"
grep -q '"epochs_completed": 1,' "$run/summary.json" || fail "the first run did not finish 1 epoch"
snapshot() { cat "$run/summary.json" "$run/scores.csv" "$run/checkpoint" "$run/args" | cksum; }
before=$(snapshot)

# completed NAME: train --out RUN --resume must exit 0 saying it has completed 1 epoch.
completed() {
  set +e
  "$sim" train --out "$run" --resume > "$dir/$1.out" 2> "$dir/$1.err"
  local code=$?
  set -e
  local shown="$1: exit $code; stdout: $(cat "$dir/$1.out"); stderr: $(cat "$dir/$1.err")"
  [ "$code" = 0 ] || fail "$shown (expected exit 0)"
  grep -q "has already completed 1 epochs" "$dir/$1.out" || fail "$shown (expected 'already completed')"
  [ "$(snapshot)" = "$before" ] || fail "$1: the completed run's files changed"
}
# refused NAME REGEX: train --out RUN --resume --epochs 2 must exit 2 with one stderr line
# matching REGEX and leave the run's files as they were.
refused() {
  set +e
  "$sim" train --out "$run" --resume --epochs 2 > "$dir/$1.out" 2> "$dir/$1.err"
  local code=$?
  set -e
  local shown="$1: exit $code; stderr: $(cat "$dir/$1.err")"
  [ "$code" = 2 ] || fail "$shown (expected exit 2)"
  [ "$(wc -l < "$dir/$1.err")" = 1 ] || fail "$shown (expected one line)"
  grep -Eq -- "$2" "$dir/$1.err" || fail "$shown (expected '$2')"
  [ "$(snapshot)" = "$before" ] || fail "$1: the refused run's files changed"
}

rm -rf "$demos"
completed gone
refused gone "--resume: --demos .*/demos: frames\.npy: file: cannot open"

"$sim" record --grid 3 --episodes 3 --out "$demos" > /dev/null
completed more_pairs
refused more_pairs "--demos .*frames\.npy holds 9 pairs, the run was started with 6"

rm -rf "$demos"
cp -r "$dir/demos.kept" "$demos"
printf '\x01' | dd of="$demos/frames.npy" bs=1 seek=200 conv=notrunc status=none
completed changed_bytes
refused changed_bytes "--demos .*frames\.npy has CRC32 [0-9a-f]{8}, the run was started with [0-9a-f]{8}"

# The recorded set back: the run trains on.
rm -rf "$demos"
cp -r "$dir/demos.kept" "$demos"
"$sim" train --out "$run" --resume --epochs 2 --quiet > "$dir/resumed.log" ||
  fail "the restored set was refused: $(cat "$dir/resumed.log")"
grep -q '"epochs_completed": 2,' "$run/summary.json" || fail "the run did not resume to 2 epochs"
echo "demos completed: ok"
