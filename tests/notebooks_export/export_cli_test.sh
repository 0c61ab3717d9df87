#!/bin/bash
# export_cli_test.sh RLSF SOURCE_DIR
# rlsf export end to end: two real tiny runs (rlsf train, the pendulum PPO-Lagrangian config, 3
# iterations, seeds 1 and 2) and a fake sweep folder (results.csv over constraint.threshold_bonus x
# classifier.solver, its run folders copies of the real run with RLSF columns added, nan cells
# included, one failed row), exported to a notebook and PNG files; the notebook is moved together
# with the runs and executed headless by jupyter nbconvert; every PNG (ours and the notebook's) is
# decoded and must not be blank; bad input writes nothing. Exit 77 (skipped) without jupyter.
set -u
rlsf=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # the script changes folder
source_dir=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$source_dir/tests/testing/cli_helpers.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if ! command -v jupyter-nbconvert >/dev/null || ! /usr/bin/python3 -c 'import matplotlib, ipykernel, nbformat' 2>/dev/null; then
  echo "cli_test: skipped: needs jupyter-nbconvert, python3-matplotlib, python3-ipykernel and" \
       "python3-nbformat (scripts/install-deps.sh installs them)"
  exit 77
fi
# Headless and writable, as root in CI too.
export MPLBACKEND=Agg HOME="$work/home" JUPYTER_RUNTIME_DIR="$work/home/runtime"
export IPYTHONDIR="$work/home/ipython" JUPYTER_CONFIG_DIR="$work/home/config"
mkdir -p "$HOME"

project="$work/project"
mkdir -p "$project/runs" "$project/report"
lag="$source_dir/configs/pendulum_constrained_ppo_lag.yaml"
for seed in 1 2; do
  "$rlsf" train --config "$lag" --set run.iterations=3 --set env.steps_per_env=200 \
    --set seed=$seed --set run.progress=off --out "$project/runs/lag_seed$seed" >"$work/train.out" 2>&1 ||
    fail "rlsf train (seed $seed): $(cat "$work/train.out")"
done

# The fake sweep: 2 deltas x 2 solvers x 2 seeds, one seed failed; folders named as rlsf sweep
# names them (a comma in the name: the run cell is quoted in results.csv).
python3 - "$project/runs/lag_seed1" "$project/sweep" <<'PY' || fail "writing the fake sweep"
import csv, json, os, shutil, sys
real, sweep = sys.argv[1:]
rows = []
for delta in ['0', '0.5']:
    for solver in ['adam', 'ipopt']:
        for seed in [1, 2]:
            run = f'runs/constraint.threshold_bonus={delta},classifier.solver={solver}/seed_{seed}'
            if delta == '0.5' and solver == 'ipopt' and seed == 2:
                rows.append([run, 'failed', seed, delta, solver, '', '', '', ''])
                continue
            folder = os.path.join(sweep, run)
            shutil.copytree(real, folder)
            with open(os.path.join(folder, 'metrics.csv')) as f:
                table = list(csv.reader(f))
            header = table[0][:-1] + ['inferred_cost', 'queries', 'classifier_accuracy', table[0][-1]]
            body = []
            for i, row in enumerate(table[1:]):
                accuracy = 'nan' if i == 0 else str(0.6 + 0.1 * i + 0.01 * seed)
                body.append(row[:-1] + [str(40 - 10 * i + float(delta)), str(50 * (i + 1)), accuracy, row[-1]])
            with open(os.path.join(folder, 'metrics.csv'), 'w', newline='') as f:
                csv.writer(f, lineterminator='\n').writerows([header] + body)
            ret = -1200 + 100 * float(delta) + (30 if solver == 'ipopt' else 0) - 10 * seed
            violation = 0.2 - 0.2 * float(delta) + 0.01 * seed
            wall = (3.0 if solver == 'ipopt' else 1.0) + 0.1 * seed
            rows.append([run, 'ok', seed, delta, solver, ret, 20.0, violation, wall])
with open(os.path.join(sweep, 'results.csv'), 'w', newline='') as f:
    writer = csv.writer(f, lineterminator='\n')
    writer.writerow(['run', 'status', 'seed', 'constraint.threshold_bonus', 'classifier.solver',
                     'episode_return', 'episode_cost', 'violation_rate', 'wall_seconds'])
    writer.writerows(rows)
PY
grep -q '^"runs/constraint.threshold_bonus=0,classifier.solver=adam/seed_1",ok' "$project/sweep/results.csv" ||
  fail "the fake sweep's run cells are not quoted"

# The export: the command prints every file it wrote.
cd "$project/report" || fail "cd"
"$rlsf" export --runs ../runs/lag_seed1 ../runs/lag_seed2 ../sweep --notebook runs.ipynb \
  --plots plots >"$work/export.out" 2>&1 || fail "rlsf export: $(cat "$work/export.out")"
cat "$work/export.out"
pngs="return true_cost inferred_cost lambda queries classifier_accuracy threshold_bonus solver_study"
for name in $pngs; do
  [ -f "plots/$name.png" ] || fail "no plots/$name.png"
  grep -q "^wrote plots/$name.png " "$work/export.out" || fail "not reported: plots/$name.png"
done
grep -q "^wrote runs.ipynb (notebook: 2 runs, 1 sweep, 8 plots)" "$work/export.out" ||
  fail "not reported: runs.ipynb"
