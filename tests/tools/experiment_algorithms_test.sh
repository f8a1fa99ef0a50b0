#!/usr/bin/env bash
# The actor-critic's figures: `experiment a2c` (shaping against plain A2C) writes a row per epoch
# and curve whose mean is the score column of the run's scores.csv, found by its name (A2C's
# scores.csv has the sampled test's success where DQN's has the score); `experiment algorithms`
# beside a fig4 and an a2c experiment reuses all four of their runs, trains none, and tables the
# four curves; `experiment a3c` reuses a2c's shaped run beside its own A3C run; `--algo` on an
# experiment is refused in one line.
set -euo pipefail
sim=$1
root=$2
rm -rf "$root"
mkdir -p "$root"
cd "$root"
common=(--grid 5 --seeds 1 --epochs 2 --steps-per-epoch 300 --jobs 2)
"$sim" experiment a2c "${common[@]}" --out a2c > a2c.log
python3 - a2c <<'PY'
import csv, sys
d = sys.argv[1]
table = list(csv.DictReader(open(f"{d}/a2c.csv")))
assert len(table) == 4, table
for curve in ("shaping", "plain"):
    runs = list(csv.DictReader(open(f"{d}/{curve}/seed1/scores.csv")))
    assert "sampled_success" in runs[0], runs[0]
    for row in runs:
        mine = [t for t in table if t["curve"] == curve and t["epoch"] == row["epoch"]]
        assert len(mine) == 1 and float(mine[0]["mean"]) == float(row["score"]), (curve, mine, row)
PY
"$sim" experiment fig4 "${common[@]}" --out fig4 > fig4.log
out=$("$sim" experiment algorithms "${common[@]}" --out algorithms)
grep -q '4 runs (4 already finished, 4 reused from other experiments)' <<< "$out" || {
  echo "algorithms did not reuse every run: $out"; exit 1; }
cat > expected-reused.txt <<'TXT'
dqn-shaping/seed1 -> ../fig4/shaping/seed1
dqn-plain/seed1 -> ../fig4/plain/seed1
a2c-shaping/seed1 -> ../a2c/shaping/seed1
a2c-plain/seed1 -> ../a2c/plain/seed1
TXT
diff expected-reused.txt algorithms/reused.txt
rows=$(tail -n +2 algorithms/algorithms.csv | cut -d, -f2 | sort -u | tr '\n' ' ')
[ "$rows" = "a2c-plain a2c-shaping dqn-plain dqn-shaping " ] || { echo "curves: $rows"; exit 1; }
grep -q 'A2C + P' algorithms/algorithms.svg && grep -q 'plain DQN' algorithms/algorithms.svg || {
  echo "the plot lacks a curve's label"; exit 1; }
# a3c beside an a2c of the same (two) actors: its A2C curve is that a2c's shaping run, reused; its
# A3C curve trains.
mkdir pair
"$sim" experiment a2c "${common[@]}" --actors 2 --out pair/a2c > pair/a2c.log
out=$("$sim" experiment a3c "${common[@]}" --actors 2 --out pair/a3c 2>&1) || {
  echo "a3c: $out"; exit 1; }
grep -q '2 runs (1 already finished, 1 reused from other experiments)' <<< "$out" || {
  echo "a3c did not reuse a2c's shaping run: $out"; exit 1; }
[ "$(cat pair/a3c/reused.txt)" = "a2c-shaping/seed1 -> ../a2c/shaping/seed1" ] || {
  echo "a3c/reused.txt: $(cat pair/a3c/reused.txt)"; exit 1; }
grep -q '"algo": "a3c"' pair/a3c/a3c-shaping/seed1/summary.json || {
  echo "the a3c run's summary does not name a3c"; exit 1; }
[ "$(tail -n +2 pair/a3c/a3c.csv | wc -l)" = 4 ] || { echo "a3c.csv:"; cat pair/a3c/a3c.csv; exit 1; }
set +e
err=$("$sim" experiment fig4 --grid 5 --algo a2c --out never 2>&1)
code=$?
set -e
[ "$code" = 2 ] && [ "$(wc -l <<< "$err")" = 1 ] && [[ "$err" == *"--algo 'a2c': the figure names"* ]] || {
  echo "--algo on experiment: exit $code: $err"; exit 1; }
[ ! -e never ] || { echo "a refused experiment wrote its folder"; exit 1; }
echo "experiment algorithms: ok"
