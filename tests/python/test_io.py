"""Mesh.load / Mesh.save: round trips in every format and encoding, polygon triangulation, atomic
saving, and bad files (each raising the documented exception with a message naming the problem)."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import jndmesh
from jndmesh import Mesh

SAMPLE_PATH = jndmesh.data.sample_mesh_path()

# Floats whose text form is short and exact, so hand-written files hold exactly these values.
SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def assert_same_arrays(a: Mesh, b: Mesh) -> None:
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


def triangle_set(mesh: Mesh) -> set:
    """The mesh's geometry, independent of vertex numbering: the set of its triangles as coordinate
    triples, each rotated to start at its smallest corner (orientation kept)."""
    out = set()
    for tri in mesh.vertices[mesh.faces]:
        corners = [tuple(p) for p in tri]
        k = min(range(3), key=lambda i: corners[i])
        out.add(tuple(corners[k:] + corners[:k]))
    return out


def ply_header(n_vertices: int, n_faces: int, fmt: str = "ascii") -> str:
    return (f"ply\nformat {fmt} 1.0\nelement vertex {n_vertices}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n")


def files_in(folder: Path) -> list[str]:
    return sorted(os.listdir(folder))


# --------------------------------------------------------------------------------------------------
# bundled data
# --------------------------------------------------------------------------------------------------


def test_sample_mesh_path_and_loader():
    assert isinstance(SAMPLE_PATH, Path)
    assert SAMPLE_PATH.name == "spot_2930.ply" and SAMPLE_PATH.is_file()
    mesh = jndmesh.data.sample_mesh()
    assert (mesh.n_vertices, mesh.n_faces) == (2930, 5856)
    assert_same_arrays(mesh, Mesh.load(SAMPLE_PATH))


def test_sample_mesh_is_float32_valued(sample_mesh):
    """Premise of the exact round trips below: the sample's coordinates are float32 values."""
    V = sample_mesh.vertices
    np.testing.assert_array_equal(V.astype(np.float32).astype(np.float64), V)


def test_supported_extensions():
    assert sorted(jndmesh.supported_extensions()) == [".obj", ".off", ".om", ".ply", ".stl"]


# --------------------------------------------------------------------------------------------------
# round trips
# --------------------------------------------------------------------------------------------------

# (extension, binary) pairs that jndmesh accepts; STL is checked separately (it renumbers vertices).
INDEXED_ENCODINGS = [
    ("obj", None), ("obj", False),
    ("off", None), ("off", False), ("off", True),
    ("ply", None), ("ply", False), ("ply", True),
    ("om", None), ("om", True),
]


@pytest.mark.parametrize("ext, binary", INDEXED_ENCODINGS)
def test_round_trip_of_float32_valued_mesh_is_exact(tmp_path, sample_mesh, ext, binary):
    path = tmp_path / f"spot.{ext}"
    sample_mesh.save(path, binary=binary)
    loaded = Mesh.load(path)
    assert_same_arrays(loaded, sample_mesh)  # same values, same vertex and face order
    assert files_in(tmp_path) == [path.name]


@pytest.mark.parametrize("ext", ["obj", "off", "ply"])
def test_text_formats_keep_small_float32_coordinates(tmp_path, ext):
    """Coordinates far below 1 must survive the text formats as well: 17 digits after the decimal
    point are not 17 significant digits (1.2345678e-12 would keep 6, -2.5e-20 none)."""
    V = np.array([[0.0, 0.0, 0.0], [1.0, 1.2345678e-12, 0.0], [0.0, 1.0, 3.3333333e-11], [-2.5e-20, 0.0, 1.0]],
                 dtype=np.float32)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    Mesh(V, F).save(tmp_path / f"small.{ext}", binary=False)
    np.testing.assert_array_equal(Mesh.load(tmp_path / f"small.{ext}").vertices, V.astype(np.float64))


