#!/usr/bin/env bash
# train --demos refuses a bad folder before anything exists: exit 2, one stderr line naming the
# file and the number, and no run folder; a malformed episode_starts.npy is refused too, although
# a run without a frame history never reads the starts, and a folder without the file trains.
# `record` refuses to replace files. A resumed run refuses a changed set (exit 2, its folder as it
# was) and continues from the unchanged one.
# Each refused case runs its train command with --out DIR/run-<case> appended.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
# Grid 3: routes of 3 steps, so 2 episodes are 6 pairs and 3 are 9 (episode_starts.npy: '<i4'
# (0, 3) and (0, 3, 6)).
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
# npy FILE DESCR SHAPE DATA: a version 1.0 .npy file laid out as np.save lays it out, DATA as
# printf escapes.
npy() {
  local header="{'descr': '$2', 'fortran_order': False, 'shape': $3, }"
  header+=$(printf '%*s' $((63 - (10 + ${#header}) % 64)) '')
  local length=$((${#header} + 1))
  {
    printf '\x93NUMPY\x01\x00'
    printf "\\x$(printf %02x $((length % 256)))\\x$(printf %02x $((length / 256)))"
    printf '%s\n' "$header"
    printf "$4"
  } > "$1"
}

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
variant first && patch "$dir/first/episode_starts.npy" 128 01
refused first "--demos .*/first: episode_starts\.npy: first start is 1, expected 0$" \
  train "${tiny[@]}" --demos "$dir/first"
variant repeated && patch "$dir/repeated/episode_starts.npy" $((128 + 4)) 00
refused repeated "episode_starts\.npy: start 1 is 0, not after start 0 \(0\)$" \
  train "${tiny[@]}" --demos "$dir/repeated"
variant past && patch "$dir/past/episode_starts.npy" $((128 + 4)) 06
refused past "episode_starts\.npy: start 1 is 6, past the last pair \(5\)$" \
  train "${tiny[@]}" --demos "$dir/past"
variant starts_truncated && truncate -s -1 "$dir/starts_truncated/episode_starts.npy"
refused starts_truncated "episode_starts\.npy: truncated: shape \(2,\) needs 8 B of data, the file holds 7 B" \
  train "${tiny[@]}" --demos "$dir/starts_truncated"
variant starts_float && patch "$dir/starts_float/episode_starts.npy" 22 66  # '<i4' -> '<f4'
refused starts_float "episode_starts\.npy: dtype '<f4' is not an integer dtype" \
  train "${tiny[@]}" --demos "$dir/starts_float"
variant starts_rank2 && npy "$dir/starts_rank2/episode_starts.npy" '<i4' '(2, 1)' '\0\0\0\0\3\0\0\0'
refused starts_rank2 "episode_starts\.npy: shape \(2, 1\), expected \(e,\)$" \
  train "${tiny[@]}" --demos "$dir/starts_rank2"
variant starts_empty && npy "$dir/starts_empty/episode_starts.npy" '|u1' '(0,)' ''
refused starts_empty "episode_starts\.npy holds 0 starts; expected at least 1" \
  train "${tiny[@]}" --demos "$dir/starts_empty"
variant starts_many && npy "$dir/starts_many/episode_starts.npy" '|u1' '(7,)' '\0\1\2\3\4\5\6'
refused starts_many "episode_starts\.npy holds 7 starts for 6 pairs" \
  train "${tiny[@]}" --demos "$dir/starts_many"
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

# A folder without episode_starts.npy holds pairs with no episode boundaries: enough for P.
variant no_starts && rm "$dir/no_starts/episode_starts.npy"
"$sim" train "${tiny[@]}" --demos "$dir/no_starts" --out "$dir/run-no-starts"
grep -q '"demo_pairs": 6,' "$dir/run-no-starts/summary.json" || { echo "no_starts: not trained on 6 pairs"; exit 1; }

# record never replaces a file, episode_starts.npy included (alone, it would be read as the
# boundaries of whatever pairs record wrote beside it).
cp "$dir/good/frames.npy" "$dir/frames.before"
set +e
"$sim" record --grid 3 --episodes 3 --out "$dir/good" 2> "$dir/record.err"
code=$?
set -e
[ "$code" = 2 ] || { echo "record over a folder: exit $code, expected 2"; exit 1; }
grep -q "already holds frames.npy; not replacing it" "$dir/record.err" || { cat "$dir/record.err"; exit 1; }
cmp -s "$dir/frames.before" "$dir/good/frames.npy" || { echo "record replaced frames.npy"; exit 1; }
mkdir "$dir/stale"
cp "$dir/nine/episode_starts.npy" "$dir/stale/"
set +e
"$sim" record --grid 3 --episodes 2 --out "$dir/stale" 2> "$dir/stale.err"
code=$?
set -e
[ "$code" = 2 ] || { echo "record beside an episode_starts.npy: exit $code, expected 2"; exit 1; }
grep -q "already holds episode_starts.npy; not replacing it" "$dir/stale.err" || { cat "$dir/stale.err"; exit 1; }
[ "$(ls "$dir/stale")" = episode_starts.npy ] || { echo "record wrote beside episode_starts.npy"; exit 1; }
cmp -s "$dir/nine/episode_starts.npy" "$dir/stale/episode_starts.npy" || { echo "record replaced episode_starts.npy"; exit 1; }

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
