"""Hostile input, round 2 (issue #20): each test reproduces a defect an attacker found, as a child
process where the defect killed or hung the interpreter, so that a regression fails here instead of
taking the test run down."""

from __future__ import annotations

import struct
import subprocess
import sys
import textwrap
from pathlib import Path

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


# --------------------------------------------------------------------------------------------------
# numeric arguments: checked on what the computation will use
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [1e-300, 1e-170, 1e160, 1e300])
def test_direction_rows_of_any_finite_scale_give_the_unit_rows_thresholds(sample_mesh, scale):
    """1e-300 n or 1e160 n under- or overflowed when normalized: every vertex came out saturated."""
    n = np.asarray(sample_mesh.vertex_normals)
    vertices = np.arange(0, sample_mesh.n_vertices, 97)
    unit = jndmesh.jnd(sample_mesh, direction=n, vertices=vertices)
    scaled = jndmesh.jnd(sample_mesh, direction=n * scale, vertices=vertices)
    np.testing.assert_allclose(scaled.threshold, unit.threshold, rtol=1e-9)
    assert not np.all(scaled.saturated)


def test_a_zero_direction_row_is_refused(sample_mesh):
    d = np.asarray(sample_mesh.vertex_normals).copy()
    d[17] = 0.0
    with pytest.raises(jndmesh.InputError, match="direction row 17 is zero"):
        jndmesh.jnd(sample_mesh, direction=d)
    jndmesh.jnd(sample_mesh, direction=d, vertices=[3, 5])  # the zero row is not used


@pytest.mark.parametrize("scene", [
    {"light": {"type": "directional", "direction": [0, 0, 1], "energy": 1e-320}},
    {"display": {"peak_luminance": 1e-9, "black_luminance": 0.0}},
    {"display": {"diagonal_in": 1e-320}},
    # Found by the audit of every numeric argument: each made every threshold NaN, silently.
    {"viewer": {"distance_cm": 1e30}},
    {"viewer": {"distance_cm": 1e-320}},
    {"csf": {"a0": 1e-320}},
    {"csf": {"a0": 1e308}},
    {"csf": {"b0": 1e308}},
    {"csf": {"c": 1e308}},
    {"masking": {"k1": 1e308}},
    {"masking": {"k2": 1e308}},
    {"masking": {"b": 1e-320}},
    {"masking": {"b": 1e308}},
    {"flat_csf": {"a": 1e308}},
    {"flat_csf": {"f0": 1e-320}},
    {"flat_masking": {"k1": 1e308}},
    {"flat_masking": {"b": 1e308}},
])
def test_scenes_whose_derived_values_vanish_or_overflow_are_refused(scene):
    """Each value passed alone, but the global luminance underflowed (every threshold infinite: nothing
    visible), the pixels per degree overflowed, or the CSF, masking or threshold overflowed or vanished
    over the model's working range (every threshold NaN)."""
    with pytest.raises(jndmesh.InputError, match="invalid scene"):
        jndmesh.Scene.from_dict(scene)


def test_a_point_light_too_far_to_light_anything_is_refused(sample_mesh):
    scene = jndmesh.Scene(light=jndmesh.PointLight(position=(0.0, 0.0, 1e160), energy=1.0))
    with pytest.raises(jndmesh.InputError, match="global luminance"):
        jndmesh.analyze(sample_mesh, scene)


@pytest.mark.parametrize("p", [0.0, 1e-300, 0.5, 1e7, float("inf"), float("nan"), True, "2", 10**400])
def test_minkowski_exponents_outside_1_to_1e6_are_refused(sample_mesh, p):
    """p = 1e-300 made every level 'invisible' (S -> 0), a large p overflowed ϑ^p."""
    with pytest.raises(jndmesh.InputError, match="Minkowski exponent"):
        jndmesh.select_quantization(sample_mesh, bits=[10], p=p)
    with pytest.raises(jndmesh.InputError, match="Minkowski exponent"):
        jndmesh.minkowski_score(np.ones(3), p)


def test_minkowski_score_does_not_overflow_for_large_exponents():
    theta = np.array([0.0, 0.5, 3.0, 2.0])
    assert jndmesh.minkowski_score(theta, 1e6) == pytest.approx(3.0 * 0.25 ** 1e-6, rel=1e-12)
    assert jndmesh.minkowski_score(theta, 2.0) == pytest.approx(np.sqrt(np.mean(theta**2)), rel=1e-14)
    assert jndmesh.minkowski_score(np.zeros(4), 2.0) == 0.0


@pytest.mark.parametrize("kw", [{"bits": 0}, {"bits": 31}, {"bits": 2.5}, {"compression_level": 11},
                                {"compression_level": -1}, {"compression_level": 3.0}])
def test_encoder_arguments_outside_their_range_are_refused(sample_mesh, tmp_path, kw):
    """bits = 0 made Draco store the positions unquantized, reported as quantized."""
    pytest.importorskip("DracoPy")
    out = tmp_path / "x.drc"
    with pytest.raises(jndmesh.InputError, match="bits|compression_level"):
        jndmesh.encode_draco(sample_mesh, out, **kw)
    assert not out.exists()
    grid = jndmesh.quantization_grid(sample_mesh)
    with pytest.raises(jndmesh.InputError):
        jndmesh.draco_roundtrip(sample_mesh, kw.get("bits", 10), grid, kw.get("compression_level", 7))


# --------------------------------------------------------------------------------------------------
# outputs: never replace what is not a regular file
# --------------------------------------------------------------------------------------------------


