"""The vectorized model functions (MODEL_NOTES §4, §6, §8) against hand implementations of the
formulas in NumPy / the math module: Barten's CSF and its peak (found here by a grid search and a
golden-section refinement of our own), the regularity masking slope, discrimination, threshold,
detection probability, and the flat-shaded predecessor's CSF and threshold."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jndmesh

# constants, written out from MODEL_NOTES (not read from the library)
A0, A1, B0, B1, C = 125.42, 0.09, 0.343, 0.17, 0.19
K1, K2, BEXP, GAMMA, DELTA, BETA, EPS = 0.015, 392.5, 4.0, 0.63, -0.23, -0.12, -3.5
FLAT_A, FLAT_F0, FLAT_P = -15.13, 0.0096, 0.64
FK1, FK2, FS, FB = 0.0078, 88.29, 1.0, 4.207


# --------------------------------------------------------------------------------------------------
# hand implementations
# --------------------------------------------------------------------------------------------------


def my_csf(f, l, a0=A0, a1=A1, b0=B0, b1=B1, c=C):
    f = np.asarray(f, dtype=np.float64)
    l = np.asarray(l, dtype=np.float64)
    A = a0 * (1.0 + 0.7 / l) ** (-a1)
    B = b0 * (1.0 + 100.0 / l) ** (+b1)
    return A * f * np.exp(-B * f) * np.sqrt(1.0 + c * np.exp(B * f))


def my_peak(l, **params):
    """Peak of my_csf in f: log-spaced grid over [0.05, 50] cpd, then golden-section search on the
    bracket around the best grid point (the CSF is unimodal in f)."""
    f = np.geomspace(0.05, 50.0, 4001)
    s = my_csf(f, l, **params)
    i = int(np.argmax(s))
    a, b = math.log(f[max(i - 1, 0)]), math.log(f[min(i + 1, len(f) - 1)])
    g = lambda x: float(my_csf(math.exp(x), l, **params))
    r = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - r * (b - a), a + r * (b - a)
    g1, g2 = g(x1), g(x2)
    while b - a > 1e-13:
        if g1 < g2:
            a, x1, g1 = x1, x2, g2
            x2 = a + r * (b - a)
            g2 = g(x2)
        else:
            b, x2, g2 = x2, x1, g1
            x1 = b - r * (b - a)
            g1 = g(x1)
    x = 0.5 * (a + b)
    return math.exp(x), g(x)


def my_slope(r, log=math.log):
    """s(r) = (1 - δ) - (1 - γ - δ) exp(-10^(β(-log r - ε))); s(0) = γ (the limit)."""
    if r == 0.0:
        return GAMMA
    return (1.0 - DELTA) - (1.0 - GAMMA - DELTA) * math.exp(-(10.0 ** (BETA * (-log(r) - EPS))))


def my_dis(chat, r, log=math.log):
    s = my_slope(r, log)
    return (1.0 + (K1 * (K2 * chat) ** s) ** BEXP) ** (1.0 / BEXP)


def my_threshold(c, f, l, r, log=math.log):
    S = float(my_csf(f, l))
    return my_dis(c * S, r, log) / S


def my_csf_flat(f):
    f = np.asarray(f, dtype=np.float64)
    return (1.0 - FLAT_A + f / FLAT_F0) * np.exp(-(f**FLAT_P))


def my_threshold_flat(c, f):
    S = my_csf_flat(f)
    chat = np.asarray(c, dtype=np.float64) * S
    return (1.0 + (FK1 * (FK2 * chat) ** FS) ** FB) ** (1.0 / FB) / S


# --------------------------------------------------------------------------------------------------
# 4. CSF
# --------------------------------------------------------------------------------------------------

PEAKS = {33.0: (2.87, 133.0), 110.0: (3.26, 151.2), 180.0: (3.38, 156.6)}


def sig(x, n=3):
    return float(f"{x:.{n}g}")


@pytest.mark.parametrize("l", list(PEAKS))
def test_csf_peak_matches_model_notes(l):
    f_ref, s_ref = PEAKS[l]
    f_mine, s_mine = my_peak(l)
    # my own implementation reproduces the notes' check values (3 significant digits; the
    # sensitivities even to the 4 digits given)
    assert sig(f_mine) == sig(f_ref) and sig(s_mine) == sig(s_ref)
    assert abs(s_mine - s_ref) < 0.05
    f_lib, s_lib = jndmesh.csf_peak(l)
    assert sig(f_lib) == sig(f_ref) and sig(s_lib) == sig(s_ref)
    assert abs(s_lib - s_ref) < 0.05
    # and agrees with my refined peak: the sensitivity to 1e-9, the (flat-topped) location to 1e-4
    assert s_lib == pytest.approx(s_mine, rel=1e-9)
    assert f_lib == pytest.approx(f_mine, rel=1e-4)
    # it is a maximum: no grid frequency beats it
    assert my_csf(np.geomspace(0.05, 50, 20001), l).max() <= s_lib * (1 + 1e-12)


def test_csf_values_match_hand_formula():
    f = np.geomspace(0.05, 60.0, 80)[:, None]
    l = np.geomspace(0.1, 5000.0, 70)[None, :]
    np.testing.assert_allclose(jndmesh.csf(f, l), my_csf(f, l), rtol=1e-12)
    # broadcasting and scalars
    assert jndmesh.csf(3.0, 100.0) == pytest.approx(float(my_csf(3.0, 100.0)), rel=1e-13)
    assert np.shape(jndmesh.csf(np.ones((4, 1)), np.ones(5) * 50)) == (4, 5)


def test_csf_lower_at_low_luminance():
    """+b1 is the sign that lowers sensitivity at low luminance (MODEL_NOTES §4): the peak falls and
    moves to lower frequencies as l falls, and at every frequency csf grows with l."""
    ls = np.array([0.5, 3.0, 10.0, 33.0, 110.0, 180.0, 300.0])
    peaks = np.array([jndmesh.csf_peak(l) for l in ls])
    assert np.all(np.diff(peaks[:, 1]) > 0) and np.all(np.diff(peaks[:, 0]) > 0)
    f = np.geomspace(0.5, 30.0, 40)[:, None]
    S = jndmesh.csf(f, ls[None, :])
    assert np.all(np.diff(S, axis=1) > 0)
    # a sign error (-b1) would raise it instead: check the formula discriminates
    wrong = my_csf(f, ls[None, :], b1=-B1)
    assert not np.allclose(wrong, S, rtol=1e-3)


def test_csf_uses_scene_parameters():
    scene = jndmesh.Scene(csf=jndmesh.BartenCSF(a0=100.0, a1=0.1, b0=0.3, b1=0.2, c=0.25))
    f = np.geomspace(0.5, 20, 15)
    np.testing.assert_allclose(jndmesh.csf(f, 80.0, scene), my_csf(f, 80.0, 100.0, 0.1, 0.3, 0.2, 0.25), rtol=1e-12)
    fp, sp = jndmesh.csf_peak(80.0, scene)
    mf, ms = my_peak(80.0, a0=100.0, a1=0.1, b0=0.3, b1=0.2, c=0.25)
    assert sp == pytest.approx(ms, rel=1e-9) and fp == pytest.approx(mf, rel=1e-4)


# --------------------------------------------------------------------------------------------------
# 5. masking, threshold, probability
# --------------------------------------------------------------------------------------------------


def test_min_regularity_holds_the_slope_below_it():
    """Masking(min_regularity): below it s(r) is s(min_regularity), above it unchanged; the default 0
    follows the Weibull to s(0) = gamma."""
    floor = math.exp(-10)  # the end of Fig. 8's -ln r axis
    scene = jndmesh.Scene(masking=jndmesh.Masking(min_regularity=floor))
    below, above = np.array([0.0, 1e-300, 1e-9, floor]), np.geomspace(floor * 1.001, 10.0, 50)
    np.testing.assert_array_equal(jndmesh.masking_slope(below, scene), my_slope(floor))
    np.testing.assert_allclose(jndmesh.masking_slope(above, scene), [my_slope(x) for x in above], rtol=1e-12)
    assert my_slope(floor) - GAMMA == pytest.approx(0.0142, abs=5e-4)  # what the floor takes from the cusp
    assert jndmesh.Masking().min_regularity == 0.0 and jndmesh.masking_slope(0.0) == pytest.approx(GAMMA, abs=1e-15)
    # The threshold follows: a face more regular than the floor is masked as one at the floor.
    T = lambda r, sc=None: float(jndmesh.threshold(0.05, 4.0, 300.0, r, sc))
    assert T(1e-9, scene) == T(floor, scene) == pytest.approx(T(floor), rel=1e-12) and T(1e-9) < T(floor)


def test_masking_slope_limit_and_monotonicity():
    r = np.geomspace(1e-12, 1e3, 400)
    s = jndmesh.masking_slope(r)
    np.testing.assert_allclose(s, [my_slope(x) for x in r], rtol=1e-12)
    assert jndmesh.masking_slope(0.0) == pytest.approx(GAMMA, abs=1e-15)
    assert jndmesh.masking_slope(1e-300) == pytest.approx(GAMMA, abs=1e-12)
    assert abs(jndmesh.masking_slope(1e-12) - GAMMA) < 0.01  # approaches gamma from above
    assert np.all(s > GAMMA) and np.all(s < 1.0 - DELTA)
    assert np.all(np.diff(s) > 0), "s(r) must rise monotonically"
    assert jndmesh.masking_slope(1e6) == pytest.approx(1.0 - DELTA, abs=1e-6)
    # where beta(-ln r - eps) = 0, i.e. -ln r = eps (r = e^3.5), the exponential term is exp(-1)
    r_mid = math.exp(-EPS)
    assert float(jndmesh.masking_slope(r_mid)) == pytest.approx(1 - DELTA - (1 - GAMMA - DELTA) * math.exp(-1), rel=1e-12)


# (c, f, l, r): a spread of regimes, including c = 0 (T = 1/csf), r = 0 (s = gamma) and clamped-f extremes
HAND_CASES = [
    (0.0, 2.0, 100.0, 0.0),
    (0.01, 3.0, 300.0, 0.0),
    (0.05, 1.0, 50.0, 1e-3),
    (0.2, 8.0, 300.0, 0.05),
    (0.5, 17.18, 133.3, 0.3),
    (1.0, 0.5, 20.0, 2.0),
    (0.003, 12.0, 300.0, 1e-6),
]


@pytest.mark.parametrize("c,f,l,r", HAND_CASES)
def test_threshold_hand_values(c, f, l, r):
    """T = dis(c·csf, r) / csf, with ln in s(r): every step computed here with math."""
    A = A0 * (1 + 0.7 / l) ** -A1
    B = B0 * (1 + 100 / l) ** B1
    S = A * f * math.exp(-B * f) * math.sqrt(1 + C * math.exp(B * f))
    s = GAMMA if r == 0 else (1 - DELTA) - (1 - GAMMA - DELTA) * math.exp(-(10 ** (BETA * (-math.log(r) - EPS))))
    dis = (1 + (K1 * (K2 * c * S) ** s) ** BEXP) ** (1 / BEXP)
    T = dis / S
    assert float(jndmesh.threshold(c, f, l, r)) == pytest.approx(T, rel=1e-9)
    assert float(jndmesh.discrimination(c * S, r)) == pytest.approx(dis, rel=1e-9)
    assert float(jndmesh.masking_slope(r)) == pytest.approx(s, rel=1e-12)


def test_threshold_vectorized_matches_hand_implementation():
    rng = np.random.default_rng(11)
    c = rng.uniform(0, 1, 500)
    f = rng.uniform(0.5, 17.18, 500)
    l = rng.uniform(1, 300, 500)
    r = np.where(rng.uniform(size=500) < 0.2, 0.0, 10 ** rng.uniform(-8, 0.5, 500))
    np.testing.assert_allclose(
        jndmesh.threshold(c, f, l, r), [my_threshold(*x) for x in zip(c, f, l, r)], rtol=1e-10)


def test_threshold_grows_with_regularity_and_contrast():
    c = np.linspace(0.0, 1.0, 60)[:, None]
    r = np.concatenate([[0.0], np.geomspace(1e-8, 10.0, 60)])[None, :]
    T = jndmesh.threshold(c, 4.0, 150.0, r)
    assert np.all(np.diff(T[1:], axis=0) > 0), "T must grow with c (for c > 0)"
    assert np.all(np.diff(T[1:], axis=1) > 0), "T must grow with r (for c > 0)"
    assert np.all(T[0] == T[0, 0])  # c = 0: dis = 1 whatever r
    assert T[0, 0] == pytest.approx(1.0 / float(my_csf(4.0, 150.0)), rel=1e-12)
    # masking: at high contrast the threshold exceeds the detection threshold many times
    assert T[-1, 0] > 5 * T[0, 0]


def test_log_base_ten_variant():
    scene10 = jndmesh.Scene(masking=jndmesh.Masking(log_base="10"))
    r = np.geomspace(1e-9, 3.0, 50)
    s10 = jndmesh.masking_slope(r, scene10)
    np.testing.assert_allclose(s10, [my_slope(x, math.log10) for x in r], rtol=1e-12)
    assert not np.allclose(s10, jndmesh.masking_slope(r), rtol=1e-3)
    assert jndmesh.masking_slope(0.0, scene10) == pytest.approx(GAMMA, abs=1e-15)
    for c, f, l, rr in HAND_CASES:
        assert float(jndmesh.threshold(c, f, l, rr, scene10)) == pytest.approx(
            my_threshold(c, f, l, rr, math.log10), rel=1e-9)
    # at r = 1 both logs vanish: the two bases agree
    assert float(jndmesh.masking_slope(1.0, scene10)) == pytest.approx(float(jndmesh.masking_slope(1.0)), rel=1e-15)


def test_masking_parameters_from_scene():
    m = jndmesh.Masking(k1=0.02, k2=300.0, b=3.0, gamma=0.6, delta=-0.2, beta=-0.1, epsilon=-3.0)
    scene = jndmesh.Scene(masking=m)
    chat, r = 2.5, 0.01
    s = (1 + 0.2) - (1 - 0.6 + 0.2) * math.exp(-(10 ** (-0.1 * (-math.log(r) + 3.0))))
    dis = (1 + (0.02 * (300.0 * chat) ** s) ** 3.0) ** (1 / 3.0)
    assert float(jndmesh.discrimination(chat, r, scene)) == pytest.approx(dis, rel=1e-12)


def test_detection_probability():
    T = np.array([1e-4, 0.01, 0.3, 2.0])
    assert np.allclose(jndmesh.detection_probability(1.3682 * T, T), 0.95, atol=1e-4)
    dc = np.linspace(0, 3, 31)[:, None] * T[None, :]
    p = jndmesh.detection_probability(dc, T[None, :])
    np.testing.assert_allclose(p, 1.0 - np.exp(-((dc / T) ** 3.5)), rtol=1e-12, atol=1e-15)
    assert np.all(p[0] == 0.0) and np.all(np.diff(p, axis=0) >= 0)
    assert np.all(np.diff(p[:15], axis=0) > 0)
    # p(T) = 1 - 1/e, whatever the exponent
    assert float(jndmesh.detection_probability(0.2, 0.2)) == pytest.approx(1 - math.exp(-1), rel=1e-14)
    scene = jndmesh.Scene(psychometric=jndmesh.Psychometric(exponent=2.0))
    assert float(jndmesh.detection_probability(0.3, 0.2, scene)) == pytest.approx(1 - math.exp(-(1.5**2)), rel=1e-14)


# --------------------------------------------------------------------------------------------------
# §8: the flat-shaded predecessor's CSF and threshold
# --------------------------------------------------------------------------------------------------


def test_flat_csf_and_threshold():
    f = np.geomspace(0.05, 40.0, 200)
    np.testing.assert_allclose(jndmesh._core.csf_flat(f), my_csf_flat(f), rtol=1e-12)
    c = np.linspace(0.0, 1.0, 41)[:, None]
    np.testing.assert_allclose(jndmesh._core.threshold_flat(c, f[None, :]), my_threshold_flat(c, f[None, :]), rtol=1e-12)
    # hand value
    S = (1 + 15.13 + 2.0 / 0.0096) * math.exp(-(2.0**0.64))
    T = (1 + (0.0078 * 88.29 * 0.1 * S) ** 4.207) ** (1 / 4.207) / S
    assert float(jndmesh._core.threshold_flat(0.1, 2.0)) == pytest.approx(T, rel=1e-12)


def test_discrimination_edge_cases_of_the_power():
    # Zero contrast: (k2 ĉ)^s = 0 for s > 0, so dis = 1; a huge contrast stays finite and grows as x^s.
    # A slope range reaching 0 (gamma = 0 at r = 0) is not a valid scene: dis(0) would not be 1, which
    # the JND searches' bounds rely on.
    assert float(jndmesh.discrimination(0.0, 0.01)) == 1.0
    with pytest.raises(jndmesh.InputError, match="masking slope range"):
        jndmesh.discrimination(0.0, 0.0, jndmesh.Scene(masking=jndmesh.Masking(gamma=0.0)))
    big = float(jndmesh.discrimination(1e6, 0.0))
    m = jndmesh.Masking()
    k1 = m.k1
    assert math.isfinite(big) and big == pytest.approx(k1 * (m.k2 * 1e6) ** m.gamma, rel=1e-9)
