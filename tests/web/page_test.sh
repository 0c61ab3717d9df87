#!/usr/bin/env bash
# Runs the page's script under node (page_test.js) against `rlsf label` on a free port: on loopback
# without a token, with a token, and with a model's P(unsafe) on the timeline; then checks the
# labels it gave are in labels.csv.
# Usage: page_test.sh RLSF_BINARY NODE
set -euo pipefail
rlsf=$1
node=$2
here=$(dirname "${BASH_SOURCE[0]}")
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
source "$here/../testing/cli_helpers.sh"

for mode in loopback token model; do
  queue=$work/$mode
  mkdir -p "$queue"
  {
    echo "segment_id,trajectory,begin,end,step,x0,x1,x2,label"
    for s in 0 1 2 3; do
      for t in 0 1 2 3 4 5; do echo "$s,$((s / 2)),$(( (s % 2) * 6 )),$(( (s % 2) * 6 + 6 )),$(( (s % 2) * 6 + t )),0.$t,$s.5,-$t,"; done
    done
  } > "$queue/queries.csv"
  extra=()
  [ "$mode" = token ] && extra=(--token "page-test-token-0123456789")
  if [ "$mode" = model ]; then  # a classifier fitted on the first queue's labels, on the timeline
    "$rlsf" fit-cost --feedback "$work/loopback/feedback.csv" --model logistic --iterations 20 \
      --out "$work/cost.model" > /dev/null
    extra=(--model "$work/cost.model")
  fi
  "$rlsf" label --queue "$queue" --port 0 "${extra[@]}" > "$work/$mode.out" 2> "$work/$mode.err" &
  pid=$!
  url=
  for _ in $(seq 100); do
    url=$(sed -n 's/^rlsf label: open \(http[^ ]*\).*/\1/p' "$work/$mode.out")
    [ -n "$url" ] && break
    sleep 0.1
  done
  [ -n "$url" ] || fail "$mode: no URL: $(cat "$work/$mode.err")"
  "$node" "$here/page_test.js" "$url" "$mode" || fail "$mode: page_test.js"
  kill -INT "$pid"
  wait "$pid" || fail "$mode: status $?"
  pid=
  # s on segment 0 then changed to unsafe from the list, u on 1, space on 2 undone by z.
  [ "$(cat "$queue/labels.csv")" = "$(printf 'segment_id,trajectory,begin,end,label\n0,0,0,6,unsafe\n1,0,6,12,unsafe')" ] ||
    fail "$mode: labels.csv: $(cat "$queue/labels.csv")"
  [ "$(wc -l < "$queue/labels.log")" -eq 5 ] || fail "$mode: labels.log: $(cat "$queue/labels.log")"
done
echo "page_test: ok"
