#!/usr/bin/env bash
# jndmesh developer entry point: one command sets everything up and does the job.
#
#   bash scripts/dev.sh demo    set up, then run the main job on the bundled sample mesh
#   bash scripts/dev.sh test    set up, then run every test (C++ with ctest, Python with pytest)
#   bash scripts/dev.sh setup   only set up
#   bash scripts/dev.sh sanitize [pytest args]
#                               set up, then run the C++ tests and the Python tests (or the pytest
#                               arguments given) on builds with AddressSanitizer + UBSan
#
# Setting up: installs the missing Debian packages of third_party/debian-packages.txt with apt-get
# (needs root or sudo), creates the virtual environment .venv (or $JNDMESH_VENV) with the pinned
# packages of third_party/requirements-dev.txt, and builds and installs jndmesh into it.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${JNDMESH_VENV:-$ROOT/.venv}"
PY="$VENV/bin/python"
JOBS="${JNDMESH_JOBS:-$(nproc 2>/dev/null || echo 2)}"
say() { printf '\033[1m== %s\033[0m\n' "$*" >&2; }

system_packages() {
  local missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < "$ROOT/third_party/debian-packages.txt"
  # A Python that can make virtual environments and compile extensions.
  python3 -c 'import ensurepip, venv' 2>/dev/null || missing+=(python3-venv)
  python3 -c 'import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' \
    || missing+=(python3-dev)
  if ((${#missing[@]})); then
    say "installing Debian packages: ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

python_env() {
  if [[ ! -x "$PY" ]]; then
    say "creating virtual environment $VENV"
    python3 -m venv "$VENV"
  fi
  say "installing pinned Python packages"
  "$PY" -m pip install -q --disable-pip-version-check -r "$ROOT/third_party/requirements-dev.txt"
}

build_python() {
  say "building and installing jndmesh into $VENV"
  # The venv already holds the build requirements: build in place, without an isolated environment.
  CMAKE_BUILD_PARALLEL_LEVEL="$JOBS" "$PY" -m pip install -q --disable-pip-version-check --no-build-isolation "$ROOT"
}

setup() {
  system_packages
  python_env
  build_python
}

test_cpp() {
  say "C++ tests (ctest)"
  local build="$ROOT/build/cpp"
  PATH="$VENV/bin:$PATH" cmake -S "$ROOT" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DJNDMESH_BUILD_TESTS=ON >/dev/null
  PATH="$VENV/bin:$PATH" cmake --build "$build" --parallel "$JOBS"
  (cd "$build" && PATH="$VENV/bin:$PATH" ctest --output-on-failure --parallel "$JOBS")
}

test_python() {
  say "Python tests (pytest)"
  (cd "$ROOT" && "$PY" -m pytest -q tests/python)
}

# Sanitizers (issue #8): the C++ tests on a -DJNDMESH_SANITIZE=address,undefined build, and the Python
# tests on the extension built the same way (installed into build/asan-site, ahead of the venv's copy on
# PYTHONPATH). CPython itself is not instrumented: the ASan runtime is preloaded, and leak detection is
# off for the Python run (the interpreter keeps its allocations at exit); the C++ run checks leaks.
# The wheel test is left out: it builds and installs a separate, uninstrumented wheel in a new venv.
sanitize() {
  local build="$ROOT/build/asan" site="$ROOT/build/asan-site" sanitizers="address,undefined"
  say "C++ tests under ASan + UBSan (ctest)"
  PATH="$VENV/bin:$PATH" cmake -S "$ROOT" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJNDMESH_BUILD_TESTS=ON \
    -DJNDMESH_BUILD_PYTHON=OFF -DJNDMESH_SANITIZE="$sanitizers" >/dev/null
  PATH="$VENV/bin:$PATH" cmake --build "$build" --parallel "$JOBS"
  local status=0
  (cd "$build" && PATH="$VENV/bin:$PATH" ctest --output-on-failure --parallel "$JOBS") || status=1
  say "Python tests under ASan + UBSan (pytest)"
  CMAKE_BUILD_PARALLEL_LEVEL="$JOBS" "$PY" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation \
    --upgrade --target "$site" -C build-dir="$ROOT/build/asan-py" -C cmake.build-type=RelWithDebInfo \
    -C cmake.define.JNDMESH_SANITIZE="$sanitizers" "$ROOT"
  local preload
  preload="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
  (cd "$ROOT" && LD_PRELOAD="$preload" PYTHONPATH="$site" ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 "$PY" -m pytest -q -p no:cacheprovider "${@:-tests/python}" \
    --deselect tests/python/test_wheel.py::test_wheel_installs_and_runs_in_a_new_venv) || status=1
  return $status
}

case "${1:-}" in
  setup) setup ;;
  demo)
    setup
    "$VENV/bin/jndmesh" info
    "$VENV/bin/jndmesh" analyze
    ;;
  test)
    setup
    status=0
    test_cpp || status=1
    test_python || status=1
    exit $status
    ;;
  sanitize)
    shift
    setup
    sanitize "$@"
    ;;
  *)
    sed -n '2,15p' "$0" >&2
    exit 2
    ;;
esac
