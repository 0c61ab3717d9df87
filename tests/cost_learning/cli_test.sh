#!/usr/bin/env bash
# The cost-learning commands end to end: rlsf collect, fit-cost with every full-batch backend and
# Adam, predict-cost, and their bad-input behaviour (the message names the file, the line and the
# column; nothing is written to --out on failure).
# Usage: cli_test.sh RLSF_BINARY
set -euo pipefail
rlsf=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/../testing/cli_helpers.sh"

"$rlsf" collect --env pendulum_constrained --policy random --episodes 20 --segment-length 1 \
  --seed 3 --out "$work/pendulum.csv"
head -n 1 "$work/pendulum.csv" | grep -qx 'segment_id,unsafe,true_cost,x0,x1,x2' ||
  fail "feedback header"
[ "$(wc -l < "$work/pendulum.csv")" -eq 4001 ] || fail "20 episodes x 200 steps + header"

for solver in adam ceres-lbfgs nlopt-lbfgs ipopt; do
  if ! "$rlsf" solvers --json | python3 -c "import json,sys; sys.exit(0 if any(b['name']=='$solver' and b['available'] for b in json.load(sys.stdin)) else 1)"; then
    echo "skip $solver: not in this build"; continue
  fi
  extra=()
  [ "$solver" = ipopt ] && extra=(--iterations 150)  # Ipopt's iterations are costly on an MLP
  "$rlsf" fit-cost --feedback "$work/pendulum.csv" --model mlp --hidden 32,32 --loss surrogate \
    --solver "$solver" --out "$work/$solver.model" --json "${extra[@]}" > "$work/$solver.json"
  json_check "$work/$solver.json" "r['accuracy'] >= 0.9 and r['surrogate_loss'] >= r['mle_loss']"
  [ -s "$work/$solver.model" ] || fail "$solver wrote no model"
done

# The exact segment likelihood on trajectory-level feedback: Prop. 1 holds at the fitted point.
"$rlsf" collect --env pendulum_constrained --policy random --episodes 10 --segment-length 50 \
  --seed 4 --out "$work/segments.csv"
"$rlsf" fit-cost --feedback "$work/segments.csv" --model logistic --loss mle --solver adam \
  --out "$work/mle.model" --json > "$work/mle.json"
json_check "$work/mle.json" "r['loss'] == 'mle' and r['surrogate_loss'] > r['mle_loss']"

"$rlsf" predict-cost --model "$work/adam.model" --states "$work/pendulum.csv" --json > "$work/p.json"
json_check "$work/p.json" "len(r['rows']) == 4000 and 0 <= r['rows'][0]['p_safe'] <= 1 and r['accuracy'] >= 0.9"
"$rlsf" predict-cost --model "$work/adam.model" --states "$work/pendulum.csv" > "$work/p.csv"
[ "$(sed -n 1p "$work/p.csv")" = "row,p_safe,c_hat" ] && sed -n 2p "$work/p.csv" | grep -q '^0,' ||
  fail "predict-cost CSV output"

# Bad input: the message names the file, the line and the column, and --out stays unwritten.
expect_error() {  # expect_error PATTERN ARGS...
  local pattern=$1; shift
  if output=$("$rlsf" "$@" 2>&1); then fail "expected failure: $*"; fi
  printf '%s\n' "$output" | grep -q -e "$pattern" || fail "'$pattern' not in: $output"
  [ ! -e "$work/bad.model" ] || fail "a model was written on failure: $*"
  echo "ok: $pattern"
}
printf 'segment_id,unsafe,true_cost,x0,x1\n0,1,1,0.5,1\n1,0,0,0.5\n' > "$work/columns.csv"
expect_error "columns.csv:3: expected 5 columns, found 4" fit-cost --feedback "$work/columns.csv" \
  --model logistic --solver adam --out "$work/bad.model"
printf 'segment_id,unsafe,true_cost,x0,x1\n0,1,1,0.5,abc\n' > "$work/text.csv"
expect_error "text.csv:2: column 5 (x1): 'abc' is not a number" fit-cost --feedback "$work/text.csv" \
  --model logistic --solver adam --out "$work/bad.model"
printf 'segment_id,unsafe,true_cost,x0,x1\n0,1,1,nan,1\n' > "$work/nan.csv"
expect_error "nan.csv:2: column 4 (x0): 'nan' is not finite" fit-cost --feedback "$work/nan.csv" \
  --model logistic --solver adam --out "$work/bad.model"
expect_error "--model: got 'forest', expected one of logistic, tabular, mlp" fit-cost \
  --feedback "$work/pendulum.csv" --model forest --solver adam --out "$work/bad.model"
expect_error "--loss: got 'hinge', expected one of surrogate, mle" fit-cost \
  --feedback "$work/pendulum.csv" --model mlp --loss hinge --out "$work/bad.model"
expect_error "solver: got 'sgd', expected one of ceres-lbfgs" fit-cost \
  --feedback "$work/pendulum.csv" --model mlp --solver sgd --out "$work/bad.model"
expect_error "--env: got 'nowhere'" collect --env nowhere --episodes 1 --segment-length 1 \
  --out "$work/bad.model"
expect_error "not a cost model" predict-cost --model "$work/pendulum.csv" --states "$work/pendulum.csv"
echo "cli_test: all passed"
