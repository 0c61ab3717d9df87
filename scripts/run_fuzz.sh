#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build (make fuzz) for SECONDS each or 10^6 executions,
# whichever comes first, from its seed corpus (tests/fuzz/corpus/TARGET, copied into
# BUILD/fuzz-corpus/TARGET, which keeps what the runs add). Prints a Markdown table of each
# target's executions, coverage (libFuzzer's cov: edges and ft: features) and verdict; a crash, a
# leak or a time-out leaves its input in BUILD/fuzz-artifacts/ and makes the script exit 1.
#
#   scripts/run_fuzz.sh [BUILD] [SECONDS] [TARGET ...]   (defaults: build-fuzz, 60, every target)
set -uo pipefail
build=${1:-build-fuzz}
seconds=${2:-60}
shift $(($# < 2 ? $# : 2))
here=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -gt 0 ]; then
  targets="$*"
  for t in $targets; do
    [ -x "$build/tests/fuzz/$t" ] || { echo "run_fuzz: $t: not a fuzz target of $build/tests/fuzz" >&2; exit 2; }
  done
else
  targets=$(cd "$build/tests/fuzz" && ls -1 *_fuzz 2> /dev/null)
fi
[ -n "$targets" ] || { echo "run_fuzz: no fuzz targets in $build/tests/fuzz (make fuzz builds them)" >&2; exit 2; }
mkdir -p "$build/fuzz-artifacts" "$build/fuzz-logs"
status=0
rows=()
for t in $targets; do
  corpus=$build/fuzz-corpus/$t
  mkdir -p "$corpus"
  [ -d "$here/tests/fuzz/corpus/$t" ] && cp -n "$here/tests/fuzz/corpus/$t"/* "$corpus"/ 2> /dev/null
  log=$build/fuzz-logs/$t.log
  echo "run_fuzz: $t for ${seconds}s or 1000000 runs" >&2
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/$t" -max_total_time="$seconds" -runs=1000000 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$t-" \
    "$corpus" > "$log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  secs=$(grep -o 'stat::.*' "$log" > /dev/null; grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*')
  verdict=ok
  if [ $rc -ne 0 ]; then
    verdict="FAILED (exit $rc: $(grep -m1 -o 'ERROR: [A-Za-z]*: [^ ]*\|ERROR: libFuzzer: [a-z-]*' "$log"); see $log)"
    status=1
  fi
  rows+=("| $t | ${runs:-?} | ${secs:-$seconds} | ${cov:-?} | ${ft:-?} | $verdict |")
done
echo "| target | executions | seconds | coverage (edges) | features | verdict |"
echo "|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
exit $status
