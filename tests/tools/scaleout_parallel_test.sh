#!/usr/bin/env bash
# The README's scale-out path through the real GNU parallel: a tiny experiment's emitted commands
# (--emit-commands prepares DIR; the lines hold absolute paths, so they run from any directory),
# one line run first and `collect` naming the runs still missing, then all of them through
# `parallel -j 2`, and `collect`'s CSV and SVG equal to what `experiment` itself writes when it
# trains the same runs in another folder.
set -euo pipefail
sim=$1
root=$2
command -v parallel > /dev/null || { echo "GNU parallel is not installed (apt-get install parallel)"; exit 1; }
rm -rf "$root"
mkdir -p "$root/here" "$root/elsewhere"
fail() { echo "FAIL: $*" >&2; exit 1; }
tiny=(fig4 --grid 5 --seeds 2 --epochs 2 --steps-per-epoch 300 --replay-start 100)

(cd "$root/here" && "$sim" experiment "${tiny[@]}" --emit-commands --out par/fig4 > cmds)
[ "$(wc -l < "$root/here/cmds")" -eq 4 ] || fail "expected 4 lines"
out=$("$sim" experiment collect "$root/here/par/fig4")
grep -q '0 of 4 runs finished' <<< "$out" && grep -q 'missing: shaping/seed1, shaping/seed2, plain/seed1, plain/seed2' <<< "$out" ||
  fail "collect before any run: $out"
(cd "$root/elsewhere" && head -1 "$root/here/cmds" | bash)
out=$("$sim" experiment collect "$root/here/par/fig4")
grep -q '1 of 4 runs finished' <<< "$out" && grep -q 'missing: shaping/seed2, plain/seed1, plain/seed2' <<< "$out" ||
  fail "collect after one run: $out"
(cd "$root/elsewhere" && parallel --will-cite -j 2 < "$root/here/cmds") || fail "parallel failed"
out=$("$sim" experiment collect "$root/here/par/fig4")
grep -q '4 of 4 runs finished' <<< "$out" && ! grep -q 'missing\|unfinished' <<< "$out" || fail "$out"

"$sim" experiment "${tiny[@]}" --jobs 2 --out "$root/reference/fig4" > "$root/reference.log"
diff "$root/reference/fig4/fig4.csv" "$root/here/par/fig4/fig4.csv" || fail "CSV differs"
diff "$root/reference/fig4/fig4.svg" "$root/here/par/fig4/fig4.svg" || fail "SVG differs"
echo "scale-out with GNU parallel: ok"