def test_outputs_refuse_to_replace_devices_and_fifos(tmp_path, sample_mesh):
    """`--npz`, `--ply`, `render --out`, `csf --out` and `Mesh.save` replaced a character device or a
    FIFO by a regular file (through the temporary file's rename)."""
    import os
    import stat

    from jndmesh._files import atomic_write

    fifo = tmp_path / "out.ply"
    os.mkfifo(fifo)
    link = tmp_path / "null.obj"
    link.symlink_to("/dev/null")
    for target in (fifo, link):
        with pytest.raises(jndmesh.MeshIOError, match="not a regular file"):
            sample_mesh.save(target)
        with pytest.raises(jndmesh.MeshIOError, match="not a regular file"):
            atomic_write(target, lambda tmp: tmp.write_bytes(b"x"))
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and link.is_symlink() and os.readlink(link) == "/dev/null"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null.obj", "out.ply"]  # no temporary left behind
    # The CLI's outputs go through the same writers.
    from jndmesh.cli import main

    fifo_npz = tmp_path / "a.npz"
    os.mkfifo(fifo_npz)
    assert main(["analyze", "--npz", str(fifo_npz)]) == 1
    assert stat.S_ISFIFO(os.stat(fifo_npz).st_mode)


def test_outputs_through_a_symbolic_link_write_the_file_it_names(tmp_path, sample_mesh):
    """The temporary file's rename replaced the link itself with a regular file, and the file the user
    pointed at kept its old content."""
    from jndmesh._files import atomic_write

    real = tmp_path / "data"
    real.mkdir()
    for name, write in (("m.ply", lambda p: sample_mesh.save(p)), ("m.obj", lambda p: sample_mesh.save(p)),
                        ("a.bin", lambda p: atomic_write(p, lambda tmp: tmp.write_bytes(b"new")))):
        (real / name).write_bytes(b"old")
        link = tmp_path / name
        link.symlink_to(real / name)
        write(link)
        assert link.is_symlink() and (real / name).read_bytes() != b"old", name
    assert jndmesh.Mesh.load(real / "m.ply").n_vertices == sample_mesh.n_vertices
    assert (real / "a.bin").read_bytes() == b"new"
    assert not [p for p in list(tmp_path.iterdir()) + list(real.iterdir()) if p.name.startswith(".jndmesh-tmp")]


