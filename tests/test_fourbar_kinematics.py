"""Tests of pedalpath.fourbar.kinematics (Vilas & Ghosal eqs. (26)-(29))."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from pedalpath.exceptions import DesignError
from pedalpath.fourbar import (
    FourBar,
    GrashofClass,
    coupler_curve,
    coupler_curves,
    crank_rotatable,
    dead_centre_angles,
    grashof_class,
    grashof_classes,
    positions,
    transmission_angle,
)

PHI = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)

lengths = st.floats(0.3, 1.0)
angles = st.floats(-math.pi, math.pi)


@st.composite
def crank_rockers(draw: st.DrawFn) -> FourBar:
    fb = FourBar(A=(draw(st.floats(-1, 1)), draw(st.floats(-1, 1))), l1=draw(lengths),
                 l2=draw(st.floats(0.02, 0.25)), l3=draw(lengths), l4=draw(lengths),
                 l5=draw(st.floats(0.0, 1.5)), beta=draw(angles), delta=draw(angles),
                 mode=draw(st.sampled_from([1, -1])))
    assume(fb.is_crank_rocker)
    # keep away from the change-point boundary so the loop is well conditioned
    s = sorted([fb.l1, fb.l2, fb.l3, fb.l4])
    assume(s[1] + s[2] - s[0] - s[3] > 0.02)
    return fb


def _dist(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1])


@settings(max_examples=60, deadline=None)
@given(crank_rockers())
def test_loop_closure_eq28_eq29(fb: FourBar) -> None:
    """|AB| = l2, |BC| = l3, |DC| = l4, |BP| = l5 at every crank angle (eqs. (28)-(29))."""
    pos = positions(fb, PHI)
    assert pos.valid.all()
    assert np.max(np.abs(_dist(pos.B, np.array(fb.A)) - fb.l2)) < 1e-9
    assert np.max(np.abs(_dist(pos.C, pos.B) - fb.l3)) < 1e-9
    assert np.max(np.abs(_dist(pos.C, np.array(fb.D)) - fb.l4)) < 1e-9
    assert np.max(np.abs(_dist(pos.P, pos.B) - fb.l5)) < 1e-9


@settings(max_examples=40, deadline=None)
@given(crank_rockers())
def test_freudenstein_equation(fb: FourBar) -> None:
    """K1 cos psi - K2 cos phi + K3 = cos(phi - psi) (Freudenstein 1955), angles from AD."""
    pos = positions(fb, PHI)
    k1, k2 = fb.l1 / fb.l2, fb.l1 / fb.l4
    k3 = (fb.l2**2 - fb.l3**2 + fb.l4**2 + fb.l1**2) / (2 * fb.l2 * fb.l4)
    lhs = k1 * np.cos(pos.psi) - k2 * np.cos(PHI) + k3
    assert np.max(np.abs(lhs - np.cos(PHI - pos.psi))) < 1e-9 * max(k1, k2, k3)


@settings(max_examples=40, deadline=None)
@given(crank_rockers())
def test_mode_is_the_sign_of_eq26(fb: FourBar) -> None:
    """psi equals the literal half-angle formula of eq. (26) with the sign ``mode``."""
    d, th = fb.delta, fb.delta + PHI
    l1, l2, l3, l4 = fb.l1, fb.l2, fb.l3, fb.l4
    q = 2 * l1 * l4 * np.cos(d) - 2 * l2 * l4 * np.cos(th)  # eq. (27)
    r = 2 * l1 * l4 * np.sin(d) - 2 * l2 * l4 * np.sin(th)
    s = l1**2 + l4**2 + l2**2 - l3**2 - 2 * l1 * l2 * (np.cos(d) * np.cos(th)
                                                       + np.sin(d) * np.sin(th))
    ok = np.abs(s - q) > 1e-3 * np.hypot(q, r)  # the half-angle form divides by S - Q
    lit = -d + 2 * np.arctan((-r + fb.mode * np.sqrt(q**2 + r**2 - s**2)) / (s - q))
    psi = positions(fb, PHI).psi
    diff = np.angle(np.exp(1j * (lit - psi)))[ok]
    assert np.max(np.abs(diff)) < 1e-8
    # geometric meaning: C lies on the counter-clockwise side of D->B for mode = +1
    pos = positions(fb, PHI)
    db, dc = pos.B - np.array(fb.D), pos.C - np.array(fb.D)
    cross = db[:, 0] * dc[:, 1] - db[:, 1] * dc[:, 0]
    assert np.all(np.sign(cross) == fb.mode)


@settings(max_examples=30, deadline=None)
@given(crank_rockers())
def test_eq6_inverts_eq29(fb: FourBar) -> None:
    """Eq. (6) (C from P and B, rotation by -beta) recovers C from the traced P."""
    assume(fb.l5 > 1e-3)
    pos = positions(fb, PHI)
    k, cb, sb = fb.l3 / fb.l5, math.cos(fb.beta), math.sin(fb.beta)
    w = pos.P - pos.B
    cx = pos.B[:, 0] + k * (w[:, 0] * cb + w[:, 1] * sb)  # eq. (6)
    cy = pos.B[:, 1] + k * (w[:, 1] * cb - w[:, 0] * sb)
    assert np.max(np.hypot(cx - pos.C[:, 0], cy - pos.C[:, 1])) < 1e-9


@pytest.mark.parametrize(
    ("links", "expected"),
    [
        ((10.0, 3.0, 8.0, 7.0), GrashofClass.CRANK_ROCKER),  # shortest = crank
        ((3.0, 10.0, 8.0, 7.0), GrashofClass.DOUBLE_CRANK),  # shortest = ground (drag link)
        ((10.0, 7.0, 3.0, 8.0), GrashofClass.DOUBLE_ROCKER),  # shortest = coupler
        ((10.0, 8.0, 7.0, 3.0), GrashofClass.ROCKER_CRANK),  # shortest = output
        ((10.0, 6.0, 7.0, 8.0), GrashofClass.TRIPLE_ROCKER),  # s + l = 16 > 15
        ((5.0, 2.0, 4.0, 3.0), GrashofClass.CHANGE_POINT),  # s + l = p + q = 7
        ((4.0, 2.0, 4.0, 2.0), GrashofClass.CHANGE_POINT),  # parallelogram
    ],
)
def test_grashof_textbook_cases(links: tuple[float, ...], expected: GrashofClass) -> None:
    """Grashof's criterion (Vilas & Ghosal constraint 5; Norton, Design of Machinery 2.12)."""
    assert grashof_class(*links) is expected
    assert grashof_classes(*[np.array([v, v]) for v in links]).tolist() == [expected] * 2
    fb = FourBar(A=(0.0, 0.0), l1=links[0], l2=links[1], l3=links[2], l4=links[3], l5=1.0,
                 beta=0.0, delta=0.0)
    rotatable = expected in (GrashofClass.CRANK_ROCKER, GrashofClass.DOUBLE_CRANK,
                             GrashofClass.CHANGE_POINT)
    assert crank_rotatable(fb) is rotatable
    # independent check: the loop closes at every crank angle iff the crank is rotatable
    # (grid avoids the exact change-point angles 0 and pi)
    assert bool(positions(fb, PHI + 1e-3).valid.all()) is rotatable


