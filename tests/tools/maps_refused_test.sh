#!/usr/bin/env bash
# A bad map is refused before anything is written, by every command that takes --map: exit 2, one
# stderr line naming the file, the line and column where there is one, and the problem, and no
# run folder (train), demonstration folder (record), picture (render) or experiment folder.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"

# map NAME TEXT: a map file written with printf (so \r, \t and bytes can be spelled).
map() { printf "$2" > "$dir/$1.map"; }
map good '#####\n#S.G#\n#####\n'
map character '#####\n#S.x#\n#..G#\n#####\n'
map tab '#####\n#S.\tG\n#####\n'
map lone_cr '#####\n#S.\r#\n#..G#\n#####\n'
map no_start '#####\n#..G#\n#####\n'
map two_starts '#####\n#S.G#\n#.^.#\n#####\n'
map no_goal '#####\n#S..#\n#####\n'
map two_goals '#####\n#S.G#\n#..G#\n#####\n'
map unreachable '#####\n#S#G#\n#####\n'
map ragged '#####\n#S.G#\n####\n'
map blank_between '#####\n#S.G#\n\n#####\n'
map one_row '#S.G#\n'
map one_column '#\nS\nG\n#\n'
map empty ''
map binary '#####\n#S\0G#\n#####\n'
map high_byte '#####\n#S\xc3\xa9G#\n#####\n'
# 65 columns, and 65 rows.
{ printf 'S'; printf '.%.0s' {1..63}; printf 'G\n'; } > "$dir/wide.map"
{ printf 'S.\n'; for _ in {1..63}; do printf '..\n'; done; printf 'G.\n'; } > "$dir/tall.map"

# refused NAME REGEX ARGS...: rlshape-sim ARGS must exit 2 with one stderr line matching REGEX and
# leave nothing new in $dir/out.
refused() {
  local name=$1 regex=$2
  shift 2
  rm -rf "$dir/out"
  mkdir -p "$dir/out"
  set +e
  "$sim" "$@" > "$dir/$name.stdout" 2> "$dir/$name.err"
  local code=$?
  set -e
  local shown="$name: exit $code; stderr: $(cat "$dir/$name.err")"
  [ "$code" = 2 ] || { echo "$shown (expected exit 2)"; exit 1; }
  [ "$(wc -l < "$dir/$name.err")" = 1 ] || { echo "$shown (expected one line)"; exit 1; }
  grep -Eq -- "$regex" "$dir/$name.err" || { echo "$shown (expected '$regex')"; exit 1; }
  [ -z "$(ls -A "$dir/out")" ] || { echo "$name: wrote $(ls "$dir/out")"; exit 1; }
}

m=$dir
tiny=(--epochs 1 --steps-per-epoch 20 --replay-start 10 --p-epochs 2 --quiet)
for task in maze first-person; do
  t=(train --task "$task" "${tiny[@]}" --out "$dir/out/run")
  refused "$task-character" "--map $m/character\.map:2:4: character 'x' is not one of # \. G S \^ > v <" "${t[@]}" --map "$m/character.map"
  refused "$task-tab" "tab\.map:2:4: character 0x09 is not one of" "${t[@]}" --map "$m/tab.map"
  refused "$task-lone_cr" "lone_cr\.map:2:4: character 0x0d " "${t[@]}" --map "$m/lone_cr.map"
  refused "$task-no_start" "no_start\.map: no start \(S, or \^ > v < for its heading\)" "${t[@]}" --map "$m/no_start.map"
  refused "$task-two_starts" "two_starts\.map:3:3: two starts \(S \^ > v <\): line 2, column 2 and line 3, column 3" "${t[@]}" --map "$m/two_starts.map"
  refused "$task-no_goal" "no_goal\.map: no goal \(G\)" "${t[@]}" --map "$m/no_goal.map"
  refused "$task-two_goals" "two_goals\.map:3:4: two goals \(G\): line 2, column 4 and line 3, column 4" "${t[@]}" --map "$m/two_goals.map"
  refused "$task-unreachable" "unreachable\.map:2:4: the goal cannot be reached from the start \(line 2, column 2\)" "${t[@]}" --map "$m/unreachable.map"
  refused "$task-ragged" "ragged\.map:3:5: line 3 has 4 characters, line 1 has 5 \(ragged rows" "${t[@]}" --map "$m/ragged.map"
  refused "$task-blank_between" "blank_between\.map:3:1: line 3 is empty" "${t[@]}" --map "$m/blank_between.map"
  refused "$task-one_row" "one_row\.map: the map is 5 x 1 \(columns x rows\); each side must be 2\.\.64" "${t[@]}" --map "$m/one_row.map"
  refused "$task-one_column" "one_column\.map: the map is 1 x 4 \(columns x rows\); each side must be 2\.\.64" "${t[@]}" --map "$m/one_column.map"
  refused "$task-wide" "wide\.map:1:65: the map is 65 columns wide, more than 64" "${t[@]}" --map "$m/wide.map"
  refused "$task-tall" "tall\.map:65:1: the map has more than 64 rows" "${t[@]}" --map "$m/tall.map"
  refused "$task-empty" "empty\.map: the map is empty" "${t[@]}" --map "$m/empty.map"
  refused "$task-binary" "binary\.map: not a text file: byte 8 is 0x00" "${t[@]}" --map "$m/binary.map"
  refused "$task-high_byte" "high_byte\.map: not a text file: byte 8 is 0xc3" "${t[@]}" --map "$m/high_byte.map"
  refused "$task-missing" "--map $m/none\.map: no such file, and not a built-in map \(example, rooms3" "${t[@]}" --map "$m/none.map"
  refused "$task-no_map" "--task $task needs --map FILE\|NAME" "${t[@]}"
  refused "$task-grid_flag" "--grid is the grid's size; --task $task takes --map" "${t[@]}" --map "$m/good.map" --grid 5