@pytest.mark.parametrize("binary", [None, True, False])
def test_stl_round_trip_keeps_the_geometry(tmp_path, sample_mesh, binary):
    path = tmp_path / "spot.stl"
    sample_mesh.save(path, binary=binary)
    loaded = Mesh.load(path)
    assert (loaded.n_vertices, loaded.n_faces) == (sample_mesh.n_vertices, sample_mesh.n_faces)
    assert triangle_set(loaded) == triangle_set(sample_mesh)


@pytest.mark.parametrize("ext, binary", [("ply", None), ("ply", False), ("obj", None), ("off", None)])
def test_double_coordinates_round_trip_to_float32_rounding(tmp_path, sample_mesh, ext, binary):
    rng = np.random.default_rng(11)
    V = sample_mesh.vertices + rng.normal(scale=1e-3, size=sample_mesh.vertices.shape)
    assert not np.array_equal(V.astype(np.float32).astype(np.float64), V)  # really double data
    path = tmp_path / f"noisy.{ext}"
    Mesh(V, sample_mesh.faces).save(path, binary=binary)
    loaded = Mesh.load(path)
    np.testing.assert_array_equal(loaded.vertices, V.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(loaded.faces, sample_mesh.faces)


def test_double_coordinates_round_trip_through_stl_to_float32_rounding(tmp_path, sample_mesh):
    V = sample_mesh.vertices + np.random.default_rng(12).normal(scale=1e-3, size=sample_mesh.vertices.shape)
    Mesh(V, sample_mesh.faces).save(tmp_path / "noisy.stl")
    expected = Mesh(V.astype(np.float32).astype(np.float64), sample_mesh.faces)
    assert triangle_set(Mesh.load(tmp_path / "noisy.stl")) == triangle_set(expected)


def test_om_keeps_float64_exactly(tmp_path, sample_mesh):
    rng = np.random.default_rng(5)
    V = rng.normal(size=sample_mesh.vertices.shape) * 10.0 ** rng.integers(-12, 12, size=(len(sample_mesh.vertices), 1))
    mesh = Mesh(V, sample_mesh.faces)
    mesh.save(tmp_path / "random.om")
    loaded = Mesh.load(tmp_path / "random.om")
    assert loaded.vertices.tobytes() == mesh.vertices.tobytes()
    np.testing.assert_array_equal(loaded.faces, mesh.faces)


@pytest.mark.parametrize("name", ["bunny_35947.ply", "bimba_2502.ply"])
@pytest.mark.parametrize("ext", ["ply", "om", "off"])
def test_real_mesh_round_trip(tmp_path, real_mesh, name, ext):
    mesh = real_mesh(name)  # float32 data; bunny_35947 has unreferenced vertices, which must survive
    mesh.save(tmp_path / f"m.{ext}")
    loaded = Mesh.load(tmp_path / f"m.{ext}")
    assert_same_arrays(loaded, mesh)
    assert loaded.statistics() == mesh.statistics()


@pytest.mark.parametrize(
    "ext, binary, magic",
    [
        ("ply", None, b"ply\nformat binary_little_endian"),
        ("ply", False, b"ply\nformat ascii"),
        ("off", None, b"OFF\n"),
        ("off", True, b"OFF BINARY"),
        ("stl", False, b"solid"),
        ("obj", None, b"# 2930 vertices"),
    ],
)
def test_encoding_written(tmp_path, sample_mesh, ext, binary, magic):
    path = tmp_path / f"spot.{ext}"
    sample_mesh.save(path, binary=binary)
    assert path.read_bytes().startswith(magic)


def test_binary_stl_has_binary_size(tmp_path, sample_mesh):
    sample_mesh.save(tmp_path / "spot.stl")
    assert (tmp_path / "spot.stl").stat().st_size == 84 + 50 * sample_mesh.n_faces


def test_file_and_arrays_with_the_same_content_give_the_same_mesh(tmp_path):
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.5], [0.0, 1.0, 0.25], [2.0, 2.0, 2.0]])
    F = np.array([[0, 1, 2], [0, 2, 3]])
    body = "".join(f"{x} {y} {z}\n" for x, y, z in V) + "".join(f"3 {a} {b} {c}\n" for a, b, c in F)
    (tmp_path / "m.ply").write_text(ply_header(5, 2) + body)
    (tmp_path / "m.off").write_text("OFF\n5 2 0\n" + body)
    expected = Mesh(V, F)
    for name in ("m.ply", "m.off"):
        loaded = Mesh.load(tmp_path / name)
        assert_same_arrays(loaded, expected)
        np.testing.assert_array_equal(loaded.vertex_normals, expected.vertex_normals)