def test_error_messages_with_bytes_that_are_not_utf8_keep_their_reason(tmp_path):
    """A path (or a file's bytes) that is not UTF-8 in a C++ error message arrived as UnicodeDecodeError."""
    import os

    name = os.fsencode(str(tmp_path)) + b"/caf\xe9.ply"
    with open(name, "wb") as f:
        f.write(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n")
    with pytest.raises(jndmesh.MeshIOError) as info:
        jndmesh.Mesh.load(os.fsdecode(name))
    assert "caf" in str(info.value)


@pytest.mark.parametrize("name,text", [("list.json", "[1, 2]"), ("number.json", "3"), ("null.json", "null"),
                                       ("deep.json", "[" * 100000 + "]" * 100000), ("string.json", '"display"')])
def test_scene_files_that_are_not_tables_raise_one_clear_error(tmp_path, name, text):
    """Valid JSON that is not a table raised a raw TypeError; nesting thousands deep a RecursionError."""
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(jndmesh.MeshIOError, match="not a valid scene file"):
        jndmesh.Scene.load(p)
    if name != "deep.json":
        with pytest.raises(jndmesh.InputError, match="must be a table"):
            jndmesh.Scene.from_json(text)


def test_an_unknown_colormap_is_refused_before_the_work(capsys, monkeypatch):
    """`render --colormap` with an unknown name raised KeyError after the JND had run."""
    from jndmesh import cli

    called = []
    monkeypatch.setattr(sys.modules["jndmesh.jnd"], "jnd_many", lambda *a, **k: called.append(1))
    assert cli.main(["render", "--values", "jnd", "--colormap", "no-such-map", "--out", "/nonexistent/x.png"]) == 1
    err = capsys.readouterr().err
    assert "unknown colormap 'no-such-map'" in err and "Traceback" not in err and not called


@pytest.mark.parametrize("exc", [KeyboardInterrupt, MemoryError, RecursionError])
def test_mesh_construction_lets_interrupts_and_memory_errors_through(exc):
    """Mesh(vertices, faces) turned every exception raised while converting, KeyboardInterrupt and
    MemoryError included, into InputError."""

    class Hostile:
        def __array__(self, *a, **k):
            raise exc("raised by the array-like")

        def __len__(self):
            raise exc("raised by the array-like")

    with pytest.raises(exc):
        jndmesh.Mesh(Hostile(), np.array([[0, 1, 2]]))


def test_mesh_construction_from_what_is_not_array_like_is_input_error():
    with pytest.raises(jndmesh.InputError, match="not array-like"):
        jndmesh.Mesh([[0, 0, 0], [1, 0], [0, 1, 0]], np.array([[0, 1, 2]]))


@pytest.mark.parametrize("kw", [{"max_faces": 10**20}, {"max_faces": 2.5}, {"max_faces": True}, {"max_rounds": 2**40},
                                {"max_rounds": -1}])
def test_integer_options_beyond_the_cpp_types_are_input_errors(sample_mesh, kw):
    """`--max-faces 100000000000000000000` gave pybind11's 'incompatible function arguments' traceback."""
    with pytest.raises(jndmesh.InputError, match="max_faces|max_rounds"):
        jndmesh.adaptive_subdivide(sample_mesh, **kw)


def test_cli_max_faces_beyond_the_cpp_type_is_one_line(capsys):
    from jndmesh.cli import main

    assert main(["subdivide", "--max-faces", str(10**20)]) == 1
    err = capsys.readouterr().err
    assert "max_faces must be an integer" in err and "Traceback" not in err


@pytest.mark.parametrize("lights", [jndmesh.GrazingBandLights(n=2**31 - 1), jndmesh.HemisphereLights(n=2**31 - 1)])
def test_a_huge_light_set_goes_through_the_memory_estimate(sample_mesh, lights):
    """2^31 - 1 lights were allocated without the memory check: a raw std::bad_alloc or the OOM killer.
    Such a set is now refused outright (at most 10,000 lights); smaller ones still go through the estimate."""
    r = run_child(f"""
        import jndmesh
        m = jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
        try:
            jndmesh.jnd(m, lights=jndmesh.{lights!r})
        except jndmesh.InputError as e:
            assert "at most 10000 lights" in str(e), e
            print("ok")
    """, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


def binary_stl(facets) -> bytes:
    import struct

    out = b"\0" * 80 + struct.pack("<I", len(facets))
    for tri in facets:
        out += struct.pack("<12fH", 0, 0, 0, *[x for p in tri for x in p], 0)
    return out


TETRA_FACETS = [[(0, 0, 0), (0, 1, 0), (1, 0, 0)], [(0, 0, 0), (1, 0, 0), (0, 0, 1)],
                [(0, 0, 0), (0, 0, 1), (0, 1, 0)], [(1, 0, 0), (0, 1, 0), (0, 0, 1)]]


def ascii_stl(facets, sep=" ") -> str:
    body = "".join("facet normal 0 0 0\n outer loop\n" + "".join(f"  vertex{sep}{p[0]} {p[1]} {p[2]}\n" for p in tri)
                   + " endloop\nendfacet\n" for tri in facets)
    return "solid t\n" + body + "endsolid t\n"


@pytest.mark.parametrize("name,make,match", [
    ("nan.stl", lambda: binary_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (0, float("nan"), 0), (0, 0, 1)]]), "non-finite"),
    ("degenerate.stl", lambda: binary_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (1, 0, 0), (0, 0, 1)]]), "repeats a corner"),
    ("tab.stl", lambda: ascii_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (0, "nan", 0), (0, 0, 1)]], sep="\t").encode(),
     "non-finite"),
    ("big.stl", lambda: ascii_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (0, "1e39", 0), (0, 0, 1)]], sep="\t").encode(),
     "non-finite"),
    ("four.stl", lambda: ascii_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)]]).encode(),
     "has 4 corners"),
    ("repeat.stl", lambda: ascii_stl(TETRA_FACETS[:3] + [[(1, 0, 0), (1, 0, 0), (0, 0, 1)]]).encode(), "repeats a corner"),
])
def test_stl_facets_the_reader_dropped_are_refused(tmp_path, name, make, match):
    """A binary facet with a NaN, a facet with two equal corners and the fourth corner of an ASCII facet
    were dropped silently; `vertex` followed by a tab skipped the pre-parse check (NaN dropped, 1e39
    clamped to FLT_MAX)."""
    p = tmp_path / name
    data = make()
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    with pytest.raises(jndmesh.InputError, match=match):
        jndmesh.Mesh.load(p)


def test_a_clean_stl_still_loads(tmp_path):
    for name, data in (("b.stl", binary_stl(TETRA_FACETS)), ("a.stl", ascii_stl(TETRA_FACETS, "\t").encode())):
        p = tmp_path / name
        p.write_bytes(data)
        m = jndmesh.Mesh.load(p)
        assert m.n_faces == 4 and m.n_vertices == 4


