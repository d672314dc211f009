"""Brightest/darkest points and Michelson contrast of smooth- and cell-shaded faces (MODEL_NOTES
§1-2), checked against independent NumPy evidence: dense barycentric sampling of the true luminance
Y(b) = max(0, normalize(N b) · l(b)), a projected pattern search on that luminance (point lights),
and closed-form cases (flat plane, light inside the normal cone, terminator faces, cell bands).

Nothing here calls the library to compute a reference: the library is only the thing under test.

Conventions: ``N`` is an (M, 3, 3) array whose entry ``N[m, i]`` is the unit normal of corner i of
face m (rows); ``jndmesh._core.extremes`` takes the transpose (normals as columns).
"""

from __future__ import annotations

import numpy as np
import pytest

import jndmesh

ext = jndmesh._core.extremes
face_extremes = jndmesh._core.face_extremes
LB = jndmesh.Display().black_luminance  # the default display's black level (cd/m²)

SMALL_REAL = ["sample", "bimba_2502.ply", "lion_vase_2502.ply"]


# --------------------------------------------------------------------------------------------------
# independent reference implementations
# --------------------------------------------------------------------------------------------------


def unit(a: np.ndarray) -> np.ndarray:
    """Vectors along the last axis scaled to unit length (zero vectors stay zero)."""
    a = np.asarray(a, dtype=np.float64)
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    return np.divide(a, n, out=np.zeros_like(a), where=n > 0)


def bary_grid(k: int) -> np.ndarray:
    """Barycentric grid with spacing 1/k: (k+1)(k+2)/2 points, vertices and edges included."""
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    i, j = i[keep], j[keep]
    return np.stack([i / k, j / k, (k - i - j) / k], axis=1)


