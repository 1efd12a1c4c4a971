"""Tests of pedalpath.paths: closed periodic-spline paths and named shapes
(Vilas & Ghosal sec. 2 and 5.1; DeJong et al. 2011 sec. 3.3, Fig. 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import ellipe

from pedalpath.exceptions import DesignError
from pedalpath.paths import (
    Path,
    bicycle_circle,
    d_stride,
    ellipse,
    path_from_csv,
    ski,
    stair_climber,
    superellipse,
)


def ramanujan(a, b):
    h = ((a - b) / (a + b)) ** 2
    return math.pi * (a + b) * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))


# ---------------------------------------------------------------- the spline


def test_spline_passes_through_given_points():
    p = d_stride(20.0, 8.0, 4.0)
    np.testing.assert_allclose(p.evaluate(p.param_of_points()), p.points, atol=1e-12)
    u = p.param_of_points()
    assert u[0] == 0.0 and np.all(np.diff(u) > 0) and u[-1] < 1.0


def test_parameter_is_normalised_chord_length():
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0], [0.0, 4.0]])
    u = Path.from_points(pts).param_of_points()
    np.testing.assert_allclose(u, [0.0, 3 / 14, 7 / 14, 10 / 14])


def test_spline_is_periodic_c2():
    p = ellipse(axes=(0.3, 0.1), tilt=0.2, n=17)
    for der in range(3):
        np.testing.assert_allclose(p.evaluate(0.0, der), p.evaluate(1.0 - 1e-13, der),
                                   atol=1e-9 * (1 + np.abs(p.evaluate(0.0, der)).max()))
    np.testing.assert_allclose(p.evaluate(1.25), p.evaluate(0.25), atol=1e-14)


def test_derivative_matches_finite_difference():
    p = ellipse(axes=(2.0, 1.0), n=30)
    u, h = np.linspace(0.05, 0.95, 9), 1e-6
    fd = (p.evaluate(u + h) - p.evaluate(u - h)) / (2 * h)
    np.testing.assert_allclose(p.evaluate(u, 1), fd, rtol=1e-6, atol=1e-6)


def test_evaluate_shapes():
    p = bicycle_circle(radius=1.0, n=12)
    assert p.evaluate(0.3).shape == (2,)
    assert p.evaluate(np.zeros((3, 4))).shape == (3, 4, 2)
    assert p.tangents(np.zeros(5)).shape == (5, 2)


# ---------------------------------------------------------------- lengths, areas


def test_circle_length_is_2_pi_r():
    r = 0.17
    p = bicycle_circle(radius=r, n=100)
    assert p.length == pytest.approx(2 * math.pi * r, rel=1e-7)


@pytest.mark.parametrize("a, b", [(3.0, 1.0), (0.253, 0.086), (1.0, 0.9)])
def test_ellipse_length_vs_elliptic_integral(a, b):
    """Perimeter 4 a E(e^2) (scipy.special.ellipe) and Ramanujan's approximation."""
    p = ellipse(axes=(a, b), tilt=0.3, center=(1.0, -2.0), n=200)
    exact = 4 * a * ellipe(1 - (b / a) ** 2)
    assert p.length == pytest.approx(exact, rel=1e-6)
    assert p.length == pytest.approx(ramanujan(a, b), rel=1e-6)


def test_ellipse_area_centroid_bounds():
    a, b, c = 0.25, 0.11, np.array([0.4, 0.5])
    p = ellipse(center=c, axes=(a, b), n=120)
    assert p.signed_area == pytest.approx(math.pi * a * b, rel=1e-7)
    np.testing.assert_allclose(p.centroid, c, atol=1e-12)
    np.testing.assert_allclose(p.bounds, [c[0] - a, c[0] + a, c[1] - b, c[1] + b], atol=1e-7)
    tilted = ellipse(center=c, axes=(a, b), tilt=0.6, n=120)
    half_w = math.hypot(a * math.cos(0.6), b * math.sin(0.6))
    assert tilted.bounds[1] - c[0] == pytest.approx(half_w, rel=1e-6)