def test_a_noff_file_whose_lines_lack_the_normals_is_refused(tmp_path):
    """NOFF promises a normal after each position; lines without one desynchronized the reader, which then
    reported an index read from uninitialised memory."""
    p = tmp_path / "n.off"
    p.write_text("NOFF\n4 4 0\n" + TETRA_V + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    with pytest.raises(jndmesh.InputError, match=r"line 3: vertex 0 has 3 numbers \(6 are needed\)"):
        jndmesh.Mesh.load(p)
    p.write_text("NOFF\n4 4 0\n" + "".join(f"{l} 0 0 1\n" for l in TETRA_V.splitlines()) + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    assert jndmesh.Mesh.load(p).n_vertices == 4


@pytest.mark.parametrize("count", [2**62, 2**62 + 1, 10**19 - 1, 1537228672809129302])
def test_ply_header_counts_that_overflow_the_size_check_are_refused(tmp_path, count):
    """`element vertex 2^62` times 12 bytes wrapped to 0 mod 2^64: a 236-byte PLY passed the size check
    and grew without limit."""
    p = tmp_path / "wrap.ply"
    p.write_text("ply\nformat binary_little_endian 1.0\n"
                 f"element vertex {count}\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + "\0" * 64)
    r = run_child(f"""
        import jndmesh
        try:
            jndmesh.Mesh.load({str(p)!r})
        except jndmesh.MeshIOError as e:
            assert "truncated or corrupt" in str(e), e
            print("ok")
    """, timeout=30)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


def test_the_cli_on_a_fifo_answers_one_line_at_once(tmp_path, capsys):
    """The CLI blocked opening a FIFO (Ctrl-C then gave two tracebacks): it is refused before opening."""
    import os

    from jndmesh.cli import main

    fifo = tmp_path / "m.ply"
    os.mkfifo(fifo)
    conf = tmp_path / "s.toml"
    os.mkfifo(conf)
    for argv in (["analyze", str(fifo)], ["analyze", "--config", str(conf)]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert "not a regular file" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_batch_into_a_folder_it_cannot_write_fails_before_the_work(tmp_path, real_path, capsys):
    """`jndmesh batch` into an output folder it could not write computed every row, then lost them all
    when the summary write failed, printing nothing useful."""
    import os

    if os.geteuid() == 0:
        target = tmp_path / "file-not-folder"  # root writes anywhere: a path through a regular file cannot be a folder
        target.write_text("x")
        out = target / "results"
    else:  # pragma: no cover - CI runs as root
        out = tmp_path / "ro"
        out.mkdir(mode=0o500)
    from jndmesh import batch
    from jndmesh.cli import main

    mesh = real_path("bimba_2502.ply")
    with pytest.raises(jndmesh.MeshIOError, match="cannot write to the output folder"):
        batch.run([str(mesh)], "analyze", out_dir=out, workers=1)
    assert main(["batch", str(mesh), "--task", "analyze", "--out", str(out), "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "cannot write to the output folder" in err and "Traceback" not in err


def test_batch_takes_a_mesh_file_and_refuses_a_binary_manifest(tmp_path, real_path):
    """A mesh file given as the batch's input was read as a manifest: UnicodeDecodeError."""
    from jndmesh import batch

    mesh = real_path("bimba_2502.ply")
    assert batch.mesh_paths(mesh) == [mesh]
    bad = tmp_path / "list.txt"
    bad.write_bytes(b"\x88\x89 not text")
    with pytest.raises(jndmesh.InputError, match="not a manifest"):
        batch.mesh_paths(bad)


# ---- what the checkers accept and the readers read, compared -------------------------------------------

def binary_ply(vertex_props: str, face_props: str, body: bytes, n_vertices: int = 3, n_faces: int = 1) -> bytes:
    return ("ply\nformat binary_little_endian 1.0\n"
            f"element vertex {n_vertices}\n{vertex_props}element face {n_faces}\n{face_props}end_header\n").encode() + body


XYZ = "property float x\nproperty float y\nproperty float z\n"
INDICES = "property list uchar int vertex_indices\n"
TRI_V = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
TRI_F = bytes([3]) + struct.pack("<3i", 0, 1, 2)


def test_a_binary_ply_face_list_claiming_5e8_entries_is_refused_before_reading(tmp_path):
    """The reader trusted the count: ~4 GB allocated and 20 s spent before failing on a 300-byte file.
    Run in a child with a 1 GB address-space cap, so an allocation of that size cannot pass unseen."""
    p = tmp_path / "list.ply"
    p.write_bytes(binary_ply(XYZ, "property list int int vertex_indices\n",
                             TRI_V + struct.pack("<i", 500_000_000) + struct.pack("<3i", 0, 1, 2)))
    r = run_child(f"""
        import resource, jndmesh
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        try:
            jndmesh.Mesh.load({str(p)!r})
        except jndmesh.MeshIOError as e:
            assert "face 0 declares a list of 500000000 entries" in str(e), e
            print("ok")
    """, timeout=30)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


# Each was read as something else without an error (found by trying every type in every role).
PLY_LAYOUTS = {
    "vertex without z": (binary_ply("property float x\nproperty float y\n", INDICES,
                                    struct.pack("<6f", 0, 0, 1, 0, 0, 1) + TRI_F), "the vertex element has no 'z'"),
    "integer coordinates": (binary_ply("property uchar x\nproperty uchar y\nproperty uchar z\n", INDICES,
                                       bytes([0, 0, 0, 1, 0, 0, 0, 1, 0]) + TRI_F), "'x' is stored as uchar"),
    "integer normals": (binary_ply(XYZ + "property short nx\nproperty short ny\nproperty short nz\n", INDICES,
                                   b"".join(struct.pack("<3f3h", *v, 0, 0, 1) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)])
                                   + TRI_F), "'nx' is stored as short"),
    "double colours": (binary_ply(XYZ + "property double red\n", INDICES,
                                  b"".join(struct.pack("<3fd", *v, 1) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]) + TRI_F),
                       "colour 'red' is stored as double"),
    "float indices": (binary_ply(XYZ, "property list uchar float vertex_indices\n",
                                 TRI_V + bytes([3]) + struct.pack("<3f", 0, 1, 2)), "indices are stored as float"),
    "float list length": (binary_ply(XYZ, "property list float int vertex_indices\n",
                                     TRI_V + struct.pack("<f", 3) + struct.pack("<3i", 0, 1, 2)), "stores its length as float"),
    "a duplicate property": (binary_ply("property float x\n" + XYZ, INDICES, struct.pack("<12f", *range(12)) + TRI_F),
                             "declares the property 'x' twice"),
    "a list on the vertex element": (binary_ply(XYZ + "property list uchar float w\n", INDICES,
                                                b"".join(struct.pack("<3fB", *v, 0) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)])
                                                + TRI_F), "the vertex element has a list property 'w'"),
    "two face elements": (binary_ply(XYZ, INDICES + "element face 1\n" + INDICES, TRI_V + TRI_F + TRI_F),
                          "the element 'face' is declared twice"),
    "faces before vertices": (b"ply\nformat binary_little_endian 1.0\nelement face 1\n" + INDICES.encode()
                              + b"element vertex 3\n" + XYZ.encode() + b"end_header\n" + TRI_F + TRI_V,
                              "the face element comes before the vertex element"),
}


@pytest.mark.parametrize("name", PLY_LAYOUTS)
def test_ply_layouts_the_reader_misreads_are_refused(tmp_path, capfd, name):
    data, match = PLY_LAYOUTS[name]
    p = tmp_path / "layout.ply"
    p.write_bytes(data)
    with pytest.raises(jndmesh.MeshIOError, match=match):
        jndmesh.Mesh.load(p)
    assert capfd.readouterr().err == ""


def test_supported_ply_layouts_still_load_exactly(tmp_path):
    """The checks refuse only what is misread: colours as bytes, extra vertex scalars, texture lists on
    faces and trailing elements all load the same three vertices."""
    rows = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    cases = [
        binary_ply(XYZ + "property uchar red\nproperty uchar green\nproperty uchar blue\n", INDICES,
                   b"".join(struct.pack("<3f3B", *v, 1, 2, 3) for v in rows) + TRI_F),
        binary_ply(XYZ + "property int flags\nproperty double quality\n", INDICES,
                   b"".join(struct.pack("<3fid", *v, 7, 0.5) for v in rows) + TRI_F),
        binary_ply(XYZ, INDICES + "property list uchar float texcoord\n",
                   TRI_V + TRI_F + bytes([6]) + struct.pack("<6f", *range(6))),
        binary_ply(XYZ, INDICES, TRI_V + TRI_F).replace(b"end_header", b"element edge 1\nproperty int a\nproperty int b\nend_header")
        + struct.pack("<2i", 0, 1),
    ]
    for k, data in enumerate(cases):
        p = tmp_path / f"ok{k}.ply"
        p.write_bytes(data)
        m = jndmesh.Mesh.load(p)
        assert m.vertices.tolist() == [list(map(float, v)) for v in rows] and m.faces.tolist() == [[0, 1, 2]], k


ASCII_PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 3\n" + XYZ +
                  "element face {nf}\nproperty list uchar int vertex_indices\nproperty uchar red\nend_header\n"
                  "0 0 0\n1 0 0\n0 1 0\n")


