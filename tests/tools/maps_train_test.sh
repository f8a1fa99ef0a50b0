#!/usr/bin/env bash
# A map written by hand trains from the command line on both new tasks:
# 1. train --task maze|first-person --map FILE runs; args and summary.json record the task, the
#    map's absolute path and its CRC32; plan prints the view cache.
# 2. --resume refuses a changed map (exit 2, one line, the run's files untouched) and a run whose
#    views were drawn otherwise, and continues with the unchanged one, ending with the scores of a
#    run never stopped.
# 3. An experiment counts task and map as identity: an identical run under another experiment is
#    reused, a run of another map is not.
# 4. --task grid is the grid as it was without --task: the same args-independent scores.
# 5. export (int8 calibrated on the task's states) and eval work on the first-person run, and
#    eval of the int8 file against the f32 one reports the agreement.
set -euo pipefail
sim=$1
export_tool=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }
cols() { cut -d, -f1-8 "$1"; }

# Rows top first: a room with a pillar, the start facing east.
printf '######\n#...G#\n#.##.#\n#>...#\n######\n' > "$dir/room.map"
crc=$(python3 -c "import zlib,sys; print('%08x' % zlib.crc32(open(sys.argv[1],'rb').read()))" "$dir/room.map")
tiny=(--epochs 2 --steps-per-epoch 200 --replay-start 50 --p-epochs 5 --quiet)

for task in maze first-person; do
  run="$dir/$task"
  "$sim" train --task "$task" --map "$dir/room.map" "${tiny[@]}" --out "$run"
  [ "$(wc -l < "$run/scores.csv")" -eq 3 ] || fail "$task: expected 2 epochs"
  grep -qx "task=$task" "$run/args" || fail "$task: args: $(cat "$run/args")"
  grep -qx "map=$dir/room.map" "$run/args" || fail "$task: args lack the map's absolute path"
  grep -qx "map-crc32=$crc" "$run/args" || fail "$task: args lack the map's CRC32 $crc"
  grep -Eqx "views-crc32=[0-9a-f]{8}" "$run/args" || fail "$task: args lack the views' CRC32"
  grep -q "\"task\": \"$task\"" "$run/summary.json" || fail "$task: summary lacks the task"
  grep -q "\"map_crc32\": \"$crc\"" "$run/summary.json" || fail "$task: summary lacks the CRC"
  grep -q '"heap_allocations_after_startup": 0' "$run/summary.json" ||
    fail "$task: heap after startup: $(grep heap "$run/summary.json")"
done
"$sim" plan --task first-person --map "$dir/room.map" | grep -Eq 'first_person\.views +282,240' ||
  fail "plan: no 282,240 B view cache (10 floor cells x 4 headings x 7,056 B)"

# 2. Resume: a changed map is refused, the unchanged one continues.
"$sim" train --task first-person --map "$dir/room.map" --epochs 1 --steps-per-epoch 200 \
  --replay-start 50 --p-epochs 5 --quiet --out "$dir/resumed"
cp "$dir/room.map" "$dir/room.orig"
printf '######\n#...G#\n#.#..#\n#>...#\n######\n' > "$dir/room.map"
sum_before=$(md5sum "$dir/resumed/checkpoint" "$dir/resumed/scores.csv")
set +e
"$sim" train --out "$dir/resumed" --resume --epochs 2 2> "$dir/changed.err"
code=$?
set -e
[ "$code" = 2 ] || fail "resume with a changed map: exit $code"
[ "$(wc -l < "$dir/changed.err")" = 1 ] || fail "resume: $(cat "$dir/changed.err")"
grep -q "the run was made with $crc (the map changed)" "$dir/changed.err" ||
  fail "resume: $(cat "$dir/changed.err")"
[ "$(md5sum "$dir/resumed/checkpoint" "$dir/resumed/scores.csv")" = "$sum_before" ] ||
  fail "the refused resume touched the run"
cp "$dir/room.orig" "$dir/room.map"
# A run made by a build that drew the views otherwise (its recorded views CRC differs) is refused.
cp "$dir/resumed/args" "$dir/args.orig"
sed -i 's/^views-crc32=.*/views-crc32=00000000/' "$dir/resumed/args"
set +e
"$sim" train --out "$dir/resumed" --resume --epochs 2 2> "$dir/views.err"
code=$?
set -e
[ "$code" = 2 ] && grep -q 'views with CRC32 [0-9a-f]*, the run was made with 00000000 (the renderer changed since)' "$dir/views.err" ||
  fail "resume across a renderer change: exit $code: $(cat "$dir/views.err")"