def test_ply_with_extra_vertex_properties(tmp_path):
    header = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
              "property uchar blue\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n")
    body = "0 0 0 0 0 1 255 0 0\n1 0 0 0 0 1 0 255 0\n1 1 0.5 0 0 1 0 0 255\n0 1 0.25 0 0 1 9 9 9\n3 0 1 2\n3 0 2 3\n"
    (tmp_path / "props.ply").write_text(header + body)
    mesh = Mesh.load(tmp_path / "props.ply")
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0.5], [0, 1, 0.25]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])


# --------------------------------------------------------------------------------------------------
# triangulation of polygons
# --------------------------------------------------------------------------------------------------

PENTAGON = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.5, 1.0, 0.0], [0.5, 2.0, 0.0], [-0.5, 1.0, 0.0]]


def polygon_file(tmp_path: Path, fmt: str, vertices, polygon) -> Path:
    """A one-polygon file; `polygon` holds 0-based indices."""
    path = tmp_path / f"polygon.{fmt}"
    coords = "".join(f"{x} {y} {z}\n" for x, y, z in vertices)
    if fmt == "obj":
        path.write_text("".join("v " + line for line in coords.splitlines(True)) +
                        "f " + " ".join(str(i + 1) for i in polygon) + "\n")
    elif fmt == "off":
        path.write_text(f"OFF\n{len(vertices)} 1 0\n" + coords + f"{len(polygon)} " + " ".join(map(str, polygon)) + "\n")
    else:
        path.write_text(ply_header(len(vertices), 1) + coords + f"{len(polygon)} " + " ".join(map(str, polygon)) + "\n")
    return path


@pytest.mark.parametrize("fmt", ["obj", "off", "ply"])
@pytest.mark.parametrize(
    "n_corners, polygon, expected",
    [
        (4, [0, 1, 2, 3], [[0, 1, 2], [0, 2, 3]]),
        (4, [1, 2, 3, 0], [[1, 2, 3], [1, 3, 0]]),  # the fan starts at the polygon's first vertex
        (5, [0, 1, 2, 3, 4], [[0, 1, 2], [0, 2, 3], [0, 3, 4]]),
        (5, [2, 3, 4, 0, 1], [[2, 3, 4], [2, 4, 0], [2, 0, 1]]),
    ],
)
def test_polygons_are_fan_triangulated_around_their_first_vertex(tmp_path, fmt, n_corners, polygon, expected):
    vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]] if n_corners == 4 else PENTAGON
    mesh = Mesh.load(polygon_file(tmp_path, fmt, vertices, polygon))
    np.testing.assert_array_equal(mesh.faces, expected)
    np.testing.assert_array_equal(mesh.face_normals, np.tile([0.0, 0.0, 1.0], (len(expected), 1)))
    expected_area = 1.0 if n_corners == 4 else 2.5  # shoelace area of PENTAGON: (0 + 1 + 2.5 + 1.5 + 0) / 2
    assert mesh.face_areas.sum() == pytest.approx(expected_area, rel=1e-12)


@pytest.mark.parametrize("fmt", ["obj", "off", "ply"])
def test_triangulate_false_rejects_polygons(tmp_path, fmt):
    path = polygon_file(tmp_path, fmt, PENTAGON, [0, 1, 2, 3, 4])
    with pytest.raises(jndmesh.InputError, match=r"face 0 has 5 vertices; only triangles are accepted") as info:
        Mesh.load(path, triangulate=False)
    assert str(path) in str(info.value)


