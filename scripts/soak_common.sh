# Sourced by kill_soak.sh and sweep_kill_soak.sh: their work folder (argument 3, or a fresh temp
# folder removed on exit), the repository root, and a CSV without its wall_seconds column.
#   source soak_common.sh "$@"    sets work and here; defines strip_wall FILE
if [ -n "${3:-}" ]; then
  work=$3
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mkdir -p "$work"

strip_wall() {  # a CSV file without its wall_seconds column
  python3 -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
keep = [i for i, n in enumerate(rows[0]) if n != "wall_seconds"]
for r in rows: print(",".join(r[i] for i in keep))' "$1"
}
