#!/usr/bin/env bash
# No duplicate compute: experiments sharing a work folder reuse each other's identical runs.
# 1. fig3's adaptive curve is fig4's plain curve: after fig4, fig3 links adaptive/seed1 to
#    fig4/plain/seed1 (a relative symlink, listed in reused.txt by its path from fig3 and said on
#    stdout; collect names its files inside fig3, no absolute path), trains only its four static
#    curves, and its adaptive rows equal fig4's plain rows. The reference is a run trained on its
#    own with the same flags outside any experiment: identical scores.
#    A history of 4 frames (--history 4) is another run: nothing of the one-frame runs is reused.
# 2. fig5's plain curve is fig3's K = 500; asked for one more epoch, fig5 resumes the shared run.
# 3. A run being trained by another process is waited for, not trained twice.
# 4. train refuses a run directory another process holds (its lock), with one line, exit 1.
set -euo pipefail
sim=$1
root=$2
rm -rf "$root"
mkdir -p "$root/a" "$root/b"
tiny=(--grid 5 --seeds 1 --steps-per-epoch 250 --replay-start 100)
fail() { echo "FAIL: $*" >&2; exit 1; }
cols() { cut -d, -f1-8 "$1"; }

"$sim" experiment fig4 "${tiny[@]}" --epochs 2 --jobs 2 --out "$root/a/fig4" > "$root/fig4.out"
before=$(stat -c %Y "$root/a/fig4/plain/seed1/scores.csv")
out=$("$sim" experiment fig3 "${tiny[@]}" --epochs 2 --jobs 2 --out "$root/a/fig3")
grep -q 'reusing adaptive seed 1: the identical run .*/a/fig4/plain/seed1' <<< "$out" ||
  fail "fig3 did not say it reused fig4's plain run: $out"
grep -q '5 runs (1 already finished, 1 reused from other experiments)' <<< "$out" || fail "$out"
[ "$(grep -c ' done ' <<< "$out")" -eq 4 ] || fail "expected 4 runs trained: $out"
[ "$(readlink "$root/a/fig3/adaptive/seed1")" = ../../fig4/plain/seed1 ] || fail "no relative link"
# reused.txt names the target from the experiment folder, never by the machine's absolute path.
[ "$(cat "$root/a/fig3/reused.txt")" = 'adaptive/seed1 -> ../fig4/plain/seed1' ] ||
  fail "reused.txt: $(cat "$root/a/fig3/reused.txt")"
out=$("$sim" experiment collect "$root/a/fig3")
[ "$out" = 'fig3: 5 of 5 runs finished, 5 of 5 curves have data; wrote fig3.csv and fig3.svg' ] ||
  fail "collect: $out"
[ "$(stat -c %Y "$root/a/fig4/plain/seed1/scores.csv")" = "$before" ] || fail "fig4's run was rewritten"
diff <(grep ',plain,' "$root/a/fig4/fig4.csv" | cut -d, -f1,3-) \
     <(grep ',adaptive,' "$root/a/fig3/fig3.csv" | cut -d, -f1,3-) || fail "curves differ"
"$sim" train --grid 5 --shaping off --target-update adaptive --seed 1 --epochs 2 \
  --steps-per-epoch 250 --replay-start 100 --quiet --out "$root/reference"
diff <(cols "$root/reference/scores.csv") <(cols "$root/a/fig3/adaptive/seed1/scores.csv") ||
  fail "the reused run differs from the same configuration trained on its own"

# 1b. A history of 4 frames is another run: fig4 at --history 4 reuses none of fig4's one-frame
#     runs, and its runs record the history.
out=$("$sim" experiment fig4 "${tiny[@]}" --epochs 2 --jobs 2 --history 4 --out "$root/a/fig4-h4")
grep -q '2 runs (0 already finished, 0 reused from other experiments)' <<< "$out" ||
  fail "fig4 at --history 4 reused one-frame runs: $out"
