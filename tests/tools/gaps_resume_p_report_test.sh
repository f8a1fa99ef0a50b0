#!/usr/bin/env bash
# summary.json keeps P's training report (p_final_loss, p_teacher_agreement, p_samples) when a run
# is resumed: P is trained once, by the run's first process, and every resumed process must carry
# the same three numbers, text for text, into the summary it rewrites (twice resumed here, so the
# second resume reads them from the first resume's summary). Resumed runs stay heap-free.
set -euo pipefail
sim=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
run="$dir/run"
fail() { echo "resume P report: $*" >&2; exit 1; }
# The three p_* lines of a summary, as written.
p_fields() { grep -E '^  "p_(final_loss|teacher_agreement|samples)": ' "$1/summary.json" || true; }
field() { sed -n "s/.*\"$2\": \\([^,]*\\),\$/\\1/p" "$1/summary.json"; }

"$sim" train --grid 3 --epochs 1 --steps-per-epoch 100 --replay-start 50 --p-epochs 2 --quiet \
  --out "$run" > "$dir/first.log"
first=$(p_fields "$run")
[ "$(printf '%s\n' "$first" | grep -c .)" = 3 ] ||
  fail "the first run's summary lacks P's report: '$first'"
[ "$(field "$run" resumed)" = false ] || fail "the first run says resumed"

for epochs in 2 3; do
  "$sim" train --out "$run" --resume --epochs "$epochs" --quiet > "$dir/resume$epochs.log"
  [ "$(field "$run" epochs_completed)" = "$epochs" ] ||
    fail "--resume --epochs $epochs: epochs_completed is '$(field "$run" epochs_completed)'"
  [ "$(field "$run" resumed)" = true ] || fail "--resume --epochs $epochs: summary not resumed"
  now=$(p_fields "$run")
  [ -n "$now" ] || fail "--resume --epochs $epochs: summary.json has no p_* fields"
  [ "$now" = "$first" ] ||
    fail "--resume --epochs $epochs: p_* changed: first run '$first', resumed '$now'"
  heap=$(field "$run" heap_allocations_after_startup)
  [ "$heap" = 0 ] || fail "--resume --epochs $epochs: $heap heap allocations after startup"
done

# A run without P (shaping off) gains no p_* fields by resuming.
"$sim" train --grid 3 --shaping off --epochs 1 --steps-per-epoch 100 --replay-start 50 --quiet \
  --out "$dir/plain" > /dev/null
"$sim" train --out "$dir/plain" --resume --epochs 2 --quiet > /dev/null
[ -z "$(p_fields "$dir/plain")" ] || fail "a run without P reports P after resuming"
echo "resume P report: ok ($(printf '%s' "$first" | tr -s ' \n' ' '))"
