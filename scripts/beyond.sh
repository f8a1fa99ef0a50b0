#!/usr/bin/env bash
# The experiments beyond the paper (BEYOND.md): shaping against plain DQN (the paper's Fig. 4
# protocol: adaptive target updates, epsilon 1.0 -> 0.1 over 100,000 steps, epochs of 2,500 steps,
# 3 seeds) on the first-person maze and on the top-down maze, each on the generated perfect mazes
# rooms3, rooms5 and rooms7 (routes of 16, 33 and 53 actions first-person; 12, 24 and 40 moves
# top-down), the first-person rooms3 and rooms5 with plain walls (--wall-tags off: one view does
# not name the place) at one frame and at a history of four (--history 4), and the tagged rooms3 at
# four frames beside one; and the actor-critic (experiment a2c: shaping against plain A2C, the same
# epochs of 2,500 environment steps) on the 15x15 grid and the tagged first-person rooms3, whose
# DQN curves are results/paper/fig4-15x15 and results/beyond/fp-rooms3; and A3C against A2C, both
# shaped, on the 15x15 grid (experiment a3c; its A2C runs are a2c-grid15's, reused; A3C's learner
# threads share the cores, so run it with JOBS=1); and A2C on rooms3 at the entropy bonus that
# began to learn it (--entropy-coef 0.3, results/beyond/a2c-fp-rooms3/settings.md). One queue in
# priority order, two runs at a time, every run's checkpoint in WORK_DIR (outside the repository);
# after each experiment (and when stopped) the small files of every run (scores.csv, summary.json,
# args), the experiment's table and plot go to results/beyond/, and the overview plots are redrawn.
#
# Usage: scripts/beyond.sh WORK_DIR
#
# Resumable: run it again and it continues from the checkpoints; finished runs are skipped, and a
# larger EPOCHS_* extends finished runs. Environment: SIM (rlshape-sim, default the release build),
# JOBS=2, SEEDS=3, EPOCHS_3=60, EPOCHS_5=80, EPOCHS_7=80, EPOCHS_15=200, RESULTS=results/beyond,
# ONLY="fp-rooms3
# maze-rooms5" (run only these items).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:?usage: scripts/beyond.sh WORK_DIR}
case "$(realpath -m "$work")/" in
  "$(pwd -P)"/*) echo "beyond.sh: WORK_DIR must be outside the repository" >&2; exit 2 ;;
esac
sim=${SIM:-build/release/tools/sim/rlshape-sim}
if [ -z "${SIM:-}" ] && [ ! -x "$sim" ]; then
  cmake --preset release > /dev/null && cmake --build --preset release --target rlshape-sim
fi
results=${RESULTS:-results/beyond}
jobs=${JOBS:-2}
seeds=${SEEDS:-3}
# item: name task map epochs [more train flags]; the grid's "map" is its size
queue=(
  "fp-rooms3 first-person rooms3 ${EPOCHS_3:-60}"
  "fp-rooms5 first-person rooms5 ${EPOCHS_5:-80}"
  "maze-rooms3 maze rooms3 ${EPOCHS_3:-60}"
  "maze-rooms5 maze rooms5 ${EPOCHS_5:-80}"
  "fp-rooms7 first-person rooms7 ${EPOCHS_7:-80}"
  "maze-rooms7 maze rooms7 ${EPOCHS_7:-80}"
  "fp-rooms3-plain-walls first-person rooms3 ${EPOCHS_3:-60} --wall-tags off"
  "fp-rooms3-plain-walls-h4 first-person rooms3 ${EPOCHS_3:-60} --wall-tags off --history 4"
  "fp-rooms3-plain-walls-k500 first-person rooms3 ${EPOCHS_3:-60} @fig5 --wall-tags off"
  "fp-rooms3-plain-walls-h4-k500 first-person rooms3 ${EPOCHS_3:-60} @fig5 --wall-tags off --history 4"
  "fp-rooms5-plain-walls first-person rooms5 ${EPOCHS_5:-80} --wall-tags off"
  "fp-rooms5-plain-walls-h4 first-person rooms5 ${EPOCHS_5:-80} --wall-tags off --history 4"
  "fp-rooms3-h4 first-person rooms3 ${EPOCHS_3:-60} --history 4"
  "a2c-grid15 grid 15 ${EPOCHS_15:-200} @a2c"
  "a2c-fp-rooms3 first-person rooms3 ${EPOCHS_3:-60} @a2c"
  "a3c-grid15 grid 15 ${EPOCHS_15:-200} @a3c"
  "a2c-fp-rooms3-ent03 first-person rooms3 ${EPOCHS_3:-60} @a2c --entropy-coef 0.3"
)
mkdir -p "$work" "$results"

# The small files of one experiment, its table and plot, as they are now.
copy_small() {
  local name=$1 from="$work/$1" to="$results/$1"
  [ -d "$from" ] || return 0
  "$sim" experiment collect "$from" > "$from/collect.txt" || true
  mkdir -p "$to"
  for file in "$from"/experiment.txt "$from"/collect.txt "$from"/*.csv "$from"/*.svg; do
    [ -f "$file" ] && cp "$file" "$to/"
  done
  for run in "$from"/*/seed*; do
    [ -d "$run" ] || continue
    local dest="$to/${run#"$from"/}"
    mkdir -p "$dest"
    for file in scores.csv summary.json args; do
      [ -f "$run/$file" ] && cp "$run/$file" "$dest/"
    done
  done
  return 0
}