def interp_normals(N: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Unit interpolated normals normalize(N b): (M, S, 3) for N (M, 3, 3) and B (S, 3) or (M, S, 3)."""
    if B.ndim == 2:
        return unit(np.einsum("si,mik->msk", B, N))
    return unit(np.einsum("msi,mik->msk", B, N))


def shade_directional(N: np.ndarray, B: np.ndarray, l: np.ndarray) -> np.ndarray:
    """Y(b) = max(0, normalize(N b) · l) for a directional light l ((3,) or (M, 3))."""
    n = interp_normals(N, B)
    l = np.broadcast_to(l, (N.shape[0], 3))
    return np.maximum(0.0, np.einsum("msk,mk->ms", n, l))


def shade_point(N: np.ndarray, P: np.ndarray, B: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Y(b) = max(0, normalize(N b) · normalize(p - P b)) for a point light at p."""
    n = interp_normals(N, B)
    x = np.einsum("si,mik->msk", B, P) if B.ndim == 2 else np.einsum("msi,mik->msk", B, P)
    return np.maximum(0.0, np.einsum("msk,msk->ms", n, unit(p - x)))


def sampled_range(N, l, k=24):
    """(sampled max, sampled min, per-face tolerance) of Y over a k-grid.

    Tolerance (how much the true maximum may exceed the sampled one): let rho bound the angle
    between neighbouring samples' normals (the longest edge of a grid cell on the sphere). The
    maximum of cos(angle to l) over the spherical triangle lies (a) at a vertex (sampled: error 0),
    (b) on an edge at the foot q of the perpendicular from l, with a sample g on that edge within
    rho/2, where cos d(l, g) = cos d(l, q) cos d(q, g) (right spherical triangle), error <= rho²/8, or
    (c) inside, only where l is inside the normal cone (Y* = 1), with a sample within rho, error
    <= 1 - cos(rho) <= rho²/2. max(0, .) is monotone, so tol = rho²/2 bounds all three. The minimum
    is at a vertex (concavity, MODEL_NOTES §2), which the grid contains: no sampling error at all.

    rho: a grid cell edge is a planar segment of length <= c/k (c the longest chord |n_i - n_j|)
    at distance >= h from the origin, so it subtends at most c / (k h); h, the distance of the
    planar triangle from the origin, is bounded below by the smallest sampled |N b| minus c/k (the
    norm is 1-Lipschitz and every point is within c/k of a sample).
    """
    B = bary_grid(k)
    nb = np.einsum("si,mik->msk", B, N)
    norm = np.linalg.norm(nb, axis=2)
    cos = np.einsum("msk,mk->ms", nb, np.broadcast_to(l, (N.shape[0], 3))) / norm
    Y = np.maximum(0.0, cos)
    chord = np.max([np.linalg.norm(N[:, i] - N[:, (i + 1) % 3], axis=1) for i in range(3)], axis=0)
    h = norm.min(axis=1) - chord / k
    assert np.all(h > 0), "grid too coarse for the bound"
    rho = chord / (k * h)
    return Y.max(axis=1), Y.min(axis=1), 0.5 * rho**2


def in_open_hemisphere(N: np.ndarray) -> np.ndarray:
    """Per face: do the three corner normals lie in an open hemisphere? Sufficient conditions that
    cover real meshes: all pairwise dot products positive (then h = n1 + n2 + n3 works), or
    |det N| > 1e-9 (then N^T h = (1, 1, 1) has a solution h)."""
    pair = np.stack([np.einsum("mk,mk->m", N[:, i], N[:, (i + 1) % 3]) for i in range(3)], axis=1)
    return (pair > 0).all(axis=1) | (np.abs(np.linalg.det(N)) > 1e-9)


def michelson(y_max, y_min, b):
    """(Ymax - Ymin) / (Ymax + Ymin + 2 b); 0 where the denominator vanishes (dark face, b = 0)."""
    y_max = np.asarray(y_max, dtype=np.float64)
    y_min = np.asarray(y_min, dtype=np.float64)
    den = y_max + y_min + 2.0 * b
    return np.divide(y_max - y_min, den, out=np.zeros_like(den), where=den > 0)


def corner_normals(mesh):
    """(M, 3, 3) corner normals and (M, 3, 3) corner positions of a jndmesh.Mesh."""
    F = np.asarray(mesh.faces, dtype=np.int64)
    return np.asarray(mesh.vertex_normals)[F], np.asarray(mesh.vertices)[F]


def library_extremes(mesh, scene=None):
    """face_extremes of every face, as arrays (y_max, y_min, b_max, b_min, degenerate)."""
    d = None if scene is None else scene.to_dict()
    return _as_arrays([face_extremes(mesh, f, d) for f in range(mesh.n_faces)])


def _as_arrays(rows):
    """Extremes dicts as arrays (y_max, y_min, b_max, b_min, degenerate)."""
    return tuple(np.array([r[key] for r in rows]) for key in ("y_max", "y_min", "b_max", "b_min", "degenerate"))


def random_faces(rng, n, spread_lo=1e-3, spread_hi=1.0):
    """n random faces: unit normals within a log-uniform spread (rad) of a random axis. Returns
    (axis (n, 3), N (n, 3, 3), spread (n,))."""
    axis = unit(rng.normal(size=(n, 3)))
    spread = np.exp(rng.uniform(np.log(spread_lo), np.log(spread_hi), n))
    N = np.empty((n, 3, 3))
    for i in range(3):
        d = unit(np.cross(axis, rng.normal(size=(n, 3))))
        ang = spread * np.sqrt(rng.uniform(0.0, 1.0, n))
        N[:, i] = np.cos(ang)[:, None] * axis + np.sin(ang)[:, None] * d
    return axis, N, spread


def random_lights(rng, axis):
    """Lights for random faces: a third grazing (80-100° from the axis, terminator faces), a third
    near the axis (often inside the normal cone), a third anywhere on the sphere."""
    n = len(axis)
    g = unit(np.cross(axis, rng.normal(size=(n, 3))))
    polar = np.where(
        np.arange(n) % 3 == 0,
        rng.uniform(np.radians(80), np.radians(100), n),
        np.where(np.arange(n) % 3 == 1, rng.uniform(0.0, 0.6, n), np.arccos(rng.uniform(-1, 1, n))),
    )
    return np.cos(polar)[:, None] * axis + np.sin(polar)[:, None] * g


def run_extremes(N, L, kind="exact"):
    return _as_arrays([ext(N[m].T.copy(), L[m], kind) for m in range(len(N))])


def luminance_at(N, b, l):
    """Y at one barycentric point per face: b (M, 3)."""
    return shade_directional(N, b[:, None, :], l)[:, 0]


# --------------------------------------------------------------------------------------------------
# 1. directional light, smooth shading: exact extremes vs dense sampling
# --------------------------------------------------------------------------------------------------

LIGHTS = {
    "front": (0.0, 0.0, 1.0),
    "oblique": (0.6, -0.5, 0.62),
    "grazing": (1.0, 0.15, 0.05),  # terminator across much of the mesh
}


@pytest.mark.parametrize("light", list(LIGHTS))
@pytest.mark.parametrize("name", SMALL_REAL)
def test_exact_extremes_bound_dense_sampling_on_real_meshes(real_mesh, name, light):
    """Every face: sampled max <= y_max + 1e-12, sampled min >= y_min - 1e-12 (sampling can only
    shrink the range); y_max - sampled max <= rho²/2 (see sampled_range); y_min equals the
    sampled min (the minimum is at a vertex); y_max, y_min equal Y at b_max, b_min."""
    mesh = real_mesh(name)
    scene = jndmesh.Scene(light=jndmesh.DirectionalLight(direction=LIGHTS[light]))
    l = unit(np.array(LIGHTS[light]))
    N, P = corner_normals(mesh)
    y_max, y_min, b_max, b_min, deg = library_extremes(mesh, scene)
    s_max, s_min, tol = sampled_range(N, l, k=29)  # 29: shares only the vertices with a 24-grid

    over = s_max - y_max
    assert over.max() <= 1e-12, f"sampled max above exact y_max by {over.max():.3e} (face {over.argmax()})"
    under = y_min - s_min
    assert under.max() <= 1e-12, f"sampled min below exact y_min by {under.max():.3e}"
    gap = y_max - s_max
    assert np.all(gap <= tol + 1e-12), f"exact max exceeds sampled by {gap.max():.3e} > bound"
    assert np.abs(s_min - y_min).max() <= 1e-12
    print(f"[{name}/{light}] max(y_max - sampled max) = {gap.max():.3e} (bound {tol.max():.3e}); "
          f"max |y_min - sampled min| = {np.abs(s_min - y_min).max():.1e}")

    # the returned barycentrics are points of the face where Y takes the returned values
    for b in (b_max, b_min):
        assert np.all(b >= -1e-15) and np.allclose(b.sum(axis=1), 1.0, atol=1e-14)
    err_max = np.abs(luminance_at(N, b_max, l) - y_max)
    err_min = np.abs(luminance_at(N, b_min, l) - y_min)
    assert err_max.max() <= 1e-12, f"|Y(b_max) - y_max| = {err_max.max():.3e} at face {err_max.argmax()}"
    assert err_min.max() <= 1e-12, f"|Y(b_min) - y_min| = {err_min.max():.3e} at face {err_min.argmax()}"
    # every face of these meshes has its vertex normals in an open hemisphere (pairwise positive
    # dot products, or linearly independent normals: N^T h = 1 has a solution h): none is degenerate
    # input (MODEL_NOTES §2), so none may be left to the sampling fallback
    assert in_open_hemisphere(N).all()
    flagged = np.flatnonzero(deg)
    assert flagged.size == 0, (
        f"{flagged.size} faces flagged degenerate although their normals lie in an open hemisphere: "
        f"{flagged.tolist()}; sampled max - y_max there: {(s_max - y_max)[flagged].max():.3e}")

    # analyze agrees with face_extremes: luminances, points, contrast
    a = jndmesh.analyze(mesh, scene)
    Lb, Lp = LB, 300.0
    assert a.effective_energy == 1.0 and a.global_luminance == Lp
    np.testing.assert_allclose(a.luminance_max, Lb + Lp * y_max, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(a.luminance_min, Lb + Lp * y_min, rtol=1e-13, atol=1e-12)
    scale = mesh.diagonal
    np.testing.assert_allclose(a.brightest, np.einsum("mi,mik->mk", b_max, P), atol=1e-12 * scale)
    np.testing.assert_allclose(a.darkest, np.einsum("mi,mik->mk", b_min, P), atol=1e-12 * scale)
    np.testing.assert_allclose(a.contrast, michelson(y_max, y_min, Lb / Lp), rtol=1e-12, atol=1e-15)
    # and with the sampled range (whose error bound is tol): |dc| <= tol / (2 b) at most
    c_sampled = michelson(s_max, s_min, Lb / Lp)
    assert np.all(a.contrast - c_sampled >= -1e-12)
    assert np.all(a.contrast - c_sampled <= tol / (s_max + s_min + 2 * Lb / Lp) + 1e-12)


def test_exact_extremes_bound_dense_sampling_on_random_faces():
    """3000 random faces (spreads 1e-3..1 rad around a random axis, log-uniform; grazing, near-axis
    and arbitrary lights): same checks as on real meshes, with a 40-grid (861 samples per face)."""
    rng = np.random.default_rng(20160707)
    axis, N, spread = random_faces(rng, 3000)
    L = random_lights(rng, axis)
    y_max, y_min, b_max, b_min, deg = run_extremes(N, L)
    s_max, s_min, tol = sampled_range(N, L, k=40)
    assert not deg.any(), "normals within 1 rad of an axis lie in an open hemisphere"
    over = s_max - y_max
    worst = over.argmax()
    assert over.max() <= 1e-12, (
        f"sampled max above exact y_max by {over.max():.3e}: face {worst}, spread {spread[worst]:.3g} rad, "
        f"N^T={N[worst].tolist()}, l={L[worst].tolist()}")
    assert (y_min - s_min).max() <= 1e-12
    gap = y_max - s_max
    assert np.all(gap <= tol + 1e-12)
    assert np.abs(s_min - y_min).max() <= 1e-12
    print(f"[random] max(y_max - sampled max) = {gap.max():.3e}; max gap / bound = {(gap / tol).max():.3f}")
    # consistency of the values with their points: 1e-12 is asserted on real meshes and, for
    # nearly parallel normals, in test_exact_extremes_attained_at_returned_points_nearly_parallel
    e_max = np.abs(luminance_at(N, b_max, L) - y_max)
    e_min = np.abs(luminance_at(N, b_min, L) - y_min)
    assert e_max.max() <= 1e-9 and e_min.max() <= 1e-12
    # a third of the lights are grazing: terminator faces must be present and have Ymin = 0
    cos_v = np.einsum("mik,mk->mi", N, L)
    term = (cos_v.min(axis=1) < 0) & (cos_v.max(axis=1) > 0)
    assert term.sum() > 200
    assert np.all(y_min[term] == 0.0)


def test_exact_extremes_attained_at_returned_points_nearly_parallel():
    """Faces whose normals span 1e-3..1e-2 rad (common on dense meshes): Y(b_max) must equal y_max to
    1e-12, and can never exceed it (Y(b_max) is a value attained on the face, y_max claims to be the
    maximum). Edge candidates computed as the length of the projection of l, with the 2x2 Gram
    system of nearly parallel normals (condition ~1/angle²), lose ~6 digits."""
    rng = np.random.default_rng(5)
    axis, N, spread = random_faces(rng, 3000, 1e-3, 1e-2)
    L = random_lights(rng, axis)
    y_max, _, b_max, _, _ = run_extremes(N, L)
    y_at = luminance_at(N, b_max, L)
    err = np.abs(y_at - y_max)
    worst = err.argmax()
    print(f"[nearly parallel normals] max |Y(b_max) - y_max| = {err.max():.3e}, "
          f"max Y(b_max) - y_max = {(y_at - y_max).max():.3e}")
    assert err.max() <= 1e-12, (
        f"|Y(b_max) - y_max| = {err.max():.3e}: face {worst}, spread {spread[worst]:.3g} rad, "
        f"N (rows) = {N[worst].tolist()}, l = {L[worst].tolist()}, y_max = {y_max[worst]!r}, "
        f"Y(b_max) = {y_at[worst]!r}, b_max = {b_max[worst].tolist()}")


def test_exact_extremes_attained_at_returned_points_on_a_dense_real_mesh(real_mesh):
    """The same consistency on bunny_35947 (70k faces, many nearly parallel vertex normals), oblique
    light: |Y(b_max) - y_max| <= 1e-12 on every face (measured: 2 faces above, up to ~4e-11)."""
    mesh = real_mesh("bunny_35947.ply")
    l = unit(np.array(LIGHTS["oblique"]))
    N, _ = corner_normals(mesh)
    y_max, y_min, b_max, b_min, _ = library_extremes(mesh, jndmesh.Scene(light=jndmesh.DirectionalLight(direction=LIGHTS["oblique"])))
    err = np.abs(luminance_at(N, b_max, l) - y_max)
    print(f"[bunny_35947] max |Y(b_max) - y_max| = {err.max():.3e}; faces above 1e-12: {(err > 1e-12).sum()}")
    assert err.max() <= 1e-12, f"face {err.argmax()}: |Y(b_max) - y_max| = {err.max():.3e}"
    assert np.abs(luminance_at(N, b_min, l) - y_min).max() <= 1e-12


@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply", "bimba_8857.ply", "bunny_3301.ply", "bunny_35947.ply",
                                  "lion_vase_2502.ply", "dinosaur_14070.ply", "horse_48485.ply", "feline_49864.ply",
                                  "venus_50002.ply"])
