#!/usr/bin/env bash
# One writer per run folder, end to end: while a training runs, a second `rlsf train --resume` on
# its folder is refused naming the first's process id and changes nothing; after a kill -9 of the
# first (no stale lock), the resume goes on to the end.
# Usage: run_lock_cli_test.sh RLSF_BINARY SOURCE_DIR
set -euo pipefail
rlsf=$1
source_dir=$2
work=$(mktemp -d)
first=""
trap '[ -n "$first" ] && kill -9 "$first" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "run_lock_cli_test: $*" >&2; exit 1; }

run="$work/run"
"$rlsf" train --config "$source_dir/configs/pendulum_constrained_ppo_lag.yaml" --out "$run" \
  --set run.iterations=200 --set run.checkpoint_every_iterations=1 --set run.progress=lines \
  --set threads=1 >"$work/first.out" 2>&1 &
first=$!
# Wait for the first checkpoint (the first writer is then well under way; older ones are pruned
# as it goes, so the folder is listed, not a file).
has_checkpoint() { [ -n "$(ls "$run/checkpoints" 2>/dev/null)" ]; }
for _ in $(seq 1 300); do
  has_checkpoint && break
  sleep 0.1
done
has_checkpoint || fail "the first training wrote no checkpoint"
before=$(md5sum "$run/config.yaml" | cut -d' ' -f1)
if "$rlsf" train --resume --out "$run" >"$work/second.out" 2>&1; then
  fail "a second writer was let in: $(cat "$work/second.out")"
fi
grep -q -- "--out" "$work/second.out" || fail "the refusal does not name --out: $(cat "$work/second.out")"
grep -q "process $first holds it" "$work/second.out" ||
  fail "the refusal does not name the holder $first: $(cat "$work/second.out")"
[ "$(md5sum "$run/config.yaml" | cut -d' ' -f1)" = "$before" ] || fail "the refused writer wrote"
kill -9 "$first"
wait "$first" 2>/dev/null || true
first=""
# No stale lock: the resume runs (a short rest of the run).
"$rlsf" train --resume --out "$run" >"$work/resume.out" 2>&1 ||
  fail "resume after kill -9: $(cat "$work/resume.out")"
grep -q '"finished": true' "$run/summary.json" || fail "the resumed run did not finish"
echo "run_lock_cli_test: all checks passed"