@pytest.mark.parametrize("name,text,match", [
    # A face element with a second property skipped the line check: a missing face was read twice,
    # and a non-number read as 0.
    ("missing face", ASCII_PLY_HEAD.format(nf=2) + "3 0 1 2 5\n", r"truncated: face 1 is missing"),
    ("non-number index", ASCII_PLY_HEAD.format(nf=1) + "3 0 1 x 5\n", r"line 14: face 0 has the int property 'vertex_indices' = 'x', not an integer"),
    ("float colour", ASCII_PLY_HEAD.format(nf=1) + "3 0 1 2 0.5\n", r"the uchar property 'red' = '0.5', not an integer"),
    ("missing colour", ASCII_PLY_HEAD.format(nf=1) + "3 0 1 2\n", r"face 0 ends before its property 'red'"),
    ("extra value", ASCII_PLY_HEAD.format(nf=1) + "3 0 1 2 5 6\n", r"face 0 has 1 values after its last property"),
])
def test_ascii_ply_records_are_checked_whatever_the_layout(tmp_path, name, text, match):
    p = tmp_path / "a.ply"
    p.write_text(text)
    with pytest.raises(jndmesh.Error, match=match):
        jndmesh.Mesh.load(p)


def text_files_with_coordinate(tok: str) -> dict[str, str]:
    return {
        "obj": f"v 0 0 0\nv {tok} 0 0\nv 0 1 0\nf 1 2 3\n",
        "off": f"OFF\n3 1 0\n0 0 0\n{tok} 0 0\n0 1 0\n3 0 1 2\n",
        "ply": "ply\nformat ascii 1.0\nelement vertex 3\n" + XYZ + "element face 1\n" + INDICES
               + f"end_header\n0 0 0\n{tok} 0 0\n0 1 0\n3 0 1 2\n",
        "stl": f"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex {tok} 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    }


@pytest.mark.parametrize("tok", ["0x1p1", "0x10", "0X1"])
@pytest.mark.parametrize("fmt", ["obj", "off", "ply", "stl"])
def test_hexadecimal_coordinates_are_refused_in_every_text_format(tmp_path, fmt, tok):
    """strtod reads 0x10 as 16, the readers as 0 followed by "x10": every later number shifted (an OFF
    file then reported a face index of 1193350376)."""
    p = tmp_path / f"hex.{fmt}"
    p.write_text(text_files_with_coordinate(tok)[fmt])
    with pytest.raises(jndmesh.InputError, match=rf"vertex 1 has the coordinate '{tok}', which is not a decimal number"):
        jndmesh.Mesh.load(p)


@pytest.mark.parametrize("tok,value", [("+1", 1.0), ("-.5", -0.5), ("1.", 1.0), (".5", 0.5), ("+.5e1", 5.0),
                                       ("1E+1", 10.0), ("00012", 12.0), ("1e38", 1e38)])
@pytest.mark.parametrize("fmt", ["obj", "off", "ply", "stl"])
def test_every_decimal_spelling_the_checker_accepts_is_read_as_written(tmp_path, fmt, tok, value):
    p = tmp_path / f"num.{fmt}"
    p.write_text(text_files_with_coordinate(tok)[fmt])
    V = jndmesh.Mesh.load(p).vertices
    assert V[1].tolist() == [pytest.approx(value, rel=1e-7), 0.0, 0.0], V.tolist()


def test_stl_corners_the_reader_welds_are_a_repeated_corner(tmp_path):
    """The reader welds corners closer than FLT_MIN per coordinate: (0, 0, 0) and (1e-38, 0, 0) made a
    facet vanish silently. 1.2e-38 apart (above FLT_MIN) the two stay distinct and the facet loads."""
    p = tmp_path / "weld.stl"
    p.write_bytes(binary_stl(TETRA_FACETS[:3] + [[(0, 0, 0), (1e-38, 0, 0), (0, 0, 1)]]))
    with pytest.raises(jndmesh.InputError, match="facet 3 repeats a corner"):
        jndmesh.Mesh.load(p)
    p.write_text(ascii_stl(TETRA_FACETS[:3] + [[(0, 0, 0), ("1e-38", 0, 0), (0, 0, 1)]]))
    with pytest.raises(jndmesh.InputError, match="facet 3 repeats a corner"):
        jndmesh.Mesh.load(p)


# ---- batch: result sets, locks, interrupts ---------------------------------------------------------------

def _batch_library(tmp_path, n: int = 1) -> Path:
    import shutil

    d = tmp_path / "lib"
    d.mkdir(exist_ok=True)
    for k in range(n):
        shutil.copy(jndmesh.data.sample_mesh_path(), d / f"spot{k}.ply")
    return d


def test_a_stored_json_beside_another_runs_arrays_is_not_a_complete_result(tmp_path):
    """Two runs into one folder left one run's JSON beside the other's arrays, and a re-run reported the
    pair as cached (40 of 200 tries): the JSON now names its arrays' digest."""
    from jndmesh import batch

    lib, out = _batch_library(tmp_path), tmp_path / "out"
    first = batch.run(lib, "jnd", out_dir=out, workers=1)
    assert first[0]["status"] == "ok" and not first[0]["cached"]
    assert batch.run(lib, "jnd", out_dir=out, workers=1)[0]["cached"]  # premise: an intact pair is reused
    npz = out / "spot0.jnd.npz"
    with np.load(npz) as z:
        other = {k: z[k] * 2 for k in z.files}  # another run's arrays, same names and shapes
    np.savez(npz, **other)
    again = batch.run(lib, "jnd", out_dir=out, workers=1)
    assert not again[0]["cached"] and again[0]["status"] == "ok"
    with np.load(npz) as z:
        assert np.array_equal(z["threshold"], other["threshold"] / 2)


def test_a_second_batch_into_a_locked_folder_is_refused_at_once(tmp_path):
    import fcntl
    import os

    from jndmesh import batch

    lib, out = _batch_library(tmp_path), tmp_path / "out"
    out.mkdir()
    fd = os.open(out / ".jndmesh-batch.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        with pytest.raises(jndmesh.MeshIOError, match="another batch is writing to the output folder"):
            batch.run(lib, "analyze", out_dir=out, workers=1)
        assert not (out / "summary.json").exists()
    finally:
        os.close(fd)
    assert batch.run(lib, "analyze", out_dir=out, workers=1)[0]["status"] == "ok"  # released: it runs


@pytest.mark.parametrize("value", [0, -1, 10**9, 2.5, True, "2"])
@pytest.mark.parametrize("option", ["workers", "threads"])
def test_invalid_worker_and_thread_counts_are_refused_before_the_work(tmp_path, option, value):
    """An invalid --threads failed in each worker's initializer, with tracebacks, and every mesh was
    reported as 'its worker process died (a crash in native code)'."""
    from jndmesh import batch

    with pytest.raises(jndmesh.InputError, match=rf"batch: {option} must be an integer in 1\.\."):
        batch.run(_batch_library(tmp_path), "analyze", out_dir=tmp_path / "out", **{option: value})


def test_cli_batch_with_invalid_threads_is_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "jndmesh", "batch", str(_batch_library(tmp_path)), "--task", "analyze",
                        "--out", str(tmp_path / "out"), "--workers", "2", "--threads", "100000"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "threads must be an integer" in r.stderr, r.stderr


@pytest.mark.parametrize("threads", [2**40, 2.5, True, -1])
def test_set_num_threads_refuses_what_is_not_a_small_integer(threads):
    before = jndmesh.num_threads()
    with pytest.raises(jndmesh.InputError, match="set_num_threads: the thread count"):
        jndmesh.set_num_threads(threads)
    assert jndmesh.num_threads() == before


def _processes_in_group(pgid: int) -> bool:
    import os

    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("how", ["SIGINT to the group (Ctrl-C)", "SIGINT to the parent", "SIGTERM to the parent"])
def test_an_interrupted_pool_batch_stops_promptly_and_leaves_no_process(tmp_path, real_path, how):
    """Ctrl-C printed "interrupted" but the process did not exit (shutdown joined the pool, whose workers
    finished their meshes); SIGTERM left orphaned workers running. Each mesh here takes far longer than
    the 10 s allowed for stopping (35,947 vertices, 64 band lights, one thread)."""
    import os
    import shutil
    import signal
    import time

    lib = tmp_path / "lib"
    lib.mkdir()
    for k in range(4):
        shutil.copy(real_path("bunny_35947.ply"), lib / f"bunny{k}.ply")
    cmd = [sys.executable, "-m", "jndmesh", "batch", str(lib), "--task", "jnd", "--lights", "band", "--n-lights", "64",
           "--out", str(tmp_path / "out"), "--workers", "2", "--threads", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        # Wait until the pool's workers exist (children of the batch process).
        while time.monotonic() < deadline:
            kids = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
            if kids.exists() and len(kids.read_text().split()) >= 2:
                break
            time.sleep(0.1)
        time.sleep(1.0)  # into the work
        assert proc.poll() is None, proc.communicate()
        t0 = time.monotonic()
        if how == "SIGINT to the group (Ctrl-C)":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGINT if how.startswith("SIGINT") else signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        assert time.monotonic() - t0 < 10, "the batch did not stop promptly"
        assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err, err
        deadline = time.monotonic() + 10
        while _processes_in_group(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _processes_in_group(proc.pid), "worker processes were left behind"
    finally:
        if _processes_in_group(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)


@pytest.mark.parametrize("offset,name", [(4, "vertices"), (8, "faces"), (12, "edges")])
def test_an_om_header_declaring_more_than_the_file_holds_is_refused(tmp_path, offset, name):
    """A patched edge count made the OM reader's child process allocate gigabytes."""
    good = tmp_path / "s.om"
    jndmesh.Mesh.load(jndmesh.data.sample_mesh_path()).save(good)
    data = bytearray(good.read_bytes())
    data[offset:offset + 4] = struct.pack("<I", 2**31)
    bad = tmp_path / "patched.om"
    bad.write_bytes(bytes(data))
    with pytest.raises(jndmesh.MeshIOError, match=rf"the OM header declares .*2147483648 {name}, |2147483648 {name} "):
        jndmesh.Mesh.load(bad)


@pytest.mark.parametrize("lights", [jndmesh.HemisphereLights(n=600_000), jndmesh.GrazingBandLights(n=10**6)])
def test_light_sets_beyond_ten_thousand_lights_are_refused(sample_mesh, lights):
    """HemisphereLights(n=600000) passed the memory estimate and aborted the interpreter (std::bad_alloc
    inside the parallel loop); a band of 1e6 lights ran for minutes."""
    with pytest.raises(jndmesh.InputError, match="at most 10000 lights"):
        jndmesh.jnd(sample_mesh, lights=lights)


@pytest.mark.parametrize("attempts", [10**30, 1e308, 2**63, 0, -1, 1.5, True])
def test_simplify_attempts_outside_1_to_64_are_refused(sample_mesh, attempts):
    """max_attempts = 10**30 ran the retry loop past any time limit."""
    with pytest.raises(jndmesh.InputError, match="max_attempts must be an integer in"):
        jndmesh.simplify(sample_mesh, max_attempts=attempts)


@pytest.mark.parametrize("bits", [range(6, 10**8), [], ["a"], [float("nan")], [31], [0]])
def test_batch_bits_are_checked_before_the_work(tmp_path, bits):
    """bits=range(6, 10**8) was walked whole (minutes) before any check; ['a'] and [nan] raised ValueError."""
    from jndmesh import batch

    with pytest.raises(jndmesh.InputError, match="bits"):
        batch.run(_batch_library(tmp_path), "quantize", out_dir=tmp_path / "out", workers=1, bits=bits)


def test_cli_errors_of_any_kind_are_one_line(capsys):
    """render --width 1e30 printed pybind11's "incompatible function arguments" with the whole scene."""
    from jndmesh.cli import main

    assert main(["render", "--width", str(10**30), "--height", "50", "--out", "/tmp/never.png"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("jndmesh render: error:"), err


# ---- the audit of every numeric argument (issue #20): each raised a raw TypeError, ValueError or
# OverflowError, ran unbounded, or returned NaN or a nonsense result; now InputError naming the argument.

def _audit_cases():
    import jndmesh as j

    M = j.Mesh.load(j.data.sample_mesh_path())
    V, F = np.asarray(M.vertices), np.asarray(M.faces)
    g = j.quantization_grid(M)
    return {
        "csf_peak('1')": (lambda: j.csf_peak("1"), "l must be a number"),
        "csf_peak(10**400)": (lambda: j.csf_peak(10**400), "l must be a number|finite"),
        "csf of strings": (lambda: j.csf(np.array(["a"]), 100.0), "f must be a number"),
        "csf complex": (lambda: j.csf(1 + 1j, 100.0), "f must be a number"),
        "csf(1e308)": (lambda: j.csf(1e308, 100.0), r"f must lie in"),
        "csf shapes": (lambda: j.csf(np.ones(3), np.ones(2)), "do not broadcast"),
        "discrimination(1e308)": (lambda: j.discrimination(1e308, 0.5), "c must lie in"),
        "masking_slope(-1)": (lambda: j.masking_slope(-1.0), "r must lie in"),
        "quadric_decimate(10**30)": (lambda: j.quadric_decimate(M, 10**30), "target_faces must be an integer"),
        "quadric_decimate(True)": (lambda: j.quadric_decimate(M, True), "target_faces must be an integer"),
        "rasterize width 1e308": (lambda: j.rasterize(M, width=1e308, height=10), "width must be an integer"),
        "rasterize width -5": (lambda: j.rasterize(M, width=-5, height=-5), "width must be an integer"),
        "rasterize NaN normals": (lambda: j.rasterize(M, normals=np.full((M.n_vertices, 3), np.nan)), "normals must be"),
        "render vmin > vmax": (lambda: j.render(M, values=np.ones(M.n_vertices), vmin=2.0, vmax=1.0), "vmin must be below"),
        "render vmin NaN": (lambda: j.render(M, values=np.ones(M.n_vertices), vmin=float("nan")), "vmin must be a finite"),
        "mrms samples 10**30": (lambda: j.mrms(M, M, samples=10**30), "samples must be an integer"),
        "mrms samples NaN": (lambda: j.mrms(M, M, samples=float("nan")), "samples must be an integer"),
        "sample_surface -1": (lambda: j.sample_surface(V, F, -1), r"n \(samples\) must be an integer"),

        "quantize(nan)": (lambda: j.quantize(M, float("nan")), "bits must be an integer"),
        "quantize(np.float64(8))": (lambda: j.quantize(M, np.float64(8.0)), "bits must be an integer"),
        "select_quantization(bits=5)": (lambda: j.select_quantization(M, bits=5), "bits must be a sequence"),
        "grid side 10**400": (lambda: j.QuantizationGrid(origin=V.min(0), side=10**400), "grid side must be a finite"),
        "grid side '1'": (lambda: j.QuantizationGrid(origin=V.min(0), side="1"), "grid side must be a number"),
        "draco grid not holding the mesh": (
            lambda: j.encode_draco(M, "/tmp/never.drc", bits=8, grid=j.QuantizationGrid(origin=V.min(0) + 0.5, side=0.1)),
            "outside the quantization grid"),
        "inject_noise beta 10**400": (lambda: j.inject_noise(M, "uniform", beta=10**400), "beta must be a finite"),
        "inject_noise beta 1e308": (lambda: j.inject_noise(M, "uniform", beta=1e308), r"beta must be in"),
        "inject_noise beta '1'": (lambda: j.inject_noise(M, "uniform", beta="1"), "beta must be a number"),
        "roughness weight 10**400": (lambda: j.roughness(M, 10**400), "min_half_weight must be a finite"),
        "seed NaN": (lambda: j.noise_pattern(M, seed=float("nan")), "seed must be an integer"),
        "seed -1": (lambda: j.noise_pattern(M, seed=-1), "seed must be an integer"),
        "seed 1.5 (mrms)": (lambda: j.mrms(M, M, seed=1.5), "seed must be an integer"),
        "subdivide alpha 10**400": (lambda: j.adaptive_subdivide(M, alpha=10**400), "alpha must be a finite"),
        "subdivide contour_pixels 1e-320": (lambda: j.adaptive_subdivide(M, contour_pixels=1e-320, criterion="contour"),
                                            "contour_pixels must be in"),
        "subdivide min_pixels -1": (lambda: j.adaptive_subdivide(M, min_pixels=-1), "min_pixels must be in"),
        "simplify margin 1e308": (lambda: j.simplify(M, margin=1e308), "margin must be in"),
        "normalized_contrast NaN normals": (lambda: j.normalized_contrast(M, normals=np.full((M.n_vertices, 3), np.nan)),
                                            "normals must be a finite"),
        "normalized_contrast reference 5": (lambda: j.normalized_contrast(M, reference=5), "reference must be"),
        "jnd scene 5": (lambda: j.jnd(M, scene=5), "scene must be a jndmesh.Scene"),
        "jnd_many directions 5": (lambda: j.jnd_many(M, directions=5), "directions must be a sequence"),
        "Viewer(distance_cm=True)": (lambda: j.analyze(M, j.Scene(viewer=j.Viewer(distance_cm=True))), "must be a number"),
        "mesh at 1e140": (lambda: j.Mesh(V * 1e140, F), "beyond 1e75"),
        "Camera position 'abc'": (lambda: j.Camera(position="abc"), "camera position must be 3 numbers"),
        "Camera position with a string": (lambda: j.Camera(position=(0, 0, "1")), "camera position must be 3 numbers"),
        "select_quantization grid 5": (lambda: j.select_quantization(M, grid=5), "grid must be a jndmesh.QuantizationGrid"),
        "displacement_probability t NaN": (lambda: j._core.displacement_probability(M, 0, [0, 0, 1], float("nan")),
                                           "displacement must be finite"),
    }


AUDIT = _audit_cases()


@pytest.mark.parametrize("case", AUDIT)
def test_every_numeric_argument_is_checked_where_it_enters(case):
    call, match = AUDIT[case]
    with pytest.raises(jndmesh.InputError, match=match):
        call()


def test_sample_surface_checks_its_faces():
    """Indices beyond the vertices raised numpy's IndexError; now the Mesh checks of every entry point."""
    M = jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
    with pytest.raises(jndmesh.InputIndexError, match="refers to vertex"):
        jndmesh.sample_surface(np.asarray(M.vertices), np.asarray(M.faces) + 10**6, 10)


def test_batch_takes_a_scene_dict(tmp_path):
    from jndmesh import batch

    rows = batch.run(_batch_library(tmp_path), "analyze", scene={"viewer": {"distance_cm": 80.0}}, workers=1)
    assert rows[0]["status"] == "ok"


def test_scenes_holding_numpy_scalars_serialise(tmp_path):
    s = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=np.float32(50)), display=jndmesh.Display(width_px=np.int64(800)))
    for name in ("s.json", "s.toml"):
        s.save(tmp_path / name)
        back = jndmesh.Scene.load(tmp_path / name)
        assert back.viewer.distance_cm == 50.0 and back.display.width_px == 800