def test_triangulate_false_accepts_triangles():
    assert_same_arrays(Mesh.load(SAMPLE_PATH, triangulate=False), Mesh.load(SAMPLE_PATH))


# --------------------------------------------------------------------------------------------------
# paths
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", [str, Path, os.fsencode], ids=["str", "Path", "bytes"])
def test_load_and_save_accept_path_types(tmp_path, sample_mesh, kind):
    target = tmp_path / "out.ply"
    sample_mesh.save(kind(target))
    assert_same_arrays(Mesh.load(kind(target)), sample_mesh)


def test_extension_is_case_insensitive(tmp_path, sample_mesh):
    sample_mesh.save(tmp_path / "UPPER.PLY")
    sample_mesh.save(tmp_path / "Mixed.Obj")
    assert_same_arrays(Mesh.load(tmp_path / "UPPER.PLY"), sample_mesh)
    assert Mesh.load(tmp_path / "Mixed.Obj").n_faces == sample_mesh.n_faces


def test_load_rejects_non_path_arguments():
    with pytest.raises(TypeError):
        Mesh.load(3)


def test_concurrent_loads_from_threads_agree():
    results, errors = [], []

    def work():
        try:
            results.append(Mesh.load(SAMPLE_PATH).vertices.copy())
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 8
    for r in results:
        np.testing.assert_array_equal(r, results[0])


# --------------------------------------------------------------------------------------------------
# saving: atomicity and errors
# --------------------------------------------------------------------------------------------------


def test_saving_over_an_existing_file_replaces_it(tmp_path, sample_mesh, tetrahedron):
    path = tmp_path / "m.ply"
    Mesh(*tetrahedron).save(path)
    assert Mesh.load(path).n_vertices == 4
    sample_mesh.save(path)
    assert_same_arrays(Mesh.load(path), sample_mesh)
    assert files_in(tmp_path) == ["m.ply"]


@pytest.mark.parametrize(
    "name, binary, message",
    [
        ("out.xyz", None, r"unsupported file format '\.xyz' \(supported: \.obj, \.off, \.ply, \.stl, \.om\)"),
        ("out", None, r"unsupported file format ''"),
        ("out.obj", True, r"OBJ has no binary encoding"),
        ("out.om", False, r"OM has no ASCII encoding"),
        ("missing/out.ply", None, r"the folder '.*missing' does not exist"),
        ("a_directory.ply", None, r"is a directory"),
    ],
)
def test_failed_save_leaves_no_file(tmp_path, sample_mesh, name, binary, message):
    (tmp_path / "a_directory.ply").mkdir()
    before = files_in(tmp_path)
    with pytest.raises(jndmesh.MeshIOError, match=message):
        sample_mesh.save(tmp_path / name, binary=binary)
    assert files_in(tmp_path) == before  # no partial file, no temporary file
    assert os.listdir(tmp_path / "a_directory.ply") == []


@pytest.mark.parametrize("ext, binary", [("obj", True), ("om", False)])
def test_failed_save_keeps_the_existing_file(tmp_path, sample_mesh, ext, binary):
    path = tmp_path / f"keep.{ext}"
    sample_mesh.save(path)
    original = path.read_bytes()
    with pytest.raises(jndmesh.MeshIOError):
        sample_mesh.save(path, binary=binary)
    assert path.read_bytes() == original
    assert files_in(tmp_path) == [path.name]


