"""Per-path parameter arrays of an adjustable four-bar and its coupler curve (Vilas & Ghosal
eqs. (28)-(30)): the internal form Stages II and III work on.

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", sec. 4.2, eqs. (26)-(30).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pedalpath.fourbar.closure import coupler_point
from pedalpath.fourbar.errors import path_errors_exact
from pedalpath.fourbar.kinematics import FourBar

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class MechanismArrays:
    """Per-path parameters of an adjustable four-bar (every field has one row per path).

    Attributes
    ----------
    A : ndarray, shape (2,)
        Crank pivot [m].
    l2, l3, l4, l5 : ndarray, shape (m,)
        Crank, coupler B-C, rocker and coupler B-P lengths [m].
    beta : ndarray, shape (m,)
        Coupler angle from BC to BP, eq. (29) [rad].
    D : ndarray, shape (m, 2)
        Rocker pivot [m].
    mode : ndarray, shape (m,)
        Assembly mode (+1: C on the counter-clockwise side of the ray D->B).
    """

    A: FloatArray
    l2: FloatArray
    l3: FloatArray
    l4: FloatArray
    l5: FloatArray
    beta: FloatArray
    D: FloatArray
    mode: FloatArray


def trace(mech: MechanismArrays, theta: FloatArray) -> ComplexArray:
    """Coupler point at absolute crank angles, eqs. (28)-(29) in circle-intersection form
    (:func:`pedalpath.fourbar.closure.coupler_point`).

    Parameters
    ----------
    mech : MechanismArrays
    theta : ndarray, shape (m, K)
        Absolute crank angle ``delta + phi`` per path [rad].

    Returns
    -------
    complex ndarray, shape (m, K)
        P [m]; NaN where the loop cannot close.
    """
    A = mech.A[0] + 1j * mech.A[1]
    D = (mech.D[:, 0] + 1j * mech.D[:, 1])[:, None]
    c = columns(mech)
    return coupler_point(A, D, c[0], c[1], c[2], c[3], c[4], c[5], theta)


def columns(mech: MechanismArrays) -> tuple[FloatArray, ...]:
    """l2, l3, l4, l5, beta, mode as (m, 1) columns (broadcast against (m, K) angles).

    Parameters
    ----------
    mech : MechanismArrays
        The m-path mechanism.

    Returns
    -------
    tuple of ndarray, shape (m, 1)
        l2, l3, l4, l5 [m], beta [rad] and mode.
    """
    return tuple(v[:, None] for v in (mech.l2, mech.l3, mech.l4, mech.l5, mech.beta, mech.mode))


def point_errors(
    mech: MechanismArrays, points: FloatArray, n_samples: int = 100, exact: bool = False
) -> FloatArray:
    """Distance of every given point to its path's coupler curve, eq. (30).

    Parameters
    ----------
    mech : MechanismArrays
    points : ndarray, shape (m, N, 2)
        Given path points [m].
    n_samples : int
        Crank positions of the traced curve (eq. 30 uses 100), equally spaced from delta.
    exact : bool
        If True, the distance to the continuous curve,
        :func:`pedalpath.fourbar.errors.path_errors_exact` (the one implementation).

    Returns
    -------
    ndarray, shape (m, N)
        e_j^k [m].
    """
    if exact:
        return np.stack([path_errors_exact(points[i], fb).e_all
                         for i, fb in enumerate(fourbars(mech))])
    delta = np.arctan2(mech.D[:, 1] - mech.A[1], mech.D[:, 0] - mech.A[0])
    phi = 2 * np.pi * np.arange(n_samples) / n_samples
    curve = trace(mech, delta[:, None] + phi[None])  # (m, k)
    P = points[..., 0] + 1j * points[..., 1]  # (m, N)
    d = np.abs(P[:, :, None] - curve[:, None, :])  # Vilas & Ghosal eq. (30), e_ji
    return np.asarray(np.nanmin(d, axis=2))


def fourbars(mech: MechanismArrays) -> list[FourBar]:
    """One :class:`pedalpath.fourbar.kinematics.FourBar` per path (l1, delta by eq. (19)).

    Parameters
    ----------
    mech : MechanismArrays
        The m-path mechanism.

    Returns
    -------
    list of FourBar
        One mechanism per path.
    """
    d = mech.D - mech.A[None, :]
    return [
        FourBar(A=(float(mech.A[0]), float(mech.A[1])), l1=float(np.hypot(*d[i])),
                l2=float(mech.l2[i]), l3=float(mech.l3[i]), l4=float(mech.l4[i]),
                l5=float(mech.l5[i]), beta=float(np.mod(mech.beta[i], 2 * np.pi)),
                delta=float(np.mod(np.arctan2(d[i, 1], d[i, 0]), 2 * np.pi)),
                mode=int(mech.mode[i]))
        for i in range(mech.l2.size)
    ]


def crank_at_points(mech: MechanismArrays, points: FloatArray) -> FloatArray:
    """Crank angle of the curve point closest to each given point (1024 samples) [rad].

    Where the curve passes a point twice (near a double point) the closest sample can lie on
    the other pass; a point whose crank angle steps against the path's sense, or by more than
    5 times the median step, on both sides is then given the closest sample between its
    neighbours' angles, so that the start keeps eq. (10)'s order where the curve allows it.

    Parameters
    ----------
    mech : MechanismArrays
        The m-path mechanism.
    points : ndarray, shape (m, N, 2)
        Points of each path [m].

    Returns
    -------
    ndarray, shape (m, N)
        Absolute crank angles [rad].
    """
    k = 1024
    theta = 2 * np.pi * np.arange(k) / k
    curve = trace(mech, np.broadcast_to(theta, (mech.l2.size, k)))
    P = points[..., 0] + 1j * points[..., 1]
    d = np.abs(P[:, :, None] - curve[:, None, :])
    d = np.where(np.isnan(d), np.inf, d)
    j = np.argmin(d, axis=2)
    out = theta[j]
    for i in range(out.shape[0]):
        step = np.angle(np.exp(1j * (np.roll(out[i], -1) - out[i])))
        med = np.median(step)
        odd = (np.sign(med) * step <= 0) | (np.abs(step) > 5 * abs(med))
        sense = np.sign(med)
        bad = np.flatnonzero(odd & np.roll(odd, 1))
        for b in bad:
            lo, hi = out[i][b - 1], out[i][(b + 1) % out.shape[1]]
            gap = np.mod(sense * (hi - lo), 2 * np.pi)
            between = np.mod(sense * (theta - lo), 2 * np.pi) < gap
            if np.any(between):
                cand = np.flatnonzero(between)
                out[i][b] = theta[cand[np.argmin(d[i, b, cand])]]
    return out