def test_real_mesh_faces_are_not_degenerate(real_mesh, name):
    """On every face of these meshes the vertex normals lie in an open hemisphere (checked here:
    pairwise positive dot products or |det N| > 1e-9), so no face is degenerate input (MODEL_NOTES
    §2) and none may be left to the sampling fallback (which is only approximate)."""
    mesh = real_mesh(name)
    N, _ = corner_normals(mesh)
    assert in_open_hemisphere(N).all()
    a = jndmesh.analyze(mesh)
    flagged = np.flatnonzero(a.degenerate)
    assert a.n_degenerate == 0, f"{a.n_degenerate} faces flagged degenerate: {flagged[:20].tolist()}"


def test_exact_extremes_for_normals_in_a_hemisphere_but_not_around_their_sum():
    """Normals n1 = (1, 0, .1), n2 = (-1, 0, .1), n3 = (1, .1, .1) (normalized) all have z > 0: they lie
    in an open hemisphere, N b never vanishes (det N != 0), and the exact closed form applies
    (MODEL_NOTES §2: only normals NOT in one open hemisphere are degenerate input). Their sum t has
    n2 · t < 0, so a hemisphere test 'around the sum' misclassifies the face."""
    N = unit(np.array([[1.0, 0.0, 0.1], [-1.0, 0.0, 0.1], [1.0, 0.1, 0.1]]))[None]
    assert abs(np.linalg.det(N[0])) > 1e-3 and np.all(N[0][:, 2] > 0)
    for l in ([0.3, 1.0, 0.2], [0.0, -1.0, 0.5], [0.2, 0.3, 1.0]):
        l = unit(np.array(l))
        s_max, s_min, tol = sampled_range(N, l, k=400)
        r = ext(N[0].T.copy(), l, "exact")
        assert not r["degenerate"], f"face flagged degenerate for l={l.tolist()}: {r}"
        assert r["y_max"] >= s_max[0] - 1e-12, f"y_max {r['y_max']:.6f} < sampled max {s_max[0]:.6f} (l={l.tolist()})"
        assert r["y_max"] <= s_max[0] + tol[0] + 1e-12
        assert r["y_min"] == pytest.approx(s_min[0], abs=1e-12)


