#!/usr/bin/env bash
# `record`'s folder is the teacher: a 5x5 run from `train --demos` of 5 recorded episodes gives
# the same scores.csv (every column but the seconds) and the same P loss, agreement, score and
# counts in summary.json as the run that collects the 5 episodes itself, with the same plan.
# The --demos run records its set (folder, pairs, CRC32s) in args and summary.json and stays
# heap-free after startup.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
"$sim" record --grid 5 --episodes 5 --out "$dir/demos" > "$dir/record.log"
grep -q "35 pairs" "$dir/record.log" || { cat "$dir/record.log"; echo "record: expected 35 pairs"; exit 1; }

flags=(--grid 5 --epochs 2 --steps-per-epoch 300 --replay-start 100 --eps-decay-steps 600
       --p-epochs 20 --quiet)
"$sim" train "${flags[@]}" --demo-episodes 5 --out "$dir/teacher"
"$sim" train "${flags[@]}" --demos "$dir/demos" --out "$dir/recorded"

cut -d, -f1-8 "$dir/teacher/scores.csv" > "$dir/a.csv"
cut -d, -f1-8 "$dir/recorded/scores.csv" > "$dir/b.csv"
[ "$(wc -l < "$dir/a.csv")" -eq 3 ] || { echo "expected 2 epochs of scores"; exit 1; }
diff "$dir/a.csv" "$dir/b.csv" || { echo "scores differ between the teacher and its recording"; exit 1; }
field() { sed -n "s/^  \"$2\": \(.*\),$/\1/p" "$1/summary.json"; }
for key in final_score first_success_epoch p_final_loss p_teacher_agreement p_samples env_steps \
           grad_steps target_updates episodes arena_bytes_planned arena_bytes_high_water; do
  a=$(field "$dir/teacher" $key)
  b=$(field "$dir/recorded" $key)
  [ -n "$a" ] && [ "$a" = "$b" ] || { echo "$key: teacher '$a', recorded '$b'"; exit 1; }
done
[ "$(field "$dir/recorded" heap_allocations_after_startup)" = 0 ] ||
  { echo "the --demos run allocated after startup"; exit 1; }
[ "$(field "$dir/recorded" demo_pairs)" = 35 ] || { echo "summary: demo_pairs is not 35"; exit 1; }
[ "$(field "$dir/recorded" demo_episodes)" = null ] || { echo "summary: demo_episodes not null"; exit 1; }
demos_abs=$(cd "$dir/demos" && pwd -P)
[ "$(field "$dir/recorded" demos)" = "\"$demos_abs\"" ] || { echo "summary: demos is not $demos_abs"; exit 1; }
grep -qx "demos=$demos_abs" "$dir/recorded/args" || { echo "args: no demos=$demos_abs"; exit 1; }
grep -qx "demos-pairs=35" "$dir/recorded/args" || { echo "args: no demos-pairs=35"; exit 1; }
frames_crc=$(field "$dir/recorded" demo_frames_crc32 | tr -d '"')
actions_crc=$(field "$dir/recorded" demo_actions_crc32 | tr -d '"')
grep -qx "demos-crc32=$frames_crc,$actions_crc" "$dir/recorded/args" ||
  { echo "args: no demos-crc32=$frames_crc,$actions_crc"; exit 1; }
# gzip's trailer carries the CRC32 of its input: an independent check of the recorded values.
gzip_crc() { gzip -c < "$1" | tail -c 8 | od -An -tx4 -N4 | tr -d ' '; }
[ "$(gzip_crc "$dir/demos/frames.npy")" = "$frames_crc" ] || { echo "frames CRC32 is not gzip's"; exit 1; }
[ "$(gzip_crc "$dir/demos/actions.npy")" = "$actions_crc" ] || { echo "actions CRC32 is not gzip's"; exit 1; }
echo "demos teacher: ok"
