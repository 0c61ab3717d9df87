#!/usr/bin/env bash
# A person's labels through files in an RLSF run: rlsf train with feedback.evaluator=file writes
# each iteration's queries to feedback/iteration_N_queries.csv in the run folder, waits for Enter,
# and learns from the labels the person wrote there (here: a script marks every segment safe, so
# the run's queries.csv holds only 0 labels, whatever the true cost says).
# Usage: file_feedback_cli_test.sh RLSF_BINARY SOURCE_DIR
set -euo pipefail
rlsf="$1"
src="$2"
source "$src/tests/testing/cli_helpers.sh"
work="$(mktemp -d)"
trap 'exec 3>&- 2>/dev/null || true; rm -rf "$work"' EXIT
mkfifo "$work/terminal"

"$rlsf" train --config "$src/configs/pendulum_constrained_rlsf.yaml" --set run.iterations=2 \
  --set env.num_envs=2 --set env.steps_per_env=200 --set run.progress=off \
  --set feedback.evaluator=file --out "$work/run" < "$work/terminal" > "$work/train.log" 2>&1 &
pid=$!
exec 3> "$work/terminal"

for iteration in 1 2; do
  queries="$work/run/feedback/iteration_${iteration}_queries.csv"
  for _ in $(seq 600); do
    [[ -f "$queries" ]] && break
    kill -0 "$pid" 2>/dev/null || { cat "$work/train.log"; fail "the run ended before $queries"; }
    sleep 0.1
  done
  [[ -f "$queries" ]] || fail "no $queries after 60 s: $(cat "$work/train.log")"
  grep -q "Label the segments in .*iteration_${iteration}_queries.csv" "$work/train.log" ||
    fail "the run does not say where the queries are: $(cat "$work/train.log")"
  python3 - "$queries" <<'PY' || fail "labelling $queries"
import csv, sys
path = sys.argv[1]
rows = list(csv.DictReader(open(path)))
assert rows, "no query rows"
for row in rows:
    row["label"] = "safe"
with open(path, "w", newline="") as out:
    writer = csv.DictWriter(out, fieldnames=list(rows[0].keys()))
    writer.writeheader()
    writer.writerows(rows)
PY
  echo >&3
done
exec 3>&-
wait "$pid" || { cat "$work/train.log"; fail "rlsf train with feedback.evaluator=file failed"; }

python3 - "$work/run" <<'PY' || fail "queries.csv of the run labelled by files"
import csv, sys
run = sys.argv[1]
rows = list(csv.reader(open(run + "/queries.csv")))
header, rows = rows[0], rows[1:]
label = header.index("label")
cost = header.index("true_cost") if "true_cost" in header else len(header) - 1
assert rows, "no queries recorded"
assert all(r[label] == "0" for r in rows), "a label the person did not give"
print(len(rows), "segments, all labelled safe by the file;",
      sum(float(r[cost]) > 0 for r in rows), "of them unsafe by the true cost")
PY
