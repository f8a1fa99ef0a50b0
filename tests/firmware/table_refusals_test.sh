#!/usr/bin/env bash
# rlshape-firmware-table refuses what the firmware cannot check, writing nothing: a task other than
# the grid and the first-person one (exit 2, one line naming the task), a --net other than q|pi
# (exit 2), and a file whose action count is not the task's (exit 1: the first-person file on the
# grid, the grid's file first-person). --net pi adds kPolicy to the table and nothing else.
# Usage: table_refusals_test.sh TABLE_PROGRAM WEIGHTS_DIR DIR
set -euo pipefail
table=$1
weights=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"

# refused CODE PATTERN ARGS...: exit CODE, stderr matching PATTERN, no header written.
refused() {
  local want=$1 pattern=$2
  shift 2
  local code=0
  "$table" "$@" --out "$dir/out.h" 2> "$dir/err" || code=$?
  [ "$code" = "$want" ] || { echo "$*: exit $code, want $want"; cat "$dir/err"; exit 1; }
  grep -q -- "$pattern" "$dir/err" || {
    echo "$*: stderr lacks '$pattern':"
    cat "$dir/err"
    exit 1
  }
  [ ! -e "$dir/out.h" ] || { echo "$*: wrote a header"; exit 1; }
}
refused 2 "^rlshape-firmware-table: --task maze: the firmware renders the grid \
and the first-person task$" "$weights/q5x5_int8.rlsw" --task maze --map rooms3
refused 2 "--net 'p' is not one of q|pi" "$weights/pi5x5_int8.rlsw" --net p
refused 1 "fp_rooms3_plain_h4_int8.rlsw: 3 actions, the grid task has 4" \
  "$weights/fp_rooms3_plain_h4_int8.rlsw"
refused 1 "q5x5_int8.rlsw: 4 actions, the first-person task has 3" \
  "$weights/q5x5_int8.rlsw" --task first-person --map rooms3 --wall-tags off

# The same file as Q and as a policy: the tables differ by the kPolicy lines alone.
"$table" "$weights/pi5x5_int8.rlsw" --out "$dir/q.h"
"$table" "$weights/pi5x5_int8.rlsw" --net pi --out "$dir/pi.h"
! grep -q kPolicy "$dir/q.h" || { echo "a Q table says kPolicy"; exit 1; }
grep -qx "constexpr bool kPolicy = true;" "$dir/pi.h" || {
  echo "the policy's table lacks kPolicy"
  exit 1
}
grep -v -e kPolicy -e "^// The network: " -e "^// the rlsw header does not say" "$dir/pi.h" \
  > "$dir/pi_less.h"
cmp -s "$dir/q.h" "$dir/pi_less.h" || {
  echo "--net pi changed more than kPolicy:"
  diff "$dir/q.h" "$dir/pi.h" || true
  exit 1
}
echo "table refusals: ok"