# --------------------------------------------------------------------------------------------------
# point light: reference = dense sampling + projected pattern search on the true luminance
# --------------------------------------------------------------------------------------------------


def point_light_reference(N, P, p, k=24, iters=34):
    """(Ymax, Ymin, b_max, b_min) of Y(b) = max(0, normalize(N b) · normalize(p - P b)) per face:
    the best sample of a k-grid, refined by a compass search in barycentric space along the six
    edge directions (±(e_i - e_j), which generate the tangent cone of the triangle at any point, so
    the search converges to a constrained local optimum), step halved on failure, vectorized."""
    B = bary_grid(k)
    M = len(N)
    Ys = shade_point(N, P, B, p)
    dirs = np.array([[1, -1, 0], [-1, 1, 0], [1, 0, -1], [-1, 0, 1], [0, 1, -1], [0, -1, 1]], float)
    out = []
    for sign in (1.0, -1.0):
        i0 = np.argmax(sign * Ys, axis=1)
        b = B[i0].copy()
        best = sign * Ys[np.arange(M), i0]
        step = np.full(M, 1.0 / k)
        for _ in range(iters):
            cand = b[:, None, :] + step[:, None, None] * dirs[None]
            inside = (cand >= 0).all(axis=2)
            cand = np.clip(cand, 0.0, None)
            cand /= cand.sum(axis=2, keepdims=True)
            v = sign * shade_point(N, P, cand, p)
            v[~inside] = -np.inf
            j = np.argmax(v, axis=1)
            vj = v[np.arange(M), j]
            better = vj > best
            b[better] = cand[better, j[better]]
            best[better] = vj[better]
            step[~better] *= 0.5
        out.append((sign * best, b))
    return out[0][0], out[1][0], out[0][1], out[1][1]


