"""Tests of pedalpath.geometry: circle fits (Gander, Golub & Strebel 1994; Vilas & Ghosal
eqs. (14), (21), (23))."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from pedalpath.exceptions import DesignError
from pedalpath.geometry import (
    Circle,
    dyad_annulus,
    dyad_lengths,
    fit_circle_algebraic,
    fit_circle_algebraic_batch,
    fit_circle_geometric,
    fit_circle_geometric_batch,
    fit_circles_common_center,
    fit_circles_common_radius,
)

# Gander, Golub & Strebel (1994), sec. 2-3 example points
GANDER = np.array([(1, 7), (2, 6), (5, 8), (7, 7), (9, 5), (3, 7)], dtype=float)


def arc(center, r, t0, t1, n):
    t = np.linspace(t0, t1, n)
    return np.column_stack([center[0] + r * np.cos(t), center[1] + r * np.sin(t)])


# ---------------------------------------------------------------- the paper's numbers


def test_gander1994_algebraic_fit_example():
    """Gander et al. 1994: algebraic fit centre (5.3794, 7.2532), r = 3.0370 (4 decimals)."""
    fit = fit_circle_algebraic(GANDER)
    np.testing.assert_allclose(fit.center, [5.3794, 7.2532], atol=5e-5)
    assert fit.radius == pytest.approx(3.0370, abs=5e-5)
    assert fit.iterations == 0 and fit.converged


def test_gander1994_geometric_fit_example():
    """Gander et al. 1994: geometric fit centre (4.7398, 2.9835), r = 4.7142 (4 decimals)."""
    fit = fit_circle_geometric(GANDER)
    np.testing.assert_allclose(fit.center, [4.7398, 2.9835], atol=5e-5)
    assert fit.radius == pytest.approx(4.7142, abs=5e-5)
    assert fit.converged and 0 < fit.iterations < 100


def test_gander1994_geometric_from_paper_start():
    """Started, as in the paper, from the (unnormalised) algebraic fit: same minimum."""
    fit = fit_circle_geometric(GANDER, start=fit_circle_algebraic(GANDER))
    np.testing.assert_allclose(fit.center, [4.7398, 2.9835], atol=5e-5)
    assert fit.radius == pytest.approx(4.7142, abs=5e-5)


def test_geometric_fit_matches_scipy_least_squares():
    """Independent cross-check: scipy's trust-region solver on the same objective (eq. (14))."""
    rng = np.random.default_rng(1)
    pts = arc((0.3, -0.2), 0.25, 0.2, 2.5, 40) + rng.normal(scale=0.004, size=(40, 2))
    fit = fit_circle_geometric(pts)

    def res(x):
        return np.hypot(pts[:, 0] - x[0], pts[:, 1] - x[1]) - x[2]

    ref = least_squares(res, [0.0, 0.0, 1.0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    np.testing.assert_allclose(fit.center, ref.x[:2], atol=1e-9)
    assert fit.radius == pytest.approx(ref.x[2], abs=1e-9)
    assert fit.rss == pytest.approx(2 * ref.cost, rel=1e-9)
    np.testing.assert_allclose(fit.residuals, res(ref.x), atol=1e-9)


def test_geometric_fit_stationarity():
    """At the least-squares optimum the residuals sum to zero (d rss / d r = 0) and the
    centre gradient vanishes (Gander et al. eq. (3.3), J^T d = 0)."""
    rng = np.random.default_rng(2)
    pts = arc((1.0, 2.0), 3.0, 0.0, 4.0, 30) + rng.normal(scale=0.05, size=(30, 2))
    fit = fit_circle_geometric(pts)
    u = (pts - fit.center) / np.hypot(*(pts - fit.center).T)[:, None]
    assert abs(fit.residuals.sum()) < 1e-10
    np.testing.assert_allclose(u.T @ fit.residuals, 0.0, atol=1e-10)
    assert fit.rss == pytest.approx(float(fit.residuals @ fit.residuals), rel=1e-14)


# ---------------------------------------------------------------- exact circles


@pytest.mark.parametrize("span", [2 * np.pi * 11 / 12, 2.0, 0.5])
def test_exact_circle_recovered(span):
    c, r = np.array([12.5, -3.25]), 7.75
    pts = arc(c, r, 0.3, 0.3 + span, 15)
    for fit in (fit_circle_algebraic(pts), fit_circle_algebraic(pts, normalize=True),
                fit_circle_geometric(pts)):
        np.testing.assert_allclose(fit.center, c, atol=1e-10 * r)
        assert fit.radius == pytest.approx(r, abs=1e-10 * r)
        np.testing.assert_allclose(fit.residuals, 0.0, atol=1e-10 * r)
    cb, rb = fit_circle_algebraic_batch(pts)
    np.testing.assert_allclose(cb, c, atol=1e-10 * r)
    assert rb == pytest.approx(r, abs=1e-10 * r)


def test_batch_fits_match_single_fits():
    rng = np.random.default_rng(3)
    k, n = 25, 20
    centers = rng.normal(size=(k, 2))
    radii = rng.uniform(0.5, 2.0, k)
    t = rng.uniform(0, 3, (k, n))
    pts = centers[:, None] + radii[:, None, None] * np.stack([np.cos(t), np.sin(t)], -1)
    cb, rb = fit_circle_algebraic_batch(pts)
    np.testing.assert_allclose(cb, centers, atol=1e-10)
    np.testing.assert_allclose(rb, radii, atol=1e-10)
    noisy = pts + rng.normal(scale=0.02, size=pts.shape)
    cg, rg, rss = fit_circle_geometric_batch(noisy, iterations=30)
    for i in range(k):
        fit = fit_circle_geometric(noisy[i])
        np.testing.assert_allclose(cg[i], fit.center, atol=1e-8)
        assert rg[i] == pytest.approx(fit.radius, abs=1e-8)
        assert rss[i] == pytest.approx(fit.rss, rel=1e-8)


def test_common_radius_exact_arcs():
    """Vilas & Ghosal eq. (21): three arcs of radius 2.5 about different centres."""
    centers = np.array([[0.0, 0.0], [3.0, 1.0], [-2.0, 4.0]])
    sets = [arc(c, 2.5, 0.4 * i, 0.4 * i + 1.8, 12 + i) for i, c in enumerate(centers)]
    fit = fit_circles_common_radius(sets)
    np.testing.assert_allclose(fit.centers, centers, atol=1e-10)
    np.testing.assert_allclose(fit.radii, 2.5, atol=1e-10)
    assert fit.converged and fit.rss < 1e-20
    assert [len(e) for e in fit.residuals] == [12, 13, 14]


def test_common_center_exact_arcs():
    """Vilas & Ghosal eq. (23): three concentric arcs, radii 1, 1.7, 2.6."""
    c = np.array([-1.5, 0.75])
    radii = [1.0, 1.7, 2.6]
    sets = [arc(c, r, 1.0 * i, 1.0 * i + 1.5, 10) for i, r in enumerate(radii)]
    fit = fit_circles_common_center(sets)
    np.testing.assert_allclose(fit.centers, np.tile(c, (3, 1)), atol=1e-10)
    np.testing.assert_allclose(fit.radii, radii, atol=1e-10)
    assert fit.converged and fit.rss < 1e-20


def _stack_residuals(sets, fun):
    return lambda x: np.concatenate([fun(x, i, p) for i, p in enumerate(sets)])


def test_multi_fits_match_scipy_least_squares():
    """Noisy arcs: common-radius and common-centre fits against scipy.optimize.least_squares."""
    rng = np.random.default_rng(4)
    sets = [arc((0.1 * i, -0.05 * i), 1.0 + 0.1 * i, i, i + 2.0, 25)
            + rng.normal(scale=0.01, size=(25, 2)) for i in range(3)]
    fr = fit_circles_common_radius(sets)
    res_r = _stack_residuals(
        sets, lambda x, i, p: np.hypot(*(p - x[2 * i: 2 * i + 2]).T) - x[-1])
    x0 = np.concatenate([fr.centers.ravel(), [fr.radii[0]]]) + 0.01
    ref = least_squares(res_r, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    np.testing.assert_allclose(fr.centers.ravel(), ref.x[:-1], atol=1e-8)
    assert fr.rss == pytest.approx(2 * ref.cost, rel=1e-8)
    fc = fit_circles_common_center(sets)
    res_c = _stack_residuals(sets, lambda x, i, p: np.hypot(*(p - x[:2]).T) - x[2 + i])
    x0 = np.concatenate([fc.centers[0], fc.radii]) + 0.01
    ref = least_squares(res_c, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    np.testing.assert_allclose(fc.centers[0], ref.x[:2], atol=1e-8)
    np.testing.assert_allclose(fc.radii, ref.x[2:], atol=1e-8)
    assert fc.rss == pytest.approx(2 * ref.cost, rel=1e-8)
    # sharing a parameter can only cost residual: each constrained rss >= sum of single fits
    single = sum(fit_circle_geometric(p).rss for p in sets)
    assert fr.rss >= single - 1e-12 and fc.rss >= single - 1e-12


# ---------------------------------------------------------------- invariance (hypothesis)

finite = st.floats(-50, 50, allow_nan=False)


@settings(max_examples=30, deadline=None)
@given(angle=st.floats(0, 2 * np.pi), dx=finite, dy=finite, s=st.floats(0.05, 20),
       seed=st.integers(0, 2**31 - 1))
def test_geometric_fit_similarity_invariance(angle, dx, dy, s, seed):
    rng = np.random.default_rng(seed)
    pts = arc((0.0, 0.0), 1.0, 0.0, rng.uniform(1.0, 6.0), 12)
    pts = pts + rng.normal(scale=0.03, size=pts.shape)
    ca, sa = np.cos(angle), np.sin(angle)
    R = np.array([[ca, -sa], [sa, ca]])
    shift = np.array([dx, dy])
    f0 = fit_circle_geometric(pts)
    f1 = fit_circle_geometric(s * pts @ R.T + shift)
    np.testing.assert_allclose(f1.center, s * R @ f0.center + shift, atol=1e-8 * (1 + s))
    assert f1.radius == pytest.approx(s * f0.radius, rel=1e-8)
    assert f1.rss == pytest.approx(s * s * f0.rss, rel=1e-6, abs=1e-20)
    cb0, rb0 = fit_circle_algebraic_batch(pts)
    cb1, rb1 = fit_circle_algebraic_batch(s * pts @ R.T + shift)
    np.testing.assert_allclose(cb1, s * R @ cb0 + shift, atol=1e-8 * (1 + s))
    assert rb1 == pytest.approx(s * rb0, rel=1e-8)


@settings(max_examples=20, deadline=None)
@given(angle=st.floats(0, 2 * np.pi), dx=finite, dy=finite, s=st.floats(0.1, 10))
def test_multi_fits_similarity_invariance(angle, dx, dy, s):
    rng = np.random.default_rng(5)
    sets = [arc((0.2 * i, 0.0), 1.0 + 0.2 * i, i, i + 2.0, 10)
            + rng.normal(scale=0.02, size=(10, 2)) for i in range(2)]
    ca, sa = np.cos(angle), np.sin(angle)
    R = np.array([[ca, -sa], [sa, ca]])
    shift = np.array([dx, dy])
    moved = [s * p @ R.T + shift for p in sets]
    for fitter in (fit_circles_common_radius, fit_circles_common_center):
        f0, f1 = fitter(sets), fitter(moved)
        np.testing.assert_allclose(f1.centers, s * f0.centers @ R.T + shift, atol=1e-7 * (1 + s))
        np.testing.assert_allclose(f1.radii, s * f0.radii, rtol=1e-7)


@settings(max_examples=30, deadline=None)
@given(cx=finite, cy=finite, r=st.floats(0.01, 100), t0=st.floats(0, 6.3),
       span=st.floats(0.3, 6.2), n=st.integers(3, 40))
def test_exact_circle_property(cx, cy, r, t0, span, n):
    pts = arc((cx, cy), r, t0, t0 + span * (n - 1) / n, n)
    fit = fit_circle_geometric(pts)
    tol = 1e-9 * (r + abs(cx) + abs(cy))
    np.testing.assert_allclose(fit.center, [cx, cy], atol=tol)
    assert fit.radius == pytest.approx(r, abs=tol)


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize("bad, words", [
    ([[0, 0], [1, 1]], "2 points"),
    ([[0, 0], [1, 1], [2, 2], [3, 3]], "collinear"),
    ([[0, 0], [1, 1e-12], [2, 0]], "collinear"),
    ([[0, 0], [1, 1], [2, 2], [5, 5]], "collinear"),
    ([[0, 0], [1, np.nan], [2, 0]], "points[1]"),
    ([[0, 0], [1, np.inf], [2, 0]], "not finite"),
    ([0, 1, 2, 3], "shape"),
    ([[0, 0, 0], [1, 1, 1], [2, 0, 3]], "shape"),
    ([[0, 0], [0, 0], [0, 0]], "collinear"),
])
def test_bad_points_raise_design_error(bad, words):
    for fitter in (fit_circle_algebraic, fit_circle_geometric):
        with pytest.raises(DesignError) as exc:
            fitter(bad)
        assert words in str(exc.value) and str(exc.value).startswith("points")


def test_nearly_collinear_threshold_is_clear():
    """An arc of 1e-10 rad is rejected; one of 1e-6 rad (ratio ~1.3e-7) is accepted."""
    with pytest.raises(DesignError, match="collinear"):
        fit_circle_geometric(arc((0, 0), 1.0, 0.0, 1e-10, 10))
    fit_circle_algebraic(arc((0, 0), 1.0, 0.0, 1e-6, 10))


def test_multi_fit_errors_name_the_set():
    good = arc((0, 0), 1.0, 0, 2, 8)
    with pytest.raises(DesignError, match=r"point_sets\[1\]"):
        fit_circles_common_radius([good, [[0, 0], [1, 1], [2, 2]]])
    with pytest.raises(DesignError, match=r"point_sets\[0\]\[2\]"):
        fit_circles_common_center([np.array([[0, 0], [1, 1], [np.nan, 2]]), good])
    with pytest.raises(DesignError, match="empty"):
        fit_circles_common_center([])


def test_circle_residuals_sign():
    c = Circle(np.array([0.0, 0.0]), 2.0)
    np.testing.assert_allclose(c.residuals([[3.0, 0.0], [0.0, 1.0]]), [1.0, -1.0])


def test_dyad_annulus_closed_form():
    """Vilas & Ghosal eqs. (1), (2), (7): for a circle of radius R and a pivot at distance e
    from its centre, l_max = R + e and l_min = |R - e|, hence l_2 = min(R, e) and
    l_5 = max(R, e)."""
    R = 2.0
    pts = arc((1.0, 1.0), R, 0.0, 2 * np.pi * 35 / 36, 36)  # contains t = 0 and t = pi
    pivots = np.array([[1.5, 1.0], [-2.0, 1.0], [1.0 + R, 1.0]])[None]  # e = 0.5, 3, R
    lo, hi = dyad_annulus(pts, pivots)
    assert lo.shape == (1, 3)
    np.testing.assert_allclose(hi[0], [2.5, 5.0, 2 * R], atol=1e-12)
    np.testing.assert_allclose(lo[0], [1.5, 1.0, 0.0], atol=1e-12)
    l2, l5 = dyad_lengths(lo, hi)
    np.testing.assert_allclose(l2[0], [0.5, 2.0, R], atol=1e-12)
    np.testing.assert_allclose(l5[0], [2.0, 3.0, R], atol=1e-12)
    np.testing.assert_allclose(l2 + l5, hi)


def test_three_points_give_the_circumcircle():
    """Three points: every fit is the circumcircle (zero residuals)."""
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])  # right triangle: centre (2, 1.5), r 2.5
    for fit in (fit_circle_algebraic(pts), fit_circle_algebraic(pts, normalize=True),
                fit_circle_geometric(pts)):
        np.testing.assert_allclose(fit.center, [2.0, 1.5], atol=1e-12)
        assert fit.radius == pytest.approx(2.5, abs=1e-12)
    c, r = fit_circle_algebraic_batch(pts[None])
    np.testing.assert_allclose(c[0], [2.0, 1.5], atol=1e-12)
