#!/usr/bin/env bash
# cmake --install into a fresh prefix, then a ten-line downstream project (downstream/) configured
# with find_package(rlsf) against it, built and run; the installed CLI, models and Python module.
#   install_test.sh BUILD_DIR SOURCE_DIR PYTHON [CXX_FLAGS [LINKER_FLAGS]]
# (the build's own flags, which the downstream build takes too: a sanitized tree needs them)
set -euo pipefail
build=$1 source=$2 python=${3:-python3} cxx_flags=${4:-} linker_flags=${5:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/rlsf/envs/registry.h include/rlsf/core/error.h lib/librlsf_core.a \
         lib/cmake/rlsf/rlsfConfig.cmake lib/cmake/rlsf/rlsfConfigVersion.cmake \
         lib/cmake/rlsf/rlsfTargets.cmake bin/rlsf share/rlsf/models/point.xml; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f is not installed"; exit 1; }
done

cmake -S "$source/tests/install/downstream" -B "$work/downstream" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$cxx_flags" \
      -DCMAKE_EXE_LINKER_FLAGS="$linker_flags" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/downstream" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$(RLSF_MODEL_DIR="$prefix/share/rlsf/models" "$work/downstream/downstream")
echo "$out"
expected_tasks=$("$build/rlsf" envs --json | "$python" -c 'import json,sys; print(len(json.load(sys.stdin)))')
[[ "$out" == "point_circle: obs_dim 28; $expected_tasks tasks, "*" solvers" ]] ||
  { echo "FAIL: downstream printed '$out'"; exit 1; }

# A version the package does not satisfy is refused.
mkdir -p "$work/too_new"
sed 's/find_package(rlsf 0.1 REQUIRED)/find_package(rlsf 9.0 REQUIRED)/' \
    "$source/tests/install/downstream/CMakeLists.txt" > "$work/too_new/CMakeLists.txt"
cp "$source/tests/install/downstream/main.cpp" "$work/too_new/"
if cmake -S "$work/too_new" -B "$work/too_new/build" -DCMAKE_PREFIX_PATH="$prefix" \
     > "$work/too_new.log" 2>&1; then
  echo "FAIL: find_package(rlsf 9.0) was satisfied by version 0.1"; exit 1
fi

"$prefix/bin/rlsf" --version | grep -q "rlsf 0.1" || { echo "FAIL: installed rlsf --version"; exit 1; }
if [ -d "$prefix/lib/python3/dist-packages/rlsf" ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" "$python" -c '
import rlsf, numpy as np
env = rlsf.make("pendulum", seed=1)
obs, _ = env.reset()
print("python:", rlsf.__file__, obs.shape)
assert "dist-packages" in rlsf.__file__
'
fi
echo "install test: ok"
