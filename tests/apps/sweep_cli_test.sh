#!/bin/bash
# sweep_cli_test.sh RLSF SOURCE_DIR WITH_MPI            rlsf sweep on one machine
# sweep_cli_test.sh RLSF SOURCE_DIR WITH_MPI MPIEXEC    the same sweep under mpirun -n 2 --mpi
# A 2 x 2 grid x 2 seeds of tiny PPO-Lagrangian runs: the run folders, results.csv and
# results.md; a rerun redoes nothing; a sweep stopped by SIGINT, or killed with its runs by
# SIGKILL, completes on a rerun without redoing finished runs and gives the uninterrupted sweep's
# results.csv (wall_seconds aside); a run that fails is reported and the others complete; bad input
# is refused with a message naming it and writes nothing; a sweep file. With MPIEXEC: two ranks
# give the single-machine results.csv.
set -u
rlsf=$1
source_dir=$2
with_mpi=$3
mpiexec=${4:-}
source "$source_dir/tests/testing/cli_helpers.sh"
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] && echo "kept $work" >&2 || rm -rf "$work"' EXIT  # KEEP=1: keep it

base="$source_dir/configs/pendulum_constrained_ppo_lag.yaml"
# Runs of about 0.3 s (long enough to interrupt a sweep between two of them).
small=(--set run.iterations=30 --set env.num_envs=4 --set env.steps_per_env=500
       --set "critic.hidden_sizes=[32, 32]" --set run.checkpoint_every_iterations=4)
grid=(--grid constraint.learner_limit_offset=0,1 --grid update.clip_ratio=0.1,0.2)
sweep_base=("$rlsf" sweep --config "$base" "${grid[@]}" "${small[@]}")
sweep=("${sweep_base[@]}" --seeds 2)

# results.csv of two sweeps, byte for byte, without the wall_seconds column.
same_results() {
  python3 - "$1" "$2" <<'EOF' || fail "results.csv of $1 and $2 differ"
import csv, sys
def strip(path):
    rows = list(csv.reader(open(path, newline="")))
    wall = rows[0].index("wall_seconds") if "wall_seconds" in rows[0] else None
    return [r[:wall] + r[wall + 1:] if wall is not None else r for r in rows]
a, b = strip(sys.argv[1]), strip(sys.argv[2])
assert a == b, "\n".join(",".join(r) for r in a + [["---"]] + b)
EOF
}
finished_runs() { scan "$1"; echo $finished; }
# scan DIR: `finished` runs, and `checkpointed` runs in progress with a checkpoint (so their
# SIGINT handler is in place); builtins only, so that polling stays fast on a loaded machine.
scan() {
  finished=0
  checkpointed=0
  local run text
  for run in "$1"/runs/*/seed_*/; do
    text=""
    [ -e "${run}summary.json" ] && read -r -d '' text <"${run}summary.json"
    if [[ "$text" == *'"finished": true'* ]]; then
      finished=$((finished + 1))
    elif compgen -G "${run}checkpoints/*.ckpt" >/dev/null; then
      checkpointed=$((checkpointed + 1))
    fi
  done
}
# inode and mtime of every finished run's summary.json
stamps() {
  for f in $(grep -l '"finished": true' "$1"/runs/*/seed_*/summary.json); do
    stat -c '%n %i %Y' "$f"
  done
}