POINT_LIGHTS = {
    "far": (1.5, (1.0, 1.0, 1.0)),  # 1.5 diagonals from the bbox centre along a bbox diagonal: E = 1/2.25
    "near": (0.7, (1.0, -0.3, 0.4)),  # close: l varies strongly over faces; E capped at 1
    "far3": (3.0, (0.2, -1.0, 1.0)),  # 3 diagonals: E = 1/9
}


@pytest.mark.parametrize("where", list(POINT_LIGHTS))
@pytest.mark.parametrize("name", ["bimba_2502.ply", "lion_vase_2502.ply"])
def test_point_light_contrast_matches_sampling_plus_local_search(real_mesh, name, where):
    """MODEL_NOTES §2: point-light contrast within 1e-4 of dense sampling + local search, every face."""
    mesh = real_mesh(name)
    dist, direction = POINT_LIGHTS[where]
    lo, hi = mesh.bounds
    centre, D = 0.5 * (lo + hi), mesh.diagonal
    p = centre + dist * D * unit(np.array(direction))
    scene = jndmesh.Scene(light=jndmesh.PointLight(position=tuple(p), energy=1.0))
    a = jndmesh.analyze(mesh, scene)

    E_expected = min(1.0, (D / np.linalg.norm(p - centre)) ** 2)
    assert a.effective_energy == pytest.approx(E_expected, rel=1e-12)
    assert a.energy_capped == (dist < 1.0)
    E = a.effective_energy
    b_black = LB / 300.0  # the default black follows the light: LB x E shown, over a peak of 300 E

    N, P = corner_normals(mesh)
    y_max, y_min, _, _ = point_light_reference(N, P, p)
    c_ref = michelson(y_max, y_min, b_black)
    err = np.abs(a.contrast - c_ref)
    print(f"[{name}/{where}] point light: max |c - c_ref| = {err.max():.3e} (face {err.argmax()})")
    ly_max, ly_min, lb_max, lb_min, deg = library_extremes(mesh, scene)
    w = err.argmax()
    assert err.max() <= 1e-4, (
        f"face {w}: c = {a.contrast[w]!r}, reference {c_ref[w]!r} (flagged degenerate: {bool(deg[w])}; "
        f"max error on unflagged faces {err[~deg].max():.3e})")
    assert in_open_hemisphere(N).all()
    assert not deg.any(), f"faces flagged degenerate: {np.flatnonzero(deg).tolist()}"

    # the library's extremes are attained at its own points
    e1 = np.abs(shade_point(N, P, lb_max[:, None, :], p)[:, 0] - ly_max)
    e2 = np.abs(shade_point(N, P, lb_min[:, None, :], p)[:, 0] - ly_min)
    assert max(e1.max(), e2.max()) <= 1e-12
    np.testing.assert_allclose(a.luminance_max, E * (LB + 300.0 * ly_max), rtol=1e-12)
    np.testing.assert_allclose(a.brightest, np.einsum("mi,mik->mk", lb_max, P), atol=1e-12 * D)


