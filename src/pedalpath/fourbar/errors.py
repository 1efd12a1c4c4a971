r"""Path errors of a synthesized mechanism against the given path points.

Vilas & Ghosal sec. 4.2: the error of given point j of path k is its distance to the
generated coupler curve, eq. (30) (printed: the minimum over 100 generated points); the
maximum and the sum over a path are E_max and E_path, eq. (31); E_Total sums E_path over the
paths, eq. (32).

Two versions of eq. (30) are provided:

* :func:`path_errors_printed` -- exactly as printed: minimum distance to a finite set of
  generated points (the paper uses 100).  This over-estimates the distance to the curve by up
  to about (chord/2)^2 / (2 * curvature radius) plus a tangential term (half the spacing).
* :func:`path_errors_exact` -- distance to the true coupler curve: nearest of a dense trace,
  then a bracketed golden-section polish on the crank angle phi, so the result is the true
  point-to-curve distance to ~1e-12 relative (the headline figure).

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", sec. 4.2, eqs. (30)-(32).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.fourbar.closure import coupler_point
from pedalpath.fourbar.kinematics import FourBar

__all__ = ["PathErrors", "path_errors_exact", "path_errors_printed", "total_error"]

_GOLDEN = 0.5 * (np.sqrt(5.0) - 1.0)


@dataclass(frozen=True, slots=True)
class PathErrors:
    """Errors of one path (Vilas & Ghosal eqs. (30)-(31)).

    Attributes
    ----------
    e_max : float
        E_max, the largest point error [m] (eq. (31)).
    e_path : float
        E_path, the sum of the point errors [m] (eq. (31)).
    e_all : ndarray, shape (N_r,)
        e_j, the error of each given point [m] (eq. (30)).
    """

    e_max: float
    e_path: float
    e_all: NDArray[np.float64]


def _points(name: str, pts: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(pts, dtype=float)
    if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 1:
        raise DesignError(f"{name}: shape {a.shape} is not a list of points; expected "
                          "(N, 2) with N >= 1 [m]", field=name)
    if not np.all(np.isfinite(a)):
        raise DesignError(f"{name}: contains non-finite coordinates; expected finite "
                          "points [m]", field=name)
    return a


def _result(e: NDArray[np.float64]) -> PathErrors:
    return PathErrors(e_max=float(np.max(e)), e_path=float(np.sum(e)),  # eq. (31)
                      e_all=e)


def path_errors_printed(given: ArrayLike, generated: ArrayLike) -> PathErrors:
    """Eqs. (30)-(31) as printed: each given point's distance to the nearest generated point.

    Parameters
    ----------
    given : array_like, shape (N_r, 2)
        Given path points P_j [m].
    generated : array_like, shape (n, 2)
        Generated coupler points P_Ci [m] (the paper uses n = 100); NaN rows are ignored.
    """
    g = _points("given", given)
    c = np.asarray(generated, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2:
        raise DesignError(f"generated: shape {c.shape} is not a list of points; expected "
                          "(n, 2) [m]", field="generated")
    c = c[np.all(np.isfinite(c), axis=1)]
    if c.shape[0] == 0:
        raise DesignError("generated: no finite points; expected at least one coupler point",
                          field="generated")
    d = np.hypot(g[:, None, 0] - c[None, :, 0], g[:, None, 1] - c[None, :, 1])  # eq. (30) e_ji
    return _result(np.min(d, axis=1))  # eq. (30) e_j


def path_errors_exact(given: ArrayLike, fb: FourBar, n_dense: int = 2048,
                      iterations: int = 60) -> PathErrors:
    """Eqs. (30)-(31) with the distance to the true coupler curve of ``fb``.

    The curve is traced at ``n_dense`` equal crank steps; for each given point the nearest
    sample brackets the crank angle [phi_k - h, phi_k + h] (h = 2 pi / n_dense), and a
    golden-section search on |P(phi) - P_j| polishes it.  Exact provided the distance has a
    single minimum per bracket, i.e. n_dense resolves the curve (the default 2048 does for
    any curve without features smaller than ~0.3 % of a turn).

    Parameters
    ----------
    given : array_like, shape (N_r, 2)
        Given path points [m].
    fb : FourBar
        The mechanism; parts of the turn where the loop cannot close are ignored.
    n_dense : int
        Samples per crank turn for the bracketing trace.
    iterations : int
        Golden-section steps (60 shrink the bracket by 0.618^60 ~ 3e-13).
    """
    g = _points("given", given)
    if isinstance(n_dense, bool) or not isinstance(n_dense, int | np.integer) or n_dense < 8:
        raise DesignError(f"n_dense: {n_dense!r}; expected an integer >= 8", field="n_dense")
    step = 2.0 * np.pi / n_dense
    phi = np.arange(n_dense) * step
    A, D = complex(*fb.A), complex(*fb.D)

    point: Any = coupler_point  # scalar lengths broadcast against the angles (its docstring)

    def curve(ph: NDArray[Any]) -> NDArray[np.float64]:
        # eqs. (28)-(29) by the circle-intersection closure (tested against positions)
        p = point(A, D, fb.l2, fb.l3, fb.l4, fb.l5, fb.beta, float(fb.mode), fb.delta + ph)
        return np.stack([p.real, p.imag], axis=-1)

    dense = curve(phi)
    if not np.any(np.isfinite(dense[:, 0])):
        raise DesignError("fb: the loop closes at no crank angle; expected an assemblable "
                          "mechanism", field="fb")
    d = np.hypot(g[:, None, 0] - dense[None, :, 0], g[:, None, 1] - dense[None, :, 1])
    d = np.where(np.isfinite(d), d, np.inf)
    k = np.argmin(d, axis=1)
    best = d[np.arange(g.shape[0]), k]

    def dist(ph: NDArray[np.float64]) -> NDArray[np.float64]:
        p = curve(ph)
        e = np.hypot(p[:, 0] - g[:, 0], p[:, 1] - g[:, 1])  # eq. (30) e_ji on the true curve
        return np.where(np.isfinite(e), e, np.inf)

    lo = phi[k] - step
    hi = phi[k] + step
    x1 = hi - _GOLDEN * (hi - lo)
    x2 = lo + _GOLDEN * (hi - lo)
    f1, f2 = dist(x1), dist(x2)
    for _ in range(int(iterations)):
        left = f1 < f2  # minimum in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        xn = np.where(left, hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo))
        fn = dist(xn)
        x1, x2, f1, f2 = (np.where(left, xn, x2), np.where(left, x1, xn),
                          np.where(left, fn, f2), np.where(left, f1, fn))
    e = np.minimum(best, np.minimum(f1, f2))
    return _result(e)


def total_error(errors: Iterable[PathErrors]) -> float:
    """E_Total = sum over paths of E_path [m] (Vilas & Ghosal eq. (32)).

    Parameters
    ----------
    errors : iterable of PathErrors
        The per-path errors (:func:`path_errors_printed` or :func:`path_errors_exact`).

    Returns
    -------
    float
        E_Total [m].
    """
    errs = list(errors)
    for i, e in enumerate(errs):
        if not isinstance(e, PathErrors):
            raise DesignError(f"errors[{i}]: {type(e).__name__} is not PathErrors; expected "
                              "the results of path_errors_exact/printed", field=f"errors[{i}]")
    return float(sum(e.e_path for e in errs))  # Vilas & Ghosal eq. (32)