cp "$dir/args.orig" "$dir/resumed/args"
"$sim" train --out "$dir/resumed" --resume --epochs 2 --quiet
diff <(cols "$dir/first-person/scores.csv") <(cols "$dir/resumed/scores.csv") ||
  fail "resumed first-person run differs from the straight one"

# 3. Experiment identity: the same task and map are reused, another map is not.
exp=(--seeds 1 --epochs 1 --steps-per-epoch 200 --replay-start 50 --p-epochs 5 --jobs 2)
"$sim" experiment fig4 --task maze --map "$dir/room.map" "${exp[@]}" --out "$dir/runs/a" > /dev/null
out=$("$sim" experiment fig4 --task maze --map "$dir/room.map" "${exp[@]}" --out "$dir/runs/b")
grep -q '2 runs (2 already finished, 2 reused from other experiments)' <<< "$out" ||
  fail "the identical maze runs were not reused: $out"
printf '######\n#..G.#\n#.##.#\n#>...#\n######\n' > "$dir/other.map"
out=$("$sim" experiment fig4 --task maze --map "$dir/other.map" "${exp[@]}" --out "$dir/runs/c")
grep -q '2 runs (0 already finished, 0 reused from other experiments)' <<< "$out" ||
  fail "runs of another map were reused: $out"
out=$("$sim" experiment fig4 --task first-person --map "$dir/room.map" "${exp[@]}" --out "$dir/runs/d")
grep -q '0 reused' <<< "$out" || fail "first-person runs reused maze runs: $out"
grep -qx 'task=maze' "$dir/runs/a/experiment.txt" || fail "manifest lacks the task"
set +e
"$sim" experiment fig4 --task first-person --map "$dir/room.map" "${exp[@]}" --out "$dir/runs/a" \
  > /dev/null 2> "$dir/other-task.err"
code=$?
set -e
[ "$code" = 2 ] && grep -q 'holds fig4 on maze room.map' "$dir/other-task.err" ||
  fail "an experiment folder of another task was not refused: $(cat "$dir/other-task.err")"

# 4. --task grid is the grid without --task.
grid=(--grid 3 --epochs 2 --steps-per-epoch 150 --replay-start 50 --p-epochs 5 --quiet)
"$sim" train "${grid[@]}" --out "$dir/grid-default"
"$sim" train --task grid "${grid[@]}" --out "$dir/grid-named"
diff <(cols "$dir/grid-default/scores.csv") <(cols "$dir/grid-named/scores.csv") ||
  fail "--task grid differs from the default"
cmp -s "$dir/grid-default/checkpoint" "$dir/grid-named/checkpoint" ||
  fail "--task grid's checkpoint differs"
! grep -q '"task"' "$dir/grid-default/summary.json" || fail "the grid's summary gained a task field"

# 5. Export and eval on the first-person run.
"$export_tool" --from "$dir/first-person" --net q --dtype f32 --out "$dir/fp-f32.rlsw" > /dev/null
"$export_tool" --from "$dir/first-person" --net q --dtype int8 --out "$dir/fp-int8.rlsw" > "$dir/export.out"
grep -q 'calibrated on 40 of 40 states' "$dir/export.out" ||
  fail "int8 export not calibrated on the task's 40 states: $(cat "$dir/export.out")"
out=$("$sim" eval --task first-person --map "$dir/room.map" --weights "$dir/fp-int8.rlsw" \
  --reference "$dir/fp-f32.rlsw")
grep -Eq 'on the first-person .*room\.map \(6x5\): test session (success|fail) in [0-9]+ steps \(shortest 6\)' <<< "$out" ||
  fail "eval: $out"
grep -Eq 'greedy action agrees on [0-9]+ of 40 states' <<< "$out" || fail "eval --reference: $out"
"$sim" eval --task first-person --map "$dir/room.map" --weights "$dir/fp-f32.rlsw" --dump-q \
  > "$dir/q.csv" 2> /dev/null
[ "$(head -1 "$dir/q.csv")" = "state,q0,q1,q2" ] && [ "$(wc -l < "$dir/q.csv")" -eq 41 ] ||
  fail "dump-q: $(head -2 "$dir/q.csv")"
echo "maps: both tasks train from a hand-written map; resume, reuse, export and eval hold"
