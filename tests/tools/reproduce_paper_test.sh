#!/usr/bin/env bash
# scripts/reproduce_paper.sh on a tiny budget (1 seed, epochs of 100 steps): the whole queue
# runs in its order; a SIGTERM stops it cleanly (exit 130, the running trains checkpoint, no
# process is left, and results/ holds the epochs they wrote though no periodic copy ran); run again
# it resumes and finishes, two trains at a time across items, 30x30's telling curves first; results/
# then holds every run's small files and an overview per figure with its three grids; a third run
# trains nothing and records no start; no file in results/ names the work folder (collect.txt and
# reused.txt name files from the experiment's folder); a work folder inside the repository or with a space in its
# path, a pool of no trains and an ONLY naming no queue item are refused.
set -euo pipefail
sim=$1
repo=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d -t rls-reproduce-paper.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export SIM=$sim SEEDS=1 STEPS_PER_EPOCH=100 EPOCHS_5=1 EPOCHS_15=4 EPOCHS_30=1 EPOCHS_30_REST=1
export EXTRA_FLAGS="--replay-start 50" SYNC_SECONDS=1 RESULTS=$tmp/results
work=$tmp/work
script=$repo/scripts/reproduce_paper.sh

set +e
"$script" "$repo/build/inside" > "$tmp/inside.log" 2>&1
code=$?
set -e
[ "$code" -eq 2 ] && grep -q 'outside the repository' "$tmp/inside.log" || fail "inside: $code"
# A pool of no trains is refused before anything is made.
set +e
err=$(JOBS=0 "$script" "$tmp/nothing" 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] && [ "$err" = "reproduce_paper.sh: JOBS must be a whole number >= 1, not '0'" ] ||
  fail "JOBS=0: $code $err"
[ ! -e "$tmp/nothing" ] || fail "JOBS=0 made the work folder"
# So is an ONLY that names no queue item (it would run nothing and report the queue done).
set +e
err=$(ONLY="fig4-15 fig3-3O" "$script" "$tmp/nothing" 2>&1)
code=$?
set -e
want="reproduce_paper.sh: ONLY names 'fig3-3O', not a queue item (one of: fig4-15 fig4-30 "
want+="fig6-30 fig6-15 fig3-15 fig5-15 fig3-5 fig4-5 fig5-5 fig6-5 fig3-30 fig5-30)"
[ "$code" -eq 2 ] && [ "$err" = "$want" ] || fail "ONLY=fig3-3O: $code $err"
[ ! -e "$tmp/nothing" ] || fail "a misspelt ONLY made the work folder"
set +e
err=$("$script" "$tmp/a space" 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] && [[ $err == *"holds a character other than"* ]] || fail "a space: $code $err"
[ ! -e "$tmp/a space" ] || fail "a refused WORK_DIR was made"