if [ -n "$mpiexec" ]; then
  # Two ranks on one machine (as root too; no CMA single-copy in containers).
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  export OMPI_MCA_btl_vader_single_copy_mechanism=none
  mpi_flags=(-n 2)
  "$mpiexec" --version 2>&1 | grep -q "Open MPI" && mpi_flags+=(--oversubscribe)
  "${sweep[@]}" --jobs 2 --out "$work/one" >"$work/one.out" 2>"$work/one.err" ||
    fail "single-machine sweep: $(cat "$work/one.err")"
  "$mpiexec" "${mpi_flags[@]}" "${sweep[@]}" --jobs 2 --out "$work/mpi" --mpi \
    >"$work/mpi.out" 2>"$work/mpi.err" || fail "mpirun sweep: $(cat "$work/mpi.err")"
  grep -q "sweep\[rank 0/2\]: started" "$work/mpi.err" || fail "rank 0 ran nothing: $(cat "$work/mpi.err")"
  grep -q "sweep\[rank 1/2\]: started" "$work/mpi.err" || fail "rank 1 ran nothing: $(cat "$work/mpi.err")"
  [ "$(grep -c "results in" "$work/mpi.out")" -eq 1 ] || fail "not one results line: $(cat "$work/mpi.out")"
  same_results "$work/one/results.csv" "$work/mpi/results.csv"
  # A rerun redoes nothing; a refusal (on every rank, or on rank 0 alone) is reported once.
  "$mpiexec" "${mpi_flags[@]}" "${sweep[@]}" --jobs 2 --out "$work/mpi" --mpi \
    >"$work/mpi2.out" 2>"$work/mpi2.err" || fail "mpirun rerun: $(cat "$work/mpi2.err")"
  grep -q "8 finished already" "$work/mpi2.err" || fail "mpirun rerun: $(cat "$work/mpi2.err")"
  grep -q ": started" "$work/mpi2.err" && fail "mpirun rerun started a run: $(cat "$work/mpi2.err")"
  "$mpiexec" "${mpi_flags[@]}" "$rlsf" sweep --config "$base" --grid update.clip_ration=0.1 \
    --out "$work/bad" --mpi >"$work/bad.out" 2>&1 && fail "mpirun: a bad key was accepted"
  [ "$(grep -c "rlsf: error: grid cell update.clip_ration=0.1: --grid: unknown key" "$work/bad.out")" -eq 1 ] ||
    fail "mpirun bad key: $(cat "$work/bad.out")"
  [ ! -e "$work/bad" ] || fail "mpirun: a refused sweep wrote its folder"
  "$mpiexec" "${mpi_flags[@]}" "$rlsf" sweep --config "$base" --grid update.clip_ratio=0.3 \
    --out "$work/mpi" --mpi >"$work/bad.out" 2>&1 && fail "mpirun: another grid was accepted"
  [ "$(grep -c "rlsf: error: --grid: got 'update.clip_ratio=0.3'" "$work/bad.out")" -eq 1 ] ||
    fail "mpirun another grid: $(cat "$work/bad.out")"
  echo "sweep_cli_test (mpi): all checks passed"
  exit 0
fi

# ---- A whole sweep: 8 run folders, their logs, results.csv and results.md.
"${sweep[@]}" --jobs 2 --out "$work/a" >"$work/a.out" 2>"$work/a.err" ||
  fail "sweep: $(cat "$work/a.err")"
[ "$(finished_runs "$work/a")" -eq 8 ] || fail "not 8 finished runs: $(ls -R "$work/a")"
for cell in constraint.learner_limit_offset=0,update.clip_ratio=0.1 \
            constraint.learner_limit_offset=1,update.clip_ratio=0.2; do
  for seed in 1 2; do
    run="$work/a/runs/$cell/seed_$seed"
    [ -e "$run/config.yaml" ] && [ -e "$run/metrics.csv" ] || fail "missing run folder $run"
    grep -q "^iter 30/30 " "$run.log" || fail "$run.log has no progress lines"
    grep -q "^seed: $seed " "$run/config.yaml" || fail "$run has not seed $seed"
  done
done
grep -q "clip_ratio: 0.2 " "$work/a/runs/constraint.learner_limit_offset=1,update.clip_ratio=0.2/seed_1/config.yaml" ||
  fail "the grid value did not reach the run"
[ "$(grep -c ": started runs/" "$work/a.err")" -eq 8 ] || fail "not 8 start lines: $(cat "$work/a.err")"
grep -q ": finished runs/.*: ok .*\[8/8 done" "$work/a.err" || fail "no 8/8 line: $(cat "$work/a.err")"
python3 - "$work/a" <<'EOF' || fail "results of the whole sweep"
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv")))
assert len(rows) == 8 and all(r["status"] == "ok" for r in rows), rows
header = open(d + "/results.csv").readline().strip().split(",")
assert header[:5] == ["run", "status", "seed", "constraint.learner_limit_offset",
                      "update.clip_ratio"], header
