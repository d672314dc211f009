"""glTF / GLB (jndmesh.gltf): the scene read with its node transforms, and the compression path, checked
with readers that are not jndmesh's: trimesh loads the KHR_mesh_quantization output (its integer
positions through the dequantizing node), the JSON and binary chunks are parsed here by hand, and Draco's
own decoder (DracoPy) reads the KHR_draco_mesh_compression output. The chosen level is invisible on the
decoded positions (S <= 1) and the level below it is not (S > 1)."""

from __future__ import annotations

import json
import struct
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import jndmesh
from jndmesh import gltf

pytest.importorskip("pygltflib")


def glb_parts(path):
    data = open(path, "rb").read()
    assert data[:4] == b"glTF"
    n = struct.unpack("<I", data[12:16])[0]
    doc = json.loads(data[20:20 + n])
    blob = data[20 + n + 8:]
    return doc, blob


def raw_accessor(doc, blob, i):
    a = doc["accessors"][i]
    v = doc["bufferViews"][a["bufferView"]]
    dt = {5123: "<u2", 5125: "<u4", 5126: "<f4"}[a["componentType"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[a["type"]]
    item = np.dtype(dt).itemsize * width
    stride = v.get("byteStride", item)
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    rows = [np.frombuffer(blob, dtype=dt, count=width, offset=start + k * stride) for k in range(a["count"])]
    return np.array(rows)


def trs(node):
    M = np.eye(4)
    if "matrix" in node:
        return np.array(node["matrix"]).reshape(4, 4).T
    T, R, S = np.eye(4), np.eye(4), np.eye(4)
    T[:3, 3] = node.get("translation", [0, 0, 0])
    S[:3, :3] = np.diag(node.get("scale", [1, 1, 1]))
    if "rotation" in node:
        x, y, z, w = node["rotation"]
        R[:3, :3] = trimesh.transformations.quaternion_matrix([w, x, y, z])[:3, :3]
    return M @ T @ R @ S


@pytest.fixture(scope="module")
def spot_glb(tmp_path_factory):
    """The sample mesh with its normals, one node rotated and translated (trimesh writes it)."""
    m = jndmesh.data.sample_mesh()
    tm = trimesh.Trimesh(np.array(m.vertices), np.array(m.faces), vertex_normals=np.array(m.vertex_normals),
                         process=False)
    scene = trimesh.Scene()
    T = trimesh.transformations.rotation_matrix(0.3, [0, 1, 0])
    T[:3, 3] = [0.5, -0.2, 0.1]
    scene.add_geometry(tm, transform=T)
    path = tmp_path_factory.mktemp("gltf") / "spot.glb"
    scene.export(path)
    return path, T


def test_read_applies_the_node_transforms_and_welds(spot_glb, tmp_path):
    path, T = spot_glb
    m = jndmesh.data.sample_mesh()
    g = gltf.read_gltf(path)
    expected = np.asarray(m.vertices) @ T[:3, :3].T + T[:3, 3]
    assert g.n_vertices == m.n_vertices and g.n_faces == m.n_faces
    np.testing.assert_allclose(np.sort(np.asarray(g.vertices), axis=0), np.sort(expected, axis=0), atol=1e-6)
    # Two instances of one mesh, one of them scaled: both in the world mesh.
    scene = trimesh.Scene()
    tm = trimesh.Trimesh(np.array(m.vertices), np.array(m.faces), process=False)
    scene.add_geometry(tm, node_name="a", geom_name="spot")
    S = np.diag([2.0, 2.0, 2.0, 1.0])
    S[:3, 3] = [3, 0, 0]
    scene.add_geometry(tm, node_name="b", geom_name="spot", transform=S)
    two = tmp_path / "two.glb"
    scene.export(two)
    both = gltf.read_gltf(two)
    assert both.n_vertices == 2 * m.n_vertices and both.n_faces == 2 * m.n_faces
    assert np.isclose(np.asarray(both.vertices)[:, 0].max(), 3 + 2 * np.asarray(m.vertices)[:, 0].max())
    # Every entry point takes the path.
    assert jndmesh.analyze(two).contrast.shape == (2 * m.n_faces,)


def decoded_world_trimesh(out):
    """The output as trimesh decodes it: world positions in the primitive's vertex order."""
    s = trimesh.load(out, force="scene", process=False)
    (name,) = list(s.geometry)
    node = s.graph.geometry_nodes[name][0]
    M, _ = s.graph[node]
    V = np.asarray(s.geometry[name].vertices, dtype=np.float64)
    return V @ M[:3, :3].T + M[:3, 3]


def test_khr_mesh_quantization_output_is_invisible_and_one_bit_less_is_not(spot_glb, tmp_path):
    path, _ = spot_glb
    out = tmp_path / "spot.q.glb"
    q = gltf.quantize_gltf(path, out)
    doc, blob = glb_parts(out)
    assert "KHR_mesh_quantization" in doc["extensionsUsed"] and "KHR_mesh_quantization" in doc["extensionsRequired"]
    prim = doc["meshes"][0]["primitives"][0]
    pos = doc["accessors"][prim["attributes"]["POSITION"]]
    assert pos["componentType"] == 5123 and pos["type"] == "VEC3" and not pos.get("normalized", False)
    assert doc["bufferViews"][pos["bufferView"]]["byteStride"] == 8
    codes = raw_accessor(doc, blob, prim["attributes"]["POSITION"])
    assert codes.max() <= (1 << q.bits) - 1 and pos["max"] == codes.max(axis=0).tolist()
    # The other attributes are kept as they were.
    din, bin_ = glb_parts(path)
    pin = din["meshes"][0]["primitives"][0]
    np.testing.assert_array_equal(raw_accessor(doc, blob, prim["attributes"]["NORMAL"]),
                                  raw_accessor(din, bin_, pin["attributes"]["NORMAL"]))
    np.testing.assert_array_equal(raw_accessor(doc, blob, prim["indices"]).reshape(-1),
                                  raw_accessor(din, bin_, pin["indices"]).reshape(-1))
    # S on the positions trimesh decodes (through the dequantizing child node).
    gs = gltf.load_gltf(path)
    decoded = decoded_world_trimesh(out)[gs.first]
    np.testing.assert_allclose(decoded, q.decoded, atol=1e-6 * gs.mesh.diagonal)
    s = jndmesh.visibility(gs.mesh, decoded, settings=jndmesh.quantization.DEFAULT_SETTINGS, probabilities=False).score
    assert s <= 1.0 and q.score <= 1.0
    below = tmp_path / "below.glb"
    gltf.quantize_gltf(path, below, bits=q.bits - 1)
    s_below = jndmesh.visibility(gs.mesh, decoded_world_trimesh(below)[gs.first],
                                 settings=jndmesh.quantization.DEFAULT_SETTINGS, probabilities=False).score
    assert s_below > 1.0
    assert q.size < q.original_size


def test_draco_output_decodes_with_dracos_own_decoder(spot_glb, tmp_path):
    DracoPy = pytest.importorskip("DracoPy")
    path, T = spot_glb
    out = tmp_path / "spot.d.glb"
    q = gltf.quantize_gltf(path, out, draco=True, levels=range(6, 21))
    doc, blob = glb_parts(out)
    assert "KHR_draco_mesh_compression" in doc["extensionsRequired"]
    prim = doc["meshes"][0]["primitives"][0]
    ext = prim["extensions"]["KHR_draco_mesh_compression"]
    assert "bufferView" not in doc["accessors"][prim["attributes"]["POSITION"]]
    view = doc["bufferViews"][ext["bufferView"]]
    draco = DracoPy.decode(blob[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]])
    local = np.asarray(draco.points, dtype=np.float64).reshape(-1, 3)
    node = next(n for n in doc["nodes"] if n.get("mesh") == 0)
    world = local @ trs(node)[:3, :3].T + trs(node)[:3, 3]
    gs = gltf.load_gltf(path)
    s = jndmesh.visibility(gs.mesh, world[gs.first], settings=jndmesh.quantization.DEFAULT_SETTINGS,
                           probabilities=False).score
    assert s <= 1.0 and abs(s - q.score) < 1e-6
    assert q.scores[q.bits - 1] > 1.0  # the level below, measured on its own decoding
    assert q.size < 0.6 * q.original_size


def test_command_line_and_errors(spot_glb, tmp_path):
    path, _ = spot_glb
    out = tmp_path / "cli.glb"
    proc = subprocess.run([sys.executable, "-m", "jndmesh", "quantize", str(path), "--out", str(out), "--json"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["extension"] == "KHR_mesh_quantization" and info["bytes"] == out.stat().st_size
    assert info["score"] <= 1.0 and info["scores"][str(info["bits"] - 1)] > 1.0
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF not really")
    with pytest.raises(jndmesh.MeshIOError):
        gltf.read_gltf(bad)
    with pytest.raises(jndmesh.InputError, match=".glb or .gltf"):
        gltf.quantize_gltf(path, tmp_path / "x.ply")
    with pytest.raises(jndmesh.InputError, match="16-bit"):
        gltf.quantize_gltf(path, tmp_path / "x.glb", bits=20)
    assert not (tmp_path / "x.glb").exists()


def test_a_mesh_with_other_primitives_is_refused_not_rescaled(spot_glb, tmp_path):
    """A line primitive beside the triangles is not quantized: moving its mesh under the dequantizing node
    would scale it, so the output is refused (and nothing written)."""
    import pygltflib

    path, _ = spot_glb
    g = pygltflib.GLTF2().load(str(path))
    prim = g.meshes[0].primitives[0]
    g.meshes[0].primitives.append(pygltflib.Primitive(attributes=pygltflib.Attributes(POSITION=prim.attributes.POSITION),
                                                      mode=1))  # LINES over the same positions
    mixed = tmp_path / "mixed.glb"
    g.save(str(mixed))
    assert gltf.read_gltf(mixed).n_faces == jndmesh.data.sample_mesh().n_faces  # the lines are not faces
    with pytest.raises(jndmesh.InputError, match="not triangles"):
        gltf.quantize_gltf(mixed, tmp_path / "out.glb", bits=10)
    assert not (tmp_path / "out.glb").exists()


def test_a_coarsely_quantized_file_reads_back(spot_glb, tmp_path):
    """At 8 bits the grid merges nearby vertices: welding them would make faces repeat a vertex, so the
    primitives' own vertices are kept; reading a .gltf (JSON, embedded buffer) output works the same."""
    path, _ = spot_glb
    for name in ("q8.glb", "q8.gltf"):
        q = gltf.quantize_gltf(path, tmp_path / name, bits=8)
        back = gltf.load_gltf(tmp_path / name)
        assert back.mesh.n_faces == jndmesh.data.sample_mesh().n_faces
        np.testing.assert_allclose(np.sort(np.asarray(back.mesh.vertices), axis=0), np.sort(q.decoded, axis=0),
                                   atol=1e-6 * back.mesh.diagonal)
