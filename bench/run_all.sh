#!/usr/bin/env bash
# Runs every benchmark program and writes its JSON to BUILD_DIR/bench-results/NAME.json.
# Usage: bench/run_all.sh [BUILD_DIR]
set -euo pipefail
build_dir=${1:-build}
out_dir="$build_dir/bench-results"
mkdir -p "$out_dir"
found=0
while IFS= read -r program; do
  name=$(basename "$program")
  found=1
  echo "bench: $name" >&2
  "$program" > "$out_dir/$name.json.tmp"
  mv "$out_dir/$name.json.tmp" "$out_dir/$name.json"
done < <(find "$build_dir/bench" -type f -executable -name '*_bench' | sort)
[ "$found" -eq 1 ] || { echo "bench: no benchmark programs under $build_dir/bench (build first)" >&2; exit 1; }
echo "bench: results in $out_dir" >&2