# One overview per family: the tagged first-person maps, the top-down maze, plain walls at one
# frame and at four (first-person-plain-walls.svg), and the tagged map at four frames beside one
# (first-person-history.svg), plain walls under static target updates (fig5,
# first-person-plain-walls-k500.svg; an overview draws one figure), the actor-critic's
# experiments (actor-critic.svg) and A3C against A2C (a3c-against-a2c.svg).
overviews() {
  local fp=() maze=() plain=() history=() a2c=() a3c=() static=() item name task
  for item in "${queue[@]}"; do
    read -r name task _ <<< "$item"
    [ -f "$work/$name/experiment.txt" ] || continue
    case "$name" in
      a2c-*) a2c+=("$work/$name") ;;
      a3c-*) a3c+=("$work/$name") ;;
      *-k500) static+=("$work/$name") ;;
      *plain-walls*) plain+=("$work/$name") ;;
      *-h4) history+=("$work/$name") ;;
      *) if [ "$task" = first-person ]; then fp+=("$work/$name"); else maze+=("$work/$name"); fi ;;
    esac
  done
  local -A files=([first-person]=fp [maze]=maze [first-person-plain-walls]=plain
                  [first-person-history]=history [actor-critic]=a2c [a3c-against-a2c]=a3c
                  [first-person-plain-walls-k500]=static)
  for file in "${!files[@]}"; do
    local -n runs=${files[$file]}
    if ((${#runs[@]})); then
      "$sim" experiment overview "${runs[@]}" --out "$results/$file.svg" > /dev/null
    fi
  done
}

stopping=0
trap 'stopping=1' INT TERM
for item in "${queue[@]}"; do
  read -r name task map epochs extra <<< "$item"
  # "@figN" first among the flags picks the paper's figure (default fig4, adaptive updates; fig5
  # is the same comparison with static updates every 500 gradient steps).
  figure=fig4
  if [[ "$extra" == @* ]]; then
    read -r figure extra <<< "$extra"
    figure=${figure#@}
  fi
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then continue; fi
  ((stopping)) && break
  echo "beyond: $name ($figure, $task on $map, $epochs epochs, $seeds seeds) $(date -u +%FT%TZ)"
  set +e
  # shellcheck disable=SC2086 # $extra is a list of flags
  where=(--task "$task" --map "$map")
  [ "$task" = grid ] && where=(--grid "$map")
  "$sim" experiment "$figure" "${where[@]}" --seeds "$seeds" --epochs "$epochs" \
    --jobs "$jobs" $extra --out "$work/$name" > "$work/$name.out" 2>&1
  code=$?
  set -e
  copy_small "$name"
  overviews
  [ "$code" = 0 ] || { echo "beyond: $name stopped (exit $code); see $work/$name.out"; break; }
done
echo "beyond: small files in $results"
