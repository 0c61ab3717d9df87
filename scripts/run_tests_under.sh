#!/usr/bin/env bash
# Runs the named test executables of a build folder (found under BUILD/tests) one after another
# with the given environment (a sanitizer's options), and prints a verdict per executable.
#   scripts/run_tests_under.sh BUILD "VAR=value ..." TEST [TEST ...]
# Exits 1 when any fails (a sanitizer report fails its test: halt_on_error), 2 when one is missing.
set -uo pipefail
build=$1
environment=$2
shift 2
status=0
for t in "$@"; do
  exe=$(find "$build/tests" -name "$t" -type f -executable | head -1)
  [ -n "$exe" ] || { echo "run_tests_under: $t not built in $build" >&2; exit 2; }
  log=$build/$t.log
  start=$(date +%s)
  if env $environment "$exe" --gtest_brief=1 > "$log" 2>&1; then
    echo "ok      $t ($(($(date +%s) - start)) s)"
  else
    echo "FAILED  $t ($(($(date +%s) - start)) s): see $log"
    grep -m3 "WARNING: ThreadSanitizer\|ERROR: AddressSanitizer\|runtime error\|FAILED" "$log" | sed 's/^/        /'
    status=1
  fi
done
exit $status
