#!/bin/sh
# check_cli.sh ok|fail PATTERN COMMAND [ARGS...]
# Runs COMMAND; passes when its exit status is zero (ok) or non-zero (fail) and its output (stdout
# and stderr) contains PATTERN (a basic regular expression, grep -e).
expect=$1
pattern=$2
shift 2
output=$("$@" 2>&1)
status=$?
echo "$output"
if [ "$expect" = ok ] && [ $status -ne 0 ]; then
  echo "check_cli: expected exit status 0, got $status" >&2
  exit 1
fi
if [ "$expect" = fail ] && [ $status -eq 0 ]; then
  echo "check_cli: expected a non-zero exit status, got 0" >&2
  exit 1
fi
if ! printf '%s\n' "$output" | grep -q -e "$pattern"; then
  echo "check_cli: output does not contain: $pattern" >&2
  exit 1
fi
