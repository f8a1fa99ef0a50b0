#!/usr/bin/env bash
# Runs the paper's Figs. 3-6 at the paper's protocol, 3 seeds, as one queue in priority
# order, two runs at a time, with every run's checkpoint in WORK_DIR (outside the repository), and
# copies each run's small files (scores.csv, summary.json, args) into results/paper/ as it goes.
#
# Usage: scripts/reproduce_paper.sh WORK_DIR
#
# Resumable: run it again (after Ctrl-C, a reboot, a lost login) and it continues from the
# checkpoints; finished runs are skipped. Ctrl-C (or SIGTERM to this script) stops cleanly: the
# running trains write their checkpoints, then their small files are copied to results/ once more.
# All experiments share WORK_DIR, so an experiment reuses an identical run of another instead of
# training it again (fig3's adaptive curve is fig4's plain curve, fig5's plain curve is fig3's
# K = 500; see each experiment's reused.txt).
#
# The protocol is rlshape-sim's defaults, which are the paper's (docs/DESIGN.md): epochs of 2,500
# steps, epsilon 1.0 -> 0.1 over 100,000 steps (0.4 -> 0.1 in fig6, which sets it), replay
# 1,000,000, replay start 500, batch 32, a gradient step every 4 steps, gamma 0.99, centred
# RMSProp 0.00025, adaptive rule `sum` (0.02), a 100-step greedy test after every epoch.
#
# The queue, in this order:
#   1. fig4 15x15 to 200 epochs, fig4 30x30 to 300
#   2. fig6 30x30 to 300, fig6 15x15 to 200
#   3. fig3 and fig5 on 15x15 to 200
#   4. fig3, fig4, fig5, fig6 on 5x5 to 60
#   5. fig3 and fig5 on 30x30 to 300 (as far as compute reaches: stop it, the epoch reached is in
#      results/paper/<fig>-30x30/<fig>.csv and in collect's output). The most telling runs first:
#      fig3's K = 500 and K = 100 (the paper's best static K on 30x30, and the one it has failing),
#      then fig5 (whose plain curve is fig3's K = 500), then fig3's K = 2500 and K = 10000 (which
#      barely learn in 200 epochs even on 15x15).
# Each item's runs come from `experiment --emit-commands` (which links the reused runs) and go to
# one pool of JOBS trains shared by the whole queue: an item's runs start once every run of the
# items before it has started, so a core freed at the end of an item (an odd number of runs, or
# runs of unequal length) takes the next item's first run instead of idling.
#
# Environment (for testing on a tiny budget; the defaults are the paper's protocol):
#   SIM=path          rlshape-sim to use (default build/release/tools/sim/rlshape-sim, built if
#                     missing)
#   SIM_COMMIT=rev    the commit SIM was built from, recorded in starts.txt (default: a file
#                     COMMIT beside SIM, else this checkout's HEAD when SIM is the default build)
#   JOBS=2 SEEDS=3    runs at a time, seeds per curve
#   STEPS_PER_EPOCH=2500  EPOCHS_5=60  EPOCHS_15=200  EPOCHS_30=300  EPOCHS_30_REST=300
#   EXTRA_FLAGS="..." more train flags for every run (changes the configuration: use only to test)
#   RESULTS=dir       where the small files go (default results/paper)
#   ONLY="fig4-15 fig6-30"  run only these queue items (default: all, in order)
#   SYNC_SECONDS=300  how often the small files are copied while runs train
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:?usage: scripts/reproduce_paper.sh WORK_DIR}
case "$(realpath -m "$work")/" in
  "$(pwd -P)"/*) echo "reproduce_paper.sh: WORK_DIR must be outside the repository" >&2; exit 2 ;;
esac
# The pool's size and the copy period are this script's own (experiment checks the rest).
jobs=${JOBS:-2}
sync_seconds=${SYNC_SECONDS:-300}
for pair in "JOBS=$jobs" "SYNC_SECONDS=$sync_seconds"; do
  [[ ${pair#*=} =~ ^[1-9][0-9]*$ ]] || {
    echo "reproduce_paper.sh: ${pair%%=*} must be a whole number >= 1, not '${pair#*=}'" >&2
    exit 2
  }
done
# item: name figure grid epochs [curves: only these curves' runs, in this order; default all]
queue=(
  "fig4-15 fig4 15 ${EPOCHS_15:-200}"
  "fig4-30 fig4 30 ${EPOCHS_30:-300}"
  "fig6-30 fig6 30 ${EPOCHS_30:-300}"
  "fig6-15 fig6 15 ${EPOCHS_15:-200}"
  "fig3-15 fig3 15 ${EPOCHS_15:-200}"
  "fig5-15 fig5 15 ${EPOCHS_15:-200}"
  "fig3-5 fig3 5 ${EPOCHS_5:-60}"
  "fig4-5 fig4 5 ${EPOCHS_5:-60}"
  "fig5-5 fig5 5 ${EPOCHS_5:-60}"
  "fig6-5 fig6 5 ${EPOCHS_5:-60}"
  "fig3-30 fig3 30 ${EPOCHS_30_REST:-300} static-500 static-100"
  "fig5-30 fig5 30 ${EPOCHS_30_REST:-300}"
  "fig3-30 fig3 30 ${EPOCHS_30_REST:-300} static-2500 static-10000"
)
# A misspelt ONLY would otherwise run nothing and report the queue done.
names=" "
for item in "${queue[@]}"; do [[ $names == *" ${item%% *} "* ]] || names+="${item%% *} "; done
read -r -a only_items <<<"${ONLY:-}"
for only in "${only_items[@]}"; do
  [[ $names == *" $only "* ]] || {
    echo "reproduce_paper.sh: ONLY names '$only', not a queue item (one of:${names% })" >&2
    exit 2
  }
done
only=" ${only_items[*]} "  # the items checked above, one space apart, for the filter below
# The runs' command lines end with --out RUN, read back as their last word: a path experiment
# would quote (a space, a quote) is refused.
[[ $(realpath -m "$work") =~ ^[A-Za-z0-9_./=:,+-]+$ ]] || {
  echo "reproduce_paper.sh: WORK_DIR '$work' holds a character other than letters, digits" \
    "and _./=:,+-" >&2
  exit 2
}
mkdir -p "$work"
work=$(realpath "$work")
sim=${SIM:-build/release/tools/sim/rlshape-sim}
if [ ! -x "$sim" ]; then
  cmake --preset release >/dev/null && cmake --build --preset release --target rlshape-sim
fi
sim=$(realpath "$sim")
results=${RESULTS:-results/paper}
steps=${STEPS_PER_EPOCH:-2500}
seeds=${SEEDS:-3}
read -r -a extra <<<"${EXTRA_FLAGS:-}"
# The commit that built the binary, not this checkout's: a frozen SIM keeps running older code.
if [ -n "${SIM_COMMIT:-}" ]; then
  commit=$SIM_COMMIT
elif [ -n "${SIM:-}" ]; then
  commit=$(cat "$(dirname "$sim")/COMMIT" 2>/dev/null || echo "unknown (SIM=$sim)")
else
  commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  [ -z "$(git status --porcelain --untracked-files=no 2>/dev/null)" ] || commit="$commit+dirty"
fi

stamp() { date -u +%FT%TZ; }

# Copies an experiment's small files (never checkpoints) to results/, then redraws the figure's
# overview (every grid of it that has an experiment in WORK_DIR) there.
sync_results() {
  local fig=$1 grid=$2 dir=$3
  local dest=$results/$fig-${grid}x$grid file run rel g
  "$sim" experiment collect "$dir" > "$dir/collect.txt" || return 0
  mkdir -p "$dest"
  for file in experiment.txt reused.txt collect.txt "$fig.csv" "$fig.svg"; do
    [ -f "$dir/$file" ] && cp "$dir/$file" "$dest/"
  done
  for run in "$dir"/*/seed*/; do
    [ -f "$run/scores.csv" ] || continue
    rel=${run#"$dir"/}
    mkdir -p "$dest/$rel"
    for file in scores.csv summary.json args; do
      [ -f "$run/$file" ] && cp "$run/$file" "$dest/$rel"
    done
  done
  local dirs=()
  for g in 5 15 30; do
    [ -f "$work/$fig-${g}x$g/experiment.txt" ] && dirs+=("$work/$fig-${g}x$g")
  done
  "$sim" experiment overview "${dirs[@]}" --out "$results/$fig-overview.svg" > /dev/null
}

