#!/usr/bin/env bash
# train --demos refuses a bad folder before anything exists: exit 2, one stderr line naming the
# file and the number, and no run folder. `record` refuses to replace files. A resumed run refuses
# a changed set (exit 2, its folder as it was) and continues from the unchanged one.
# Each refused case runs its train command with --out DIR/run-<case> appended.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
# Grid 3: routes of 3 steps, so 2 episodes are 6 pairs and 3 are 9.
"$sim" record --grid 3 --episodes 2 --out "$dir/good" > /dev/null
"$sim" record --grid 3 --episodes 3 --out "$dir/nine" > /dev/null
tiny=(--grid 3 --epochs 1 --steps-per-epoch 20 --replay-start 10 --p-epochs 2 --quiet)

# refused NAME REGEX ARGS...: rlshape-sim ARGS --out DIR/run-NAME must exit 2 with one stderr line
# matching REGEX and leave no DIR/run-NAME behind.
refused() {
  local name=$1 regex=$2
  shift 2
  local run="$dir/run-$name"
  set +e
  "$sim" "$@" --out "$run" > "$dir/$name.out" 2> "$dir/$name.err"
  local code=$?
  set -e
  local shown="$name: exit $code; stderr: $(cat "$dir/$name.err")"
  [ "$code" = 2 ] || { echo "$shown (expected exit 2)"; exit 1; }
  [ "$(wc -l < "$dir/$name.err")" = 1 ] || { echo "$shown (expected one line)"; exit 1; }
  grep -Eq -- "$regex" "$dir/$name.err" || { echo "$shown (expected '$regex')"; exit 1; }
  [ ! -e "$run" ] || { echo "$name: $run was created"; exit 1; }
}

variant() {  # a copy of the good folder to spoil
  rm -rf "$dir/$1"
  cp -r "$dir/good" "$dir/$1"
}
# patch FILE OFFSET BYTE: one byte overwritten in place.
patch() { printf "\\x$3" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none; }

variant action && patch "$dir/action/actions.npy" $((128 + 4 * 4)) 09
refused action "--demos .*/action: actions\.npy: element 4 is 9, allowed 0\.\.3" \
  train "${tiny[@]}" --demos "$dir/action"
variant negative && patch "$dir/negative/actions.npy" $((128 + 4 * 2 + 3)) ff
refused negative "actions\.npy: element 2 is -[0-9]+, allowed 0\.\.3" \
  train "${tiny[@]}" --demos "$dir/negative"
variant truncated && truncate -s -1 "$dir/truncated/frames.npy"
refused truncated "frames\.npy: truncated: shape \(6, 84, 84\) needs 42,336 B of data, the file holds 42,335 B" \
  train "${tiny[@]}" --demos "$dir/truncated"
variant trailing && printf 'x' >> "$dir/trailing/actions.npy"
refused trailing "actions\.npy: 1 B after the 24 B of data" train "${tiny[@]}" --demos "$dir/trailing"
variant magic && patch "$dir/magic/frames.npy" 1 6e
refused magic "frames\.npy: not a \.npy file: magic expected 93 4e 55 4d 50 59" \
  train "${tiny[@]}" --demos "$dir/magic"
variant version && patch "$dir/version/frames.npy" 6 04
refused version "frames\.npy: \.npy format version 4\.0" train "${tiny[@]}" --demos "$dir/version"
variant count && cp "$dir/nine/actions.npy" "$dir/count/actions.npy"
refused count "frames\.npy holds 6 frames but actions\.npy holds 9 actions" \
  train "${tiny[@]}" --demos "$dir/count"
refused missing "--demos .*/none: frames\.npy: file: cannot open" \
  train "${tiny[@]}" --demos "$dir/none"
refused shaping_off "--demos needs --shaping on" train "${tiny[@]}" --shaping off --demos "$dir/good"
refused with_episodes "--demos and --demo-episodes both choose" \
  train "${tiny[@]}" --demo-episodes 5 --demos "$dir/good"
refused pairs_mismatch "frames\.npy holds 6 pairs, --demos-pairs says 7" \
  train "${tiny[@]}" --demos "$dir/good" --demos-pairs 7
refused crc_mismatch "frames\.npy has CRC32 [0-9a-f]{8}, --demos-crc32 says 00000000" \
  train "${tiny[@]}" --demos "$dir/good" --demos-crc32 00000000,00000000
refused crc_text "--demos-crc32 'xyz' is not two CRC32s" \
  train "${tiny[@]}" --demos "$dir/good" --demos-crc32 xyz
refused pairs_alone "--demos-pairs needs --demos DIR" train "${tiny[@]}" --demos-pairs 6

# record never replaces a file.
cp "$dir/good/frames.npy" "$dir/frames.before"
set +e
"$sim" record --grid 3 --episodes 3 --out "$dir/good" 2> "$dir/record.err"
code=$?
set -e
[ "$code" = 2 ] || { echo "record over a folder: exit $code, expected 2"; exit 1; }
grep -q "already holds frames.npy; not replacing it" "$dir/record.err" || { cat "$dir/record.err"; exit 1; }
cmp -s "$dir/frames.before" "$dir/good/frames.npy" || { echo "record replaced frames.npy"; exit 1; }

# A resumed run holds its set to the recorded CRCs; its files stay as they were.
variant resumed
"$sim" train "${tiny[@]}" --demos "$dir/resumed" --out "$dir/run"
(cd "$dir/run" && md5sum args scores.csv summary.json checkpoint) > "$dir/run.md5"
patch "$dir/resumed/actions.npy" $((128 + 4 * 5)) 00  # a valid action, another set
set +e
"$sim" train --resume --epochs 2 --out "$dir/run" 2> "$dir/resume.err"
code=$?
set -e
[ "$code" = 2 ] || { echo "resume with a changed set: exit $code, expected 2"; exit 1; }
grep -Eq "^rlshape-sim train: --resume: --demos .*resumed: actions\.npy has CRC32 [0-9a-f]{8}, the run was started with [0-9a-f]{8} \(the demonstrations changed\)$" \
  "$dir/resume.err" || { cat "$dir/resume.err"; exit 1; }
(cd "$dir/run" && md5sum -c --quiet "$dir/run.md5") || { echo "the refused resume changed the run"; exit 1; }
cp "$dir/good/actions.npy" "$dir/resumed/actions.npy"
"$sim" train --resume --epochs 2 --out "$dir/run"
grep -q '"epochs_completed": 2,' "$dir/run/summary.json" || { echo "did not resume to 2 epochs"; exit 1; }
grep -q '"heap_allocations_after_startup": 0,' "$dir/run/summary.json" || { echo "resume allocated"; exit 1; }
grep -q '"demo_pairs": 6,' "$dir/run/summary.json" || { echo "resumed summary lost demo_pairs"; exit 1; }
# Shaping off is refused above, but not when P starts Q: then P learns from the recording.
"$sim" train "${tiny[@]}" --shaping off --init-q-from-p on --demos "$dir/good" --out "$dir/run-init-q"
grep -q '"p_samples": 6,' "$dir/run-init-q/summary.json" || { echo "init-q-from-p: P did not learn from --demos"; exit 1; }
echo "demos refused: ok"
