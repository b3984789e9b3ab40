#!/usr/bin/env bash
# shapeblend's entry point for newcomers and CI (Debian 12). Every command first sets up what it
# needs: Debian packages (apt-get, with sudo when not root), a venv in .venv, the wheel built by
# scikit-build-core and the add-on installed and enabled in Blender 3.4's user add-on folder.
#
#   ./dev.sh demo [OUT]   morph the built-in samples in Blender: OUT/demo.blend, OUT/{contact,spherical,recombine,smooth}_sheet.png
#   ./dev.sh test         every test: C++ (ASan+UBSan), binding (pytest + hypothesis), add-on in
#                         Blender 3.4 and in the bpy 4.5 module
#   ./dev.sh bench        the benchmarks (engine and Blender end to end), figures printed
#   ./dev.sh setup        only the set-up (re-runs reuse what is built)
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$ROOT"

BUILD_PACKAGES=(g++ cmake ninja-build libcgal-dev libopenmesh-dev libeigen3-dev python3 python3-venv python3-dev ca-certificates
                python3-numpy blender zip)  # Debian's blender does not pull in numpy
TEST_PACKAGES=(libgtest-dev libbenchmark-dev python3-pytest
               libxrender1 libxi6 libsm6 libxfixes3 libxxf86vm1 libgl1 libxkbcommon0)  # the last: headless bpy
BPY="bpy==4.5.*"
VENV=.venv
PY=$VENV/bin/python
BLENDER=(blender -b --factory-startup --python-exit-code 1)

step() { printf '\n==> %s\n' "$*"; }
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

debian_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  step "installing Debian packages: ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

python_env() {
  [ -x "$PY" ] || { step "creating $VENV"; /usr/bin/python3 -m venv "$VENV"; }
  "$PY" -m pip install -q --disable-pip-version-check "$@"
}

build_package() {
  step "building and installing the shapeblend wheel (scikit-build-core)"
  rm -rf build/dist
  "$PY" -m pip wheel -q --disable-pip-version-check --no-deps -w build/dist .
  "$PY" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps build/dist/shapeblend-*.whl
  "$PY" -m pip install -q --disable-pip-version-check "numpy>=1.24"
}

install_addon() {
  step "installing the add-on into Blender 3.4 (zip through the preferences) and enabling it"
  local package zip
  package=$("$PY" -c "import os, shapeblend; print(os.path.dirname(shapeblend.__file__))")
  zip="$ROOT/build/dist/shapeblend-addon.zip"
  (cd "$(dirname "$package")" && zip -q -r "$zip" shapeblend -x '*__pycache__*')
  blender -b --python-exit-code 1 --python scripts/install_addon.py -- "$zip" >build/install_addon.log 2>&1 ||
    { cat build/install_addon.log; exit 1; }
}

setup() {
  debian_packages "${BUILD_PACKAGES[@]}"
  python_env "numpy>=1.24"
  build_package
  install_addon
}

demo() {
  setup
  step "running the demo in Blender"
  "${BLENDER[@]}" --python scripts/demo.py -- "${1:-out}"
}

run_tests() {
  debian_packages "${BUILD_PACKAGES[@]}" "${TEST_PACKAGES[@]}"
  python_env "$BPY" pytest hypothesis  # bpy first: it pins numpy
  build_package
  install_addon
  step "C++ tests (GoogleTest, AddressSanitizer + UndefinedBehaviorSanitizer)"
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSHAPEBLEND_BUILD_PYTHON=OFF \
        -DSHAPEBLEND_BUILD_TESTS=ON -DSHAPEBLEND_SANITIZE=ON >build/asan-configure.log
  ninja -C build/asan
  ctest --test-dir build/asan --output-on-failure -j2
  step "binding tests (pytest, hypothesis) against the installed wheel"
  "$PY" -m pytest tests/python -q
  step "add-on tests in Blender $(blender -b --version 2>/dev/null | head -n1 | cut -d' ' -f2) (Debian)"
  "${BLENDER[@]}" --python tests/blender/run_in_blender.py -- tests/blender -q
  step "add-on tests in the bpy module ($("$PY" -c 'import bpy; print(bpy.app.version_string)' 2>/dev/null))"
  "$PY" -m pytest tests/blender -q
}

bench() {
  setup
  debian_packages libbenchmark-dev
  bench/run.sh
}

case "${1:-}" in
  demo) shift; demo "$@" ;;
  test) run_tests ;;
  bench) bench ;;
  setup) setup ;;
  *) sed -n '2,11p' "$0"; exit 2 ;;
esac