declare -A run_of=()  # pid of a running train -> its run folder
started_items=()      # "fig grid dir" of every item whose runs were handed to the pool
failed=0
last_sync=$SECONDS

sync_started() {
  local item fig grid dir
  for item in "${started_items[@]}"; do
    read -r fig grid dir <<<"$item"
    sync_results "$fig" "$grid" "$dir"
  done
  last_sync=$SECONDS
}

# Reports every train that has ended (bash reaps its children and keeps their exit codes).
reap() {
  local pid code run
  for pid in "${!run_of[@]}"; do
    kill -0 "$pid" 2>/dev/null && continue
    run=${run_of[$pid]}
    unset "run_of[$pid]"
    code=0
    wait "$pid" || code=$?
    case $code in
      0) echo "$(stamp) ${run#"$work"/} done (log $run.log)" ;;
      130) echo "$(stamp) ${run#"$work"/} stopped (log $run.log)" ;;
      *)
        echo "$(stamp) ${run#"$work"/} FAILED, exit $code (log $run.log)" >&2
        failed=$((failed + 1))
        ;;
    esac
  done
}

tick() {
  sleep 1
  reap
  if ((SECONDS - last_sync >= sync_seconds)); then sync_started; fi
}

stop() {
  trap - INT TERM
  echo "reproduce_paper.sh: stopping (${#run_of[@]} running trains write their checkpoints)"
  local pid
  for pid in "${!run_of[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  while ((${#run_of[@]} > 0)); do
    sleep 1
    reap
  done
  # The last periodic copy can be up to SYNC_SECONDS old; copy the epochs the trains just wrote.
  sync_started
  exit 130
}
trap stop INT TERM

