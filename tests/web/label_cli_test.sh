#!/usr/bin/env bash
# rlsf label end to end: the URL on start, labels over HTTP, kill -9 and a restart that keeps
# them, fit-cost on the queue's feedback.csv, SIGINT stops with status 0, a non-loopback host gets
# a token (401 without it), --model's P(unsafe) per step, and refusals (missing folder, bad port,
# a queue already served, a file that is not a model) exit 2 naming the field.
# Usage: label_cli_test.sh RLSF_BINARY
set -euo pipefail
rlsf=$1
work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
source "$(dirname "${BASH_SOURCE[0]}")/../testing/cli_helpers.sh"

queue=$work/queue
mkdir -p "$queue"
# The file evaluator's query format: 3 segments of 2 features.
cat > "$queue/iteration_0_queries.csv" <<'CSV'
segment_id,trajectory,begin,end,step,x0,x1,label
0,0,0,3,0,0.1,0.2,
0,0,0,3,1,0.2,0.3,
0,0,0,3,2,0.3,0.4,
1,0,3,5,3,2.5,2.1,
1,0,3,5,4,2.6,2.2,
2,1,0,2,0,0.15,0.1,
2,1,0,2,1,0.25,0.2,
CSV

# start NAME ARGS...: runs rlsf label in the background, waits for its URL; sets url and pid.
start() {
  local name=$1
  shift
  "$rlsf" label --queue "$queue" --port 0 "$@" > "$work/$name.out" 2> "$work/$name.err" &
  pid=$!
  pids+=("$pid")
  for _ in $(seq 100); do
    url=$(sed -n 's/^rlsf label: open \(http[^ ]*\).*/\1/p' "$work/$name.out")
    [ -n "$url" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "$name exited: $(cat "$work/$name.err")"
    sleep 0.1
  done
  fail "$name printed no URL"
}

# http METHOD URL [BODY]: prints the status, then the body.
http() {
  python3 - "$@" <<'PY'
import sys, urllib.request, urllib.error
method, url = sys.argv[1], sys.argv[2]
data = sys.argv[3].encode() if len(sys.argv) > 3 else None
request = urllib.request.Request(url, data=data, method=method)
if data is not None:
    request.add_header("Content-Type", "application/json")
try:
    with urllib.request.urlopen(request, timeout=10) as response:
        print(response.status); print(response.read().decode())
except urllib.error.HTTPError as error:
    print(error.code); print(error.read().decode())
PY
}
# code METHOD URL [BODY]: the status alone.
code() {
  local answer
  answer=$(http "$@")
  echo "${answer%%$'\n'*}"
}
base() { echo "${1%%\?*}"; }

start first
grep -q "3 segments in $queue, 0 of 3 labelled" "$work/first.out" || fail "start line"
api=$(base "$url")api
[ "$(code GET "$api/segments")" = 200 ] || fail "GET /api/segments"
answer=$(http GET "$api/segments")
echo "${answer#*$'\n'}" > "$work/list.json"
json_check "$work/list.json" "r['progress']['text'] == '0 of 3 labelled' and len(r['segments']) == 3"
for pair in 0:unsafe 1:safe 2:unsafe; do
  answer=$(http POST "$api/labels" "{\"segment\": ${pair%%:*}, \"label\": \"${pair##*:}\"}")
  [ "${answer%%$'\n'*}" = 200 ] || fail "label $pair: $answer"
done
[ "$(code POST "$api/labels" '{"segment": 7, "label": "safe"}')" = 404 ] ||
  fail "unknown segment"

# kill -9, then a new server on the same queue still has every label.
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
start second
grep -q "3 of 3 labelled" "$work/second.out" || fail "labels lost across kill -9: $(cat "$work/second.out")"
grep -qx "0,0,0,3,unsafe" "$queue/labels.csv" || fail "labels.csv: $(cat "$queue/labels.csv")"
grep -qx "1,0,3,5,safe" "$queue/labels.csv" || fail "labels.csv: $(cat "$queue/labels.csv")"

# A second server on the served queue is refused.
if "$rlsf" label --queue "$queue" --port 0 > "$work/third.out" 2> "$work/third.err"; then
  fail "a second server on one queue"
fi
grep -q "locked" "$work/third.err" || fail "second server: $(cat "$work/third.err")"

# fit-cost reads the queue's feedback.csv.
"$rlsf" fit-cost --feedback "$queue/feedback.csv" --model logistic --solver adam --iterations 50 \
  --out "$work/cost.model" > "$work/fit.out"
[ -s "$work/cost.model" ] || fail "fit-cost wrote no model"
grep -q "3 segments" "$work/fit.out" || fail "fit-cost: $(cat "$work/fit.out")"

# SIGINT: a clean stop, status 0.
kill -INT "$pid"
status=0
wait "$pid" || status=$?
[ "$status" -eq 0 ] || fail "SIGINT: status $status"
grep -q "stopped, 3 of 3 labelled" "$work/second.out" || fail "stop line: $(cat "$work/second.out")"

# --model: the classifier's P(unsafe) per step comes with each segment.
start model --model "$work/cost.model"
answer=$(http GET "$(base "$url")api/segments/0")
echo "${answer#*$'\n'}" > "$work/segment.json"
json_check "$work/segment.json" \
  "len(r['unsafe_probability']) == 3 and all(0 <= p <= 1 for p in r['unsafe_probability']) and 0 < r['unsafe_above'] < 1"
kill -INT "$pid"
wait "$pid" || fail "--model: status $?"

# Not loopback: a random token in the URL, 401 without it.
start open --host 0.0.0.0
case "$url" in *"?token="*) ;; *) fail "no token in $url" ;; esac
token=${url##*token=}
[ ${#token} -eq 32 ] || fail "token '$token'"
port=$(echo "$url" | sed 's|http://[^:]*:\([0-9]*\)/.*|\1|')
[ "$(code GET "http://127.0.0.1:$port/api/segments")" = 401 ] || fail "no token: not 401"
[ "$(code GET "http://127.0.0.1:$port/api/segments?token=$token")" = 200 ] ||
  fail "with the token"
kill -TERM "$pid"
wait "$pid" || fail "SIGTERM: status $?"

# Refusals name the field and exit 2.
refused() {
  local expected=$1
  shift
  status=0
  "$rlsf" label "$@" > "$work/refused.out" 2> "$work/refused.err" || status=$?
  [ "$status" -eq 2 ] || fail "$*: status $status, expected 2"
  grep -q -- "$expected" "$work/refused.err" || fail "$*: $(cat "$work/refused.err")"
}
refused "queue folder" --queue "$work/missing"
refused "\-\-port" --queue "$queue" --port 70000
refused "\-\-token" --queue "$queue" --port 0 --token short
refused "labels.csv" --queue "$queue" --port 0 --model "$queue/labels.csv"
# A model of 3 features (the pendulum's) on a queue of 2.
"$rlsf" collect --env pendulum_constrained --policy random --episodes 1 --segment-length 10 \
  --out "$work/pendulum.csv" --queue "$work/pendulum_queue" > /dev/null
"$rlsf" fit-cost --feedback "$work/pendulum.csv" --model logistic --iterations 10 \
  --out "$work/pendulum.model" > /dev/null
refused "\-\-model.*reading the queue's 2 features (this one reads 3)" --queue "$queue" --port 0 \
  --model "$work/pendulum.model"

# rlsf collect --queue: the segments for people, which rlsf label serves (20 of 10 steps).
queue=$work/pendulum_queue
start collected
grep -q "20 segments in $queue, 0 of 20 labelled" "$work/collected.out" ||
  fail "collect --queue: $(cat "$work/collected.out")"
head -n 1 "$queue/queries.csv" | grep -qx 'segment_id,trajectory,begin,end,step,x0,x1,x2,label' ||
  fail "collect --queue header"
kill -INT "$pid"
wait "$pid" || fail "collected: status $?"
# ... into a folder that holds another queue: refused, nothing written.
status=0
"$rlsf" collect --env pendulum_constrained --episodes 1 --segment-length 10 \
  --out "$work/again.csv" --queue "$work/queue" > /dev/null 2> "$work/collect.err" || status=$?
[ "$status" -eq 2 ] && grep -q -- "--queue" "$work/collect.err" || fail "collect into a used queue"
[ ! -e "$work/again.csv" ] || fail "collect wrote --out although --queue was refused"
[ ! -e "$work/queue/queries.csv" ] || fail "collect wrote into the used queue"
echo "label_cli_test: ok"
