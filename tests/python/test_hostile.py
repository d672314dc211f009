"""Hostile input, round 2 (issue #20): each test reproduces a defect an attacker found, as a child
process where the defect killed or hung the interpreter, so that a regression fails here instead of
taking the test run down."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import jndmesh


def run_child(code: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout)


# --------------------------------------------------------------------------------------------------
# callbacks from C++ into Python
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("returned", ["'yes'", "[1]", "np.array([True, False])", "object()"])
def test_a_progress_callback_returning_a_non_bool_raises_input_error(returned):
    """It used to throw pybind11's cast error inside the OpenMP loop: std::terminate, SIGABRT."""
    r = run_child(f"""
        import numpy as np, jndmesh
        m = jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
        for call in (lambda p: jndmesh.jnd(m, progress=p), lambda p: jndmesh.adaptive_subdivide(m, max_rounds=1, progress=p)):
            try:
                call(lambda *a: {returned})
            except jndmesh.InputError as e:
                assert "progress callback must return None or a bool" in str(e), e
            else:
                raise SystemExit("no error")
        print("ok")
    """)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


def test_a_progress_callback_may_return_numpy_bools(sample_mesh):
    with pytest.raises(jndmesh.Cancelled):
        jndmesh.jnd(sample_mesh, progress=lambda d, t: np.bool_(False))
    r = jndmesh.jnd(sample_mesh, progress=lambda d, t: np.bool_(True))
    assert np.all(np.isfinite(r.threshold))


# --------------------------------------------------------------------------------------------------
# bound classes without their C++ object
# --------------------------------------------------------------------------------------------------


def test_instances_made_with_new_and_no_init_raise_instead_of_crashing():
    """``jndmesh.Mesh.__new__(jndmesh.Mesh)`` gave an instance without a C++ object: ``n_vertices`` read
    garbage and ``.vertices`` segfaulted; the same for every bound class. Every attribute and every
    function taking one now raises InputError."""
    r = run_child("""
        import pickle, jndmesh
        from jndmesh import _core
        checked = 0
        for cls in (_core.Mesh, _core.Adjacency, _core.FaceAnalysis, _core.EdgeAnalysis, _core.JndResult):
            obj = cls.__new__(cls)
            names = [n for n in dir(cls) if not n.startswith("__") or n in ("__repr__", "__getstate__")]
            for name in names:
                try:
                    value = getattr(obj, name)
                    if callable(value):
                        value()
                except jndmesh.InputError as e:
                    assert "never initialized" in str(e), (cls, name, e)
                    checked += 1
                except TypeError:
                    pass  # a method that needs arguments
        m = _core.Mesh.__new__(_core.Mesh)
        for call in (lambda: jndmesh.jnd(m), lambda: jndmesh.analyze(m), lambda: m.save("x.ply"), lambda: pickle.dumps(m)):
            try:
                call()
            except jndmesh.InputError as e:
                checked += 1
        # A real mesh still round-trips through pickle (its __setstate__ makes the object).
        real = jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
        assert pickle.loads(pickle.dumps(real)).n_vertices == real.n_vertices
        print(checked)
    """)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    assert int(r.stdout.strip()) > 30


# --------------------------------------------------------------------------------------------------
# readers: files that are not regular files
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("ext", [".stl", ".ply", ".obj", ".off", ".om"])
def test_devices_and_fifos_are_refused_at_once(tmp_path, ext):
    """A mesh path that is a link to /dev/zero spun the STL reader forever (ignoring Ctrl-C) and read
    without bound in the PLY reader; a FIFO blocked in open."""
    import os

    zero = tmp_path / f"zero{ext}"
    zero.symlink_to("/dev/zero")
    fifo = tmp_path / f"fifo{ext}"
    os.mkfifo(fifo)
    r = run_child(f"""
        import jndmesh
        for p in ({str(zero)!r}, {str(fifo)!r}, "/dev/null"):
            try:
                jndmesh.Mesh.load(p)
            except jndmesh.MeshIOError as e:
                assert "not a regular file" in str(e) or "no mesh" in str(e) or "extension" in str(e), e
            else:
                raise SystemExit("loaded " + p)
        print("ok")
    """, timeout=20)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


def test_scene_files_that_are_fifos_are_refused(tmp_path):
    import os

    fifo = tmp_path / "study.toml"
    os.mkfifo(fifo)
    with pytest.raises(jndmesh.MeshIOError, match="not a regular file"):
        jndmesh.Scene.load(fifo)


# --------------------------------------------------------------------------------------------------
# readers: files that load something other than what they say
# --------------------------------------------------------------------------------------------------

TETRA_V = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"


def ply(faces: str) -> str:
    return ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n" + TETRA_V + faces)


@pytest.mark.parametrize("name,text", [
    ("neg.off", "OFF\n4 2 0\n" + TETRA_V + "3 0 1 2\n3 0 -4294967293 1\n"),
    ("neg.ply", ply("3 0 1 2\n3 0 -4294967293 1\n")),
    ("big.off", "OFF\n4 2 0\n" + TETRA_V + "3 0 1 2\n3 0 4294967299 1\n"),
    ("minus.ply", ply("3 0 1 2\n3 0 -1 1\n")),
    ("huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4294967300 2\n"),
])
def test_vertex_indices_that_wrap_are_refused(tmp_path, name, text):
    """-4294967293 (or 4294967299) in a text OFF/PLY face wrapped to vertex 3 and loaded silently."""
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(jndmesh.InputIndexError, match="vertex (index|reference)"):
        jndmesh.Mesh.load(p)


def test_an_obj_with_a_byte_order_mark_is_refused(tmp_path):
    """The OBJ reader skipped the first vertex line after a UTF-8 BOM: every face index shifted."""
    p = tmp_path / "bom.obj"
    p.write_bytes(b"\xef\xbb\xbf" + b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n")
    with pytest.raises(jndmesh.MeshIOError, match="byte-order mark"):
        jndmesh.Mesh.load(p)
    p.write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n")
    assert jndmesh.Mesh.load(p).n_vertices == 4


@pytest.mark.parametrize("line", ["v0 0 0", "vx 1 2 3", "f1 2 3"])
def test_obj_lines_that_look_like_vertices_or_faces_are_refused(tmp_path, line):
    """`v0 0 0` was skipped by both the check and the reader: one vertex fewer, silently."""
    p = tmp_path / "odd.obj"
    p.write_text(f"{line}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n")
    with pytest.raises(jndmesh.InputError, match="not an OBJ statement"):
        jndmesh.Mesh.load(p)
