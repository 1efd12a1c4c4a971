"""The check's Fourier orders measured together (DeJong 2011, sec. 5.5): the same numbers as
one order at a time, and the spline's one-look-up jets the same as its three evaluations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pedalpath import jobs
from pedalpath.robot.dynamics.control import fit_fourier, fit_fourier_columns, fourier_fit_matrix
from pedalpath.robot.mechanism import fourier as F
from pedalpath.robot.mechanism.workspace import check_path


def _kinked_design() -> dict[str, object]:
    # the default 50 x 22 cm ellipse with one point moved 3 mm: no order meets 0.33 mm, so
    # the check measures all 13 orders
    t = [2 * math.pi * k / 72 for k in range(72)]
    c, s = math.cos(math.radians(-6.0)), math.sin(math.radians(-6.0))
    pts = [[round(c * 25 * math.cos(a) - s * 11 * math.sin(a), 3),
            round(50 + s * 25 * math.cos(a) + c * 11 * math.sin(a), 3)] for a in t]
    pts[63][0] += 0.3
    return {"title": "kinked ellipse", "length_unit": "cm",
            "path": {"name": "kinked", "points": pts},
            "dimensioning": {"pantograph_link_length": 70.0}}


def test_orders_measured_together_equal_each_order_alone() -> None:
    d = jobs.load_design(_kinked_design(), "robot_check", allow_files=False)
    dev = jobs.run("robot_check", d).device
    jp = check_path(dev, d.path, d.check.samples).joint_path
    assert jp is not None
    batch = list(F._fitted_orders(dev, d.path, jp, 12))
    assert [m.order for m in batch] == list(range(13))
    for m in batch:
        one = F.fit_theta4_fourier(dev, jp, m.order, d.path)
        assert m.max_path_error == pytest.approx(one.max_path_error, rel=1e-12, abs=0)
        assert m.max_pointwise_error == pytest.approx(one.max_pointwise_error, rel=1e-12)
        np.testing.assert_allclose(m.coefficients, one.coefficients, rtol=1e-12, atol=1e-15)
    errs = [m.max_path_error for m in batch[1:]]
    assert min(errs) > 0.33e-3  # the case the batch is for: every order measured


@pytest.mark.parametrize("order", [0, 1, 3, 7])
def test_a_lower_order_fit_from_the_top_matrix(order: int) -> None:
    rng = np.random.default_rng(order)
    t3 = np.sort(rng.uniform(0, 2 * np.pi, 300)) + 4 * np.pi  # uneven, not reduced mod 2 pi
    t4 = 0.3 + 0.2 * np.cos(t3) - 0.1 * np.sin(3 * t3) + 0.01 * rng.standard_normal(300)
    A, sw = fourier_fit_matrix(t3, 9)
    a0, a, b = fit_fourier_columns(A, sw, t4, order)
    e0, ea, eb = fit_fourier(t3, t4, order)
    assert a0 == pytest.approx(e0, rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(a, ea, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(b, eb, rtol=1e-10, atol=1e-14)
    if order >= 3:  # the generating harmonics are found
        assert a0 == pytest.approx(0.3, abs=3e-3) and a[0] == pytest.approx(0.2, abs=3e-3)
        assert b[2] == pytest.approx(-0.1, abs=3e-3)


def test_jets_are_the_three_evaluations() -> None:
    d = jobs.load_design(_kinked_design(), "robot_check", allow_files=False)
    u = np.random.default_rng(1).uniform(-2.0, 3.0, 500)
    c, d1, d2 = d.path.jets(u)
    for der, got in enumerate((c, d1, d2)):
        np.testing.assert_array_equal(got, d.path.evaluate(u, der))
    # and a central difference of the point is the first derivative
    h = 1e-6
    fd = (d.path.evaluate(u + h) - d.path.evaluate(u - h)) / (2 * h)
    np.testing.assert_allclose(d1, fd, rtol=1e-5, atol=1e-9)
