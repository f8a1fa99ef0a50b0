#!/usr/bin/env bash
# train closes scores.csv on every return after opening it: traced with strace, the descriptor
# fopen returned for scores.csv is closed before the process exits, on a fresh run, a resumed run
# and a resumed run whose checkpoint cannot be written (exit 1 after an epoch, the return that
# used to leave the stream open). Skipped (77) without strace or where it cannot trace.
set -euo pipefail
sim=$1
dir=$2
command -v strace > /dev/null || { echo "strace not installed: skipped"; exit 77; }
rm -rf "$dir"
mkdir -p "$dir"
strace -f -qq -e trace=close -o "$dir/probe.trace" true 2> /dev/null ||
  { echo "strace cannot trace here: skipped"; exit 77; }
run="$dir/run"
fail() { echo "scores closed: $*" >&2; exit 1; }

# traced NAME EXIT ARGS...: rlshape-sim ARGS under strace must exit EXIT, open RUN/scores.csv for
# writing once (truncating or appending, not the .tmp of a rewrite) and close that descriptor.
traced() {
  local name=$1 expect=$2
  shift 2
  local trace="$dir/$name.trace"
  set +e
  # LeakSanitizer cannot run under ptrace: an ASan build's leak check is off for the traced run
  # only (the asan preset's other tests keep it).
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" strace -f -qq -e trace=openat,open,close -o "$trace" "$sim" "$@" > "$dir/$name.out" 2> "$dir/$name.err"
  local code=$?
  set -e
  [ "$code" = "$expect" ] || fail "$name: exit $code, expected $expect; stderr: $(cat "$dir/$name.err")"
  local opens
  opens=$(grep -E "\"$run/scores\.csv\", O_WRONLY[^)]*\) = [0-9]+" "$trace" || true)
  [ "$(printf '%s\n' "$opens" | grep -c .)" = 1 ] ||
    fail "$name: expected one open of scores.csv for writing, found: '$opens'"
  local fd=${opens##*= }
  # The first close of that descriptor after the open (it cannot be reused before it is closed).
  awk -v fd="$fd" -v path="\"$run/scores.csv\"," '
    index($0, path) && /O_WRONLY/ { opened = 1; next }
    opened && $0 ~ ("close\\(" fd "\\) += 0") { closed = 1; exit }
    END { exit closed ? 0 : 1 }' "$trace" ||
    fail "$name: scores.csv (fd $fd) was never closed; trace in $trace"
}

tiny=(--grid 3 --shaping off --steps-per-epoch 100 --replay-start 50 --quiet)
traced fresh 0 train "${tiny[@]}" --epochs 1 --out "$run"
traced resumed 0 train --out "$run" --resume --epochs 2 --quiet
mkdir "$run/checkpoint.tmp"  # the checkpoint's temporary file cannot be created
traced checkpoint_fails 1 train --out "$run" --resume --epochs 3 --quiet
grep -q "checkpoint: .*checkpoint\.tmp" "$dir/checkpoint_fails.err" ||
  fail "checkpoint_fails: not the checkpoint error: $(cat "$dir/checkpoint_fails.err")"
echo "scores closed: ok"