DISK_FULL_SCRIPT = r"""
import resource, signal, sys
import jndmesh
mesh = jndmesh.data.sample_mesh()
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)        # writes past the limit fail with EFBIG instead
resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))  # no file may grow beyond 4 KiB
try:
    mesh.save(sys.argv[1])
except jndmesh.MeshIOError as exc:
    print("MeshIOError:", exc)
    sys.exit(0)
print("save() returned without an error")
sys.exit(3)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses RLIMIT_FSIZE semantics of Linux")
@pytest.mark.parametrize("ext", ["ply", "obj", "off", "stl", "om"])
def test_write_error_midway_raises_and_keeps_the_existing_file(tmp_path, ext):
    """A write that fails part-way (here: a 4 KiB file-size limit, like a full disk) must raise
    MeshIOError and leave neither a partial file nor a damaged previous version."""
    path = tmp_path / f"out.{ext}"
    path.write_bytes(b"previous version")
    proc = subprocess.run([sys.executable, "-c", DISK_FULL_SCRIPT, str(path)], capture_output=True, text=True,
                          timeout=60)
    state = (f"rc={proc.returncode}, stdout={proc.stdout.strip()!r}, stderr={proc.stderr.strip()[-500:]!r}, "
             f"folder={files_in(tmp_path)}, {path.name} now {path.stat().st_size} bytes")
    assert proc.returncode == 0 and "could not be written" in proc.stdout, state
    assert path.read_bytes() == b"previous version", state
    assert files_in(tmp_path) == [path.name], state


def test_save_to_a_long_but_valid_file_name(tmp_path, sample_mesh):
    """A 244-character name is valid (NAME_MAX is 255 on common file systems), so saving must work."""
    path = tmp_path / ("m" * 240 + ".ply")
    try:
        path.write_bytes(b"x")  # premise: the file system takes this name
    except OSError as exc:  # pragma: no cover
        pytest.skip(f"file system rejects a 244-character name: {exc}")
    path.unlink()
    sample_mesh.save(path)
    assert_same_arrays(Mesh.load(path), sample_mesh)
    assert files_in(tmp_path) == [path.name]


# --------------------------------------------------------------------------------------------------
# loading bad files
# --------------------------------------------------------------------------------------------------


def sample_bytes() -> bytes:
    return SAMPLE_PATH.read_bytes()


def header_end(data: bytes) -> int:
    return data.index(b"end_header\n") + len(b"end_header\n")


def binary_stl_bytes(tmp_path: Path, header80: bytes | None = None) -> bytes:
    jndmesh.data.sample_mesh().save(tmp_path / "source.stl")
    data = (tmp_path / "source.stl").read_bytes()
    (tmp_path / "source.stl").unlink()
    if header80 is not None:
        data = header80.ljust(80, b" ") + data[80:]
    return data


def binary_off_bytes(tmp_path: Path) -> bytes:
    jndmesh.data.sample_mesh().save(tmp_path / "source.off", binary=True)
    data = (tmp_path / "source.off").read_bytes()
    (tmp_path / "source.off").unlink()
    return data


def random_bytes(n: int, seed: int = 0) -> bytes:
    return np.random.default_rng(seed).integers(0, 256, n, dtype=np.uint8).tobytes()


def binary_ply(vertices, faces) -> bytes:
    body = b"".join(struct.pack("<3f", *v) for v in vertices)
    body += b"".join(struct.pack("<B3i", 3, *f) for f in faces)
    return ply_header(len(vertices), len(faces), "binary_little_endian").encode() + body


# name -> (file name, content builder taking tmp_path (bytes, or None: do not create), exception, message)
BAD_FILES = {
    "missing": ("missing.ply", None, jndmesh.MeshIOError, r"no such file"),
    "empty ply": ("empty.ply", lambda t: b"", jndmesh.MeshIOError, r"the file is empty"),
    "empty obj": ("empty.obj", lambda t: b"", jndmesh.MeshIOError, r"the file is empty"),
    "unsupported extension": ("mesh.xyz", lambda t: b"0 0 0\n", jndmesh.MeshIOError,
                              r"unsupported file format '\.xyz'"),
    "no extension": ("mesh", lambda t: sample_bytes(), jndmesh.MeshIOError, r"unsupported file format ''"),
    "garbage ply": ("garbage.ply", lambda t: random_bytes(1000), jndmesh.MeshIOError,
                    r"not a valid PLY file: it does not start with 'ply'"),
    "garbage off": ("garbage.off", lambda t: b"hello\nworld\n", jndmesh.MeshIOError,
                    r"not a valid OFF file: no 'OFF' keyword"),
    "garbage stl": ("garbage.stl", lambda t: random_bytes(1000, seed=1), jndmesh.MeshIOError,
                    r"truncated or corrupt: the binary STL header declares \d+ triangles"),
    "garbage om": ("garbage.om", lambda t: random_bytes(1000, seed=2), jndmesh.MeshIOError, r"not a valid OM file"),
    "ply with unknown header keyword": ("bad.ply", lambda t: b"ply\nformat ascii 1.0\nbogus 3\nend_header\n",
                                        jndmesh.MeshIOError, r"unknown header keyword 'bogus'"),
    # Text after the OFF keyword: OpenMesh read a 20-digit face size from one, and finds no vertex in
    # "OFF 3 1 0" (the counts on the keyword's line).
    "off with junk after the keyword": ("junk.off", lambda t: b"OFF\x0b2u 4\x01F\n\n0\n7777777777\n",
                                        jndmesh.MeshIOError, r"not a valid OFF file: text after the OFF keyword on its line"),
    "off with counts on the keyword line": ("kw.off", lambda t: b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                                            jndmesh.MeshIOError, r"the counts 'V F E' must be on a line of their own"),
    # Without E the reader took the edge count from the first vertex line (every number shifted).
    "off without its edge count": ("noe.off", lambda t: b"OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                                   jndmesh.MeshIOError, r"bad vertex and face counts '3 1' \(expected three integers 'V F E'\)"),
    "off with junk counts": ("junk2.off", lambda t: b"OFF\n3 1 x\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                             jndmesh.MeshIOError, r"not a valid OFF file: bad vertex and face counts '3 1 x'"),
    # A property of no element crashed OpenMesh's PLY reader (found by the fuzzer in CI).
    "ply property before any element": ("orphan.ply", lambda t: b"ply\nformat binary_little_endian 1.0\n"
                                        b"property list uchar int vertex_indices\nend_header\n" + bytes(40),
                                        jndmesh.MeshIOError, r"a property line before any element line"),
    "garbage obj (no v lines)": ("garbage.obj", lambda t: b"hello world\nthis is not an obj file\n",
                                 jndmesh.InputError, r"the file holds no vertices \(empty mesh\)"),
    "obj without faces": ("nofaces.obj", lambda t: SQUARE.encode(), jndmesh.InputError,
                          r"the file holds no faces \(empty mesh\)"),
    "ply cut in half": ("half.ply", lambda t: sample_bytes()[: len(sample_bytes()) // 2], jndmesh.MeshIOError,
                        r"truncated or corrupt: face \d+ declares a list of 3 entries \(3 x 4 bytes\), but only \d+ bytes follow it"),
    "ply cut inside header": ("header.ply", lambda t: sample_bytes()[: header_end(sample_bytes()) // 2],
                              jndmesh.MeshIOError, r"the header ends before 'end_header' \(truncated file\)"),
    "ply cut after the header": ("bodyless.ply", lambda t: sample_bytes()[: header_end(sample_bytes())],
                                 jndmesh.MeshIOError, r"truncated or corrupt: the header declares elements"),
    "ply cut after the vertices": ("novfaces.ply", lambda t: sample_bytes()[: header_end(sample_bytes()) + 2930 * 12],
                                   jndmesh.MeshIOError, r"truncated or corrupt"),
    "ply missing its last byte": ("lastbyte.ply", lambda t: sample_bytes()[:-1], jndmesh.MeshIOError,
                                  r"face 5855 declares a list of 3 entries \(3 x 4 bytes\), but only 11 bytes follow it"),
    "ply header claims 2e9 vertices": (
        "huge.ply", lambda t: sample_bytes().replace(b"element vertex 2930", b"element vertex 2000000000", 1),
        jndmesh.MeshIOError, r"truncated or corrupt: the header declares elements needing at least 24000\d+ bytes"),
    "ply header claims 2e9 faces": (
        "hugef.ply", lambda t: sample_bytes().replace(b"element face 5856", b"element face 2000000000", 1),
        jndmesh.MeshIOError, r"truncated or corrupt: the header declares elements"),
    "off header claims 2e9 vertices": (
        "huge.off", lambda t: b"OFF\n2000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", jndmesh.MeshIOError,
        r"truncated or corrupt: the header declares 2000000000 vertices"),
    "binary off cut in half": ("half.off", lambda t: binary_off_bytes(t)[: len(binary_off_bytes(t)) // 2],
                               jndmesh.MeshIOError, r"truncated or corrupt: the header declares 2930 vertices"),
    "binary stl cut in half": ("half.stl", lambda t: binary_stl_bytes(t)[: 84 + 50 * 2928], jndmesh.MeshIOError,
                               r"truncated or corrupt: the binary STL header declares 5856 triangles \(292884 bytes\)"),
    "binary stl missing its last byte": ("last.stl", lambda t: binary_stl_bytes(t)[:-1], jndmesh.MeshIOError,
                                         r"truncated or corrupt: the binary STL header declares 5856 triangles"),
    "stl shorter than its header": ("short.stl", lambda t: binary_stl_bytes(t)[:50], jndmesh.MeshIOError,
                                    r"shorter than a binary STL header"),
    "obj face index out of range": ("oor.obj", lambda t: (SQUARE + "f 1 2 5\n").encode(), jndmesh.InputIndexError,
                                    r"face 0 refers to vertex 4, but the mesh has 4 vertices"),
    "obj face index 0": ("zero.obj", lambda t: (SQUARE + "f 0 1 2\n").encode(), jndmesh.InputIndexError,
                         r"line 5: face 0 has the vertex reference '0', which names no vertex"),
    "off face index out of range": ("oor.off", lambda t: b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n",
                                    jndmesh.InputIndexError,
                                    r"line 6: face 0 has the vertex index 5, outside 0..2 \(the file declares 3 vertices\)"),
    "binary ply face index out of range": (
        "oor.ply", lambda t: binary_ply([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 7]]), jndmesh.InputIndexError,
        r"face 0 refers to vertex 7"),
    "binary ply negative face index": (
        "neg.ply", lambda t: binary_ply([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, -1, 1]]), jndmesh.InputIndexError,
        r"face 0 refers to vertex -1"),
    "binary ply with NaN": (
        "nan.ply", lambda t: binary_ply([[0, 0, 0], [0, np.nan, 0], [1, 0, 0], [0, 1, 0]], [[0, 2, 3]]),
        jndmesh.InputError, r"vertex 1 has a non-finite coordinate"),
    "binary ply with inf": (
        "inf.ply", lambda t: binary_ply([[0, 0, 0], [1, 0, 0], [0, 1, np.inf]], [[0, 1, 2]]),
        jndmesh.InputError, r"vertex 2 has a non-finite coordinate"),
    "off face with two vertices": ("two.off", lambda t: b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
                                   jndmesh.InputError, r"face 0 has 2 vertices \(at least 3 are needed\)"),
    "off edge in three faces": (
        "nonmanifold.off",
        lambda t: b"OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
        jndmesh.InputError, r"faces 0 and 2 both use the edge 0 -> 1"),
}


@pytest.mark.parametrize("name, build, exc_type, message", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_bad_file_raises_typed_error(tmp_path, name, build, exc_type, message):
    path = tmp_path / name
    if build is not None:
        path.write_bytes(build(tmp_path))
    with pytest.raises(exc_type, match=message) as info:
        Mesh.load(path)
    assert f"'{path}'" in str(info.value)  # every message starts with the quoted path
    assert str(info.value).startswith(f"'{path}': ")


def test_directory_raises_mesh_io_error(tmp_path):
    folder = tmp_path / "folder.ply"
    folder.mkdir()
    with pytest.raises(jndmesh.MeshIOError, match=r"is a directory, not a mesh file"):
        Mesh.load(folder)


def test_mesh_io_error_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        Mesh.load(tmp_path / "nothing.obj")


def test_bad_files_do_not_print_to_stderr(tmp_path, capfd):
    """OpenMesh's complaints go into the exception message, not to the console (a texture coordinate
    with one value is one the reader itself rejects)."""
    (tmp_path / "vt.obj").write_bytes(SQUARE.encode() + b"f 1 2 3\nvt 1\n")
    with pytest.raises(jndmesh.MeshIOError, match="OpenMesh: Only single 2D or 3D texture coordinate"):
        Mesh.load(tmp_path / "vt.obj")
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize("name, build, exc_type, message", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_no_bad_file_prints_to_stderr(tmp_path, capfd, name, build, exc_type, message):
    """Nothing in the bad-file matrix reaches the console: every complaint is in the exception."""
    path = tmp_path / name
    if build is not None:
        path.write_bytes(build(tmp_path))
    with pytest.raises(exc_type):
        Mesh.load(path)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_truncated_binary_stl_whose_header_starts_with_solid(tmp_path):
    """Many exporters start binary STL headers with 'solid'. Cut short, such a file must still be
    reported as a truncated binary STL (MeshIOError), not parsed as ASCII into an empty mesh."""
    data = binary_stl_bytes(tmp_path, header80=b"solid exported by some CAD tool")
    (tmp_path / "whole.stl").write_bytes(data)
    assert Mesh.load(tmp_path / "whole.stl").n_faces == 5856  # premise: the complete file is fine
    (tmp_path / "cut.stl").write_bytes(data[: 84 + 50 * 2928])
    with pytest.raises(jndmesh.MeshIOError, match=r"truncated"):
        Mesh.load(tmp_path / "cut.stl")


# Vertex 1 is NaN and referenced by no face; the one face uses vertices 0, 2, 3 (of 5).
NAN_TEXT_FILES = {
    "obj": "v 0 0 0\nv nan 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 3 4\n",
    "off": "OFF\n5 1 0\n0 0 0\nnan 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 2 3\n",
    "ply": ply_header(5, 1) + "0 0 0\nnan 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 2 3\n",
}


@pytest.mark.parametrize("fmt", NAN_TEXT_FILES)
def test_nan_coordinate_in_text_file_is_reported(tmp_path, fmt):
    """Like a NaN in a binary PLY (see BAD_FILES), a NaN in a text file must raise InputError naming
    vertex 1, never load with the vertex dropped and the other vertices renumbered."""
    path = tmp_path / f"nan.{fmt}"
    path.write_text(NAN_TEXT_FILES[fmt])
    with pytest.raises(jndmesh.InputError, match=r"vertex 1 has a non-finite coordinate"):
        mesh = Mesh.load(path)
        print("loaded vertices:", mesh.vertices.tolist(), "faces:", mesh.faces.tolist())


DEGENERATE_FACE_FILES = {
    "obj": SQUARE + "f 1 2 2\nf 1 2 3\nf 1 3 4\n",
    "off": "OFF\n4 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 1\n3 0 1 2\n3 0 2 3\n",
    "ply": ply_header(4, 3) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 1\n3 0 1 2\n3 0 2 3\n",
}


@pytest.mark.parametrize("fmt", DEGENERATE_FACE_FILES)
def test_face_repeating_a_vertex_in_a_file_is_rejected(tmp_path, fmt):
    """Same content, same error as Mesh(vertices, faces): a face (0, 1, 1) raises InputError; it is
    not silently dropped (which would renumber the faces after it)."""
    path = tmp_path / f"degenerate.{fmt}"
    path.write_text(DEGENERATE_FACE_FILES[fmt])
    with pytest.raises(jndmesh.InputError, match=r"face 0 \(0, 1, 1\) repeats a vertex"):
        mesh = Mesh.load(path)
        print("loaded faces:", mesh.faces.tolist())
