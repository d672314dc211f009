#!/usr/bin/env bash
# Fuzzing (issue #8), bounded: libFuzzer (Clang, with AddressSanitizer and UndefinedBehaviorSanitizer) on
# mesh construction and on the file readers, then atheris on the Python entry points.
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60; installs clang and atheris if missing)
# Inputs that crash are written to fuzz/crashes/ and the script fails: fix the bug, then move the input
# to fuzz/regressions/<target>/, which the ordinary ctest run replays (test fuzz_regressions).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_PER_TARGET="${1:-60}"
VENV="${JNDMESH_VENV:-$ROOT/.venv}"
BUILD="$ROOT/build/fuzz"
sudo=""; [[ $(id -u) -ne 0 ]] && sudo="sudo"
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi
PATH="$VENV/bin:$PATH" CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DJNDMESH_BUILD_TESTS=ON -DJNDMESH_BUILD_PYTHON=OFF -DJNDMESH_BUILD_FUZZERS=ON -DJNDMESH_USE_OPENMP=OFF \
  -DJNDMESH_SANITIZE=address,undefined >/dev/null
PATH="$VENV/bin:$PATH" cmake --build "$BUILD" --target fuzz_read_mesh fuzz_mesh fuzz_numbers
mkdir -p "$ROOT/fuzz/crashes"
export LSAN_OPTIONS="suppressions=$ROOT/cmake/lsan.supp" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
for target in read_mesh mesh numbers; do
  work="$(mktemp -d)"; cp "$ROOT"/fuzz/corpus/$target/* "$work"/
  dict=(); [[ -f "$ROOT/fuzz/$target.dict" ]] && dict=(-dict="$ROOT/fuzz/$target.dict")
  echo "== libFuzzer fuzz_$target for ${SECONDS_PER_TARGET}s"
  "$BUILD/fuzz/fuzz_$target" "$work" "${dict[@]}" -max_total_time="$SECONDS_PER_TARGET" -max_len=4096 -rss_limit_mb=2048 \
    -artifact_prefix="$ROOT/fuzz/crashes/${target}-" -print_final_stats=1 2>&1 | tail -12
  rm -rf "$work"
done
echo "== atheris on the Python entry points for ${SECONDS_PER_TARGET}s"
"$VENV/bin/python" -m pip install -q "atheris==2.3.0"
"$VENV/bin/python" "$ROOT/fuzz/fuzz_python.py" -max_total_time="$SECONDS_PER_TARGET" -max_len=4096 \
  -artifact_prefix="$ROOT/fuzz/crashes/python-" 2>&1 | tail -5
if compgen -G "$ROOT/fuzz/crashes/*" >/dev/null; then echo "crashes found: fuzz/crashes/" >&2; exit 1; fi
echo "no crash"