# --------------------------------------------------------------------------------------------------
# gnomonic method (the paper's Eq. 3-4)
# --------------------------------------------------------------------------------------------------


def test_gnomonic_matches_exact_for_small_spreads():
    """Spreads < 0.1 rad (log-uniform from 1e-3), lights up to 88° from the axis: contrast within
    1e-4 of the exact method, within 1e-6 below 0.05 rad (measured on this seed: max |dc| = 3.9e-7;
    with spreads uniform in [0, 0.1] it reaches ~3e-5, and ~3e-8 in [0, 0.05]). The gnomonic luminances
    are evaluated from the true cosine at its own points, so they can never exceed the true range."""
    rng = np.random.default_rng(7)
    axis, N, spread = random_faces(rng, 3000, spread_lo=1e-3, spread_hi=0.1)
    g = unit(np.cross(axis, rng.normal(size=axis.shape)))
    polar = rng.uniform(0.0, np.radians(88), len(axis))
    L = np.cos(polar)[:, None] * axis + np.sin(polar)[:, None] * g
    b = LB / 300.0
    ex = run_extremes(N, L, "exact")
    gn = run_extremes(N, L, "gnomonic")
    dc = np.abs(michelson(ex[0], ex[1], b) - michelson(gn[0], gn[1], b))
    print(f"[gnomonic, spread < 0.1 rad] max |c_gnomonic - c_exact| = {dc.max():.3e}")
    assert dc.max() <= 1e-4
    small = spread < 0.05
    assert dc[small].max() <= 1e-6
    # luminance from the true cosine at the gnomonic points
    assert np.abs(luminance_at(N, gn[2], L) - gn[0]).max() <= 1e-12
    assert np.abs(luminance_at(N, gn[3], L) - gn[1]).max() <= 1e-12
    # a point of the face: within the true range (up to the rounding of the exact closed form)
    s_max, s_min, tol = sampled_range(N, L, k=16)
    assert np.all(gn[0] <= s_max + tol + 1e-12) and np.all(gn[1] >= s_min - 1e-12)


@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply", "lion_vase_2502.ply"])
def test_gnomonic_matches_exact_on_real_meshes(real_mesh, name):
    """analyze with method='gnomonic' vs 'exact', front and oblique lights, binned by the face's
    normal spread (largest angle between two vertex normals). 2.5k-vertex meshes have large spreads
    (median 0.24 rad on spot, 0.35 on bimba, 0.64 on lion). Asserted: |dc| <= 1e-4 below 0.1 rad
    (measured <= 3.2e-7) and <= 1e-3 in 0.1-0.3 rad (measured <= 1.4e-4). Measured, not asserted:
    0.3-0.5 rad up to 2.7e-3 (lion); above 0.5 rad up to 1.4e-2 (spot), 0.72 (bimba), 0.98 (lion):
    there the farthest planar vertex, or the planar closest point, is the wrong one."""
    mesh = real_mesh(name)
    N, _ = corner_normals(mesh)
    pair_cos = np.stack([np.einsum("mk,mk->m", N[:, i], N[:, (i + 1) % 3]) for i in range(3)], axis=1)
    spread = np.arccos(np.clip(pair_cos, -1, 1)).max(axis=1)
    for light in ("front", "oblique"):
        lt = jndmesh.DirectionalLight(direction=LIGHTS[light])
        ce = jndmesh.analyze(mesh, jndmesh.Scene(light=lt)).contrast
        cg = jndmesh.analyze(mesh, jndmesh.Scene(light=lt, method="gnomonic")).contrast
        dc = np.abs(ce - cg)
        bins = [(0, 0.1), (0.1, 0.3), (0.3, 0.5), (0.5, 10)]
        report = {f"{lo}-{hi}": f"{dc[(spread >= lo) & (spread < hi)].max(initial=0):.2e}" for lo, hi in bins}
        print(f"[{name}/{light}] gnomonic vs exact, max |dc| by spread (rad): {report}")
        assert dc[spread < 0.1].max(initial=0) <= 1e-4
        assert dc[(spread >= 0.1) & (spread < 0.3)].max(initial=0) <= 1e-3
        assert not np.isnan(cg).any()