[ "$(find plots -type f | wc -l)" -eq 8 ] || fail "plots/ holds other files: $(ls plots)"
grep -q "$work" runs.ipynb && fail "the notebook holds an absolute path"
json_check runs.ipynb "r['nbformat'] == 4 and r['metadata']['kernelspec']['name'] == 'python3'"
/usr/bin/python3 -c 'import nbformat, sys; nbformat.validate(nbformat.read(sys.argv[1], as_version=4))' \
  runs.ipynb || fail "nbformat.validate rejects runs.ipynb"

# Move the notebook and the runs together: the relative paths still hold.
mv "$project" "$work/moved"
cd "$work/moved/report" || fail "cd"
start=$(date +%s)
jupyter nbconvert --to notebook --execute --ExecutePreprocessor.timeout=120 \
  --output executed.ipynb runs.ipynb >"$work/nbconvert.out" 2>&1 ||
  fail "jupyter nbconvert --execute: $(tail -30 "$work/nbconvert.out")"
echo "notebook executed in $(($(date +%s) - start)) s"
mkdir -p notebook_png
/usr/bin/python3 - executed.ipynb notebook_png <<'PY' || fail "the executed notebook"
import base64, json, os, sys
nb = json.load(open(sys.argv[1]))
plots = tables = 0
for index, cell in enumerate(nb['cells']):
    if cell['cell_type'] != 'code':
        continue
    source = ''.join(cell['source'])
    errors = [o for o in cell['outputs'] if o['output_type'] == 'error']
    assert not errors, (source, errors)
    assert not any(o.get('name') == 'stderr' for o in cell['outputs']), (source, cell['outputs'])
    if source.startswith(('plot_curves(', 'plot_study(')):
        images = [o['data']['image/png'] for o in cell['outputs'] if 'image/png' in o.get('data', {})]
        assert len(images) == 1, (source, cell['outputs'])
        with open(os.path.join(sys.argv[2], f'cell_{index}.png'), 'wb') as f:
            f.write(base64.b64decode(images[0]))
        plots += 1
    if source.startswith(('runs_table(', 'sweep_table(')):
        text = ''.join(''.join(o['data']['text/markdown']) for o in cell['outputs']
                       if 'text/markdown' in o.get('data', {}))
        tables += 1
        if source.startswith('runs_table('):
            run = json.load(open('../runs/lag_seed1/summary.json'))
            assert f"| lag_seed1 | ppo_lagrangian | pendulum_constrained | 1 | yes | {run['episode_return']:.4g} |" in text, text
        else:
            # delta 0.5, adam: returns -1160 and -1170 -> -1165 ± 7.071; the failed seed is "not ok".
            assert '| 0.5 | adam | 2 | 0 | -1165 ± 7.071 |' in text, text
            assert '| 0.5 | ipopt | 1 | 1 | -1130 |' in text, text
assert plots == 8 and tables == 2, (plots, tables)
print(f'executed notebook: {plots} plot cells with a PNG, {tables} tables, no errors')
PY
python3 "$here/png_check.py" --self-test plots/*.png notebook_png/*.png || fail "a PNG is not valid"

# Bad input: a message naming it, a non-zero exit, nothing written.
mkdir -p "$work/bad" && cd "$work/bad" || fail "cd"
echo "not a folder" >file.txt
mkdir neither && echo "notes" >neither/notes.txt
expect_refusal() {  # PATTERN ARGS...: exit 2, the message matches, the folder unchanged
  local pattern=$1
  shift
  local before
  before=$(find . | sort)
  "$rlsf" export "$@" >out.txt 2>&1
  local status=$?
  local message
  message=$(cat out.txt)
  rm -f out.txt
  [ $status -eq 2 ] || fail "export $*: exit status $status, expected 2 ($message)"
  echo "$message" | grep -q -- "$pattern" || fail "export $*: '$message' does not match '$pattern'"
  [ "$(find . | sort)" = "$before" ] || fail "export $*: wrote $(find . | sort)"
}
moved_run="$work/moved/runs/lag_seed1"
expect_refusal "--runs: got 'missing'" --notebook a.ipynb --plots p
expect_refusal "--runs: got 'absent', expected an existing run or sweep folder" \
  --runs "$moved_run" absent --notebook a.ipynb --plots p
expect_refusal "--runs: got 'neither', expected a run folder .* it holds neither" \
  --runs neither --notebook a.ipynb --plots p
expect_refusal "--runs: got 'file.txt', expected a run or sweep folder, not a file" \
  --runs file.txt --notebook a.ipynb
expect_refusal "--notebook: got 'file.txt/a.ipynb', expected a path in an existing folder" \
  --runs "$moved_run" --notebook file.txt/a.ipynb --plots p
expect_refusal "--notebook: got 'a.txt', expected a file name ending in .ipynb" \
  --runs "$moved_run" --notebook a.txt
expect_refusal "--plots: got 'file.txt', expected a folder for the PNG files (it is a file)" \
  --runs "$moved_run" --notebook a.ipynb --plots file.txt
expect_refusal "--plots: got 'absent/p'" --runs "$moved_run" --plots absent/p
expect_refusal "--notebook: got 'missing'" --runs "$moved_run"
rm "$work/moved/sweep/runs/constraint.threshold_bonus=0,classifier.solver=adam/seed_2/metrics.csv"
expect_refusal "results.csv:3: got .*metrics.csv is missing" --runs "$work/moved/sweep" --plots p
echo "export cli: all checks passed"
