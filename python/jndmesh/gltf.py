"""glTF 2.0 and GLB, where compression users work: read every triangle primitive of the scene, with its
nodes' transforms, into one mesh; and write the scene back with its positions quantized at the lowest
level jndmesh finds invisible, as ``KHR_mesh_quantization`` (integer positions on the bounding cube's
grid, gltfpack's ``-vp``) or ``KHR_draco_mesh_compression`` (Draco), everything else kept.

Reading and writing use pygltflib (the ``gltf`` extra); Draco, DracoPy (the ``draco`` extra).

The level is searched on the scene as rendered: the primitives in world space (their nodes' transforms
applied), welded where positions coincide exactly (a UV seam's copies are one vertex for the model), and
S measured on the world positions the file decodes to (Eqs. 18-19, `visibility`). The quantization grid
is the cube around every primitive's positions in its own (mesh) space, one for the whole file, so that
one dequantization transform serves every mesh: it goes on a new child node that takes over each
node's mesh (the node's own transform, and its other children, unchanged)."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from ._files import atomic_write
from .extras import require
from .orientation import inward_checked, warn_if_inward
from .quantization import DEFAULT_SETTINGS, GLTFPACK_MAX_BITS, QuantizationGrid
from .scene import SceneLike
from .settings import JndSettings, resolve

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_TRIANGLES = 4
QUANTIZATION = "KHR_mesh_quantization"
DRACO = "KHR_draco_mesh_compression"
GLTF_SUFFIXES = (".glb", ".gltf")


def is_gltf(path) -> bool:
    return isinstance(path, (str, os.PathLike)) and Path(path).suffix.lower() in GLTF_SUFFIXES


@dataclass
class Primitive:
    """One triangle primitive as one node instances it: local positions and faces, the world matrix."""

    node: int
    mesh: int
    primitive: int
    matrix: np.ndarray  # (4, 4) world transform
    positions: np.ndarray  # (n, 3) float64, the mesh's own space
    faces: np.ndarray  # (m, 3) into positions


@dataclass
class GltfScene:
    """A glTF file as jndmesh sees it: ``mesh`` (world space, welded), how its vertices come from the
    primitives, and the parsed file (``gltf``, ``blob``) for writing it back."""

    path: Path
    gltf: object
    blob: bytes
    primitives: List[Primitive]
    mesh: _core.Mesh
    first: np.ndarray = field(repr=False)  # per welded vertex: its first copy among the stacked primitives' vertices

    def world(self, local: Sequence[np.ndarray]) -> np.ndarray:
        """The welded world positions of per-primitive local positions (as ``primitives``)."""
        stacked = np.concatenate([_apply(p.matrix, x) for p, x in zip(self.primitives, local)])
        return stacked[self.first]


def _apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def _node_matrix(node) -> np.ndarray:
    if node.matrix is not None:
        return np.asarray(node.matrix, dtype=np.float64).reshape(4, 4).T  # column-major
    T, S = np.eye(4), np.eye(4)
    if node.translation is not None:
        T[:3, 3] = node.translation
    if node.scale is not None:
        S[:3, :3] = np.diag(node.scale)
    R = np.eye(4)
    if node.rotation is not None:
        x, y, z, w = node.rotation
        R[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return T @ R @ S


def _accessor(g, blob: bytes, index: int) -> np.ndarray:
    """Accessor ``index`` as an array (normalized integers as floats, glTF 2.0 §3.11)."""
    a = g.accessors[index]
    if a.sparse is not None:
        raise _core.InputError(f"glTF accessor {index}: sparse accessors are not supported")
    if a.bufferView is None:
        raise _core.InputError(f"glTF accessor {index} has no data (Draco-compressed input is not supported)")
    dtype = np.dtype(_COMPONENTS[a.componentType]).newbyteorder("<")
    width = _WIDTH[a.type]
    view = g.bufferViews[a.bufferView]
    start = (view.byteOffset or 0) + (a.byteOffset or 0)
    stride = view.byteStride or dtype.itemsize * width
    need = start + stride * (a.count - 1) + dtype.itemsize * width if a.count else start
    if need > (view.byteOffset or 0) + view.byteLength or need > len(blob):
        raise _core.InputError(f"glTF accessor {index} reaches past its buffer view")
    raw = np.frombuffer(blob, dtype=np.uint8, count=max(0, need - start), offset=start)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(a.count, dtype.itemsize * width), strides=(stride, 1))
    out = np.ascontiguousarray(rows).view(dtype).reshape(a.count, width).astype(np.float64 if dtype.kind == "f" or a.normalized else np.int64)
    if a.normalized and dtype.kind in "iu":
        top = float(np.iinfo(dtype).max)
        out = np.maximum(out / top, -1.0)
    return out


def load_gltf(path: Union[str, os.PathLike]) -> GltfScene:
    """Every triangle primitive of ``path``'s scene (its default scene, else every root node), with the
    nodes' transforms, welded into one world-space mesh (unwelded where welding would make a face
    degenerate or an edge non-manifold, as in a coarsely quantized file). MeshIOError for unreadable files, InputError for
    what is not supported (sparse accessors, Draco or meshopt input, morph targets)."""
    require("gltf", "glTF input")
    import pygltflib

    path = Path(path)
    try:
        with warnings.catch_warnings():  # its complaints about a file become the error below
            warnings.simplefilter("ignore")
            g = pygltflib.GLTF2().load(str(path))
    except Exception as exc:  # pygltflib raises whatever its parser meets
        raise _core.MeshIOError(f"{str(path)!r}: not a readable glTF/GLB file ({type(exc).__name__}: {exc})") from None
    if g is None:
        raise _core.MeshIOError(f"{str(path)!r}: not a readable glTF/GLB file")
    for ext in g.extensionsRequired or []:
        if ext not in (QUANTIZATION,):
            raise _core.InputError(f"{str(path)!r}: glTF extension {ext} is required and not supported")
    if len(g.buffers) > 1:
        raise _core.InputError(f"{str(path)!r}: glTF files with several buffers are not supported")
    if g.buffers and g.buffers[0].uri is not None:
        g.convert_buffers(pygltflib.BufferFormat.BINARYBLOB)
    blob = g.binary_blob() or b""
    scene = g.scenes[g.scene or 0] if g.scenes else None
    roots = scene.nodes if scene is not None else [i for i in range(len(g.nodes))
                                                     if not any(i in (n.children or []) for n in g.nodes)]
    primitives: List[Primitive] = []

    def visit(i: int, parent: np.ndarray, depth: int):
        if depth > 256:
            raise _core.InputError(f"{str(path)!r}: node hierarchy too deep (a cycle?)")
        node = g.nodes[i]
        M = parent @ _node_matrix(node)
        if node.mesh is not None:
            for k, prim in enumerate(g.meshes[node.mesh].primitives):
                if (prim.mode if prim.mode is not None else _TRIANGLES) != _TRIANGLES:
                    continue  # points, lines, strips and fans are not triangle meshes for the model
                if prim.targets:
                    raise _core.InputError(f"{str(path)!r}: mesh {node.mesh} has morph targets (not supported)")
                if prim.attributes.POSITION is None:
                    continue
                P = _accessor(g, blob, prim.attributes.POSITION).astype(np.float64)
                n = len(P)
                idx = (_accessor(g, blob, prim.indices).reshape(-1) if prim.indices is not None
                       else np.arange(n, dtype=np.int64))
                if len(idx) % 3 or (idx.size and (idx.min() < 0 or idx.max() >= n)):
                    raise _core.InputError(f"{str(path)!r}: mesh {node.mesh} primitive {k} has bad indices")
                primitives.append(Primitive(i, node.mesh, k, M, P, idx.reshape(-1, 3)))
        for c in node.children or []:
            visit(c, M, depth + 1)

    for r in roots:
        visit(r, np.eye(4), 0)
    if not primitives:
        raise _core.InputError(f"{str(path)!r}: the glTF scene has no triangle primitive")
    stacked = np.concatenate([_apply(p.matrix, p.positions) for p in primitives])
    offsets = np.cumsum([0] + [len(p.positions) for p in primitives])
    faces = np.concatenate([p.faces + o for p, o in zip(primitives, offsets)])
    welded, first, inverse = np.unique(stacked, axis=0, return_index=True, return_inverse=True)
    try:
        mesh = _core.Mesh(welded, inverse.reshape(-1)[faces].astype(np.int32))
    except _core.InputError:
        # Welding made a face repeat a vertex or an edge non-manifold (a quantized file's grid merges
        # nearby vertices): the primitives' own vertices then, unwelded (Mesh checks those as given).
        first = np.arange(len(stacked))
        mesh = _core.Mesh(stacked, faces.astype(np.int32))
    return GltfScene(path, g, blob, primitives, mesh, first)


def read_gltf(path: Union[str, os.PathLike]) -> _core.Mesh:
    """The world-space mesh of a glTF/GLB file (see :func:`load_gltf`)."""
    return load_gltf(path).mesh


def position_grid(scene: GltfScene) -> QuantizationGrid:
    """The cube around every primitive's positions in its mesh's own space (one grid for the file)."""
    P = np.concatenate([p.positions for p in scene.primitives])
    lo, hi = P.min(axis=0), P.max(axis=0)
    side = float(np.max(hi - lo))
    return QuantizationGrid(lo, side if side > 0 else 1.0)


@dataclass
class GltfQuantization:
    """``out`` written at ``bits`` (S = ``score``; ``scores`` of every level tried), ``extension`` used,
    ``size`` bytes against the input's ``original_size``; ``decoded``: the welded world positions the output
    decodes to."""

    path: Path
    out: Path
    bits: int
    score: float
    scores: Dict[int, float]
    extension: str
    size: int
    original_size: int
    decoded: np.ndarray = field(repr=False)


def _codes(grid: QuantizationGrid, P: np.ndarray, bits: int) -> np.ndarray:
    """Integer grid codes (the rounding of QuantizationGrid.quantize)."""
    return np.floor((P - grid.origin) / grid.step(bits) + 0.5).astype(np.int64)


def _draco_primitive(p: Primitive, bits: int, level: int):
    import DracoPy

    data = DracoPy.encode(p.positions.astype(np.float32), p.faces.astype(np.uint32), quantization_bits=bits,
                          compression_level=level, preserve_order=True)
    decoded = DracoPy.decode(data)
    points = np.asarray(decoded.points, dtype=np.float64).reshape(-1, 3)
    if points.shape != p.positions.shape or not np.array_equal(np.asarray(decoded.faces).reshape(-1, 3), p.faces):
        raise _core.Error("Draco reordered the vertices despite preserve_order: cannot keep the other attributes")
    return data, points


def quantize_gltf(
    path: Union[str, os.PathLike],
    out: Union[str, os.PathLike],
    scene: SceneLike = None,
    draco: bool = False,
    bits: Optional[int] = None,
    levels: Sequence[int] = range(6, GLTFPACK_MAX_BITS + 1),
    settings: Optional[JndSettings] = None,
    p: float = 2.0,
    compression_level: int = 7,
    progress=None,
    **conveniences,
) -> GltfQuantization:
    """Write ``path``'s scene to ``out`` (.glb or .gltf) with its positions quantized at the lowest level
    of ``levels`` whose decoded positions are invisible (S <= 1; or at ``bits``): as KHR_mesh_quantization
    (levels up to 16 bits: unsigned 16-bit positions), or with ``draco=True`` as KHR_draco_mesh_compression
    (Draco's own grid per primitive, S measured on what it decodes). ``settings``: the JND's (default
    select_quantization's, ``DEFAULT_SETTINGS``), or its fields as keywords."""
    require("gltf", "glTF output")
    if draco:
        require("draco", "Draco-compressed glTF")
    from .visibility import visibility

    settings = resolve(settings, DEFAULT_SETTINGS, **conveniences)
    out = Path(out)
    if out.suffix.lower() not in GLTF_SUFFIXES:
        raise _core.InputError(f"out must end in .glb or .gltf, got {str(out)!r}")
    top = 30 if draco else GLTFPACK_MAX_BITS
    levels = sorted({int(b) for b in ([bits] if bits is not None else levels)})
    if not levels or levels[0] < 1 or levels[-1] > top:
        raise _core.InputError(f"levels must lie in [1, {top}] bits{'' if draco else ' (16-bit positions)'}, got {levels}")
    gs = load_gltf(path)
    _check_rewritable(gs)
    warn_if_inward(gs.mesh, "quantize_gltf", settings)
    grid = position_grid(gs)
    decoded_at: Dict[int, tuple] = {}

    def decode(b: int):
        if b not in decoded_at:
            if draco:
                parts = [_draco_primitive(q, b, compression_level) for q in gs.primitives]
                decoded_at[b] = ([d for d, _ in parts], [x for _, x in parts])
            else:
                decoded_at[b] = (None, [grid.origin + _codes(grid, q.positions, b) * grid.step(b) for q in gs.primitives])
        return decoded_at[b]

    scores: Dict[int, float] = {}

    def score(b: int) -> float:
        if b not in scores:
            world = gs.world(decode(b)[1])
            with inward_checked():  # warned once, above
                scores[b] = visibility(gs.mesh, world, scene, p=p, settings=settings, probabilities=False,
                                       progress=progress).score
        return scores[b]

    # The lowest invisible level, by bisection (S falls as the grid gets finer).
    lo, hi = -1, len(levels) - 1
    if score(levels[hi]) > 1.0 and bits is None:
        raise _core.Error(f"no quantization level in {levels[0]}..{levels[-1]} bits is invisible "
                          f"(S = {scores[levels[-1]]:.3g} at {levels[-1]} bits)")
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if score(levels[mid]) <= 1.0:
            hi = mid
        else:
            lo = mid
    chosen = levels[hi]
    data, local = decode(chosen)
    blob = _write(gs, grid, chosen, out, draco, data, local)
    original = Path(path).stat().st_size
    return GltfQuantization(Path(path), out, chosen, scores[chosen], dict(sorted(scores.items())),
                            DRACO if draco else QUANTIZATION, len(blob), original, gs.world(local))


def _check_rewritable(gs: GltfScene) -> None:
    """Every primitive of every instanced mesh is one of the triangle primitives read: the output rewrites
    their positions (and moves the meshes under a dequantizing node), which would corrupt or rescale the
    others (points, lines, strips sharing a mesh)."""
    g = gs.gltf
    read = {(p.mesh, p.primitive) for p in gs.primitives}
    for node in g.nodes:
        if node.mesh is not None and any((node.mesh, k) not in read for k in range(len(g.meshes[node.mesh].primitives))):
            raise _core.InputError(f"glTF mesh {node.mesh} also has primitives that are not triangles (points, lines, "
                                   "strips): rewriting its positions would change them; not supported")


def _write(gs: GltfScene, grid: QuantizationGrid, bits: int, out: Path, draco: bool, draco_data, draco_local) -> bytes:
    """The file with its POSITION accessors (and, for Draco, indices) replaced; returns what was written."""
    import pygltflib

    g = gs.gltf
    blob = gs.blob
    replaced: Dict[int, int] = {}  # POSITION accessor -> first primitive instance that uses it
    for k, p in enumerate(gs.primitives):
        replaced.setdefault(g.meshes[p.mesh].primitives[p.primitive].attributes.POSITION, k)
    draco_index: Dict[int, int] = {}  # indices accessor compressed with its primitive
    if draco:
        for p in gs.primitives:
            prim = g.meshes[p.mesh].primitives[p.primitive]
            if prim.indices is not None:
                draco_index[prim.indices] = 1
    # Buffer views still read by an accessor that stays, or by an image: copied, in order, re-aligned.
    dropped = set(replaced) | set(draco_index)
    keep = sorted({a.bufferView for i, a in enumerate(g.accessors) if i not in dropped and a.bufferView is not None}
                  | {im.bufferView for im in (g.images or []) if im.bufferView is not None})
    parts: List[bytes] = []
    size = 0

    def add(data: bytes) -> int:
        nonlocal size
        pad = (-size) % 4
        parts.append(b"\0" * pad)
        size += pad
        offset = size
        parts.append(data)
        size += len(data)
        return offset

    views: List[pygltflib.BufferView] = []
    remap: Dict[int, int] = {}
    for v in keep:
        old = g.bufferViews[v]
        start = old.byteOffset or 0
        remap[v] = len(views)
        views.append(pygltflib.BufferView(buffer=0, byteOffset=add(blob[start:start + old.byteLength]),
                                          byteLength=old.byteLength, byteStride=old.byteStride, target=old.target,
                                          name=old.name))
    for i, a in enumerate(g.accessors):
        if i not in dropped and a.bufferView is not None:
            a.bufferView = remap[a.bufferView]
    for im in g.images or []:
        if im.bufferView is not None:
            im.bufferView = remap[im.bufferView]
    done_meshes = set()
    for acc, k in replaced.items():
        p = gs.primitives[k]
        a = g.accessors[acc]
        if draco:
            continue
        q = _codes(grid, p.positions, bits).astype(np.uint16)
        rows = np.zeros((len(q), 4), dtype="<u2")  # 8-byte stride: vertex attributes align to 4 bytes
        rows[:, :3] = q
        views.append(pygltflib.BufferView(buffer=0, byteOffset=add(rows.tobytes()), byteLength=rows.nbytes,
                                          byteStride=8, target=34962))
        g.accessors[acc] = pygltflib.Accessor(bufferView=len(views) - 1, byteOffset=0, componentType=5123,
                                              normalized=False, count=len(q), type="VEC3",
                                              min=[int(x) for x in q.min(axis=0)], max=[int(x) for x in q.max(axis=0)],
                                              name=a.name)
    if draco:
        for k, p in enumerate(gs.primitives):
            prim = g.meshes[p.mesh].primitives[p.primitive]
            if (p.mesh, p.primitive) in done_meshes:
                continue
            done_meshes.add((p.mesh, p.primitive))
            views.append(pygltflib.BufferView(buffer=0, byteOffset=add(draco_data[k]), byteLength=len(draco_data[k])))
            prim.extensions = dict(prim.extensions or {})
            prim.extensions[DRACO] = {"bufferView": len(views) - 1, "attributes": {"POSITION": 0}}
            for acc in [prim.attributes.POSITION] + ([prim.indices] if prim.indices is not None else []):
                g.accessors[acc].bufferView = None
                g.accessors[acc].byteOffset = None
            decoded = draco_local[k].astype(np.float32)  # POSITION's bounds are the decoded positions'
            g.accessors[prim.attributes.POSITION].min = [float(x) for x in decoded.min(axis=0)]
            g.accessors[prim.attributes.POSITION].max = [float(x) for x in decoded.max(axis=0)]
        if any(prim.indices is None for m in g.meshes for prim in m.primitives if DRACO in (prim.extensions or {})):
            raise _core.InputError("Draco compression needs indexed primitives")
    else:
        # One dequantization for every mesh: a child node with the grid's origin and step takes each mesh.
        step = grid.step(bits)
        for i, node in enumerate(list(g.nodes)):
            if node.mesh is None:
                continue
            if node.skin is not None:
                raise _core.InputError(f"node {i} is skinned: its mesh cannot move to a child node")
            g.nodes.append(pygltflib.Node(mesh=node.mesh, translation=[float(x) for x in grid.origin],
                                          scale=[step, step, step], name=f"{node.name or i}:dequantize"))
            node.mesh = None
            node.children = list(node.children or []) + [len(g.nodes) - 1]
    g.bufferViews = views
    ext = DRACO if draco else QUANTIZATION
    g.extensionsUsed = sorted(set(g.extensionsUsed or []) | {ext})
    g.extensionsRequired = sorted(set(g.extensionsRequired or []) | {ext})
    data = b"".join(parts)
    data += b"\0" * ((-len(data)) % 4)
    g.buffers = [pygltflib.Buffer(byteLength=len(data))]
    g.set_binary_blob(data)
    if out.suffix.lower() == ".glb":
        payload = b"".join(g.save_to_bytes())
        atomic_write(out, lambda tmp: tmp.write_bytes(payload))
    else:
        g.convert_buffers(pygltflib.BufferFormat.DATAURI)
        text = g.to_json()
        atomic_write(out, lambda tmp: tmp.write_text(text))
        payload = text.encode()
    return payload


__all__ = ["GltfQuantization", "GltfScene", "Primitive", "is_gltf", "load_gltf", "position_grid", "quantize_gltf",
           "read_gltf"]
