"""Numba kernel for batched coupler curves (Vilas & Ghosal eqs. (26)-(29)).

The kernel evaluates the same loop closure as :func:`pedalpath.fourbar.kinematics.positions`
but in the circle-intersection form (C is an intersection of the circle of radius ``l3``
about B and the circle of radius ``l4`` about D), which needs one division and one square
root per point and no trigonometry: the crank direction ``delta + phi`` is built from the
shared ``cos(phi)``, ``sin(phi)`` of the crank angles and the per-mechanism ``cos(delta)``,
``sin(delta)``.  The assembly-mode convention is the one of eq. (26) (see
:mod:`pedalpath.fourbar.kinematics`): ``mode = +1`` puts C on the counter-clockwise side of
the ray D->B.

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", sec. 4.2, eqs. (26)-(29).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray


@nb.njit(cache=True, nogil=True)
def first_bad_param(params: NDArray[np.float64]) -> int:  # pragma: no cover - compiled
    """Row index of the first invalid row of the (10, M) block of coupler_curves, or -1.

    Rows: xA, yA (finite), l1..l4 (> 0), l5 (>= 0), beta, delta (finite), mode (+-1).
    """
    for i in range(params.shape[0]):
        for v in params[i]:
            if not np.isfinite(v):
                return i
            if 2 <= i <= 5 and not v > 0.0:
                return i
            if i == 6 and not v >= 0.0:
                return i
            if i == 9 and abs(v) != 1.0:
                return i
    return -1


#: Tolerance on the squared, normalised half-chord ``(h/|BD|)^2`` below which a slightly
#: negative value (rounding at a toggle position) is treated as zero.
CLOSURE_TOL = 1e-12


@nb.njit(cache=True, nogil=True, error_model="numpy",
         fastmath={"nsz", "arcp", "contract", "reassoc"})
def coupler_curves_kernel(
    ax: NDArray[np.float64],
    ay: NDArray[np.float64],
    l1: NDArray[np.float64],
    l2: NDArray[np.float64],
    l3: NDArray[np.float64],
    l4: NDArray[np.float64],
    l5: NDArray[np.float64],
    beta: NDArray[np.float64],
    delta: NDArray[np.float64],
    mode: NDArray[np.float64],
    phi: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:  # pragma: no cover - compiled
    """Fill ``out[m, 2 n], out[m, 2 n + 1]`` with P (x, y) of mechanism m at crank angle n.

    All parameter arrays have shape (M,), ``phi`` shape (N,) [rad], ``out`` is the
    (M, 2 N) view of a C-contiguous (M, N, 2) array (a flat row lets LLVM vectorize the
    interleaved stores).  NaN is written where the loop cannot close.  No ``nnan``/``ninf``
    fast-math flags, so NaN propagates as in IEEE arithmetic.
    """
    m_count = l1.shape[0]
    n_count = phi.shape[0]
    cphi = np.cos(phi)  # shared by all mechanisms
    sphi = np.sin(phi)
    for m in range(m_count):
        cd = np.cos(delta[m])
        sd = np.sin(delta[m])
        axm = ax[m]
        aym = ay[m]
        dx = axm + l1[m] * cd  # Vilas & Ghosal eq. (28), D
        dy = aym + l1[m] * sd
        r2 = l2[m]
        l3sq = l3[m] * l3[m]
        diff = l3sq - l4[m] * l4[m]
        k = l5[m] / l3[m]
        kc = k * np.cos(beta[m])
        ks = k * np.sin(beta[m])
        sgn = mode[m]
        row = out[m]
        for n in range(n_count):
            ct = cd * cphi[n] - sd * sphi[n]  # cos(delta + phi)
            st = sd * cphi[n] + cd * sphi[n]  # sin(delta + phi)
            bx = axm + r2 * ct  # Vilas & Ghosal eq. (28), B
            by = aym + r2 * st
            vx = dx - bx
            vy = dy - by
            inv = 1.0 / (vx * vx + vy * vy)
            a = 0.5 * (diff * inv + 1.0)  # projection of BC on BD over |BD|
            h2 = l3sq * inv - a * a  # (half-chord / |BD|)^2
            h2c = max(h2, 0.0)
            h2 = h2c if h2 > -CLOSURE_TOL else h2  # rounding at a toggle -> 0
            h = sgn * np.sqrt(h2)  # NaN where the loop cannot close (eq. (26) radicand < 0)
            wx = a * vx + h * vy  # C - B, assembly mode of eq. (26)
            wy = a * vy - h * vx
            row[2 * n] = bx + kc * wx - ks * wy  # Vilas & Ghosal eq. (29)
            row[2 * n + 1] = by + ks * wx + kc * wy