def test_polygon_area_of_square_spline_is_between_inscribed_bounds():
    """A spline through a square's corners bulges outward: area > the square's."""
    sq = Path.from_points([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert 1.0 < sq.signed_area < math.pi / 2
    np.testing.assert_allclose(sq.centroid, [0.5, 0.5], atol=1e-12)


def test_arclength_resampling_is_equal_arclength():
    p = ellipse(axes=(3.0, 1.0), n=40)
    u = p.param_at_arclength(p.length * np.arange(30) / 30)
    s = p.arclength(u)
    np.testing.assert_allclose(np.diff(s), p.length / 30, rtol=1e-10)
    np.testing.assert_allclose(p.resample(30, by="arclength"), p.evaluate(u), atol=1e-12)
    assert p.arclength(1.0) == pytest.approx(p.length, rel=1e-13)


# ---------------------------------------------------------------- frames, orientation


def test_normals_orthogonal_unit_and_inward_for_ccw():
    p = ellipse(axes=(3.0, 1.0), tilt=0.4, n=50)
    u = np.linspace(0, 1, 101)
    t, nrm = p.tangents(u), p.normals(u)
    np.testing.assert_allclose(np.sum(t * nrm, -1), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.hypot(*nrm.T), 1.0, atol=1e-14)
    np.testing.assert_allclose(t[:, 0] * nrm[:, 1] - t[:, 1] * nrm[:, 0], 1.0, atol=1e-14)
    inward = p.centroid - p.evaluate(u)
    assert p.orientation == 1 and np.all(np.sum(nrm * inward, -1) > 0)


def test_orientation_flips_with_reversed():
    p = d_stride(27.0, 10.8, 2.25)
    r = p.reversed()
    assert p.orientation == 1 and r.orientation == -1
    assert r.signed_area == pytest.approx(-p.signed_area, rel=1e-12)
    assert r.length == pytest.approx(p.length, rel=1e-12)
    np.testing.assert_array_equal(r.points[0], p.points[0])
    np.testing.assert_array_equal(r.reversed().points, p.points)


def test_curvature_of_circle():
    p = bicycle_circle(radius=2.0, n=100)
    # second derivatives of an interpolating cubic are O(h^2) accurate: (2 pi/100)^2/12 ~ 3e-4
    np.testing.assert_allclose(p.curvature(np.linspace(0, 1, 13)), 0.5, rtol=1e-3)
    assert np.all(bicycle_circle(radius=2.0, n=20).reversed().curvature([0.1, 0.6]) < 0)


# ---------------------------------------------------------------- distances


def test_distance_to_circle_at_known_offsets():
    r = 0.2
    p = bicycle_circle(center=(0.1, -0.3), radius=r, n=200)
    rng = np.random.default_rng(0)
    ang = rng.uniform(0, 2 * np.pi, 200)
    off = rng.uniform(-0.9 * r, 2 * r, 200)
    q = np.array([0.1, -0.3]) + (r + off)[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    u, d = p.closest(q)
    np.testing.assert_allclose(d, np.abs(off), atol=1e-6 * r)
    foot = p.evaluate(u)
    np.testing.assert_allclose(np.arctan2(foot[:, 1] + 0.3, foot[:, 0] - 0.1),
                               np.angle(np.exp(1j * ang)), atol=1e-5)


def test_distance_to_ellipse_along_true_normals():
    """Points offset by delta along the exact ellipse normal are delta away (delta below the
    smallest radius of curvature b^2/a, so the foot point is unique)."""
    a, b = 0.3, 0.12
    p = ellipse(axes=(a, b), n=300)
    t = np.linspace(0, 2 * np.pi, 73)
    foot = np.column_stack([a * np.cos(t), b * np.sin(t)])
    nrm = np.column_stack([b * np.cos(t), a * np.sin(t)])
    nrm /= np.hypot(*nrm.T)[:, None]
    delta = np.linspace(-0.04, 0.1, 73)
    d = p.distance(foot + delta[:, None] * nrm)
    np.testing.assert_allclose(d, np.abs(delta), atol=1e-6 * a)


def test_closest_beats_dense_sampling():
    p = d_stride(35.0, 14.0)
    q = np.random.default_rng(1).uniform(-40, 40, (50, 2))
    _, d = p.closest(q)
    dense = p.evaluate(np.linspace(0, 1, 200_001))
    brute = np.sqrt(((q[:, None] - dense[None]) ** 2).sum(-1)).min(1)
    assert np.all(d <= brute + 1e-12)
    np.testing.assert_allclose(d, brute, atol=1e-6)


def test_given_points_are_at_zero_distance():
    p = stair_climber(n=30)
    u, d = p.closest(p.points)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.mod(u - p.param_of_points() + 0.5, 1) - 0.5, 0, atol=1e-10)


# ---------------------------------------------------------------- Fourier


def test_fourier_of_circle_is_exact_at_order_one():
    r = 0.17
    p = bicycle_circle(center=(0.2, 0.1), radius=r, n=64)
    f = p.fourier(1)
    assert f.max_error < 1e-6 * r  # the spline's own deviation from the circle: ~1.3e-7 r
    np.testing.assert_allclose(f.coefficients[0, 0], [0.2, 0.1], atol=1e-9)
    np.testing.assert_allclose(f.coefficients[1], [[r, 0.0], [0.0, r]], atol=1e-7 * r)


def test_fourier_of_ellipse_converges():
    """An ellipse sampled evenly in angle is an order-1 curve in the angle, but the chord-length
    parameter u is not proportional to the angle, so the u-series needs more harmonics; the
    error must fall steadily with the order and the order-1 term must carry the ellipse axes."""
    a, b = 0.25, 0.11
    p = ellipse(axes=(a, b), n=100)
    errs = [p.fourier(k).max_error for k in (1, 3, 7, 15, 31)]
    assert all(e1 < e0 for e0, e1 in zip(errs, errs[1:], strict=False))
    assert errs[-1] < 1e-3 * errs[0]
    c = ellipse(center=(0.3, -0.1), axes=(a, b), n=100).fourier(1).coefficients
    np.testing.assert_allclose(c[0, 0], [0.3, -0.1], atol=1e-12)  # mean = centre (symmetry)
    assert c[1, 0, 0] > 0 and c[1, 1, 1] > 0  # counter-clockwise, starting at (+a, 0)
    np.testing.assert_allclose([c[1, 0, 1], c[1, 1, 0]], 0.0, atol=1e-12)


def test_fourier_evaluate_and_derivative():
    p = ski(n=40)
    f = p.fourier(12)
    u = np.linspace(0, 1, 50)
    assert np.max(np.hypot(*(f.evaluate(u) - p.evaluate(u)).T)) <= f.max_error * 1.5
    h = 1e-6
    fd = (f.evaluate(u + h) - f.evaluate(u - h)) / (2 * h)
    np.testing.assert_allclose(f.evaluate(u, 1), fd, atol=1e-5)
    assert f.order == 12 and f.coefficients.shape == (13, 2, 2)


# ---------------------------------------------------------------- D stride (Vilas & Ghosal 5.1)


@pytest.mark.parametrize("a, y0", [(20.0, 4.0), (27.0, 2.25), (35.0, 0.0)])
def test_vilas_example1_d_paths(a, y0):
    """Vilas & Ghosal sec. 5.1: stride 2a, b = 2a/5, chord on y = y0, 20 data points."""
    b = 2 * a / 5
    p = d_stride(a, b, y0)
    assert p.n_points == 20
    pts = p.points
    on_chord = np.isclose(pts[:, 1], y0, atol=1e-12)
    on_arc = np.isclose((pts[:, 0] / a) ** 2 + ((pts[:, 1] - y0) / b) ** 2, 1.0, atol=1e-12)
    assert np.all(on_chord | on_arc)
    assert on_arc.sum() == 12 and (on_chord & ~on_arc).sum() == 8  # corners lie on both
    np.testing.assert_allclose(pts[0], [a, y0])
    assert len(np.unique(np.round(pts, 9), axis=0)) == 20
    x0, x1, _, y1 = p.bounds
    assert y1 == pytest.approx(y0 + b, rel=1e-3) and x1 - x0 == pytest.approx(2 * a, rel=5e-3)


def test_vilas_example1_refine_20_to_50():
    """'Each path is specified by 20 data points. The path is further refined to 50 points
    using spline interpolation' (Vilas & Ghosal sec. 5.1)."""
    p = d_stride(20.0, 8.0, 4.0)
    r = p.resample(50)
    assert r.shape == (50, 2)
    np.testing.assert_allclose(r[0], p.points[0], atol=1e-12)
    np.testing.assert_allclose(p.distance(r), 0.0, atol=1e-9)
    q = p.resampled(50)
    assert q.n_points == 50 and q.name == p.name
    assert q.length == pytest.approx(p.length, rel=2e-3)
    # the refined arc points stay on the true half-ellipse to 1 % of the D height
    top = r[r[:, 1] > 4.0 + 2.0]
    rad = np.hypot(top[:, 0] / 20.0, (top[:, 1] - 4.0) / 8.0)
    np.testing.assert_allclose(rad, 1.0, atol=0.01)


def test_d_stride_placement_options():
    p = d_stride(1.0, 0.4, n_arc=7, n_chord=3)
    assert p.n_points == 10
    np.testing.assert_allclose(p.points[7:, 0], [-0.5, 0.0, 0.5])
    assert d_stride(1.0, 0.4, n=30).n_points == 30
    assert d_stride(1.0, 0.4, n_arc=5, n=9).n_points == 9
    with pytest.raises(DesignError, match="n_chord"):
        d_stride(1.0, 0.4, n_arc=5, n_chord=0)
    with pytest.raises(DesignError, match="^b:"):
        d_stride(1.0, -0.4)


# ---------------------------------------------------------------- other named shapes


def test_named_shapes_extents():
    sc = stair_climber(height=0.36, width=0.08)
    x0, x1, y0, y1 = sc.bounds
    # n = 50 does not sample t = pi/2: the spline top is within 1e-3 of the true one
    assert (x1 - x0, y1 - y0) == (pytest.approx(0.08, rel=1e-9), pytest.approx(0.36, rel=1e-3))
    sk = ski(length=0.6, height=0.06)
    x0, x1, y0, y1 = sk.bounds
    # the spline through the superellipse points overshoots its flat runs by ~0.15 %
    assert x1 - x0 == pytest.approx(0.6, rel=5e-3) and y1 - y0 == pytest.approx(0.06, rel=5e-3)
    # superellipse p = 4 encloses more of its bounding box than the ellipse pi/4
    assert sk.signed_area / (0.6 * 0.06) > 0.85
    bc = bicycle_circle(center=(1, 2), radius=0.17)
    np.testing.assert_allclose(bc.centroid, [1, 2], atol=1e-12)
    for shape in (sc, sk, bc, ellipse()):
        assert shape.orientation == 1


def test_superellipse_area():
    """Area of |x/a|^p + |y/b|^p = 1 is 4ab Gamma(1+1/p)^2 / Gamma(1+2/p)."""
    a, b, pe = 2.0, 1.0, 4.0
    s = superellipse(axes=(a, b), exponent=pe, n=400)
    exact = 4 * a * b * math.gamma(1 + 1 / pe) ** 2 / math.gamma(1 + 2 / pe)
    assert s.signed_area == pytest.approx(exact, rel=1e-4)


# ---------------------------------------------------------------- transforms (hypothesis)


@settings(max_examples=25, deadline=None)
@given(dx=st.floats(-10, 10), dy=st.floats(-10, 10), s=st.floats(0.01, 100),
       angle=st.floats(0, 2 * np.pi))
def test_similarity_transforms(dx, dy, s, angle):
    p = d_stride(0.2, 0.08, 0.0)
    for q in (p.translated(dx, dy), p.rotated(angle, (dx, dy))):
        assert q.length == pytest.approx(p.length, rel=1e-10)
        assert q.signed_area == pytest.approx(p.signed_area, rel=1e-9)
    t = p.translated(dx, dy)
    np.testing.assert_allclose(t.centroid, p.centroid + [dx, dy], atol=1e-9)
    sc = p.scaled(s)
    assert sc.length == pytest.approx(s * p.length, rel=1e-10)
    assert sc.signed_area == pytest.approx(s * s * p.signed_area, rel=1e-9)
    u = np.linspace(0, 1, 7)
    np.testing.assert_allclose(sc.evaluate(u), s * p.evaluate(u), atol=1e-12 * s)


# ---------------------------------------------------------------- validation


def test_closing_duplicate_is_dropped():
    pts = [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]
    assert Path.from_points(pts).n_points == 4


@pytest.mark.parametrize("pts, words", [
    ([[0, 0], [1, 0], [1, 1]], "3 points; expected at least 4"),
    ([[0, 0], [1, 0], [1, 1], [1, 1], [0, 1]], "P[3]: [1.0, 1.0] repeats point 2"),
    ([[0, 0], [1, 0], [1, 1], [0, 1], [1e-15, 0]], "do not repeat the first point"),
    ([[0, 0], [1, 0], [1, np.nan], [0, 1]], "P[2]"),
    ([[0, 0], [1, 0], [1, 1], [0, np.inf]], "P[3]: [0.0, inf] is not finite"),
    ([0, 1, 2, 3], "P: shape (4,) is not (N, 2)"),
    ([[0, 0], [1, 1], [1, 0], [0, 1]], "edge 0 (points 0-1) crosses edge 2 (points 2-3)"),
    ([[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]], "crosses edge"),
    ("abc", "cannot be read"),
])
def test_validation_messages_name_field_and_index(pts, words):
    with pytest.raises(DesignError) as exc:
        Path.from_points(pts, field="P")
    assert words in str(exc.value)
    assert str(exc.value).startswith("P") and exc.value.field == "P"


def test_direct_constructor_also_validates():
    with pytest.raises(DesignError, match="points: 3 points"):
        Path(np.array([[0, 0], [1, 0], [1, 1]]))


def test_bad_arguments():
    p = ellipse()
    with pytest.raises(DesignError, match="by:"):
        p.resample(10, by="angle")  # type: ignore[arg-type]
    with pytest.raises(DesignError, match="n:"):
        p.resample(2)
    with pytest.raises(DesignError, match="order"):
        p.fourier(-1)
    with pytest.raises(DesignError, match="factor"):
        p.scaled(0.0)
    with pytest.raises(DesignError, match="axes"):
        ellipse(axes=(0.0, 1.0))


# ---------------------------------------------------------------- CSV


def test_path_from_csv_with_header_and_scale(tmp_path):
    f = tmp_path / "stride.csv"
    f.write_text("x_cm, y_cm\n0, 0\n10, 0\n10, 5  # corner\n\n0, 5\n")
    p = path_from_csv(f, scale=0.01)
    np.testing.assert_allclose(p.points, np.array([[0, 0], [0.1, 0], [0.1, 0.05], [0, 0.05]]))
    assert p.name == "stride.csv"
    g = tmp_path / "tabs.txt"
    g.write_text("0\t0\n1\t0\n1\t1\n0\t1\n0\t0\n")
    assert path_from_csv(g).n_points == 4


def test_path_from_csv_errors(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("x,y\n0,0\n1,0\n1,oops\n0,1\n")
    with pytest.raises(DesignError, match=r"bad.csv: line 4 '1,oops' is not two numbers"):
        path_from_csv(f)
    with pytest.raises(DesignError, match="cannot read"):
        path_from_csv(tmp_path / "missing.csv")
    g = tmp_path / "short.csv"
    g.write_text("0,0\n1,0\n1,1\n")
    with pytest.raises(DesignError, match=r"short.csv: 3 points"):
        path_from_csv(g)


def _brute_force_crossing(p):
    """Reference: first pair of non-adjacent edges that intersect (plain loops)."""
    n = len(p)

    def orient(o, q, r):
        return (q[0] - o[0]) * (r[1] - o[1]) - (q[1] - o[1]) * (r[0] - o[0])

    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            a, b, c, d = p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]
            if orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0:
                return i, j
    return None


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(4, 12), star=st.booleans())
def test_self_intersection_matches_brute_force(seed, n, star):
    """The x-sweep edge test agrees with an all-pairs loop (random and star-shaped polygons)."""
    rng = np.random.default_rng(seed)
    if star:  # simple polygon: random radii at sorted angles
        t = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.2, 1.0, n)
        pts = np.column_stack([r * np.cos(t), r * np.sin(t)])
    else:
        pts = rng.uniform(-1, 1, (n, 2))
    ref = _brute_force_crossing(pts)
    if ref is None:
        assert Path.from_points(pts).n_points == n  # must not raise
    else:
        with pytest.raises(DesignError, match=f"edge {ref[0]} .* crosses edge {ref[1]} "):
            Path.from_points(pts)