def test_parallelogram_coupler_translates() -> None:
    """l1 = l3, l2 = l4: on the parallel branch C - B = D - A, P runs on a circle of radius l2.

    At the change points phi = 0, pi the two branches meet; a fixed sign of eq. (26) is the
    parallel branch on one half-turn and the anti-parallel branch on the other.
    """
    l1, l2, l5, beta = 0.5, 0.2, 0.3, 0.7
    upper = np.linspace(0.01, np.pi - 0.01, 200)
    for mode, phi in ((-1, upper), (1, upper + np.pi)):
        fb = FourBar(A=(0.1, -0.2), l1=l1, l2=l2, l3=l1, l4=l2, l5=l5, beta=beta, delta=0.4,
                     mode=mode)
        pos = positions(fb, phi)
        ad = np.array(fb.D) - np.array(fb.A)
        assert np.max(np.abs(pos.C - pos.B - ad)) < 1e-9
        # the rocker stays parallel to the crank
        assert np.max(np.abs(np.angle(np.exp(1j * (pos.psi - phi))))) < 1e-9
        centre = np.array(fb.A) + (l5 / l1) * np.array(
            [ad[0] * math.cos(beta) - ad[1] * math.sin(beta),
             ad[0] * math.sin(beta) + ad[1] * math.cos(beta)])
        assert np.max(np.abs(_dist(pos.P, centre) - l2)) < 1e-9
        # the other sign is the anti-parallel (crossed) branch: C - B is not constant
        anti = positions(FourBar(A=fb.A, l1=l1, l2=l2, l3=l1, l4=l2, l5=l5, beta=beta,
                                 delta=0.4, mode=-mode), phi)
        assert np.max(np.abs(anti.C - anti.B - ad)) > 0.1 * l2


