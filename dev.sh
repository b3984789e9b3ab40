#!/usr/bin/env bash
# shapeblend's entry point for newcomers and CI (Debian 12). Every command first sets up what it
# needs: Debian packages (apt-get, with sudo when not root), a venv in .venv, the wheel built by
# scikit-build-core, the Blender extension built from it, and the legacy add-on installed and enabled
# in Blender 3.4's user add-on folder.
#
#   ./dev.sh demo [OUT]   morph the built-in samples in Blender: OUT/demo.blend, OUT/{contact,spherical,recombine,smooth}_sheet.png
#   ./dev.sh test         every test: C++ (on the Release build the wheel is made from), binding (pytest +
#                         hypothesis), add-on in Blender 3.4 (background, then windowed under xvfb-run: modal
#                         jobs, Esc, undo), and the built extension installed into fresh profiles of bpy 4.5 and
#                         bpy 5.0 (PyPI)
#   ./dev.sh test-sanitized  the C++ tests built with AddressSanitizer + UndefinedBehaviorSanitizer (asserts on)
#   ./dev.sh test-trixie  the engine built on Debian 13 (CGAL 6, OpenMesh 11, CPython 3.13) in a debootstrap
#                         root: its C++ tests, the extension with both engines validated by Blender 4.3.2, the
#                         add-on tests in bpy 5.2 (run ./dev.sh test first: it builds the CPython 3.11 wheel)
#   ./dev.sh bench        the benchmarks (engine and Blender end to end), figures printed
#   ./dev.sh setup        only the set-up (re-runs reuse what is built)
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$ROOT"

CXX_PACKAGES=(g++ cmake ninja-build libcgal-dev libopenmesh-dev libeigen3-dev)  # the engine's build
BUILD_PACKAGES=("${CXX_PACKAGES[@]}" python3 python3-venv python3-dev ca-certificates
                python3-numpy blender zip)  # Debian's blender does not pull in numpy
TEST_PACKAGES=(libgtest-dev libbenchmark-dev python3-pytest xvfb xauth
               libxrender1 libxi6 libsm6 libxfixes3 libxxf86vm1 libgl1 libxkbcommon0)  # the last: headless bpy
BPY_VERSIONS=(4.5 5.0)  # the PyPI bpy releases built for CPython 3.11 (the current LTS and 5.0)
TRIXIE_BPY=5.2          # the current release, built for CPython 3.13 (Debian 13)
VENV=.venv
PY=$VENV/bin/python
BLENDER=(blender -b --factory-startup --python-exit-code 1)
VERSION=$(sed -n 's/^version = "\(.*\)"/\1/p' pyproject.toml)
EXTENSION=build/dist/shapeblend-$VERSION.zip

step() { printf '\n==> %s\n' "$*"; }
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# timed NAME COMMAND...: runs COMMAND and records its wall time for the summary.
TIMES=()
timed() {
  local name=$1 start=$SECONDS status=0
  shift
  "$@" || status=$?
  TIMES+=("$(printf '%5d s  %s%s' $((SECONDS - start)) "$name" "$([ $status -eq 0 ] || echo " (FAILED)")")")
  return $status
}
summary() {
  step "time per part (wall clock)"
  printf '%s\n' "${TIMES[@]}"
}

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

# build_package [ON]: the wheel, built by scikit-build-core in $RELEASE (Release), with ON also the C++
# test suite in the same tree: the engine is compiled once, and the C++ tests run the code that ships.
# No build isolation: the venv's scikit-build-core and pybind11 keep the paths stable, so rebuilds are incremental.
RELEASE=build/release
PACKAGE_BUILD_TOOLS=("scikit-build-core>=0.10" "pybind11>=2.10")
build_package() {
  step "building and installing the shapeblend wheel (scikit-build-core)${1:+, with the C++ tests}"
  rm -f build/dist/shapeblend-*.whl "$EXTENSION"
  # (Debian's cmake, named: scikit-build-core gives `cmake --version` 5 s, which a wrapper earlier on PATH can miss)
  CMAKE_EXECUTABLE=/usr/bin/cmake "$PY" -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation -w build/dist \
    --config-settings=build-dir="$RELEASE" --config-settings=cmake.define.SHAPEBLEND_BUILD_TESTS="${1:-OFF}" .
  "$PY" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps build/dist/shapeblend-*-cp311-*.whl
}

