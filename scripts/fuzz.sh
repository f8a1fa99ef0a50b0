#!/usr/bin/env bash
# Runs every libFuzzer target of the fuzz build for SECONDS seconds each (default 30), two at a
# time, each over a scratch copy of its committed corpus (tests/fuzz/corpus/<target>; nothing new
# lands in the tree), with tests/fuzz/<target>.dict when there is one. Prints one line per target
# and exits 1 if any found a crash, a leak, a timeout, an out-of-memory or a sanitizer report,
# naming the input that did it.
#
#   cmake --preset fuzz && cmake --build --preset fuzz --target rls_fuzzers && scripts/fuzz.sh 30
#
# Environment: BUILD_DIR (default build/fuzz), FUZZ_TARGETS (names, default all),
# FUZZ_JOBS (targets at once, default 2), FUZZ_RUNS (libFuzzer -runs, default unlimited),
# FUZZ_LOG_DIR (keep each target's libFuzzer log there as <target>.log).
set -euo pipefail

seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: scripts/fuzz.sh [SECONDS]" >&2
  exit 2
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD_DIR:-$root/build/fuzz}"
jobs="${FUZZ_JOBS:-2}"
targets="${FUZZ_TARGETS:-weight_file npy_file demo_folder checkpoint nav_map run_flags external_protocol}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/rls_fuzz.XXXXXX")"

for t in $targets; do
  if [ ! -x "$build/tests/fuzz/${t}_fuzzer" ]; then
    echo "fuzz.sh: $build/tests/fuzz/${t}_fuzzer missing; build it with" >&2
    echo "  cmake --preset fuzz && cmake --build --preset fuzz --target rls_fuzzers" >&2
    exit 2
  fi
  if [ ! -d "$root/tests/fuzz/corpus/$t" ]; then
    echo "fuzz.sh: no corpus tests/fuzz/corpus/$t" >&2
    exit 2
  fi
done

run_one() {
  local t="$1" dir="$scratch/$1"
  mkdir -p "$dir/corpus" "$dir/artifacts" "$dir/work"
  cp "$root/tests/fuzz/corpus/$t/"* "$dir/corpus/"
  # Relative corpus and artifact paths, as anyone types them: a target that moved its working
  # directory would lose them (and did once).
  local args=(-max_total_time="$seconds" -print_final_stats=1 -artifact_prefix=artifacts/
              -timeout=60 -rss_limit_mb=2048)
  [ -n "${FUZZ_RUNS:-}" ] && args+=(-runs="$FUZZ_RUNS")
  [ -f "$root/tests/fuzz/$t.dict" ] && args+=(-dict="$root/tests/fuzz/$t.dict")
  local status=0
  # Its own temporary folder: the targets write files of their own there.
  (cd "$dir" && TMPDIR="$dir/work" \
     ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}" \
     UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
     "$build/tests/fuzz/${t}_fuzzer" "${args[@]}" corpus >"$dir/log" 2>&1) || status=$?
  echo "$status" >"$dir/status"
}

start=$(date +%s)
running=0
for t in $targets; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
wait || true

failed=0
printf '%-12s %12s %8s %7s %7s %8s %8s  %s\n' target executions exec/s cov ft corpus rss_mb crashes
for t in $targets; do
  dir="$scratch/$t"
  log="$dir/log"
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  last="$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1 || true)"
  cov="$(sed -nE 's/.*cov: ([0-9]+).*/\1/p' <<<"$last")"
  ft="$(sed -nE 's/.*ft: ([0-9]+).*/\1/p' <<<"$last")"
  artifacts=("$dir/artifacts/"*)
  crashes=0
  [ -e "${artifacts[0]}" ] && crashes=${#artifacts[@]}
  status="$(cat "$dir/status")"
  if [ "$status" != 0 ] && [ "$crashes" = 0 ]; then crashes=1; fi
  printf '%-12s %12s %8s %7s %7s %8s %8s  %s\n' "$t" "$(stat number_of_executed_units)" \
    "$(stat average_exec_per_sec)" "${cov:-?}" "${ft:-?}" "$(ls "$dir/corpus" | wc -l)" \
    "$(stat peak_rss_mb)" "$crashes"
  [ -n "${FUZZ_LOG_DIR:-}" ] && mkdir -p "$FUZZ_LOG_DIR" && cp "$log" "$FUZZ_LOG_DIR/$t.log"
  if [ "$crashes" != 0 ]; then
    failed=1
    for a in "${artifacts[@]}"; do [ -e "$a" ] && echo "fuzz.sh: $t: input $a" >&2; done
    grep -m3 -E 'ERROR: |runtime error|deadly signal|SUMMARY' "$log" >&2 || true
    echo "fuzz.sh: $t: log $log" >&2
  fi
  # A target that never read its corpus (it moved its working directory before libFuzzer did)
  # ends at once with this line; its figures would be those of an empty corpus.
  if grep -q 'no interesting inputs were found' "$log"; then
    failed=1
    echo "fuzz.sh: $t: the corpus was not read (relative paths broken?); log $log" >&2
  fi
done
echo "fuzz.sh: $(( $(date +%s) - start )) s for $(wc -w <<<"$targets") targets of $seconds s"
if [ "$failed" != 0 ]; then
  echo "fuzz.sh: scratch folder kept: $scratch" >&2
  exit 1
fi
rm -rf "$scratch"