def test_change_point_linkage() -> None:
    """s + l = p + q (5, 2, 4, 3): all links collinear at phi = pi, both modes coincide there,
    transmission angle pi; elsewhere the two modes differ and the loop always closes."""
    fbs = [FourBar(A=(0.0, 0.0), l1=5.0, l2=2.0, l3=4.0, l4=3.0, l5=1.0, beta=0.3, delta=0.0,
                   mode=m) for m in (1, -1)]
    p0, p1 = positions(fbs[0], math.pi), positions(fbs[1], math.pi)
    assert np.allclose(p0.C, p1.C, atol=1e-6) and np.allclose(p0.C, [-2.0 + 4.0, 0.0], atol=1e-6)
    assert math.isclose(float(transmission_angle(fbs[0], math.pi)), math.pi, abs_tol=1e-6)
    assert crank_rotatable(fbs[0]) and fbs[0].grashof() is GrashofClass.CHANGE_POINT
    away = positions(fbs[0], PHI[10:350]), positions(fbs[1], PHI[10:350])
    assert away[0].valid.all() and np.min(_dist(away[0].C, away[1].C)) > 1e-3


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_batch_equals_loop_over_single(seed: int) -> None:
    """coupler_curves (numba, circle-intersection form) == positions (eq. (26) form)."""
    rng = np.random.default_rng(seed)
    m = 25
    A = rng.uniform(-1, 1, (m, 2))
    l1, l2, l3, l4 = (rng.uniform(0.1, 1.0, m) for _ in range(4))
    l5, beta, delta = rng.uniform(0, 1, m), rng.uniform(-4, 4, m), rng.uniform(-4, 4, m)
    mode = rng.choice([1.0, -1.0], m)
    batch = coupler_curves(A, l1, l2, l3, l4, l5, beta, delta, mode, PHI)
    assert batch.shape == (m, PHI.size, 2)
    for i in range(m):
        fb = FourBar(A=tuple(A[i]), l1=l1[i], l2=l2[i], l3=l3[i], l4=l4[i], l5=l5[i],
                     beta=beta[i], delta=delta[i], mode=int(mode[i]))
        single = coupler_curve(fb, PHI)
        nan_b, nan_s = np.isnan(batch[i, :, 0]), np.isnan(single[:, 0])
        # closure verdicts may differ only at the boundary; compare where both closed
        both = ~nan_b & ~nan_s
        assert np.mean(nan_b != nan_s) < 0.01
        np.testing.assert_allclose(batch[i][both], single[both], rtol=0, atol=1e-7)
        # well inside the closable range the forms agree to rounding
        mu = transmission_angle(fb, PHI)
        inner = both & (np.sin(mu) > 0.05)
        np.testing.assert_allclose(batch[i][inner], single[inner], rtol=0, atol=1e-11)