def test_gnomonic_deviation_for_large_spreads():
    """Documents the paper's method where it is only approximate (MODEL_NOTES §2). On 3000 random
    faces per band (lights up to 88° from the axis, b = 1e-3), seed 7, measured max |c_gn - c_exact|:
    spreads in [0.15, 0.3] rad: 3.1e-4; [0.25, 0.5]: 6.6e-3; [0.5, 1]: 0.26. In the three bands
    y_max is low by up to 1.6e-4 / 1.3e-3 / 2.1e-2 and y_min high by up to 6.1e-4 / 5.5e-3 / 0.34:
    the farthest planar vertex is not the darkest one, the closest planar point not the brightest.
    The test asserts that the deviation is real and of these orders of magnitude, and that the
    gnomonic values stay inside the true range (they are true luminances at points of the face)."""
    rng = np.random.default_rng(7)
    b = LB / 300.0
    measured = {}
    for hi in (0.3, 0.5, 1.0):
        axis, N, _ = random_faces(rng, 3000, spread_lo=0.5 * hi, spread_hi=hi)
        g = unit(np.cross(axis, rng.normal(size=axis.shape)))
        polar = rng.uniform(0.0, np.radians(88), len(axis))
        L = np.cos(polar)[:, None] * axis + np.sin(polar)[:, None] * g
        ex = run_extremes(N, L, "exact")
        gn = run_extremes(N, L, "gnomonic")
        dc = np.abs(michelson(ex[0], ex[1], b) - michelson(gn[0], gn[1], b))
        measured[hi] = dc.max()
        print(f"[gnomonic, spreads {0.5 * hi}-{hi} rad] max y_max deficit {(ex[0] - gn[0]).max():.3e}, "
              f"max y_min excess {(gn[1] - ex[1]).max():.3e}")
        assert np.all(gn[0] <= ex[0] + 1e-9) and np.all(gn[1] >= ex[1] - 1e-12)
    print("[gnomonic, large spreads] max |dc| by spread band:", {k: f"{v:.2e}" for k, v in measured.items()})
    assert 1e-5 < measured[0.3] < 5e-3
    assert 1e-4 < measured[0.5] < 5e-2
    assert 1e-2 < measured[1.0] < 0.6
    assert measured[0.3] < measured[0.5] < measured[1.0]


# --------------------------------------------------------------------------------------------------
# 2. analytic cases
# --------------------------------------------------------------------------------------------------


def grid_plane(n=12, tilt=False):
    """A triangulated n x n grid in the plane z = 0 (or a tilted plane z = 0.3 x - 0.2 y)."""
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    z = 0.3 * x - 0.2 * y if tilt else np.zeros_like(x)
    V = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return V, F


@pytest.mark.parametrize("tilt", [False, True])
def test_flat_plane_has_zero_contrast(tilt):
    V, F = grid_plane(tilt=tilt)
    mesh = jndmesh.Mesh(V, F)
    for direction in ((0.0, 0.0, 1.0), (0.4, 0.3, 0.8), (0.9, -0.1, 0.05)):
        a = jndmesh.analyze(mesh, jndmesh.Scene(light=jndmesh.DirectionalLight(direction=direction)))
        if tilt:
            assert np.abs(a.contrast).max() <= 1e-14
        else:
            assert np.all(a.contrast == 0.0)
            assert np.all(np.isnan(a.frequency)) and np.all(np.isnan(a.contrast_threshold))
            assert np.all(a.normalized_contrast == 0.0)
        assert np.ptp(a.luminance_max) <= 1e-12 and np.ptp(a.luminance_min) <= 1e-12


def test_light_inside_normal_cone_gives_ymax_one():
    """l = normalize(N λ) with λ > 0: Ymax = 1 exactly, at barycentrics λ / Σλ (up to the scale of
    l: b_max ∝ λ), for random faces; and on a real mesh under the front light, every face whose
    normal cone contains (0, 0, 1) (decided here by solving N^T λ = l) has y_max = 1."""
    rng = np.random.default_rng(3)
    axis, N, _ = random_faces(rng, 500, 0.05, 1.0)
    lam = rng.uniform(0.05, 1.0, size=(500, 3))
    L = unit(np.einsum("mi,mik->mk", lam, N))
    y_max, _, b_max, _, _ = run_extremes(N, L)
    assert np.all(y_max >= 1.0 - 1e-15) and np.all(y_max <= 1.0 + 1e-15)
    np.testing.assert_allclose(b_max, lam / lam.sum(axis=1, keepdims=True), atol=1e-9)


