"""Tests of pedalpath.fourbar.errors (Vilas & Ghosal eqs. (30)-(32)) and the paper check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pedalpath.exceptions import DesignError
from pedalpath.fourbar import (
    FourBar,
    PathErrors,
    coupler_curve,
    coupler_path,
    path_errors_exact,
    path_errors_printed,
    total_error,
)
from pedalpath.paths import Path, d_stride

CM = 0.01  # [m] per cm; the paper's Example 1 is printed in cm

# Vilas & Ghosal sec. 5.1 (Example 1, crank-length adjustment): shared parameters [cm, rad]
EX1_A = (15.271, -80.0)
EX1_L1, EX1_L3, EX1_L4, EX1_L5 = 19.980, 29.740, 24.750, 89.246
EX1_BETA, EX1_DELTA = 0.3146, 2.3803
# per path: crank l2 [cm], D half-stride a, chord height y0 [cm], printed E_max [cm]
EX1_PATHS = [(5.2428, 20.0, 4.0, 2.8592), (6.991, 27.0, 2.25, 3.0108), (9.236, 35.0, 0.0, 1.5172)]


def _ex1(l2: float, mode: int = 1, beta_sign: float = 1.0) -> FourBar:
    return FourBar(A=(EX1_A[0] * CM, EX1_A[1] * CM), l1=EX1_L1 * CM, l2=l2 * CM,
                   l3=EX1_L3 * CM, l4=EX1_L4 * CM, l5=EX1_L5 * CM,
                   beta=beta_sign * EX1_BETA, delta=EX1_DELTA, mode=mode)


def _d_points(a: float, y0: float) -> np.ndarray:
    """The 20 given points of the D (paths.d_stride: 11 on the arc incl. corners, 9 chord)."""
    return d_stride(a * CM, 0.4 * a * CM, y0 * CM).points


@pytest.mark.parametrize(("l2", "a", "y0", "printed"), EX1_PATHS)
def test_vilas_example1_emax(l2: float, a: float, y0: float, printed: float) -> None:
    """Vilas & Ghosal sec. 5.1: E_max = 2.8592 / 3.0108 / 1.5172 cm for paths 1/2/3.

    We obtain 2.8699 / 3.0214 / 1.5286 cm (+0.011 cm each). The maximum sits at the rear
    corner (-a, y0) of the D, a given point in any placement that includes the corners, so
    the figure does not depend on how the other 18 points are spaced.  Rounding the printed
    parameters (A, l1..l5, beta, delta to their last digit) moves E_max by up to 0.016 cm
    (linear worst case, see the next test), so the tolerance is 0.02 cm.
    Reproduced only with mode = +1 and beta counter-clockwise as eq. (29) prints it.
    """
    fb = _ex1(l2)
    assert fb.is_crank_rocker
    err = path_errors_exact(_d_points(a, y0), fb)
    assert abs(err.e_max / CM - printed) < 0.02
    corner = path_errors_exact(np.array([[-a * CM, y0 * CM]]), fb)
    assert math.isclose(err.e_max, corner.e_max, rel_tol=1e-12)


@pytest.mark.parametrize(("l2", "a", "y0", "printed"), EX1_PATHS)
def test_vilas_example1_offset_within_parameter_rounding(l2: float, a: float, y0: float,
                                                         printed: float) -> None:
    """The gap to the printed E_max (sec. 5.1) is within what rounding the printed parameters
    to their last digit can cause (linear worst case over A, l1..l5, beta, delta)."""
    corner = np.array([[-a * CM, y0 * CM]])
    base = [EX1_A[0], EX1_A[1], EX1_L1, l2, EX1_L3, EX1_L4, EX1_L5, EX1_BETA, EX1_DELTA]
    half = [5e-4, 5e-5, 5e-4, 5e-5 if l2 == 5.2428 else 5e-4, 5e-4, 5e-4, 5e-4, 5e-5, 5e-5]

    def emax(v: list[float]) -> float:
        fb = FourBar(A=(v[0] * CM, v[1] * CM), l1=v[2] * CM, l2=v[3] * CM, l3=v[4] * CM,
                     l4=v[5] * CM, l5=v[6] * CM, beta=v[7], delta=v[8])
        return path_errors_exact(corner, fb).e_max / CM

    e0 = emax(base)
    envelope = sum(abs(emax([x + (h if j == i else 0.0) for j, x in enumerate(base)]) - e0)
                   for i, h in enumerate(half))
    assert 0.005 < envelope < 0.02  # the tolerance of test_vilas_example1_emax
    assert abs(e0 - printed) <= envelope


def test_vilas_example1_conventions_are_unique() -> None:
    """The other three (mode, beta sign) combinations miss the printed E_max by > 50 cm."""
    l2, a, y0, printed = EX1_PATHS[0]
    for mode, bs in ((1, -1.0), (-1, 1.0), (-1, -1.0)):
        err = path_errors_exact(_d_points(a, y0), _ex1(l2, mode, bs))
        assert err.e_max / CM - printed > 50.0


def test_printed_metric_with_100_points_is_an_upper_bound() -> None:
    """Eq. (30) over 100 generated points >= the exact distance; equal as n grows."""
    l2, a, y0, _ = EX1_PATHS[2]
    fb = _ex1(l2)
    pts = _d_points(a, y0)
    exact = path_errors_exact(pts, fb)
    p100 = path_errors_printed(pts, coupler_curve(fb, n=100))
    p20k = path_errors_printed(pts, coupler_curve(fb, n=20000))
    assert np.all(p100.e_all >= exact.e_all - 1e-12)
    assert np.all(p20k.e_all >= exact.e_all - 1e-12)
    # spacing of 20000 samples on a ~1.6 m curve is ~8e-5 m: error within half of it
    assert np.max(p20k.e_all - exact.e_all) < 5e-5
    assert p100.e_max > exact.e_max  # 100 samples on path 3 over-estimate E_max


def test_exact_error_matches_path_spline_distance() -> None:
    """Independent cross-check: distance to a periodic spline through 4000 coupler points."""
    l2, a, y0, _ = EX1_PATHS[1]
    fb = _ex1(l2)
    pts = _d_points(a, y0)
    spline = coupler_path(fb, n=4000)
    assert isinstance(spline, Path)
    np.testing.assert_allclose(path_errors_exact(pts, fb).e_all, spline.distance(pts),
                               rtol=0, atol=1e-8)


def test_circle_coupler_closed_form() -> None:
    """Parallelogram (l1 = l3, l2 = l4): P runs on a circle of radius l2 about a known centre
    on half a turn per mode; a point at radius r from the centre is |r - l2| away."""
    fb = FourBar(A=(0.0, 0.0), l1=0.5, l2=0.2, l3=0.5, l4=0.2, l5=0.0, beta=0.0, delta=0.0,
                 mode=-1)  # l5 = 0: P = B, exactly the crank circle for either branch
    rng = np.random.default_rng(1)
    ang, r = rng.uniform(0, 2 * np.pi, 30), rng.uniform(0.0, 0.6, 30)
    pts = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
    err = path_errors_exact(pts, fb)
    np.testing.assert_allclose(err.e_all, np.abs(r - 0.2), atol=1e-12)
    assert math.isclose(err.e_path, float(np.sum(np.abs(r - 0.2))), rel_tol=1e-12)
    assert math.isclose(err.e_max, float(np.max(np.abs(r - 0.2))), rel_tol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(0, 2**32 - 1))
def test_printed_metric_brute_force(n_given: int, n_gen: int, seed: int) -> None:
    """Eq. (30): e_j = min_i |P_Ci - P_j| (brute-force double loop); eqs. (31)-(32)."""
    rng = np.random.default_rng(seed)
    g, c = rng.normal(size=(n_given, 2)), rng.normal(size=(n_gen, 2))
    err = path_errors_printed(g, c)
    ref = [min(math.dist(p, q) for q in c) for p in g]
    np.testing.assert_allclose(err.e_all, ref, rtol=1e-12)
    assert err.e_max == max(err.e_all) and math.isclose(err.e_path, sum(ref), rel_tol=1e-12)
    other = path_errors_printed(c, g)
    assert math.isclose(total_error([err, other]), err.e_path + other.e_path)


def test_total_error_vilas_table1_sums() -> None:
    """Eq. (32) on Table 1's E_path (Type I: 1.987 + 1.813 = 3.800 printed)."""
    errs = [PathErrors(e_max=v, e_path=v, e_all=np.array([v])) for v in (1.987, 1.813)]
    assert math.isclose(total_error(errs), 3.800, rel_tol=1e-12)


def test_bad_inputs() -> None:
    fb = _ex1(EX1_PATHS[0][0])
    with pytest.raises(DesignError, match="given"):
        path_errors_exact(np.zeros((3, 3)), fb)
    with pytest.raises(DesignError, match="generated"):
        path_errors_printed(np.zeros((3, 2)), np.full((4, 2), np.nan))
    with pytest.raises(DesignError, match="errors"):
        total_error([1.0])  # type: ignore[list-item]
    with pytest.raises(DesignError, match="n_dense"):
        path_errors_exact(np.zeros((3, 2)), fb, n_dense=2)
