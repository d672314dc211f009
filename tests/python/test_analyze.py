"""Per-face and per-edge analysis (MODEL_NOTES §3, §5, §6, §8) against independent NumPy
implementations: the viewing geometry and spatial frequency of the pattern between the brightest and
darkest points, its scaling laws (viewer distance, mesh density) and clamps, visual regularity
(neighbour contrasts, breadth-first neighbourhood of radius R united with the vertex ring, minimum-norm
least squares), the threshold chain, the flat-shaded predecessor's per-edge model, thread-count
independence and degenerate input."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
import trimesh

import jndmesh

REAL = ["sample", "bimba_2502.ply", "lion_vase_2502.ply"]

# model constants, from MODEL_NOTES (not read from the library)
A0, A1, B0, B1, C = 125.42, 0.09, 0.343, 0.17, 0.19
K1, K2, BEXP, GAMMA, DELTA, BETA, EPS = 0.015, 392.5, 4.0, 0.63, -0.23, -0.12, -3.5


# --------------------------------------------------------------------------------------------------
# independent reference implementations
# --------------------------------------------------------------------------------------------------


def unit(a):
    a = np.asarray(a, dtype=np.float64)
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    return np.divide(a, n, out=np.zeros_like(a), where=n > 0)


def my_view(mesh, *, width=1600, height=1200, diagonal_in=20.0, distance_cm=50.0, camera=None, fov_deg=60.0,
            viewport=None, f_min=0.5):
    """MODEL_NOTES §3 viewing geometry, by hand."""
    lo, hi = np.asarray(mesh.bounds)
    D = float(np.linalg.norm(hi - lo))
    cam = 0.5 * (lo + hi) + np.array([0.0, 0.0, D]) if camera is None else np.asarray(camera, float)
    ppcm = math.hypot(width, height) / (diagonal_in * 2.54)
    d1 = distance_cm * math.tan(math.radians(1.0))
    ppd = d1 * ppcm
    return dict(camera_position=cam, tan_half_fov=math.tan(math.radians(fov_deg) / 2),
                viewport_height_px=float(viewport or height), ppcm=ppcm, d_1deg=d1, ppd=ppd, f_min=f_min,
                f_nyquist=ppd / 2)


def my_frequency(xa, xb, view, clamp=True):
    """f of the pattern from xa to xb (rows): seen face-on at the distance of its midpoint."""
    s = np.linalg.norm(xa - xb, axis=1)
    d_c = np.linalg.norm(view["camera_position"] - 0.5 * (xa + xb), axis=1)
    dpp = 2.0 * d_c * view["tan_half_fov"] / view["viewport_height_px"]
    n_px = s / dpp
    d_ph = n_px / view["ppcm"]
    with np.errstate(divide="ignore"):
        f = view["d_1deg"] / d_ph
    return np.clip(f, view["f_min"], view["f_nyquist"]) if clamp else f


def my_csf(f, l):
    A = A0 * (1.0 + 0.7 / l) ** (-A1)
    B = B0 * (1.0 + 100.0 / l) ** B1
    return A * f * np.exp(-B * f) * np.sqrt(1.0 + C * np.exp(B * f))


def my_threshold(c, f, l, r):
    S = my_csf(f, l)
    with np.errstate(divide="ignore"):
        lnr = np.where(r > 0, np.log(np.where(r > 0, r, 1.0)), -np.inf)
    s = (1 - DELTA) - (1 - GAMMA - DELTA) * np.exp(-(10.0 ** (BETA * (-lnr - EPS))))
    s = np.where(r > 0, s, GAMMA)
    return (1.0 + (K1 * (K2 * c * S) ** s) ** BEXP) ** (1.0 / BEXP) / S


def my_topology(F):
    """(edge adjacency as a list of neighbour lists, vertex -> faces lists) from F alone."""
    owner = {}
    for f, tri in enumerate(F.tolist()):
        for i in range(3):
            a, b = tri[i], tri[(i + 1) % 3]
            owner.setdefault((min(a, b), max(a, b)), []).append(f)
    adj = [[] for _ in range(len(F))]
    n_missing = np.zeros(len(F), dtype=int)
    for faces in owner.values():
        if len(faces) == 2:
            adj[faces[0]].append(faces[1])
            adj[faces[1]].append(faces[0])
    for f in range(len(F)):
        n_missing[f] = 3 - len(adj[f])
    vf = [[] for _ in range(int(F.max()) + 1)]
    for f, tri in enumerate(F.tolist()):
        for v in tri:
            vf[v].append(f)
    return adj, vf, owner


def my_regularity(mesh, contrast, view, freq=3.5, radius_scale=1.0, return_sizes=False, faces=None):
    """MODEL_NOTES §5, face by face: neighbour contrasts (descending, 0 for a boundary), BFS over
    edge adjacency entering faces whose centroid lies within R of F's centroid, united with every
    face sharing a vertex with F; minimum-norm least squares (numpy.linalg.lstsq); r = |c - c'|.
    The distance test is done up front for all centroids (the same set of faces as testing the
    distance on entry). ``faces``: evaluate only these faces."""
    V = np.asarray(mesh.vertices)
    F = np.asarray(mesh.faces, dtype=np.int64)
    c = np.asarray(contrast, dtype=np.float64)
    adj, vf, _ = my_topology(F)
    nc = np.zeros((len(F), 3))
    for f in range(len(F)):
        vals = sorted((c[g] for g in adj[f]), reverse=True)
        nc[f, : len(vals)] = vals
    cent = V[F].mean(axis=1)
    depth = np.linalg.norm(view["camera_position"] - cent, axis=1)
    R = radius_scale * (view["ppd"] / freq) * 2.0 * depth * view["tan_half_fov"] / view["viewport_height_px"]
    todo = range(len(F)) if faces is None else faces
    r = np.full(len(F), np.nan)
    sizes = np.zeros(len(F), dtype=int)
    ring_sizes = np.zeros(len(F), dtype=int)
    for f in todo:
        ball = np.linalg.norm(cent - cent[f], axis=1) <= R[f]
        seen = {f}
        queue = deque([f])
        while queue:
            g = queue.popleft()
            for h in adj[g]:
                if ball[h] and h not in seen:
                    seen.add(h)
                    queue.append(h)
        ring = set(vf[F[f, 0]]) | set(vf[F[f, 1]]) | set(vf[F[f, 2]])
        hood = sorted(seen | ring)
        sizes[f], ring_sizes[f] = len(hood), len(ring)
        x = np.linalg.lstsq(nc[hood], c[hood], rcond=None)[0]
        r[f] = abs(c[f] - x @ nc[f])
    if return_sizes:
        return r, sizes, ring_sizes
    return r


def lib_view(mesh, scene=None):
    v = jndmesh.view_geometry(mesh, scene)
    v["camera_position"] = np.asarray(v["camera_position"])
    return v


# --------------------------------------------------------------------------------------------------
# 6. viewing geometry and frequency
# --------------------------------------------------------------------------------------------------


def test_view_geometry_by_hand(sample_mesh):
    mine = my_view(sample_mesh)
    lib = lib_view(sample_mesh)
    for k in ("tan_half_fov", "viewport_height_px", "ppcm", "d_1deg", "ppd", "f_min", "f_nyquist"):
        assert lib[k] == pytest.approx(mine[k], rel=1e-14), k
    np.testing.assert_allclose(lib["camera_position"], mine["camera_position"], rtol=1e-14, atol=1e-14)
    # the paper's numbers: 2000 px over 50.8 cm, 50 cm viewer
    assert lib["ppcm"] == pytest.approx(2000 / 50.8, rel=1e-15)
    assert lib["d_1deg"] == pytest.approx(50 * math.tan(math.pi / 180), rel=1e-15)
    assert abs(lib["d_1deg"] - 50 * math.pi / 180) / lib["d_1deg"] < 2e-4  # the paper's approximation
    s = jndmesh.Scene(display=jndmesh.Display(width_px=1000, height_px=800, diagonal_in=15), viewer=jndmesh.Viewer(distance_cm=80),
                      camera=jndmesh.Camera(position=(1, 2, 9), fov_deg=35, viewport_height_px=700), f_min=0.8)
    mine = my_view(sample_mesh, width=1000, height=800, diagonal_in=15, distance_cm=80, camera=(1, 2, 9), fov_deg=35,
                   viewport=700, f_min=0.8)
    lib = lib_view(sample_mesh, s)
    for k in ("tan_half_fov", "viewport_height_px", "ppcm", "d_1deg", "ppd", "f_min", "f_nyquist"):
        assert lib[k] == pytest.approx(mine[k], rel=1e-14), k
    assert list(lib["camera_position"]) == [1.0, 2.0, 9.0]


SCENES = {
    "default": dict(scene={}, view={}),
    "custom camera": dict(
        scene=dict(camera=jndmesh.Camera(position=(0.3, -0.2, 2.2), fov_deg=40, viewport_height_px=900),
                   light=jndmesh.DirectionalLight(direction=(0.5, 0.3, 0.8))),
        view=dict(camera=(0.3, -0.2, 2.2), fov_deg=40, viewport=900)),
    "far viewer": dict(scene=dict(viewer=jndmesh.Viewer(distance_cm=120)), view=dict(distance_cm=120)),
}


@pytest.mark.parametrize("which", list(SCENES))
@pytest.mark.parametrize("name", REAL)
def test_frequency_from_brightest_and_darkest_points(real_mesh, name, which):
    mesh = real_mesh(name)
    cfg = SCENES[which]
    scene = jndmesh.Scene(**cfg["scene"])
    a = jndmesh.analyze(mesh, scene)
    view = my_view(mesh, **cfg["view"])
    f = my_frequency(np.asarray(a.brightest), np.asarray(a.darkest), view)
    lit = np.asarray(a.contrast) > 0
    assert lit.sum() > 100
    np.testing.assert_allclose(a.frequency[lit], f[lit], rtol=1e-12)
    assert np.all(np.isnan(a.frequency[~lit]))
    assert np.all(a.frequency[lit] >= view["f_min"]) and np.all(a.frequency[lit] <= view["f_nyquist"])


@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_frequency_with_point_light(real_mesh, name):
    mesh = real_mesh(name)
    lo, hi = mesh.bounds
    p = 0.5 * (lo + hi) + 1.5 * mesh.diagonal * unit([1.0, 1.0, 1.0])
    a = jndmesh.analyze(mesh, jndmesh.Scene(light=jndmesh.PointLight(position=tuple(p))))
    f = my_frequency(np.asarray(a.brightest), np.asarray(a.darkest), my_view(mesh))
    lit = np.asarray(a.contrast) > 0
    np.testing.assert_allclose(a.frequency[lit], f[lit], rtol=1e-12)


def test_doubling_viewer_distance_doubles_frequency(real_mesh):
    mesh = real_mesh("bimba_2502.ply")
    a1 = jndmesh.analyze(mesh, jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=50)))
    a2 = jndmesh.analyze(mesh, jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=100)))
    v1 = my_view(mesh)
    f1, f2 = np.asarray(a1.frequency), np.asarray(a2.frequency)
    inside = (f1 > v1["f_min"] * (1 + 1e-9)) & (f1 < v1["f_nyquist"] * (1 - 1e-9))
    assert inside.sum() > 1000
    np.testing.assert_allclose(f2[inside], 2.0 * f1[inside], rtol=1e-12)
    # the points do not depend on the viewer
    np.testing.assert_array_equal(a1.contrast, a2.contrast)
    # faces at f_min at 50 cm land on 2 f_min or on the clamp; Nyquist doubles with the distance
    assert lib_view(mesh, jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=100)))["f_nyquist"] == pytest.approx(2 * v1["f_nyquist"])


def test_doubling_mesh_density_doubles_frequency():
    """An icosphere and its 1-to-4 midpoint subdivision (re-projected to the sphere: same smooth
    surface, triangles half the size), fixed camera, oblique light: the median frequency of the lit,
    unclamped faces doubles. Measured ratio: ~2.0 (asserted within 5 %)."""
    cam = jndmesh.Camera(position=(0.0, 0.0, 4.0))
    light = jndmesh.DirectionalLight(direction=(0.4, 0.5, 0.77))
    scene = jndmesh.Scene(camera=cam, light=light)
    med = []
    for level in (4, 5):
        s = trimesh.creation.icosphere(subdivisions=level, radius=1.0)
        mesh = jndmesh.Mesh(np.asarray(s.vertices), np.asarray(s.faces))
        a = jndmesh.analyze(mesh, scene)
        v = lib_view(mesh, scene)
        f = np.asarray(a.frequency)
        ok = (np.asarray(a.contrast) > 0) & (f > v["f_min"] * 1.001) & (f < v["f_nyquist"] * 0.999)
        assert ok.mean() > 0.3
        med.append(float(np.median(f[ok])))
    ratio = med[1] / med[0]
    print(f"[density] median f: {med[0]:.4f} -> {med[1]:.4f} cpd, ratio {ratio:.4f}")
    assert ratio == pytest.approx(2.0, rel=0.05)


def test_frequency_clamps(real_mesh):
    """Far camera: patterns below two pixels are clamped to Nyquist = ppd / 2; near camera with a
    close viewer: big patterns clamped to f_min (default 0.5 cpd, and configurable)."""
    mesh = real_mesh("bimba_2502.ply")
    lo, hi = mesh.bounds
    centre, D = 0.5 * (lo + hi), mesh.diagonal
    cases = [
        (dict(camera=jndmesh.Camera(position=tuple(centre + [0, 0, 30 * D]))), dict(camera=centre + [0, 0, 30 * D]), "nyquist"),
        (dict(camera=jndmesh.Camera(position=tuple(centre + [0, 0, 0.7 * D])), viewer=jndmesh.Viewer(distance_cm=15)),
         dict(camera=centre + [0, 0, 0.7 * D], distance_cm=15), "low"),
        (dict(camera=jndmesh.Camera(position=tuple(centre + [0, 0, 0.7 * D])), viewer=jndmesh.Viewer(distance_cm=15), f_min=1.25),
         dict(camera=centre + [0, 0, 0.7 * D], distance_cm=15, f_min=1.25), "low"),
    ]
    for scene_kw, view_kw, which in cases:
        a = jndmesh.analyze(mesh, jndmesh.Scene(**scene_kw))
        view = my_view(mesh, **view_kw)
        lit = np.asarray(a.contrast) > 0
        raw = my_frequency(np.asarray(a.brightest), np.asarray(a.darkest), view, clamp=False)
        f = np.asarray(a.frequency)
        np.testing.assert_allclose(f[lit], np.clip(raw, view["f_min"], view["f_nyquist"])[lit], rtol=1e-12)
        if which == "nyquist":
            hit = lit & (raw > view["f_nyquist"])
            assert hit.sum() > 100
            assert np.all(f[hit] == pytest.approx(view["f_nyquist"], rel=1e-14))
        else:
            hit = lit & (raw < view["f_min"])
            assert hit.sum() > 100
            assert np.all(f[hit] == view["f_min"])
        assert np.all(f[lit] >= view["f_min"]) and np.all(f[lit] <= view["f_nyquist"] * (1 + 1e-15))


# --------------------------------------------------------------------------------------------------
# threshold chain
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_normalized_contrast_and_threshold(real_mesh, name):
    mesh = real_mesh(name)
    for scene in (jndmesh.Scene(), jndmesh.Scene(light=jndmesh.DirectionalLight(direction=(0.3, 0.6, 0.7), energy=0.4))):
        a = jndmesh.analyze(mesh, scene)
        l = a.global_luminance
        c, f, r = np.asarray(a.contrast), np.asarray(a.frequency), np.asarray(a.regularity)
        lit = c > 0
        np.testing.assert_allclose(a.normalized_contrast[lit], c[lit] * my_csf(f[lit], l), rtol=1e-12)
        assert np.all(a.normalized_contrast[~lit] == 0.0)
        np.testing.assert_allclose(a.contrast_threshold[lit], my_threshold(c[lit], f[lit], l, r[lit]), rtol=1e-10)
        assert np.all(np.isnan(a.contrast_threshold[~lit]))


# --------------------------------------------------------------------------------------------------
# 7. regularity
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("distance", [50.0, 200.0])
@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_regularity_matches_independent_implementation(real_mesh, name, distance):
    """My implementation of §5 applied to analyze's own contrast array, to 1e-9. At 200 cm the radius
    R (one cycle at 3.5 cpd: ppd / 3.5 pixels) is 4x larger and the BFS ball reaches beyond the
    vertex ring; the comparison also fails when R is off by a factor 2 (so it does test R)."""
    mesh = real_mesh(name)
    scene = jndmesh.Scene(viewer=jndmesh.Viewer(distance_cm=distance), light=jndmesh.DirectionalLight(direction=(0.4, 0.3, 0.87)))
    a = jndmesh.analyze(mesh, scene)
    view = my_view(mesh, distance_cm=distance)
    r, sizes, ring = my_regularity(mesh, a.contrast, view, return_sizes=True)
    err = np.abs(r - a.regularity)
    print(f"[{name}, {distance} cm] max |r - r_mine| = {err.max():.2e}; faces whose ball exceeds the ring: "
          f"{(sizes > ring).mean():.1%}; mean r = {r.mean():.4f}")
    assert err.max() <= 1e-9, f"face {err.argmax()}: r = {a.regularity[err.argmax()]!r}, mine {r[err.argmax()]!r}"
    assert not np.isnan(a.regularity).any() and np.all(a.regularity >= 0)
    if distance == 200.0:
        assert (sizes > ring).mean() > 0.2
        some = range(0, len(a.contrast), 4)
        for scale in (0.5, 2.0):
            wrong = my_regularity(mesh, a.contrast, view, radius_scale=scale, faces=some)
            assert np.nanmax(np.abs(wrong - a.regularity)) > 1e-6, f"R x {scale} not distinguished"


def test_regularity_uses_the_scene_regularity_frequency(sample_mesh):
    scene = jndmesh.Scene(regularity_frequency=1.0)
    a = jndmesh.analyze(sample_mesh, scene)
    view = my_view(sample_mesh)
    r = my_regularity(sample_mesh, a.contrast, view, freq=1.0)
    np.testing.assert_allclose(a.regularity, r, atol=1e-9)
    assert np.abs(r - my_regularity(sample_mesh, a.contrast, view)).max() > 1e-6


def zigzag_strip(n_ridges=4, rows=6, slope=0.6):
    """A corrugated strip z = triangle wave in x (ridges, mid-slope lines, valleys), extruded along
    y, with every column's diagonals mirrored across each ridge/valley line. Ridge and valley vertex
    normals are exactly +z (mirror-symmetric one-rings), mid-slope vertices (and the x-ends, at
    mid-slope lines) have the plane slope normals. Under l = +z every face has one vertex with
    n·l = 1 and one with n·l = cos(alpha): all faces share one non-zero contrast."""
    xs = np.arange(-1, 4 * n_ridges) * 0.5  # starts and ends at mid-slope lines (x = -0.5 mod 1)
    period = 2.0
    ph = np.mod(xs, period)
    z = np.where(ph <= 1.0, slope * (1.0 - ph), slope * (ph - 1.0))  # ridge at x = 0 mod 2, valley at 1 mod 2
    ys = np.linspace(0.0, 3.0, rows + 1)
    V = np.array([[x, y, zz] for x, zz in zip(xs, z) for y in ys])
    idx = np.arange(len(V)).reshape(len(xs), rows + 1)
    F = []
    for k in range(len(xs) - 1):
        for j in range(rows):
            a, b, c, d = idx[k, j], idx[k + 1, j], idx[k + 1, j + 1], idx[k, j + 1]
            if k % 2 == 0:
                F += [[a, b, d], [b, c, d]]  # diagonal b-d
            else:
                F += [[a, b, c], [a, c, d]]  # diagonal a-c (mirror image)
    return V, np.array(F)


def test_regularity_zero_for_constant_contrast():
    V, F = zigzag_strip()
    mesh = jndmesh.Mesh(V, F)
    a = jndmesh.analyze(mesh, jndmesh.Scene(camera=jndmesh.Camera(position=(3.5, 1.5, 6.0))))
    cos_alpha = 1.0 / math.sqrt(1.0 + 0.6**2)  # slope |dz/dx| = 0.6
    b = jndmesh.Display().black_luminance / 300.0
    c_expected = (1.0 - cos_alpha) / (1.0 + cos_alpha + 2 * b)
    np.testing.assert_allclose(a.contrast, c_expected, rtol=1e-12)
    # (c, c, c), (c, c, 0), (c, 0, 0) rows are all fitted exactly by x = (1, 0, 0): r = 0
    assert np.abs(a.regularity).max() <= 1e-12
    assert not np.isnan(a.regularity).any()


def test_regularity_zero_where_linearly_predictable():
    """Independent of geometry: my §5 implementation on a contrast field equal to a fixed linear
    combination of the sorted neighbour contrasts everywhere is exactly predictable (r = 0); this
    validates the reference on which the mesh comparison relies."""
    V, F = zigzag_strip()
    mesh = jndmesh.Mesh(V, F)
    view = my_view(mesh, camera=(3.5, 1.5, 6.0))
    c = np.full(len(F), 0.2)
    assert my_regularity(mesh, c, view).max() <= 1e-14


def test_regularity_grows_with_noise(real_mesh):
    """Uniform noise along the vertex normals, amplitude 0.25 and 1 mean edge length (seeded):
    the mean regularity rises (measured on bimba_2502: 0.031 -> ~0.037 -> ~0.066) and so does the
    median (0.0025 -> ~0.003 -> ~0.012)."""
    mesh = real_mesh("bimba_2502.ply")
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    rng = np.random.default_rng(1)
    edge = np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean()
    r0 = np.asarray(jndmesh.analyze(mesh).regularity)
    means, medians = [r0.mean()], [np.median(r0)]
    for amp in (0.25, 1.0):
        noisy = jndmesh.Mesh(V + rng.uniform(-amp, amp, (len(V), 1)) * edge * np.asarray(mesh.vertex_normals), F)
        r = np.asarray(jndmesh.analyze(noisy).regularity)
        means.append(r.mean())
        medians.append(np.median(r))
    print(f"[noise] mean r: {np.round(means, 4).tolist()}, median r: {np.round(medians, 4).tolist()}")
    assert means[0] < means[1] < means[2] and medians[0] < medians[1] < medians[2]
    assert means[2] > 1.5 * means[0] and medians[2] > 2.0 * medians[0]


# --------------------------------------------------------------------------------------------------
# 8. threads
# --------------------------------------------------------------------------------------------------


THREAD_SCENES = {
    "default": jndmesh.Scene(),
    "point": None,  # built per mesh
    "cell": jndmesh.Scene(shading="cell", light=jndmesh.DirectionalLight(direction=(0.2, 0.5, 0.84))),
    "gnomonic-far": jndmesh.Scene(method="gnomonic", viewer=jndmesh.Viewer(distance_cm=200)),
    "flat": jndmesh.Scene(shading="flat", light=jndmesh.DirectionalLight(direction=(0.3, 0.3, 0.9))),
}

FACE_FIELDS = ("contrast", "brightest", "darkest", "luminance_max", "luminance_min", "frequency", "regularity",
               "normalized_contrast", "contrast_threshold", "degenerate")
EDGE_FIELDS = ("edges", "faces", "contrast", "frequency", "normalized_contrast", "contrast_threshold")


@pytest.mark.parametrize("which", list(THREAD_SCENES))
def test_bit_identical_with_one_and_two_threads(real_mesh, restore_threads, which):
    mesh = real_mesh("bimba_2502.ply")
    scene = THREAD_SCENES[which]
    if scene is None:
        lo, hi = mesh.bounds
        scene = jndmesh.Scene(light=jndmesh.PointLight(position=tuple(0.5 * (lo + hi) + 0.8 * mesh.diagonal * unit([1, -1, 1]))))
    fields = EDGE_FIELDS if scene.shading == "flat" else FACE_FIELDS
    out = []
    for n in (1, 2):
        jndmesh.set_num_threads(n)
        if jndmesh.has_openmp():
            assert jndmesh.num_threads() == n
        a = jndmesh.analyze(mesh, scene)
        out.append({k: np.array(getattr(a, k)).tobytes() for k in fields})
    for k in fields:
        assert out[0][k] == out[1][k], k


# --------------------------------------------------------------------------------------------------
# 10. flat-shaded model (MODEL_NOTES §8)
# --------------------------------------------------------------------------------------------------


def my_flat(mesh, light, *, black=None, peak=300.0, view, point=None, energy=1.0, black_scaling="with_light"):
    """Per interior edge (sorted vertex pair): faces, contrast from face normals, frequency from the
    two opposite vertices, Sakrison CSF, Daly masking. ``black``: cd/m² (default: the default display's),
    shown as black x E (``black_scaling="with_light"``) or as it is ("fixed")."""
    if black is None:
        black = jndmesh.Display().black_luminance
    V = np.asarray(mesh.vertices)
    F = np.asarray(mesh.faces, dtype=np.int64)
    _, _, owner = my_topology(F)
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    nf = unit(cross)
    if point is None:
        Lf = np.broadcast_to(unit(light), nf.shape)
    else:
        Lf = unit(np.asarray(point) - V[F].mean(axis=1))
    Y = np.maximum(0.0, np.einsum("mk,mk->m", nf, Lf))
    edges = {}
    for (a, b), faces in owner.items():
        if len(faces) != 2:
            continue
        f1, f2 = faces
        o1 = [v for v in F[f1] if v not in (a, b)][0]
        o2 = [v for v in F[f2] if v not in (a, b)][0]
        edges[(a, b)] = (f1, f2, o1, o2)
    keys = sorted(edges)
    f1, f2, o1, o2 = (np.array([edges[k][i] for k in keys]) for i in range(4))
    bb = black / peak if black_scaling == "with_light" else black / (peak * energy)
    y1, y2 = Y[f1], Y[f2]
    den = y1 + y2 + 2 * bb
    c = np.divide(np.abs(y1 - y2), den, out=np.zeros_like(den), where=den > 0)
    f = my_frequency(V[o1], V[o2], view)
    S = (1 - (-15.13) + f / 0.0096) * np.exp(-(f**0.64))
    chat = c * S
    T = (1 + (0.0078 * (88.29 * chat) ** 1.0) ** 4.207) ** (1 / 4.207) / S
    return dict(keys=np.array(keys), faces=np.stack([f1, f2], 1), contrast=c, frequency=f, csf=S, normalized=chat,
                threshold=T)


def check_flat(e, ref):
    edges = np.sort(np.asarray(e.edges), axis=1)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    np.testing.assert_array_equal(edges[order], ref["keys"])
    faces = np.sort(np.asarray(e.faces)[order], axis=1)
    np.testing.assert_array_equal(faces, np.sort(ref["faces"], axis=1))
    c = np.asarray(e.contrast)[order]
    np.testing.assert_allclose(c, ref["contrast"], rtol=1e-12, atol=1e-13)
    lit = c > 1e-9
    assert lit.sum() > 100
    np.testing.assert_allclose(np.asarray(e.frequency)[order][lit], ref["frequency"][lit], rtol=1e-12)
    # c · csf(f): compared as c at the same tolerance (tiny contrasts of nearly coplanar faces are
    # differences of nearly equal cosines: their relative rounding is ~1e-16 / c)
    S = ref["csf"][lit]
    np.testing.assert_allclose(np.asarray(e.normalized_contrast)[order][lit] / S, ref["contrast"][lit], rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(np.asarray(e.normalized_contrast)[order][lit], ref["normalized"][lit], rtol=1e-9)
    np.testing.assert_allclose(np.asarray(e.contrast_threshold)[order][lit], ref["threshold"][lit], rtol=1e-12)
    zero = c == 0
    assert np.all(np.isnan(np.asarray(e.frequency)[order][zero]))
    assert np.all(np.isnan(np.asarray(e.contrast_threshold)[order][zero]))
    assert np.all(np.asarray(e.normalized_contrast)[order][zero] == 0)


@pytest.mark.parametrize("direction", [(0.0, 0.0, 1.0), (0.5, -0.4, 0.77)])
@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_flat_model_matches_independent_implementation(real_mesh, name, direction):
    mesh = real_mesh(name)
    e = jndmesh.analyze(mesh, jndmesh.Scene(shading="flat", light=jndmesh.DirectionalLight(direction=direction)))
    assert isinstance(e, jndmesh.EdgeAnalysis)
    ref = my_flat(mesh, direction, view=my_view(mesh))
    assert len(e) == len(ref["keys"]) == mesh.statistics()["edges"] - mesh.statistics()["boundary_edges"]
    check_flat(e, ref)
    # both lit: the notes' closed form |(n1 - n2)·l| / ((n1 + n2)·l) with b = 0
    e0 = jndmesh.analyze(mesh, jndmesh.Scene(shading="flat", display=jndmesh.Display(black_luminance=0.0),
                                             light=jndmesh.DirectionalLight(direction=direction)))
    ref0 = my_flat(mesh, direction, black=0.0, view=my_view(mesh))
    check_flat(e0, ref0)


def test_flat_model_with_point_light_at_centroids(real_mesh):
    """Documented in analyze.hpp: a point light is evaluated at each face's centroid."""
    mesh = real_mesh("bimba_2502.ply")
    lo, hi = mesh.bounds
    p = 0.5 * (lo + hi) + 2.0 * mesh.diagonal * unit([0.2, 1.0, 0.6])
    for scaling in ("with_light", "fixed"):
        e = jndmesh.analyze(mesh, jndmesh.Scene(shading="flat", light=jndmesh.PointLight(position=tuple(p)),
                                                display=jndmesh.Display(black_scaling=scaling)))
        assert e.effective_energy == pytest.approx(0.25, rel=1e-12)
        assert e.black_luminance == pytest.approx(0.5 if scaling == "with_light" else 2.0, rel=1e-12)
        check_flat(e, my_flat(mesh, None, point=p, energy=0.25, view=my_view(mesh), black_scaling=scaling))


# --------------------------------------------------------------------------------------------------
# degenerate input
# --------------------------------------------------------------------------------------------------


def zero_area_mesh():
    """Four faces around a zero-area face (0, 2, 1) whose vertices are collinear."""
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0.3], [1, -1, 0.3]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 4]])
    return V, F, [0]