for column in ["episode_return", "episode_cost", "violation_rate", "env_steps", "wall_seconds"]:
    assert column in header, column
assert "finished" not in header and "algorithm" not in header and header.count("seed") == 1
order = [(r["constraint.learner_limit_offset"], r["update.clip_ratio"], r["seed"]) for r in rows]
assert order == [(o, c, s) for o in "01" for c in ["0.1", "0.2"] for s in "12"], order
for r in rows:
    s = json.load(open(d + "/" + r["run"] + "/summary.json"))
    assert float(r["episode_return"]) == s["episode_return"], (r, s)
    assert int(r["env_steps"]) == 30 * 4 * 500
md = [l for l in open(d + "/results.md") if l.startswith("| ")]
assert len(md) == 5, md  # header and 4 cells
assert "episode_return" in md[0] and "violation_rate" in md[0] and "wall_seconds" in md[0], md[0]
assert all("2/2" in l and " ± " in l for l in md[1:]), md
s = json.load(open(d + "/sweep.json"))
assert len(s["runs"]) == 8 and s["seeds"] == 2 and s["grid"][1]["values"] == ["0.1", "0.2"], s
EOF

# The same command again: nothing is redone, the results are the same.
stamps "$work/a" >"$work/a.stamps"
cp "$work/a/results.csv" "$work/a.results.csv"
"${sweep[@]}" --jobs 2 --out "$work/a" >"$work/a2.out" 2>"$work/a2.err" ||
  fail "rerun: $(cat "$work/a2.err")"
grep -q "8 finished already" "$work/a2.err" || fail "rerun: $(cat "$work/a2.err")"
grep -q ": started" "$work/a2.err" && fail "rerun started a run: $(cat "$work/a2.err")"
stamps "$work/a" | cmp -s - "$work/a.stamps" || fail "rerun rewrote a summary.json"
cmp -s "$work/a/results.csv" "$work/a.results.csv" || fail "rerun changed results.csv"

# --report rewrites the tables from the runs finished so far and starts none: a run whose
# summary.json is gone counts as incomplete, and stays so.
cp -r "$work/a" "$work/r"
victim="$work/r/runs/constraint.learner_limit_offset=1,update.clip_ratio=0.1/seed_2"
rm "$victim/summary.json"
log_lines=$(wc -l <"$victim.log")
"${sweep[@]}" --out "$work/r" --report >"$work/r.out" 2>"$work/r.err" ||
  fail "--report: $(cat "$work/r.err")"
grep -q "report of 8 runs: 7 finished, 1 not (yet)" "$work/r.out" || fail "--report: $(cat "$work/r.out")"
grep -q ": started" "$work/r.err" && fail "--report started a run: $(cat "$work/r.err")"
[ ! -e "$victim/summary.json" ] && [ "$(wc -l <"$victim.log")" -eq "$log_lines" ] ||
  fail "--report ran the unfinished run"
python3 - "$work/r" <<'EOF2' || fail "--report results"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/results.csv")))
status = [r["status"] for r in rows]
assert status.count("ok") == 7 and status.count("incomplete") == 1, status
md = [l for l in open(sys.argv[1] + "/results.md") if l.startswith("| ")]
assert sum("1/2" in l for l in md) == 1, md
EOF2
"${sweep[@]}" --out "$work/nothing_here" --report >"$work/r2.out" 2>&1 &&
  fail "--report on a missing folder succeeded"
grep -q "the folder of a sweep" "$work/r2.out" || fail "--report refusal: $(cat "$work/r2.out")"
[ ! -e "$work/nothing_here" ] || fail "--report made a folder"

# Another grid, seeds or overrides into the same folder are refused; nothing changes.
(cd "$work/a" && find . -type f -printf '%p %s %T@\n' | sort) >"$work/a.files"
"$rlsf" sweep --config "$base" --grid constraint.learner_limit_offset=0,1 \
  --grid update.clip_ratio=0.1,0.3 --seeds 2 "${small[@]}" --out "$work/a" >"$work/g.out" 2>&1 &&
  fail "another grid into the same folder was accepted"