epochs_done() {  # the epochs a run's summary.json records, 0 if none
  local n
  n=$(grep -o '"epochs_completed": [0-9]*' "$1/summary.json" 2>/dev/null | grep -o '[0-9]*$') ||
    true
  echo "${n:-0}"
}

for item in "${queue[@]}"; do
  read -r name fig grid epochs curves <<<"$item"
  if ((${#only_items[@]} > 0)) && [[ $only != *" $name "* ]]; then continue; fi
  dir=$work/$fig-${grid}x$grid
  mkdir -p "$results/$fig-${grid}x$grid"
  # Reused runs are linked now and left to the item that owns them (started before this one,
  # so their args exist); the lines are this item's own runs.
  if ! lines=$("$sim" experiment "$fig" --grid "$grid" --seeds "$seeds" --epochs "$epochs" \
    --steps-per-epoch "$steps" "${extra[@]}" --emit-commands --out "$dir"); then
    echo "reproduce_paper.sh: $name: experiment --emit-commands failed" >&2
    failed=$((failed + 1))
    break
  fi
  [[ " ${started_items[*]} " == *" $fig $grid $dir "* ]] || started_items+=("$fig $grid $dir")
  if [ -n "$curves" ]; then  # only these curves' runs, in this order
    chosen=
    for curve in $curves; do chosen+=$(grep "/$curve/seed[0-9]*\$" <<<"$lines" || true)$'\n'; done
    lines=$chosen
  fi
  todo=  # the runs short of their epochs (the line ends with --out RUN)
  while IFS= read -r line; do
    if [ -n "$line" ] && (($(epochs_done "${line##* }") < epochs)); then todo+=$line$'\n'; fi
  done <<<"$lines"
  # starts.txt records the binary of every start that trains, not every pass over the queue.
  if [ -z "$todo" ]; then
    echo "$(stamp) $name: every run has its $epochs epochs${curves:+ (curves $curves)}"
    continue
  fi
  echo "$(stamp) $name: $epochs epochs of $steps steps, commit $commit${curves:+, curves $curves}" |
    tee -a "$results/$fig-${grid}x$grid/starts.txt"
  while IFS= read -r line; do
    [ -n "$line" ] || continue
    run=${line##* }
    while ((${#run_of[@]} >= jobs)); do tick; done
    bash -c "exec $line" > "$run.log" 2>&1 &
    run_of[$!]=$run
    echo "$(stamp) ${run#"$work"/} started"
    # The next item's reuse looks for this run's args: wait until train has written them.
    while [ ! -f "$run/args" ] && kill -0 "$!" 2>/dev/null; do sleep 0.1; done
  done <<<"$todo"
done
while ((${#run_of[@]} > 0)); do tick; done
sync_started
if ((failed > 0)); then
  echo "reproduce_paper.sh: $failed run(s) failed; see their logs" >&2
  exit 1
fi
echo "reproduce_paper.sh: queue done; small files in $results/"