done
head -c 70000 /dev/zero | tr '\0' '#' > "$dir/huge.map"
refused huge "huge\.map: 70000 bytes, more than a map file can be \(65536\)" train --task maze --map "$m/huge.map" "${tiny[@]}" --out "$dir/out/run"
refused directory "--map $m/out: not a regular file" train --task maze --map "$m/out" "${tiny[@]}" --out "$dir/out/run"
refused maze-tags "--wall-tags is for --task first-person, not maze" train --task maze --map "$m/good.map" --wall-tags off "${tiny[@]}" --out "$dir/out/run"
refused bad-tags "--wall-tags" train --task first-person --map "$m/good.map" --wall-tags maybe "${tiny[@]}" --out "$dir/out/run"
refused grid-map "--map is for --task maze\|first-person, not grid" train "${tiny[@]}" --map "$m/good.map" --out "$dir/out/run"
refused bad-task "--task " train --task maze3d --map "$m/good.map" "${tiny[@]}" --out "$dir/out/run"

# The other commands that take --map refuse the same way, before writing.
refused record "character\.map:2:4: character 'x'" record --task first-person --map "$m/character.map" --out "$dir/out/demos"
refused plan "ragged\.map:3:5: " plan --task maze --map "$m/ragged.map"
refused render "unreachable\.map:2:4: the goal cannot" render --task first-person --map "$m/unreachable.map" --sheet --out "$dir/out/sheet.png"
refused render-wall "--cell 1 is \(x 0, y 0\), a wall of the map" render --task first-person --map "$m/good.map" --cell 1 --out "$dir/out/view.png"
refused render-heading "--heading must be N, E, S or W, got 'up'" render --task first-person --map "$m/good.map" --cell 5 --heading up --out "$dir/out/view.png"
refused experiment "two_goals\.map:3:4: two goals" experiment fig4 --task maze --map "$m/two_goals.map" --seeds 1 --epochs 1 --out "$dir/out/exp"
refused eval "no_goal\.map: no goal" eval --task first-person --map "$m/no_goal.map" --weights "$m/good.map"
refused maze-size "--size '3by3' is not WxH" maze --size 3by3 --out "$dir/out/m.map"
refused maze-range "--size maze generator: 32x3 cells; each side must be 1\.\.31" maze --size 32x3 --out "$dir/out/m.map"
refused maze-one "--size maze generator: a 1x1 maze has no room" maze --size 1x1 --out "$dir/out/m.map"
"$sim" maze --size 2x2 --out "$dir/out/kept.map" > /dev/null
cp "$dir/out/kept.map" "$dir/kept.copy"
set +e
"$sim" maze --size 3x3 --out "$dir/out/kept.map" 2> "$dir/kept.err"
code=$?
set -e
[ "$code" = 2 ] && grep -q "already exists; not replacing it" "$dir/kept.err" &&
  cmp -s "$dir/out/kept.map" "$dir/kept.copy" || { echo "maze replaced an existing file"; exit 1; }
echo "every bad map refused in one line, nothing written"