grep -qx 'history=4' "$root/a/fig4-h4/plain/seed1/args" || fail "the run did not record --history 4"
grep -q '"history": 4' "$root/a/fig4-h4/shaping/seed1/summary.json" || fail "summary lacks history"
# The manifest and the plot's title name the flags, which alone tell this folder from fig4's.
grep -qx 'flags=--replay-start 100 --history 4' "$root/a/fig4-h4/experiment.txt" ||
  fail "the manifest lacks the flags: $(cat "$root/a/fig4-h4/experiment.txt")"
grep -q '(--replay-start 100 --history 4)' "$root/a/fig4-h4/fig4.svg" ||
  fail "the plot's title lacks the flags"
grep -qx 'flags=--replay-start 100' "$root/a/fig4/experiment.txt" ||
  fail "fig4's manifest: $(cat "$root/a/fig4/experiment.txt")"

out=$("$sim" experiment fig5 "${tiny[@]}" --epochs 3 --jobs 2 --out "$root/a/fig5")
grep -q 'reusing plain seed 1: the identical run .*/a/fig3/static-500/seed1' <<< "$out" || fail "$out"
[ "$(cat "$root/a/fig5/reused.txt")" = 'plain/seed1 -> ../fig3/static-500/seed1' ] ||
  fail "fig5's reused.txt: $(cat "$root/a/fig5/reused.txt")"
[ "$(wc -l < "$root/a/fig3/static-500/seed1/scores.csv")" -eq 4 ] || fail "not resumed to 3 epochs"
[ "$(grep -c ',plain,' "$root/a/fig5/fig5.csv")" -eq 3 ] || fail "fig5 plain lacks epoch 3"
[ "$(grep -c ',static-500,' "$root/a/fig3/fig3.csv")" -eq 2 ] || fail "fig3 must stay at 2 epochs"
"$sim" train --grid 5 --shaping off --target-update 500 --seed 1 --epochs 3 \
  --steps-per-epoch 250 --replay-start 100 --quiet --out "$root/reference-500"
diff <(cols "$root/reference-500/scores.csv") <(cols "$root/a/fig5/plain/seed1/scores.csv") ||
  fail "the resumed shared run differs from the same configuration trained straight"

# 3: fig4 trains (plain seed 1 locked) while fig3 starts in the same folder.
"$sim" experiment fig4 "${tiny[@]}" --epochs 4 --jobs 1 --out "$root/b/fig4" > "$root/b4.out" &
pid=$!
# Until plain seed 1 has started (however slow a loaded machine makes fig4's first runs), or
# fig4 has ended without it.
while [ ! -f "$root/b/fig4/plain/seed1/args" ] && kill -0 "$pid" 2> /dev/null; do
  sleep 0.1
done
out=$("$sim" experiment fig3 "${tiny[@]}" --epochs 4 --jobs 1 --out "$root/b/fig3")
wait "$pid"
grep -q 'waiting for adaptive seed 1: .*/b/fig4/plain/seed1 is being trained by another process' \
  <<< "$out" || fail "fig3 did not wait for the running run: $out"
grep -q 'adaptive seed 1 finished by another process' <<< "$out" || fail "$out"
[ ! -s "$root/b/fig3/adaptive/seed1.log" ] && [ ! -e "$root/b/fig3/adaptive/seed1.log" ] ||
  fail "fig3 started a train of the shared run"
[ "$(grep -c ',adaptive,' "$root/b/fig3/fig3.csv")" -eq 4 ] || fail "fig3 adaptive lacks epochs"

# 4: a held lock.
flock "$root/reference/lock" sleep 3 &
holder=$!
sleep 0.5
set +e
err=$("$sim" train --out "$root/reference" --resume --epochs 3 --quiet 2>&1 >/dev/null)
code=$?
set -e
wait "$holder"
[ "$code" -eq 1 ] || fail "expected exit 1 on a locked run, got $code"
[ "$(wc -l <<< "$err")" -eq 1 ] && grep -q 'being trained by another process' <<< "$err" ||
  fail "expected one line naming the lock: $err"
[ "$(wc -l < "$root/reference/scores.csv")" -eq 3 ] || fail "the locked run was touched"
echo "experiment reuse: ok"