grep -q -- "--grid: got 'constraint.learner_limit_offset=0,1 update.clip_ratio=0.1,0.3', expected the grid of the sweep in .*update.clip_ratio=0.1,0.2.*sweep.json" \
  "$work/g.out" || fail "another grid: $(cat "$work/g.out")"
"${sweep_base[@]}" --seeds 3 --out "$work/a" >"$work/g.out" 2>&1 && fail "other seeds accepted"
grep -q -- "--seeds: got '3 from 1'" "$work/g.out" || fail "other seeds: $(cat "$work/g.out")"
"${sweep[@]}" --set threads=2 --out "$work/a" >"$work/g.out" 2>&1 && fail "other --set accepted"
grep -q -- "--set: got .*threads=2" "$work/g.out" || fail "other --set: $(cat "$work/g.out")"
(cd "$work/a" && find . -type f -printf '%p %s %T@\n' | sort) | cmp -s - "$work/a.files" ||
  fail "a refused sweep changed the folder"

# ---- SIGINT once some runs are finished: the runs in progress checkpoint, exit status 130; the
# rerun finishes the rest without redoing the finished runs, and gives the same results.csv.
interrupt() {  # interrupt DIR SIGNAL: start the sweep; SIGNAL once 2 to 5 runs are finished and
               # one in progress has a checkpoint (up to 3 attempts, for a machine under load)
  local attempt
  for attempt in 1 2 3; do
    rm -rf "$1"
    setsid "${sweep[@]}" --jobs 2 --out "$1" >"$1.out" 2>"$1.err" &
    pid=$!
    local signalled=0
    while kill -0 "$pid" 2>/dev/null; do
      scan "$1"
      [ $finished -gt 5 ] && break
      if [ $finished -ge 2 ] && [ $checkpointed -ge 1 ]; then
        if [ "$2" = KILL ]; then kill -KILL -- -"$pid"; else kill -"$2" "$pid"; fi
        signalled=1
        break
      fi
      sleep 0.005
    done
    [ $signalled -eq 1 ] || kill -KILL -- -"$pid" 2>/dev/null
    { wait "$pid"; } 2>/dev/null  # no "Killed" line from the shell
    status=$?
    for _ in $(seq 1 100); do kill -0 -- -"$pid" 2>/dev/null || break; sleep 0.05; done
    scan "$1"
    done_runs=$finished
    # Missed when the runs in progress finished before the signal reached them (runs of 0.3 s):
    # SIGINT must have stopped one, or the attempt is repeated.
    if [ $signalled -eq 1 ] && [ "$done_runs" -lt 8 ] &&
      { [ "$2" != INT ] || grep -q ": stopped runs/" "$1.err"; }; then
      return 0
    fi
    echo "interrupt $2: attempt $attempt missed the window ($done_runs runs finished)" >&2
  done
  fail "interrupt $2: could not stop the sweep with some but not all runs finished"
}
interrupt "$work/b" INT
[ "$status" -eq 130 ] || fail "SIGINT: exit status $status, expected 130: $(cat "$work/b.err")"
grep -q "interrupted; rerun the same command" "$work/b.err" || fail "SIGINT: $(cat "$work/b.err")"
grep -q ",incomplete," "$work/b/results.csv" || fail "SIGINT: no incomplete rows in results.csv"
grep -q ": stopped runs/" "$work/b.err" || fail "SIGINT: no run was stopped: $(cat "$work/b.err")"
# A stopped run keeps its checkpoint (it resumes); one whose checkpoints are gone starts afresh.
stopped=$(grep -l '"finished": false' "$work"/b/runs/*/seed_*/summary.json | head -n 2)
[ -n "$stopped" ] || fail "SIGINT: no stopped run wrote its summary"
first=$(dirname "$(echo "$stopped" | head -n 1)")
rm -f "$first"/checkpoints/*
stamps "$work/b" >"$work/b.stamps"
"${sweep[@]}" --jobs 2 --out "$work/b" >"$work/b2.out" 2>"$work/b2.err" ||
  fail "rerun after SIGINT: $(cat "$work/b2.err")"
grep -q "$done_runs finished already" "$work/b2.err" || fail "rerun after SIGINT: $(cat "$work/b2.err")"
grep -q "started ${first#"$work/b/"} (restart" "$work/b2.err" ||
  fail "the run without checkpoints was not restarted: $(cat "$work/b2.err")"
if [ "$(echo "$stopped" | wc -l)" -ge 2 ]; then
  grep -q "(resume from iteration" "$work/b2.err" || fail "no run resumed: $(cat "$work/b2.err")"
fi
stamps "$work/b" | grep -F -f "$work/b.stamps" | cmp -s - "$work/b.stamps" ||
  fail "the rerun after SIGINT rewrote a finished run"
[ "$(finished_runs "$work/b")" -eq 8 ] || fail "rerun after SIGINT: not 8 finished runs"
same_results "$work/a/results.csv" "$work/b/results.csv"

# SIGKILL to the sweep and its runs: the same.
interrupt "$work/c" KILL
stamps "$work/c" >"$work/c.stamps"
"${sweep[@]}" --jobs 2 --out "$work/c" >"$work/c2.out" 2>"$work/c2.err" ||
  fail "rerun after SIGKILL: $(cat "$work/c2.err")"
stamps "$work/c" | grep -F -f "$work/c.stamps" | cmp -s - "$work/c.stamps" ||
  fail "the rerun after SIGKILL rewrote a finished run"
same_results "$work/a/results.csv" "$work/c/results.csv"

# ---- A run that fails at run time (SLSQP refuses a policy larger than max_slsqp_parameters, at
# the first update) is reported with its log; the other run completes; exit status 1.
"$rlsf" sweep --config "$base" --grid update.solver=adam,nlopt-slsqp --seeds 1 "${small[@]}" \
  --set update.max_slsqp_parameters=1 --set run.iterations=2 --jobs 2 --out "$work/f" \
  >"$work/f.out" 2>"$work/f.err"
status=$?
[ $status -eq 1 ] || fail "failing run: exit status $status, expected 1: $(cat "$work/f.err")"
grep -q "FAILED runs/update.solver=nlopt-slsqp/seed_1 (exit status 2)" "$work/f.err" ||
  fail "failing run not reported: $(cat "$work/f.err")"
grep -q "log: $work/f/runs/update.solver=nlopt-slsqp/seed_1.log" "$work/f.err" ||
  fail "failing run: no log path: $(cat "$work/f.err")"
grep -q "^    rlsf: error: update.solver: got 'nlopt-slsqp'" "$work/f.err" ||
  fail "failing run: the log's last lines are not shown: $(cat "$work/f.err")"
grep -q "^runs/update.solver=adam/seed_1,ok," "$work/f/results.csv" || fail "the other run did not complete"
grep -q "^runs/update.solver=nlopt-slsqp/seed_1,failed,1,nlopt-slsqp,,," "$work/f/results.csv" ||
  fail "results.csv: $(cat "$work/f/results.csv")"
grep -q "1 ok, 1 failed" "$work/f.out" || fail "failing run summary: $(cat "$work/f.out")"

# ---- Bad input: refused before anything is written, with a message that names it.
refused() {  # refused PATTERN ARGS...: the sweep exits non-zero, says PATTERN, writes nothing
  local pattern=$1
  shift
  "$rlsf" sweep "$@" --out "$work/bad" >"$work/bad.out" 2>&1 && fail "accepted: $*"
  grep -q -- "$pattern" "$work/bad.out" || fail "refusal of $*: $(cat "$work/bad.out")"
  [ ! -e "$work/bad" ] || fail "a refused sweep wrote $work/bad: $*"
}
refused "grid cell update.clip_ration=0.1: --grid: unknown key 'update.clip_ration' (did you mean 'update.clip_ratio'?)" \
  --config "$base" --grid update.clip_ration=0.1,0.2
refused "update.clip_ratio: got '2', expected a number in \[0, 1\]" \
  --config "$base" --grid update.clip_ratio=0.1,2
refused "grid cell update.clip_ratio=0: update.clip_ratio: got '0', expected a positive value" \
  --config "$base" --grid update.clip_ratio=0.2,0
refused "grid cell .*env.name=no_such_task" --config "$base" --grid env.name=pendulum_constrained,no_such_task
refused "\-\-grid: got 'update.clip_ratio=', expected key=v1,v2,... with at least one value" \
  --config "$base" --grid update.clip_ratio=
refused "\-\-grid: got 'update.clip_ratio=0.1,,0.2', expected .*no empty one" \
  --config "$base" --grid update.clip_ratio=0.1,,0.2
refused "\-\-grid: got 'update.clip_ratio=0.1,0.1', expected distinct values" \
  --config "$base" --grid update.clip_ratio=0.1,0.1
refused "\-\-grid: got 'seed=1,2', expected a key other than seed" --config "$base" --grid seed=1,2
refused "\-\-set: got 'seed=4', expected a key other than seed" --config "$base" --set seed=4
refused "\-\-jobs: got '0', expected an integer >= 1" --config "$base" --jobs 0
refused "\-\-seeds: got '0', expected an integer >= 1" --config "$base" --seeds 0
refused "\-\-config: got '$work/none.yaml'" --config "$work/none.yaml"
if [ "$with_mpi" != 1 ]; then
  refused "\-\-mpi: got 'given', expected a build with MPI: configure with -DRLSF_WITH_MPI=ON" \
    --config "$base" --mpi
fi
mkdir "$work/bad" && touch "$work/bad/other"
"$rlsf" sweep --config "$base" --out "$work/bad" >"$work/bad.out" 2>&1 && fail "a used folder was accepted"
grep -q -- "--out: got '$work/bad', expected a new folder, or the folder of this sweep" "$work/bad.out" ||
  fail "used folder: $(cat "$work/bad.out")"
[ "$(ls -A "$work/bad")" = other ] || fail "a refused sweep wrote into a used folder"
rm -rf "$work/bad"

# ---- A sweep file: its config (relative to it), grid, seeds and set; --grid and --seeds replace
# the file's. --dry-run lists the runs and writes nothing.
mkdir "$work/exp"
cp "$base" "$work/exp/base.yaml"
cat >"$work/exp/sweep.yaml" <<'EOF'
sweep:
  config: base.yaml
  grid:
    update.clip_ratio: [0.1, 0.2]
    policy.hidden_sizes: [[8, 8], [16, 16]]
  seeds: 2
  set: [run.iterations=2, env.num_envs=2, env.steps_per_env=100]
EOF
(cd "$work" && "$rlsf" sweep --config exp/sweep.yaml --out "$work/s" --dry-run) >"$work/s.out" 2>&1 ||
  fail "sweep file: $(cat "$work/s.out")"
[ "$(grep -c "  new  " "$work/s.out")" -eq 8 ] || fail "sweep file: not 8 new runs: $(cat "$work/s.out")"
grep -q "^runs/update.clip_ratio=0.2,policy.hidden_sizes=_8__8_/seed_2  new  rlsf train --config $work/exp/base.yaml --set run.progress=lines --set run.iterations=2 .* --set 'policy.hidden_sizes=\[8, 8\]' --set seed=2 --out" \
  "$work/s.out" || fail "sweep file: $(cat "$work/s.out")"
[ ! -e "$work/s" ] || fail "--dry-run wrote the folder"
"$rlsf" sweep --config "$work/exp/sweep.yaml" --grid update.clip_ratio=0.3 --seeds 1 --jobs 2 \
  --out "$work/s" >"$work/s.out" 2>"$work/s.err" || fail "sweep file run: $(cat "$work/s.err")"
python3 - "$work/s" <<'EOF' || fail "sweep file results"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/results.csv")))
assert [(r["update.clip_ratio"], r["policy.hidden_sizes"], r["seed"], r["status"]) for r in rows] == \
    [("0.3", "[8, 8]", "1", "ok"), ("0.3", "[16, 16]", "1", "ok")], rows
assert all(r["iterations"] == "2" for r in rows), rows
EOF
printf 'sweep:\n  config: base.yaml\n  seeds: 2\n  grids: {}\n' >"$work/exp/typo.yaml"
refused "sweep.grids: got 'an unknown key', expected .*did you mean 'grid'" --config "$work/exp/typo.yaml"

echo "sweep_cli_test: all checks passed"