def folded_mesh():
    """A small face (0, 1, 2) (normal +z) folded against a large one (1, 0, 3) (normal -z): the
    area-weighted normals of vertices 0 and 1 are -z, that of vertex 2 is +z. Face 0's normals are
    antipodal, not in any open hemisphere; N b vanishes inside it."""
    V = np.array([[0, 0, 0], [0.1, 0, 0], [0.05, 0.05, 0], [0.05, 3, 0]], float)
    F = np.array([[0, 1, 2], [1, 0, 3]])
    return V, F, [0]


def convex_tetrahedron():
    """A closed convex tetrahedron, apex above the base: every face has its vertex normals in an open
    hemisphere (the base's three normals all have z < 0): nothing degenerate."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.25, 0.25, 1.0]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return V, F, []


def not_in_open_hemisphere(N):
    """Per face: 0 lies in the convex hull of the three unit normals (no h with h·n_i > 0 for all i).
    With det N != 0 the normals are always in an open hemisphere (N^T h = 1 is solvable); with det N
    = 0 (coplanar with the origin) check whether 0 is in the planar triangle, via least squares
    barycentrics of the origin."""
    out = np.zeros(len(N), dtype=bool)
    for m, n in enumerate(N):
        if abs(np.linalg.det(n)) > 1e-12:
            continue
        A = np.vstack([n.T, np.ones(3)])
        w = np.linalg.lstsq(A, np.array([0.0, 0.0, 0.0, 1.0]), rcond=None)[0]
        out[m] = np.allclose(A @ w, [0, 0, 0, 1], atol=1e-12) and np.all(w >= -1e-12)
    return out


LIGHT_DIRS = ((0, 0, 1), (0.3, 0.2, 1), (1, 0, 0), (0, 0, -1), (0.2, -0.9, 0.1))


@pytest.mark.parametrize("make", [zero_area_mesh, folded_mesh, convex_tetrahedron])
def test_degenerate_faces_never_nan(make):
    """No NaN in contrast, luminances, regularity, points; frequency/threshold NaN exactly where
    c = 0; n_degenerate = number of flagged faces; faces whose normals are not in an open hemisphere
    are flagged (directional and point lights, smooth and cell shading)."""
    V, F, _ = make()
    mesh = jndmesh.Mesh(V, F)
    must = np.flatnonzero(not_in_open_hemisphere(np.asarray(mesh.vertex_normals)[F]))
    for direction in LIGHT_DIRS:
        for light in (jndmesh.DirectionalLight(direction=direction), jndmesh.PointLight(position=direction)):
            for shading in ("smooth", "cell"):
                a = jndmesh.analyze(mesh, jndmesh.Scene(light=light, shading=shading))
                for k in ("contrast", "luminance_max", "luminance_min", "regularity", "normalized_contrast",
                          "brightest", "darkest"):
                    assert not np.isnan(np.asarray(getattr(a, k))).any(), (k, direction, type(light).__name__)
                c = np.asarray(a.contrast)
                assert np.all((c >= 0) & (c <= 1))
                assert np.all(np.isnan(a.frequency) == (c == 0))
                assert np.all(np.isnan(a.contrast_threshold) == (c == 0))
                assert a.n_degenerate == int(np.asarray(a.degenerate).sum())
                assert set(must) <= set(np.flatnonzero(a.degenerate).tolist())
            e = jndmesh.analyze(mesh, jndmesh.Scene(light=light, shading="flat"))
            assert not np.isnan(np.asarray(e.contrast)).any()


def test_folded_face_is_flagged():
    V, F, expected = folded_mesh()
    mesh = jndmesh.Mesh(V, F)
    assert np.flatnonzero(not_in_open_hemisphere(np.asarray(mesh.vertex_normals)[F])).tolist() == expected
    a = jndmesh.analyze(mesh)
    assert np.flatnonzero(a.degenerate).tolist() == expected and a.n_degenerate == 1


def test_zero_area_face_is_counted():
    """MODEL_NOTES §2: degenerate input (zero-area face, normals not in one open hemisphere, ...)
    must never produce NaN, and such faces are counted in the result."""
    V, F, expected = zero_area_mesh()
    mesh = jndmesh.Mesh(V, F)
    assert np.asarray(mesh.face_areas)[expected].tolist() == [0.0]
    a = jndmesh.analyze(mesh)
    assert not np.isnan(a.contrast).any() and not np.isnan(a.regularity).any()
    assert a.n_degenerate == len(expected), f"n_degenerate = {a.n_degenerate}, zero-area faces: {expected}"


def test_convex_tetrahedron_has_no_degenerate_face():
    """The base face (0, 2, 1) has normals with z = -0.33, -0.24, -0.24: inside the open hemisphere
    z < 0, so the exact closed form applies; it must not be left to the 24-point sampling fallback
    (which under-estimates y_max). Checked against dense sampling (k = 200, 20301 points)."""
    V, F, expected = convex_tetrahedron()
    mesh = jndmesh.Mesh(V, F)
    N = np.asarray(mesh.vertex_normals)[F]
    assert np.all(N[0][:, 2] < 0)
    k = 200
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    B = np.stack([i[keep] / k, j[keep] / k, (k - i[keep] - j[keep]) / k], axis=1)
    worst = 0.0
    for direction in ((0.3, 0.9, -0.3), (1.0, 0.0, -0.2), (0.0, 0.0, -1.0)):
        l = unit(direction)
        Y = np.maximum(0.0, unit(B @ N[0]) @ l)
        r = jndmesh._core.face_extremes(mesh, 0, jndmesh.Scene(light=jndmesh.DirectionalLight(direction=direction)).to_dict())
        worst = max(worst, Y.max() - r["y_max"])
    a = jndmesh.analyze(mesh)
    assert np.flatnonzero(a.degenerate).tolist() == expected, f"flagged: {np.flatnonzero(a.degenerate).tolist()}"
    assert worst <= 1e-12, f"dense sampling exceeds y_max by {worst:.3e}"


def test_folded_face_values():
    """The antipodal-normal face under l = +z: Y = 1 where b3 > b1 + b2 (normal +z), 0 elsewhere:
    y_max = 1, y_min = 0; the darkest point is the vertex with the smallest n·l, the lowest index on a
    tie (vertex 0), the brightest is lit."""
    V, F, _ = folded_mesh()
    mesh = jndmesh.Mesh(V, F)
    a = jndmesh.analyze(mesh, jndmesh.Scene(display=jndmesh.Display(black_luminance=0.0)))
    assert a.contrast[0] == 1.0 and a.luminance_max[0] == 300.0 and a.luminance_min[0] == 0.0
    np.testing.assert_array_equal(a.darkest[0], V[0])
    assert a.contrast[1] == 0.0 and a.n_degenerate == 1
