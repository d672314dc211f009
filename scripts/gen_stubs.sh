#!/usr/bin/env bash
# Regenerate the type stubs of the compiled module (python/jndmesh/_core.pyi) with pybind11-stubgen,
# after a change to the bindings: bash scripts/gen_stubs.sh (uses .venv or $JNDMESH_VENV).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${JNDMESH_VENV:-$ROOT/.venv}"
"$VENV/bin/python" -m pip install -q "pybind11-stubgen==3.0.0"
OUT="$(mktemp -d)"
"$VENV/bin/pybind11-stubgen" jndmesh._core -o "$OUT"
cp "$OUT/jndmesh/_core.pyi" "$ROOT/python/jndmesh/_core.pyi"
rm -rf "$OUT"
echo "wrote python/jndmesh/_core.pyi"
