#!/usr/bin/env bash
# NumPy and rlshape-sim read each other's demonstration files: np.load reads `record`'s output
# back unchanged (tests/tools/demos_numpy.py check-record), and a folder NumPy writes with np.save
# (uint8 frames, '>i2' actions, '<i8' episode starts) trains P to exactly the run that `record`'s
# folder gives. Float or
# Fortran-order frames from np.save are refused (exit 2). summary.json's CRC32s are zlib's.
# Needs a python3 that imports numpy (Debian: python3-numpy, which .ci/run installs); without one
# this test fails rather than skip.
set -euo pipefail
sim=$1
script=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"

py=""
for candidate in "${RLS_PYTHON:-}" python3 /usr/bin/python3; do
  [ -n "$candidate" ] || continue
  if "$candidate" -c 'import numpy' 2>/dev/null; then
    py=$candidate
    break
  fi
done
[ -n "$py" ] || { echo "no python3 that imports numpy (install python3-numpy, or set RLS_PYTHON)"; exit 1; }

"$sim" record --grid 5 --episodes 5 --out "$dir/record" > /dev/null
for cell in 1 6 7 12 13 18 19; do
  "$sim" render --grid 5 --cell "$cell" --out "$dir/cell$cell.pgm" > /dev/null
done
"$py" "$script" check-record "$dir/record" "$dir"

"$py" "$script" write "$dir/record" "$dir/numpy"
grep -aq "'descr': '>i2'" "$dir/numpy/actions.npy" || { echo "np.save did not write '>i2' actions"; exit 1; }
grep -aq "'descr': '<i8'" "$dir/numpy/episode_starts.npy" || { echo "np.save did not write '<i8' starts"; exit 1; }

flags=(--grid 5 --epochs 1 --steps-per-epoch 200 --replay-start 100 --p-epochs 10 --quiet)
"$sim" train "${flags[@]}" --demos "$dir/record" --out "$dir/run-record"
"$sim" train "${flags[@]}" --demos "$dir/numpy" --out "$dir/run-numpy"
cut -d, -f1-8 "$dir/run-record/scores.csv" > "$dir/a.csv"
cut -d, -f1-8 "$dir/run-numpy/scores.csv" > "$dir/b.csv"
diff "$dir/a.csv" "$dir/b.csv" || { echo "the '>i2' folder trained differently"; exit 1; }
field() { sed -n "s/^  \"$2\": \(.*\),$/\1/p" "$1/summary.json"; }
for key in p_final_loss p_teacher_agreement p_samples final_score target_updates; do
  a=$(field "$dir/run-record" $key)
  b=$(field "$dir/run-numpy" $key)
  [ -n "$a" ] && [ "$a" = "$b" ] || { echo "$key: '$a' from record, '$b' from np.save"; exit 1; }
done
[ "$(field "$dir/run-numpy" p_samples)" = 35 ] || { echo "P did not train on 35 pairs"; exit 1; }
for run in record numpy; do
  crcs=$("$py" "$script" crc "$dir/$run")
  got="$(field "$dir/run-$run" demo_frames_crc32 | tr -d '"'),$(field "$dir/run-$run" demo_actions_crc32 | tr -d '"')"
  [ "$crcs" = "$got" ] || { echo "$run: summary CRC32s $got, zlib's $crcs"; exit 1; }
done

for kind in float32 fortran; do
  "$py" "$script" write-bad "$dir/record" "$dir/bad-$kind" "$kind"
  set +e
  "$sim" train "${flags[@]}" --demos "$dir/bad-$kind" --out "$dir/run-bad-$kind" 2> "$dir/$kind.err"
  code=$?
  set -e
  [ "$code" = 2 ] || { echo "$kind frames: exit $code, expected 2"; cat "$dir/$kind.err"; exit 1; }
  [ ! -e "$dir/run-bad-$kind" ] || { echo "$kind frames: the run folder was created"; exit 1; }
done
grep -q "frames.npy: dtype '<f4' is not an integer dtype" "$dir/float32.err" || { cat "$dir/float32.err"; exit 1; }
grep -q "frames.npy: fortran_order is True" "$dir/fortran.err" || { cat "$dir/fortran.err"; exit 1; }
echo "demos numpy: ok"