# Stopped during its first item (fig4 on 15x15), once a run has written an epoch; no periodic copy
# runs, so only the stop's copy can bring the epochs to results/.
SYNC_SECONDS=3600 ONLY=fig4-15 "$script" "$work" > "$tmp/pass0.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  compgen -G "$work/fig4-15x15/*/seed1/checkpoint" > /dev/null && break
  sleep 0.1
done
kill -TERM "$pid"
set +e
wait "$pid"
code=$?
set -e
[ "$code" -eq 130 ] || fail "expected exit 130 after SIGTERM, got $code: $(cat "$tmp/pass0.log")"
grep -q 'stopped' "$tmp/pass0.log" || fail "no run was stopped: $(cat "$tmp/pass0.log")"
if pgrep -f -- "--out $work/" > /dev/null; then fail "a train outlived the stop"; fi
grep -q '"interrupted": true' "$work"/fig4-15x15/*/seed1/summary.json || fail "no interrupted run"
copied=0
for run in "$work"/fig4-15x15/*/seed1; do
  [ -f "$run/scores.csv" ] || continue
  copied=$((copied + 1))
  copy=$RESULTS/fig4-15x15/${run#"$work"/fig4-15x15/}
  cmp -s "$run/scores.csv" "$copy/scores.csv" || fail "the stop did not copy $run/scores.csv"
  cmp -s "$run/summary.json" "$copy/summary.json" || fail "the stop did not copy $run/summary.json"
done
[ "$copied" -ge 1 ] || fail "no stopped run had written an epoch"

"$script" "$work" > "$tmp/pass1.log" 2>&1 || fail "pass 1: $(tail -5 "$tmp/pass1.log")"
order=$(grep -o '^[0-9TZ:-]* fig[3-6]-[0-9]*:' "$tmp/pass1.log" | cut -d' ' -f2 | tr -d : | xargs)
want="fig4-15 fig4-30 fig6-30 fig6-15 fig3-15 fig5-15 fig3-5 fig4-5 fig5-5 fig6-5"
want+=" fig3-30 fig5-30 fig3-30"
[ "$order" = "$want" ] || fail "queue order: $order"
# 6 reused runs (fig3's adaptive and fig5's plain on each grid), fig3-30's adaptive reported by
# both of its items.
[ "$(grep -c '^reusing ' "$tmp/pass1.log")" -eq 7 ] || fail "expected 7 reuse reports"
# On 30x30 the telling curves first: fig3's K = 500 and 100, then fig5, then fig3's other K.
started=$(grep -oE 'fig[35]-30x30/[a-z0-9-]+/seed1 started' "$tmp/pass1.log" | cut -d/ -f2 |
  xargs)
[ "$started" = "static-500 static-100 shaping static-2500 static-10000" ] ||
  fail "30x30 order: $started"
# One pool of JOBS (2) trains for the whole queue: never more than 2 at once, and an item's run
# starts while the item before it still trains (fig5-15's one own run, shaped, outlasts the
# unshaped last runs of fig3-15, so fig3-5 starts beside it).
python3 - "$tmp/pass1.log" <<'PY' || fail "pool: $(grep -E ' (started|done)' "$tmp/pass1.log")"
import re, sys
running, most, overlaps = {}, 0, 0
for line in open(sys.argv[1]):
    m = re.match(r'\S+ ((fig\d-\d+x\d+)/\S+) (started|done)', line)
    if not m:
        continue
    run, item, what = m.groups()
    if what == 'done':
        del running[run]
        continue
    overlaps += any(other != item for other in running.values())
    running[run] = item
    most = max(most, len(running))
assert most == 2 and overlaps >= 1 and not running, (most, overlaps, running)
PY
for fig in fig3 fig4 fig5 fig6; do
  curves=2
  [ $fig = fig3 ] && curves=5
  for grid in 5 15 30; do
    dest=$RESULTS/$fig-${grid}x$grid
    [ -f "$dest/$fig.csv" ] && [ -f "$dest/experiment.txt" ] || fail "$dest: no table"
    [ "$(ls -d "$dest"/*/seed1 | wc -l)" -eq "$curves" ] || fail "$dest: runs missing"
    for run in "$dest"/*/seed1; do
      for file in scores.csv summary.json args; do [ -f "$run/$file" ] || fail "$run/$file"; done
    done
    grep -qx "$fig: .* runs finished, .*; wrote $fig.csv and $fig.svg" "$dest/collect.txt" ||
      fail "$dest/collect.txt: $(cat "$dest/collect.txt")"
  done
  python3 - "$RESULTS/$fig-overview.svg" <<'PY' || fail "$fig overview"
import sys, xml.etree.ElementTree as ET
ns = '{http://www.w3.org/2000/svg}'
panels = ET.parse(sys.argv[1]).getroot().findall(ns + 'g')
titles = [[t.text for t in g.iter(ns + 'text')][0] for g in panels]
# Each panel names its grid and the train flags its runs were given (EXTRA_FLAGS).
assert titles == [f'{n}x{n} grid (--replay-start 50)' for n in (5, 15, 30)], titles
PY
done
! grep -rlF "$work" "$RESULTS" || fail "results/ names the work folder $work"
grep -qx 'adaptive/seed1 -> ../fig4-15x15/plain/seed1' "$RESULTS/fig3-15x15/reused.txt" ||
  fail "fig3-15x15/reused.txt: $(cat "$RESULTS/fig3-15x15/reused.txt")"
[ "$(tail -n +2 "$RESULTS/fig4-15x15/shaping/seed1/scores.csv" | wc -l)" -eq 4 ] ||
  fail "the stopped run did not resume to 4 epochs"

starts=$(cat "$RESULTS"/*/starts.txt)
"$script" "$work" > "$tmp/pass2.log" 2>&1 || fail "pass 2"
if grep -q ' done (log' "$tmp/pass2.log"; then fail "pass 2 trained again: $(cat "$tmp/pass2.log")"; fi
# A pass that trains nothing records no start: starts.txt lists the starts that trained.
[ "$(cat "$RESULTS"/*/starts.txt)" = "$starts" ] || fail "pass 2 wrote starts.txt"
[ "$(grep -c ': every run has its' "$tmp/pass2.log")" -eq 13 ] ||
  fail "pass 2 did not pass over all 13 queue items: $(cat "$tmp/pass2.log")"
echo "reproduce_paper: ok"
