#!/usr/bin/env bash
# Installs the Debian packages this project needs, and only those that are missing.
# Idempotent; works as root (no sudo needed) or through sudo for another user.
set -euo pipefail

packages=(
  build-essential cmake pkg-config clang-format
  libeigen3-dev libopenblas-dev
  libceres-dev libnlopt-cxx-dev libnlopt-dev coinor-libipopt-dev
  libmujoco-dev libbox2d-dev libcairo2-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev libcpp-httplib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  python3-matplotlib python3-ipykernel python3-nbformat jupyter-nbconvert
  pybind11-dev python3-dev python3-numpy python3-pytest
  nodejs
)

# `--test` (make test): also what the real-browser test of the labelling page drives (headless
# chromium through chromedriver and selenium; tests/web/browser_test.py).
if [ "${1:-}" = "--test" ]; then
  packages+=(chromium chromium-driver python3-selenium)
fi
# `--fuzz` (make fuzz): clang and libFuzzer for the fuzz targets of tests/fuzz.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang-14 libfuzzer-14-dev libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