def test_coupler_curves_broadcasts_scalars() -> None:
    fb = FourBar(A=(0.1, 0.2), l1=0.6, l2=0.1, l3=0.5, l4=0.4, l5=0.3, beta=0.5, delta=0.2)
    l2 = np.array([0.05, 0.1, 0.15])
    out = coupler_curves(fb.A, fb.l1, l2, fb.l3, fb.l4, fb.l5, fb.beta, fb.delta, 1, PHI)
    assert out.shape == (3, PHI.size, 2)
    np.testing.assert_allclose(out[1], coupler_curve(fb, PHI), atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(crank_rockers())
def test_branch_continuity_full_turn(fb: FourBar) -> None:
    """Through a full crank turn a crank-rocker stays on one assembly mode: the largest step
    between consecutive samples (including the wrap 2 pi -> 0) halves when the sampling
    doubles (a jump to the other branch would not), and psi has no 2 pi wrap."""
    steps = []
    for n in (2000, 4000):
        phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
        pos = positions(fb, phi)
        p = np.vstack([pos.P, pos.P[:1]])
        c = np.vstack([pos.C, pos.C[:1]])
        psi = np.append(pos.psi, pos.psi[0])
        steps.append((np.max(_dist(p[1:], p[:-1])), np.max(_dist(c[1:], c[:-1])),
                      np.max(np.abs(np.diff(psi)))))
        assert np.ptp(pos.psi) < np.pi  # constraint (18) holds for any crank-rocker
    for coarse, fine in zip(steps[0], steps[1], strict=True):
        assert fine < 0.6 * coarse + 1e-12


@settings(max_examples=25, deadline=None)
@given(crank_rockers())
def test_dead_centres_are_rocker_extremes(fb: FourBar) -> None:
    """At the dead centres A, B, C are collinear and psi is at its max/min."""
    ext, fold = dead_centre_angles(fb)
    pe, pf = positions(fb, ext), positions(fb, fold)
    a = np.array(fb.A)
    assert math.isclose(float(_dist(pe.C, a)), fb.l3 + fb.l2, abs_tol=1e-9)
    assert math.isclose(float(_dist(pf.C, a)), abs(fb.l3 - fb.l2), abs_tol=1e-9)
    dense = positions(fb, np.linspace(0, 2 * np.pi, 20000, endpoint=False)).psi
    extremes = sorted([float(pe.psi), float(pf.psi)])
    assert extremes[0] <= dense.min() + 1e-9 and extremes[1] >= dense.max() - 1e-9


@settings(max_examples=25, deadline=None)
@given(crank_rockers())
def test_transmission_angle_matches_positions(fb: FourBar) -> None:
    """mu from the law of cosines equals the angle BCD of the traced positions."""
    pos = positions(fb, PHI)
    u, v = pos.B - pos.C, np.array(fb.D) - pos.C
    ang = np.arccos(np.sum(u * v, axis=1) / (fb.l3 * fb.l4))
    np.testing.assert_allclose(fb.transmission_angle(PHI), ang, atol=1e-7)


def test_psi_and_shapes_for_scalar_phi() -> None:
    fb = FourBar(A=(0.0, 0.0), l1=0.6, l2=0.1, l3=0.5, l4=0.4, l5=0.3, beta=0.5, delta=0.2)
    pos = fb.positions(0.3)
    assert pos.B.shape == (2,) and pos.psi.shape == () and bool(pos.valid)
    assert coupler_curve(fb, n=37).shape == (37, 2)


def test_triple_rocker_reports_invalid_angles() -> None:
    """Non-Grashof (10, 6, 7, 8): the crank cannot reach phi = pi (|BD| = 16 > l3 + l4)."""
    fb = FourBar(A=(0.0, 0.0), l1=10.0, l2=6.0, l3=7.0, l4=8.0, l5=1.0, beta=0.0, delta=0.0)
    pos = positions(fb, np.array([0.0, np.pi]))
    assert pos.valid.tolist() == [True, False]
    assert np.isnan(pos.P[1]).all() and np.isnan(pos.psi[1])
    out = coupler_curves(fb.A, 10.0, 6.0, 7.0, 8.0, 1.0, 0.0, 0.0, 1, [0.0, np.pi])
    assert np.isfinite(out[0, 0]).all() and np.isnan(out[0, 1]).all()


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"l2": -1.0}, "l2"),
        ({"l3": float("nan")}, "l3"),
        ({"mode": 0}, "mode"),
        ({"A": (1.0,)}, "A"),
        ({"beta": float("inf")}, "beta"),
    ],
)
def test_bad_input_raises_design_error(kwargs: dict[str, object], field: str) -> None:
    base: dict[str, object] = dict(A=(0.0, 0.0), l1=0.6, l2=0.1, l3=0.5, l4=0.4, l5=0.3,
                                   beta=0.5, delta=0.2)
    base.update(kwargs)
    with pytest.raises(DesignError, match=field) as info:
        FourBar(**base)  # type: ignore[arg-type]
    assert info.value.field == field


def test_coupler_curves_bad_input() -> None:
    with pytest.raises(DesignError, match="mode"):
        coupler_curves((0, 0), 0.6, 0.1, 0.5, 0.4, 0.3, 0.5, 0.2, 0.5, PHI)
    with pytest.raises(DesignError, match="l1"):
        coupler_curves((0, 0), [0.6, -0.1], 0.1, 0.5, 0.4, 0.3, 0.5, 0.2, 1, PHI)
    with pytest.raises(DesignError, match="A"):
        coupler_curves((0, 0, 0), 0.6, 0.1, 0.5, 0.4, 0.3, 0.5, 0.2, 1, PHI)