build_extension() {
  step "building the Blender extension $EXTENSION (engine wheel repaired by auditwheel)"
  rm -rf build/dist/wheels
  "$PY" scripts/build_extension.py engine build/dist/shapeblend-"$VERSION"-cp311-*.whl build/dist/wheels
  "$PY" scripts/build_extension.py zip "$EXTENSION" build/dist/shapeblend-"$VERSION"-cp311-*.whl build/dist/wheels/*.whl
}

install_addon() {
  step "installing the legacy add-on into Blender 3.4 (zip through the preferences) and enabling it"
  local package zip
  package=$("$PY" -c "import os, shapeblend; print(os.path.dirname(shapeblend.__file__))")
  zip="$ROOT/build/dist/shapeblend-addon.zip"
  rm -f "$zip"
  (cd "$(dirname "$package")" && zip -q -r "$zip" shapeblend -x '*__pycache__*')
  blender -b --python-exit-code 1 --python scripts/install_addon.py -- "$zip" >build/install_addon.log 2>&1 ||
    { cat build/install_addon.log; exit 1; }
}

setup() {
  debian_packages "${BUILD_PACKAGES[@]}"
  python_env "numpy>=1.24" auditwheel patchelf "${PACKAGE_BUILD_TOOLS[@]}"
  build_package
  build_extension
  install_addon
}

# An environment holding only bpy $1 (and pytest): the extension must bring its own engine.
bpy_env() {
  local venv=.venv-bpy$1
  [ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "bpy==$1.*" pytest
}

# The extension installed into a fresh user profile of bpy $1: `extension validate` (Blender's own
# checker, shipped in bpy), then the add-on tests.
test_in_bpy() {
  local venv=.venv-bpy$1 validate
  step "bpy $1 (PyPI): extension validate, then the add-on tests with the extension installed"
  validate=$(ls "$venv"/lib/python3.*/site-packages/bpy/*/scripts/addons_core/bl_pkg/cli/blender_ext.py)
  "$venv/bin/python" "$validate" validate "$EXTENSION"
  "$venv/bin/python" tests/blender/run_in_extension_host.py "$EXTENSION" tests/blender -q
}

run_tests() {
  timed "Debian packages" debian_packages "${BUILD_PACKAGES[@]}" "${TEST_PACKAGES[@]}"
  timed "venv (pytest, hypothesis, auditwheel, build tools)" python_env "numpy>=1.24" pytest hypothesis auditwheel patchelf \
    "${PACKAGE_BUILD_TOOLS[@]}"
  timed "wheel and C++ tests (scikit-build-core, Release)" build_package ON
  timed "extension (auditwheel, zip)" build_extension
  timed "legacy add-on into Blender 3.4" install_addon
  step "C++ tests (GoogleTest, the Release build of the wheel)"
  timed "C++ tests" ctest --test-dir "$RELEASE" --output-on-failure -j2
  step "binding tests (pytest, hypothesis) against the installed wheel"
  timed "binding tests" "$PY" -m pytest tests/python -q
  step "add-on tests in Blender $(blender -b --version 2>/dev/null | head -n1 | cut -d' ' -f2) (Debian, background)"
  timed "Blender 3.4 add-on tests (-b)" "${BLENDER[@]}" --python tests/blender/run_in_blender.py -- tests/blender -q
  step "windowed Blender 3.4 under xvfb-run: modal jobs, Esc, undo"
  timed "Blender 3.4 windowed tests (xvfb)" windowed_tests
  local v
  for v in "${BPY_VERSIONS[@]}"; do
    timed "bpy $v (PyPI) install" bpy_env "$v"
    timed "bpy $v extension tests" test_in_bpy "$v"
  done
  summary
}

# The C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer (-O1 -g1, asserts on). A command of
# its own: a second compile of the engine, 9–12 minutes from scratch, took ./dev.sh test past
# CI's 45 minutes on a fresh machine. Run it before merging engine changes.
run_sanitized_tests() {
  timed "Debian packages" debian_packages "${CXX_PACKAGES[@]}" libgtest-dev
  mkdir -p build
  step "C++ tests (GoogleTest, AddressSanitizer + UndefinedBehaviorSanitizer)"
  timed "C++ build (ASan + UBSan)" cmake_asan
  timed "C++ tests (ASan + UBSan)" ctest --test-dir build/asan --output-on-failure -j2
  summary
}

cmake_asan() {
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSHAPEBLEND_BUILD_PYTHON=OFF \
        -DSHAPEBLEND_BUILD_TESTS=ON -DSHAPEBLEND_SANITIZE=ON >build/asan-configure.log
  ninja -C build/asan
}

windowed_tests() {  # (a small window and one llvmpipe thread: software OpenGL redraws are the slow part here)
  LP_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
    -p 0 0 640 480 --python tests/blender_windowed/run_windowed.py
}

# ---- Debian 13 (trixie): CGAL 6, OpenMesh 11, CPython 3.13, bpy 5.2 -------------------------------

TRIXIE=${SHAPEBLEND_TRIXIE_ROOT:-$ROOT/build/trixie-root}
TRIXIE_PACKAGES=(g++ cmake ninja-build libcgal-dev libopenmesh-dev libeigen3-dev pybind11-dev python3 python3-dev
                 python3-venv ca-certificates libgtest-dev blender
                 libxrender1 libxi6 libsm6 libxfixes3 libxxf86vm1 libgl1 libxkbcommon0)

# in_trixie COMMAND: runs COMMAND with bash as root inside the root, the project copied to /project.
in_trixie() {
  local m
  for m in dev dev/pts proc sys; do mountpoint -q "$TRIXIE/$m" || as_root mount --bind "/$m" "$TRIXIE/$m"; done
  local status=0
  as_root chroot "$TRIXIE" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin TERM=dumb \
    $(env | grep -E '^(PIP_|https?_proxy=|HTTPS?_PROXY=|no_proxy=|NO_PROXY=)' | grep -v '^PIP_CERT=' | tr '\n' ' ') \
    PIP_CERT=/etc/host-ca.crt /bin/bash -c "$1" || status=$?
  for m in dev/pts dev proc sys; do as_root umount "$TRIXIE/$m" 2>/dev/null || true; done
  return $status
}

trixie_root() {
  if [ ! -x "$TRIXIE/usr/bin/python3.13" ]; then
    debian_packages debootstrap
    local mirror
    mirror=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
    [ -n "$mirror" ] || mirror=$(awk '$1=="deb" {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
    step "making a Debian 13 root with debootstrap in $TRIXIE (mirror ${mirror:-deb.debian.org})"
    as_root debootstrap --variant=minbase trixie "$TRIXIE" "${mirror:-http://deb.debian.org/debian}" >build/trixie-debootstrap.log
  fi
  # this machine's network and package-client settings (a mirror, a proxy, a certificate authority)
  as_root cp /etc/resolv.conf "$TRIXIE/etc/resolv.conf"
  as_root cp -r /etc/apt/apt.conf.d/. "$TRIXIE/etc/apt/apt.conf.d/" 2>/dev/null || true
  as_root cp /etc/ssl/certs/ca-certificates.crt "$TRIXIE/etc/host-ca.crt"
  local f
  for f in /etc/pip.conf /etc/xdg/pip/pip.conf; do
    [ -f "$f" ] && as_root mkdir -p "$TRIXIE$(dirname "$f")" && as_root cp "$f" "$TRIXIE$f"
  done
  for f in $(cat /etc/pip.conf /etc/xdg/pip/pip.conf 2>/dev/null | awk -F' *= *' '/^(constraint|cert)/{print $2}'); do
    [ -f "$f" ] && as_root mkdir -p "$TRIXIE$(dirname "$f")" && as_root cp "$f" "$TRIXIE$f"
  done
  in_trixie "missing=\$(for p in ${TRIXIE_PACKAGES[*]}; do dpkg-query -W -f='\${Status}' \$p 2>/dev/null | grep -q 'ok installed' || echo \$p; done)
             [ -z \"\$missing\" ] || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \$missing >/dev/null; }
             [ -x /opt/venv/bin/python ] || python3 -m venv /opt/venv
             /opt/venv/bin/pip install -q --disable-pip-version-check scikit-build-core auditwheel patchelf numpy
             [ -x /opt/bpy/bin/python ] || python3 -m venv /opt/bpy
             /opt/bpy/bin/pip install -q --disable-pip-version-check 'bpy==$TRIXIE_BPY.*' pytest"
}

run_trixie_tests() {
  ls build/dist/shapeblend-"$VERSION"-cp311-*.whl >/dev/null 2>&1 || { echo "run ./dev.sh setup (or test) first"; exit 1; }
  timed "Debian 13 root (debootstrap, packages, venvs)" trixie_root
  step "copying the project into the root (its build folder kept)"
  as_root mkdir -p "$TRIXIE/project"
  as_root find "$TRIXIE/project" -mindepth 1 -maxdepth 1 ! -name build -exec rm -rf {} +
  git ls-files -co --exclude-standard | grep -v '^\.venv' | tar -cf - -T - | as_root tar -xf - -C "$TRIXIE/project"
  step "Debian 13: the C++ tests (CGAL 6, OpenMesh 11, GCC 14)"
  local failed=()  # the later stages run even when the C++ tests fail; the command fails at the end
  timed "Debian 13 C++ build and tests" in_trixie "cd /project && cmake -S . -B build/t -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DSHAPEBLEND_BUILD_PYTHON=OFF -DSHAPEBLEND_BUILD_TESTS=ON >/dev/null && ninja -C build/t && ctest --test-dir build/t -j2 --output-on-failure" ||
    failed+=("the C++ tests on Debian 13")
  step "Debian 13: the CPython 3.13 wheel (Debian's pybind11 2.13) and its engine wheel (auditwheel)"
  timed "Debian 13 wheel" in_trixie "cd /project && rm -f build/dist/*.whl build/dist/wheels/*.whl &&
      /opt/venv/bin/pip wheel -q --no-deps --no-build-isolation -w build/dist . &&
      /opt/venv/bin/python scripts/build_extension.py engine build/dist/shapeblend-$VERSION-cp313-*.whl build/dist/wheels"
  cp "$TRIXIE"/project/build/dist/wheels/shapeblend_engine-*cp313*.whl build/dist/wheels/
  step "the extension with both engines (CPython 3.11 and 3.13)"
  "$PY" scripts/build_extension.py zip "$EXTENSION" build/dist/shapeblend-"$VERSION"-cp311-*.whl build/dist/wheels/*.whl
  cp "$EXTENSION" "$TRIXIE/project/build/dist/"
  step "Debian 13: blender --command extension validate"
  in_trixie "cd /project && blender --version | head -n1 && blender --command extension validate $EXTENSION"
  step "Debian 13: the add-on tests in bpy $TRIXIE_BPY with the extension installed"
  timed "bpy $TRIXIE_BPY extension tests" in_trixie "cd /project && /opt/bpy/bin/python tests/blender/run_in_extension_host.py $EXTENSION tests/blender -q"
  summary
  [ ${#failed[@]} -eq 0 ] || { echo "failed: ${failed[*]}"; return 1; }
}

demo() {
  setup
  step "running the demo in Blender"
  "${BLENDER[@]}" --python scripts/demo.py -- "${1:-out}"
}

bench() {
  setup
  debian_packages libbenchmark-dev
  bench/run.sh
}

case "${1:-}" in
  demo) shift; demo "$@" ;;
  test) run_tests ;;
  test-sanitized) run_sanitized_tests ;;
  test-trixie) run_trixie_tests ;;
  bench) bench ;;
  setup) setup ;;
  *) sed -n '2,17p' "$0"; exit 2 ;;
esac