def test_light_inside_normal_cone_on_real_mesh(sample_mesh):
    mesh = sample_mesh
    N, _ = corner_normals(mesh)
    l = np.array([0.0, 0.0, 1.0])
    lam = np.linalg.solve(np.transpose(N, (0, 2, 1)), np.broadcast_to(l, (len(N), 3))[..., None])[..., 0]
    inside = (lam > 1e-9).all(axis=1)
    assert inside.sum() >= 5
    a = jndmesh.analyze(mesh)
    np.testing.assert_allclose(a.luminance_max[inside], LB + 300.0, rtol=1e-15)
    outside = (lam < -1e-9).any(axis=1)
    assert np.all(a.luminance_max[outside] < LB + 300.0 - 1e-12)


@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_terminator_faces(real_mesh, name):
    """Faces with min n_i·l < 0 < max n_i·l: Ymin = 0 (displayed L_black), the darkest point is the
    vertex with the smallest n_i·l (MODEL_NOTES §2), c = Ymax / (Ymax + 2b), and c = 1 exactly with
    L_black = 0."""
    mesh = real_mesh(name)
    direction = (0.9, 0.2, 0.1)
    l = unit(np.array(direction))
    N, P = corner_normals(mesh)
    cos_v = np.einsum("mik,k->mi", N, l)
    term = (cos_v.min(axis=1) < -1e-12) & (cos_v.max(axis=1) > 1e-12)
    assert term.sum() > 20
    scene = jndmesh.Scene(light=jndmesh.DirectionalLight(direction=direction))
    a = jndmesh.analyze(mesh, scene)
    assert np.all(a.luminance_min[term] == LB)
    y_max = (a.luminance_max[term] - LB) / 300.0
    b = LB / 300.0
    np.testing.assert_allclose(a.contrast[term], y_max / (y_max + 2 * b), rtol=1e-12)
    darkest_vertex = P[np.arange(len(P)), cos_v.argmin(axis=1)]
    np.testing.assert_array_equal(a.darkest[term], darkest_vertex[term])

    black = jndmesh.Scene(display=jndmesh.Display(black_luminance=0.0),
                          light=jndmesh.DirectionalLight(direction=direction))
    a0 = jndmesh.analyze(mesh, black)
    assert np.all(a0.contrast[term] == 1.0)
    # fully unlit faces: no pattern, contrast 0 (not 0/0)
    dark = cos_v.max(axis=1) < 0
    assert dark.sum() > 0 and np.all(a0.contrast[dark] == 0.0) and np.all(np.isnan(a0.frequency[dark]))
    assert not np.isnan(a0.contrast).any()


# --------------------------------------------------------------------------------------------------
# 3. cell shading
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bands", [4, 3, 7])
@pytest.mark.parametrize("name", ["sample", "bimba_2502.ply"])
def test_cell_shading_quantizes_the_exact_extremes(real_mesh, name, bands):
    """Cell contrast = Michelson of ceil(K Ymax)/K and ceil(K Ymin)/K (quantization is monotone);
    0 unless a band boundary crosses the face. Extremes from face_extremes, which the sampling tests
    above validate; faces with K·Y within 1e-9 of an integer are ambiguous and skipped."""
    mesh = real_mesh(name)
    lt = jndmesh.DirectionalLight(direction=LIGHTS["oblique"])
    y_max, y_min, *_ = library_extremes(mesh, jndmesh.Scene(light=lt))
    K = bands
    q_max, q_min = np.ceil(K * y_max) / K, np.ceil(K * y_min) / K
    ambiguous = (np.abs(K * y_max - np.round(K * y_max)) < 1e-9) | (np.abs(K * y_min - np.round(K * y_min)) < 1e-9)
    ok = ~ambiguous
    a = jndmesh.analyze(mesh, jndmesh.Scene(light=lt, shading="cell", cell_bands=K))
    expected = michelson(q_max, q_min, LB / 300.0)
    np.testing.assert_allclose(a.contrast[ok], expected[ok], rtol=1e-13, atol=1e-15)
    crossed = np.ceil(K * y_max) != np.ceil(K * y_min)
    assert np.all(a.contrast[ok & ~crossed] == 0.0)
    assert np.all(a.contrast[ok & crossed] > 0.0)
    assert 0 < crossed.sum() < len(crossed)
    np.testing.assert_allclose(a.luminance_max[ok], LB + 300.0 * q_max[ok], rtol=1e-13)
    np.testing.assert_allclose(a.luminance_min[ok], LB + 300.0 * q_min[ok], rtol=1e-13)
    # the quantized luminances only take the band values
    levels = np.round((a.luminance_max - LB) / 300.0 * K, 9)
    assert np.all(levels == np.round(levels))
