"""Path.project_near: the Newton projection onto a closed spline (the pedal errors of the
theta34 Fourier model, DeJong 2011 sec. 5.5, use it), against closed forms and dense searches."""

from __future__ import annotations

import numpy as np
import pytest

from pedalpath.exceptions import DesignError
from pedalpath.paths import shapes
from pedalpath.robot.mechanism import fourier as F


@pytest.fixture(scope="module")
def path():
    return shapes.ellipse((0.0, 0.5), (0.25, 0.11), tilt=-0.1, n=72)


def test_circle_projection_is_exact():
    """The closest point of a circle of radius R to a point at distance r from the centre
    is at |r - R| (a closed form; the spline of 400 points matches it to its own error)."""
    R = 0.2
    c = shapes.bicycle_circle((0.1, 0.4), R, n=400)
    rng = np.random.default_rng(3)
    u0 = rng.uniform(0, 1, 300)
    ang = 2 * np.pi * u0 + rng.normal(0, 0.01, u0.size)  # start near the true parameter
    r = R * rng.uniform(0.7, 1.3, u0.size)
    pts = np.column_stack([0.1 + r * np.cos(ang), 0.4 + r * np.sin(ang)])
    # the circle's parameter runs from its first point; find each point's start by angle
    first = np.arctan2(*(c.points[0] - (0.1, 0.4))[::-1])
    t, rad = c.points[1] - c.points[0], c.points[0] - (0.1, 0.4)
    sense = np.sign(t[0] * rad[1] - t[1] * rad[0])
    u_start = (sense * -(ang - first) / (2 * np.pi)) % 1.0
    _u, d = c.project_near(pts, u_start)
    np.testing.assert_allclose(d, np.abs(r - R), atol=1e-9)


def test_matches_a_dense_search_and_the_numpy_newton(path):
    rng = np.random.default_rng(7)
    u0 = np.sort(rng.uniform(0, 1, 500))
    normal = path.evaluate(u0, 1)[:, ::-1] * (1, -1)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    pts = path.evaluate(u0) + normal * rng.uniform(-0.01, 0.01, (u0.size, 1))
    u, d = path.project_near(pts, u0 + rng.normal(0, 0.002, u0.size))
    dense = path.evaluate(np.arange(200_000) / 200_000)
    brute = np.array([np.min(np.hypot(*(dense - p).T)) for p in pts[::25]])
    # the dense search over-estimates by at most ~(spacing / 2)^2 / (2 d) ~ 1e-9 here
    assert np.all(d[::25] <= brute + 1e-12) and np.all(brute - d[::25] < 5e-9)
    np.testing.assert_allclose(np.hypot(*(path.evaluate(u) - pts).T), d, atol=1e-15)


def test_pedal_errors_are_the_distances_to_the_path():
    """The path error of each Fourier model's pedal point is its distance to the desired
    path (a dense search of 200 000 path points, refined 2000-fold around its best, bounds it
    from above within ~1e-12)."""
    from pedalpath import jobs

    d = jobs.load_design("examples/dejong_default.toml", "robot_check")
    o = jobs.run("robot_check", d)
    jp = o.report.joint_path
    grid = np.arange(200_000) / 200_000
    dense = d.path.evaluate(grid)

    def nearest(p):
        j = np.argmin(np.hypot(*(dense - p).T))
        fine = d.path.evaluate(grid[j] + np.linspace(-1, 1, 4001) / 200_000)
        return np.min(np.hypot(*(fine - p).T))

    for k in (0, 1, 3, 6):
        m = F.fit_theta4_fourier(o.device, jp, k)
        err, pointwise = F.pedal_errors(o.device, d.path, jp, m)
        xm = F.pedal_from_theta34(o.device, jp.theta3, m.evaluate(jp.theta3))
        np.testing.assert_allclose(pointwise, np.hypot(*(xm - jp.pedal).T), rtol=1e-12)
        idx = np.argsort(err)[-5:]  # the largest errors, the ones the verdict reads
        brute = np.array([nearest(xm[i]) for i in idx])
        assert np.all(err[idx] <= brute + 1e-12) and np.all(brute - err[idx] < 1e-11)
        assert err.max() > 0  # a real error to compare, not two zeros


def test_one_start_per_point_is_required(path):
    with pytest.raises(DesignError, match="u0: 3 parameters for 2 points"):
        path.project_near(np.zeros((2, 2)), np.zeros(3))
