"""The type stubs of the compiled module (python/jndmesh/_core.pyi, made by scripts/gen_stubs.sh) cover
what the module exports, so IDEs complete it; the package is marked typed."""

from __future__ import annotations

import ast
from pathlib import Path

import jndmesh
from jndmesh import _core

STUB = Path(jndmesh.__file__).with_name("_core.pyi")


def test_stub_names_every_public_function_and_class_of_the_module():
    tree = ast.parse(STUB.read_text())
    defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    defined |= {a.target.id for a in tree.body if isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name)}
    defined |= {alias.asname or alias.name for n in tree.body if isinstance(n, ast.ImportFrom) for alias in n.names}
    public = {name for name in dir(_core) if not name.startswith("_")}
    missing = public - defined
    assert not missing, f"stale stub (run scripts/gen_stubs.sh): missing {sorted(missing)}"
    assert Path(jndmesh.__file__).with_name("py.typed").is_file()
