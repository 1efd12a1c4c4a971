r"""Least-squares circle fits (single circle, common radius, common centre).

Stage II of Vilas & Ghosal fits circles through the loci of the rocker pin C:

* one circle through all points (eq. (14)); the fixed pivot and rocker follow
  from eq. (19): :math:`D = (a, b)`, :math:`l_4 = r`;
* ``m`` circles with their own centres and one radius (eq. (21), adjustable
  rocker pivot);
* ``m`` circles with one centre and their own radii (eq. (23), adjustable rocker
  length).

Each objective is the sum of squared *geometric* distances

.. math:: f = \sum_i \sum_j \left(\lVert C^i_j - (a_i, b_i) \rVert - r_i\right)^2

minimised by Gauss-Newton with Levenberg-Marquardt damping (Gander, Golub &
Strebel 1994, sec. 3) from an algebraic start (Gander et al. sec. 2). For fixed
centres the optimal radii are mean distances, so the radii are eliminated
(variable projection, Golub & Pereyra 1973) and the iteration runs on the centres
only: same minimiser, much faster convergence on noisy short arcs.

Conventions
-----------
* Residuals are signed: positive outside the circle, negative inside.
* Points are rejected (``DesignError``) when fewer than 3, not finite, or
  collinear: the smallest singular value of the centred point cloud is at most
  ``COLLINEAR_TOL`` (1e-9) times the largest one. Points evenly spread on an
  arc of opening angle :math:`\phi` have a ratio of about :math:`\phi/\sqrt{60}`
  for small :math:`\phi`, so only arcs flatter than about 1e-8 rad are rejected.

References
----------
.. [1] W. Gander, G. H. Golub, R. Strebel, "Least-squares fitting of circles
   and ellipses", BIT 34 (1994) 558-578, doi:10.1007/BF01934268.
.. [2] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar
   crank-rocker type mechanisms for approximate multi-path generation".
.. [3] I. Kasa, "A circle fitting procedure and its error analysis", IEEE Trans.
   Instrum. Meas. 25 (1976) 8-14, doi:10.1109/TIM.1976.6312298.
.. [4] G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and
   nonlinear least squares problems whose variables separate", SIAM J. Numer.
   Anal. 10 (1973) 413-432, doi:10.1137/0710036.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.paths import as_xy_array

__all__ = [
    "COLLINEAR_TOL",
    "Circle",
    "CircleFit",
    "MultiCircleFit",
    "dyad_annulus",
    "dyad_lengths",
    "fit_circle_algebraic",
    "fit_circle_algebraic_batch",
    "fit_circle_geometric",
    "fit_circle_geometric_batch",
    "fit_circles_common_center",
    "fit_circles_common_radius",
]

COLLINEAR_TOL = 1e-9
"""Points whose centred singular-value ratio is at most this are 'collinear'."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Circle:
    """A circle.

    Attributes
    ----------
    center : ndarray, shape (2,)
        Centre [length unit of the input].
    radius : float
        Radius [same unit].
    """

    center: FloatArray
    radius: float

    def residuals(self, points: ArrayLike) -> FloatArray:
        """Signed geometric distances of ``points`` (..., 2) to the circle [length]."""
        p = np.asarray(points, dtype=float)
        return np.hypot(p[..., 0] - self.center[0], p[..., 1] - self.center[1]) - self.radius


@dataclass(frozen=True)
class CircleFit:
    """Result of a single-circle fit.

    Attributes
    ----------
    center : ndarray, shape (2,)
        Fitted centre (a, b) [length].
    radius : float
        Fitted radius r [length].
    residuals : ndarray, shape (N,)
        Signed geometric distances ``|p - center| - radius`` [length].
    rss : float
        Sum of squared residuals [length^2] (Vilas & Ghosal eq. (14)).
    iterations : int
        Gauss-Newton iterations (0 for an algebraic fit).
    converged : bool
        Whether the iteration met its tolerance (always True for algebraic fits).
    """

    center: FloatArray
    radius: float
    residuals: FloatArray
    rss: float
    iterations: int
    converged: bool

    @property
    def circle(self) -> Circle:
        """The fitted :class:`Circle`."""
        return Circle(self.center, self.radius)


@dataclass(frozen=True)
class MultiCircleFit:
    """Result of a fit of ``m`` circles sharing a radius or a centre.

    Attributes
    ----------
    centers : ndarray, shape (m, 2)
        Centres [length] (all rows equal for a common-centre fit).
    radii : ndarray, shape (m,)
        Radii [length] (all equal for a common-radius fit).
    rss : float
        Total sum of squared geometric residuals [length^2]
        (Vilas & Ghosal eq. (21) or (23)).
    residuals : list of ndarray
        Signed geometric residuals of each point set [length].
    iterations : int
        Gauss-Newton / Levenberg-Marquardt iterations.
    converged : bool
        Whether the iteration met its tolerance.
    """

    centers: FloatArray
    radii: FloatArray
    rss: float
    residuals: list[FloatArray]
    iterations: int
    converged: bool


# --------------------------------------------------------------------------- validation


def _as_points(points: ArrayLike, field: str = "points", min_points: int = 3) -> FloatArray:
    p = as_xy_array(points, field)
    if p.shape[0] < min_points:
        raise DesignError(
            f"{field}: {p.shape[0]} points; expected at least {min_points} to fit a circle",
            field=field,
        )
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DesignError(
            f"{field}[{i}]: {p[i].tolist()} is not finite; expected finite coordinates",
            field=field,
        )
    s = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
    if s[0] == 0.0 or s[1] <= COLLINEAR_TOL * s[0]:
        ratio = 0.0 if s[0] == 0.0 else s[1] / s[0]
        raise DesignError(
            f"{field}: the {p.shape[0]} points are collinear (singular-value ratio {ratio:.3g} "
            f"<= {COLLINEAR_TOL:g}); expected points on a circular arc",
            field=field,
        )
    return p


def _fit_result(p: FloatArray, center: FloatArray, radius: float, it: int, ok: bool) -> CircleFit:
    res = np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]) - radius
    return CircleFit(center, float(radius), res, float(res @ res), it, ok)


# --------------------------------------------------------------------------- algebraic


def fit_circle_algebraic(points: ArrayLike, *, normalize: bool = False) -> CircleFit:
    r"""Algebraic circle fit of Gander, Golub & Strebel (1994), sec. 2.

    Minimises :math:`\lVert B u \rVert` subject to :math:`\lVert u \rVert = 1`
    with rows :math:`B_i = (x_i^2 + y_i^2, x_i, y_i, 1)` and
    :math:`u = (a, b_1, b_2, c)` (Gander et al. eq. (2.4)); ``u`` is the right
    singular vector of the smallest singular value. Then centre
    :math:`z = -b/(2a)` and :math:`r = \sqrt{\lVert z \rVert^2 - c/a}`
    (Gander et al. eq. (2.2)).

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Points [length], N >= 3, not collinear.
    normalize : bool, optional
        Centre the points and scale them to unit RMS radius before the fit and
        undo it afterwards. The plain fit (default, as in the paper) is not
        invariant under translation and scaling; the normalised one is.

    Returns
    -------
    CircleFit
        With ``iterations=0`` and ``converged=True``.

    Raises
    ------
    DesignError
        Fewer than 3 points, non-finite or collinear points.
    """
    p = _as_points(points)
    center, radius = _algebraic(p, normalize)
    return _fit_result(p, center, radius, 0, True)


def _algebraic(p: FloatArray, normalize: bool) -> tuple[FloatArray, float]:
    if normalize:
        shift = p.mean(axis=0)
        scale = float(np.sqrt(np.mean(np.sum((p - shift) ** 2, axis=1))))
    else:
        shift, scale = np.zeros(2), 1.0
    q = (p - shift) / scale
    B = np.column_stack([np.sum(q * q, axis=1), q, np.ones(len(q))])  # Gander eq. (2.4)
    if len(B) < 4:  # keep the 4th right singular vector (the null vector) for N = 3
        B = np.vstack([B, np.zeros((4 - len(B), 4))])
    u = np.linalg.svd(B, full_matrices=False)[2][-1]
    a, b, c = u[0], u[1:3], u[3]
    if abs(a) <= 1e-14 * np.abs(u).max():  # a straight line solves Bu = 0 best
        raise DesignError("points: the algebraic fit degenerates to a line; expected an arc")
    z = -b / (2.0 * a)  # Gander eq. (2.2)
    r2 = float(z @ z - c / a)
    if r2 <= 0.0:
        raise DesignError(f"points: algebraic fit gives r^2 = {r2:.3g}; expected points on an arc")
    return z * scale + shift, float(np.sqrt(r2)) * scale


def fit_circle_algebraic_batch(points: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Vectorized Kasa (1976) algebraic fits of K point sets at once.

    For each set, in coordinates centred on its mean, solves the 2x2 normal
    equations of :math:`\min \sum (x^2 + y^2 - 2 a x - 2 b y - c)^2`
    (Kasa 1976; Gander et al. 1994 eq. (2.1) with the normalisation
    :math:`a=1`):

    .. math:: \begin{pmatrix} S_{uu} & S_{uv} \\ S_{uv} & S_{vv} \end{pmatrix}
              \begin{pmatrix} a \\ b \end{pmatrix} = \frac12
              \begin{pmatrix} S_{uuu} + S_{uvv} \\ S_{vvv} + S_{uuv} \end{pmatrix},
              \qquad r^2 = a^2 + b^2 + (S_{uu} + S_{vv})/N .

    Unlike :func:`fit_circle_algebraic` it is invariant under rotation and
    translation (and equivariant under scaling); it is exact for exact circles.
    No validation per set: collinear sets give ``nan``.

    Parameters
    ----------
    points : array_like, shape (K, N, 2) or (N, 2)
        K point sets of N points each [length].

    Returns
    -------
    centers : ndarray, shape (K, 2) (or (2,) for one set)
        Fitted centres [length].
    radii : ndarray, shape (K,) (or () for one set)
        Fitted radii [length].
    """
    p = np.asarray(points, dtype=float)
    if p.ndim < 2 or p.shape[-1] != 2:
        raise DesignError(f"points: shape {p.shape} is not (..., N, 2); expected point sets")
    mean = p.mean(axis=-2)
    u = p[..., 0] - mean[..., None, 0]
    v = p[..., 1] - mean[..., None, 1]
    suu, svv, suv = (u * u).sum(-1), (v * v).sum(-1), (u * v).sum(-1)
    w = u * u + v * v
    ru, rv = 0.5 * (u * w).sum(-1), 0.5 * (v * w).sum(-1)  # Kasa normal equations
    det = suu * svv - suv * suv
    with np.errstate(divide="ignore", invalid="ignore"):
        det = np.where(np.abs(det) <= 1e-300, np.nan, det)
        a = (ru * svv - rv * suv) / det
        b = (rv * suu - ru * suv) / det
        r = np.sqrt(a * a + b * b + (suu + svv) / p.shape[-2])
    centers = np.stack([a, b], axis=-1) + mean
    return centers, r


# --------------------------------------------------------------------------- Gauss-Newton / LM


def _levenberg_marquardt(
    fun: Callable[[FloatArray], tuple[FloatArray, FloatArray]],
    x0: FloatArray,
    tol: float,
    max_iter: int,
) -> tuple[FloatArray, int, bool]:
    """Minimise ||r(x)||^2 by Gauss-Newton steps with Levenberg-Marquardt damping.

    ``fun(x)`` returns (residuals, Jacobian). Each step solves the damped normal
    equations as the least-squares problem [J; sqrt(lam) D] dx = [-r; 0] (QR, via
    lstsq) for accuracy. Converged when ||dx|| <= tol * (1 + ||x||).
    """
    x = np.array(x0, dtype=float)
    r, J = fun(x)
    cost = float(r @ r)
    lam = 0.0  # start as pure Gauss-Newton (Gander et al. sec. 3)
    n = x.size
    for it in range(1, max_iter + 1):
        d = np.sqrt(np.maximum(np.sum(J * J, axis=0), 1e-300))
        while True:
            A = np.vstack([J, np.sqrt(lam) * np.diag(d)]) if lam > 0 else J
            rhs = np.concatenate([-r, np.zeros(n)]) if lam > 0 else -r
            dx = np.linalg.lstsq(A, rhs, rcond=None)[0]
            x_new = x + dx
            r_new, J_new = fun(x_new)
            cost_new = float(r_new @ r_new)
            small = np.linalg.norm(dx) <= tol * (1.0 + np.linalg.norm(x))
            # accept within rounding of the cost, so Gauss-Newton can settle J^T r = 0
            if np.isfinite(cost_new) and cost_new <= cost * (1.0 + 1e-13) + 1e-300:
                x, r, J, cost = x_new, r_new, J_new, cost_new
                lam = 0.0 if lam < 1e-6 else lam / 10.0
                break
            if small:  # no decrease but step negligible: at the minimum to rounding
                return x, it, True
            lam = 1e-3 if lam == 0.0 else lam * 10.0
            if lam > 1e12:
                return x, it, False
        if small:
            return x, it, True
    return x, max_iter, False


def _centre_fit(
    allp: FloatArray,
    ci: NDArray[np.intp],
    ri: NDArray[np.intp],
    c0: FloatArray,
    n_r: int,
    tol: float,
    max_iter: int,
) -> tuple[FloatArray, FloatArray, int, bool]:
    r"""Geometric fit of circles over the centres only (variable projection).

    Point t belongs to centre ``ci[t]`` and radius ``ri[t]``. For fixed centres
    the optimal radii of :math:`\sum (\lVert p_t - c_{ci[t]} \rVert - r_{ri[t]})^2`
    are the group means of the distances, so the radii are eliminated
    (Golub & Pereyra 1973, variable projection) and Gauss-Newton runs on the
    centres with Kaufman's Jacobian: the centre Jacobian of Gander et al.
    eq. (3.3) with its per-radius-group means removed. The minimiser is the
    one of the full problem (same stationarity conditions), but convergence is
    much faster for noisy short arcs than Gauss-Newton on (a, b, r).
    Returns (centres (m, 2), radii (n_r,), iterations, converged).
    """
    m_c = c0.shape[0]
    rows = np.arange(len(allp))
    counts = np.bincount(ri, minlength=n_r).astype(float)
    G = np.zeros((len(allp), n_r))
    G[rows, ri] = 1.0
    Gm = G / counts  # column r averages group r

    def radii(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        dxy = allp - x.reshape(m_c, 2)[ci]
        d = np.maximum(np.hypot(dxy[:, 0], dxy[:, 1]), 1e-300)
        return dxy, d, d @ Gm  # optimal radius of each group: mean distance

    def fun(x: FloatArray) -> tuple[FloatArray, FloatArray]:
        dxy, d, rbar = radii(x)
        res = d - rbar[ri]  # Gander eq. (3.1); Vilas & Ghosal eqs. (14), (21), (23)
        J = np.zeros((len(allp), 2 * m_c))
        J[rows, 2 * ci] = -dxy[:, 0] / d  # Gander eq. (3.3), centre columns
        J[rows, 2 * ci + 1] = -dxy[:, 1] / d
        J -= G @ (Gm.T @ J)  # Kaufman: project out the radius directions
        return res, J

    x, it, ok = _levenberg_marquardt(fun, c0.ravel(), tol, max_iter)
    return x.reshape(m_c, 2), radii(x)[2], it, ok


def fit_circle_geometric(
    points: ArrayLike,
    start: Circle | CircleFit | None = None,
    *,
    tol: float = 1e-12,
    max_iter: int = 100,
) -> CircleFit:
    r"""Geometric (orthogonal-distance) least-squares circle fit.

    Minimises :math:`\sum_i (\lVert p_i - z \rVert - r)^2` over centre ``z`` and
    radius ``r`` (Gander et al. 1994 eq. (3.1); the objective of Vilas & Ghosal
    eq. (14)) by Gauss-Newton (Gander et al. sec. 3.1) with Levenberg-Marquardt
    damping when a step fails to decrease the cost. The radius is eliminated
    (r = mean distance to the centre, variable projection), which converges
    in far fewer steps than Gauss-Newton on (a, b, r) for noisy short arcs and
    has the same minimiser. Only ``start.center`` is used.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Points [length], N >= 3, not collinear.
    start : Circle or CircleFit, optional
        Starting circle. Default: the normalised algebraic fit
        (:func:`fit_circle_algebraic` with ``normalize=True``), which makes the
        whole fit invariant under rotation, translation and scaling.
    tol : float, optional
        Relative step tolerance [-].
    max_iter : int, optional
        Maximum iterations.

    Returns
    -------
    CircleFit

    Raises
    ------
    DesignError
        Fewer than 3 points, non-finite or collinear points.
    """
    p = _as_points(points)
    c0 = _algebraic(p, True)[0] if start is None else np.asarray(start.center, dtype=float)
    zero = np.zeros(len(p), dtype=np.intp)
    c, r, it, ok = _centre_fit(p, zero, zero, c0.reshape(1, 2), 1, tol, max_iter)
    return _fit_result(p, c[0].copy(), float(r[0]), it, ok)


def fit_circle_geometric_batch(
    points: ArrayLike, *, iterations: int = 8
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""Vectorized geometric circle fits of K point sets (fixed Gauss-Newton count).

    Starts from :func:`fit_circle_algebraic_batch` (Kasa) and applies
    ``iterations`` undamped Gauss-Newton steps (Gander et al. 1994 eq. (3.3),
    radius eliminated as in :func:`fit_circle_geometric`) to every set at once
    through the 2x2 normal equations of the centre. Meant for inner loops
    (Vilas & Ghosal Stage II, eq. (14)) where thousands of candidate C-loci are
    scored; use :func:`fit_circle_geometric` for a checked single fit.

    Parameters
    ----------
    points : array_like, shape (K, N, 2)
        Point sets [length].
    iterations : int, optional
        Gauss-Newton steps.

    Returns
    -------
    centers : ndarray, shape (K, 2)
        Centres [length].
    radii : ndarray, shape (K,)
        Radii [length].
    rss : ndarray, shape (K,)
        Sums of squared geometric residuals [length^2] (Vilas & Ghosal eq. (14)).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 3 or p.shape[-1] != 2:
        raise DesignError(f"points: shape {p.shape} is not (K, N, 2); expected K point sets")
    c, _ = fit_circle_algebraic_batch(p)
    for _ in range(iterations):
        dxy = p - c[:, None, :]
        d = np.maximum(np.hypot(dxy[..., 0], dxy[..., 1]), 1e-300)
        res = d - d.mean(axis=1, keepdims=True)  # Gander eq. (3.1) at the optimal r
        jx, jy = -dxy[..., 0] / d, -dxy[..., 1] / d  # Gander eq. (3.3), centre columns
        jx = jx - jx.mean(axis=1, keepdims=True)  # variable projection (Kaufman)
        jy = jy - jy.mean(axis=1, keepdims=True)
        sxx, syy, sxy = (jx * jx).sum(1), (jy * jy).sum(1), (jx * jy).sum(1)
        gx, gy = (jx * res).sum(1), (jy * res).sum(1)
        det = sxx * syy - sxy * sxy
        ok = np.isfinite(det) & (det > 1e-300)
        det = np.where(ok, det, 1.0)
        step = np.stack([(syy * gx - sxy * gy) / det, (sxx * gy - sxy * gx) / det], axis=1)
        c = c - np.where(ok[:, None], step, 0.0)  # Gauss-Newton step (2x2 normal equations)
    d = np.hypot(p[..., 0] - c[:, None, 0], p[..., 1] - c[:, None, 1])
    r = d.mean(axis=1)
    res = d - r[:, None]
    return c, r, np.sum(res * res, axis=1)


# --------------------------------------------------------------------------- dyad workspace


def dyad_annulus(points: ArrayLike, pivots: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Radii of the annulus about each pivot A that just contains the points.

    :math:`l_{max} = \max_i \lVert A - P_i \rVert`, :math:`l_{min} = \min_i
    \lVert A - P_i \rVert` (Vilas & Ghosal eq. (1)); the driving dyad A-B-P reaches
    exactly this annulus when :math:`l_2 + l_5 = l_{max}` and
    :math:`|l_5 - l_2| = l_{min}` (eq. (2)), see :func:`dyad_lengths`.
    Vectorized over any number of candidate pivots.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Path points [length].
    pivots : array_like, shape (..., 2)
        Candidate crank pivots A [length].

    Returns
    -------
    l_min, l_max : ndarray, shape (...)
        Annulus radii [length].
    """
    p = np.asarray(points, dtype=float)
    a = np.asarray(pivots, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or a.shape[-1:] != (2,):
        raise DesignError(f"points/pivots: shapes {p.shape}, {a.shape}; expected (N, 2), (..., 2)")
    d = np.hypot(a[..., None, 0] - p[:, 0], a[..., None, 1] - p[:, 1])  # Vilas & Ghosal eq. (1)
    return d.min(axis=-1), d.max(axis=-1)


def dyad_lengths(l_min: ArrayLike, l_max: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Crank l_2 and coupler-side l_5 with l_2 < l_5 from the annulus radii.

    :math:`l_2 = (l_{max} - l_{min})/2`, :math:`l_5 = (l_{max} + l_{min})/2`
    (Vilas & Ghosal eq. (2) solved for l_2 < l_5, as in eq. (7) and sec. 3.3).

    Returns
    -------
    l2, l5 : ndarray [length]
    """
    lo, hi = np.asarray(l_min, dtype=float), np.asarray(l_max, dtype=float)
    return 0.5 * (hi - lo), 0.5 * (hi + lo)  # Vilas & Ghosal eq. (7)


# --------------------------------------------------------------------------- multi-circle


def _point_sets(point_sets: Sequence[ArrayLike]) -> list[FloatArray]:
    if len(point_sets) < 1:
        raise DesignError("point_sets: empty; expected at least one point set")
    return [_as_points(ps, field=f"point_sets[{i}]") for i, ps in enumerate(point_sets)]


def _multi_result(
    sets: list[FloatArray], centers: FloatArray, radii: FloatArray, it: int, ok: bool
) -> MultiCircleFit:
    res = [
        np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - r
        for p, c, r in zip(sets, centers, radii, strict=True)
    ]
    rss = float(sum(float(e @ e) for e in res))
    return MultiCircleFit(centers, radii, rss, res, it, ok)


def fit_circles_common_radius(
    point_sets: Sequence[ArrayLike], *, tol: float = 1e-12, max_iter: int = 100
) -> MultiCircleFit:
    r"""Fit ``m`` circles with their own centres and one common radius.

    Minimises Vilas & Ghosal eq. (21),
    :math:`\sum_i \sum_j (\lVert C^i_j - (a_i, b_i) \rVert - r)^2`, over
    :math:`(a_1, b_1, \ldots, a_m, b_m, r)` by Gauss-Newton / Levenberg-Marquardt.
    Start as in the paper (sec. 3.3, Type I, steps 1-2): each set fitted alone
    (:func:`fit_circle_geometric`) gives the starting centres. The radius is
    eliminated (variable projection: r = mean distance of all points to their
    centres), which supersedes the paper's start "r = mean of r_is" and has the
    same minimiser.

    Parameters
    ----------
    point_sets : sequence of array_like, each shape (N_i, 2)
        The m point sets [length], each with >= 3 non-collinear points.
    tol, max_iter
        As in :func:`fit_circle_geometric`.

    Returns
    -------
    MultiCircleFit
        ``radii`` holds the common radius m times.
    """
    sets = _point_sets(point_sets)
    m = len(sets)
    singles = [fit_circle_geometric(p, tol=tol, max_iter=max_iter) for p in sets]
    c0 = np.array([f.center for f in singles])  # Vilas & Ghosal sec. 3.3 step 1
    ci = np.concatenate([np.full(len(p), i, dtype=np.intp) for i, p in enumerate(sets)])
    c, r, it, ok = _centre_fit(np.concatenate(sets), ci, np.zeros_like(ci), c0, 1, tol, max_iter)
    return _multi_result(sets, c.copy(), np.full(m, float(r[0])), it, ok)


def fit_circles_common_center(
    point_sets: Sequence[ArrayLike], *, tol: float = 1e-12, max_iter: int = 100
) -> MultiCircleFit:
    r"""Fit ``m`` concentric circles: one common centre, own radii.

    Minimises Vilas & Ghosal eq. (23),
    :math:`\sum_i \sum_j (\lVert C^i_j - (a, b) \rVert - r_i)^2`, over
    :math:`(a, b, r_1, \ldots, r_m)` by Gauss-Newton / Levenberg-Marquardt.
    Start as in the paper (sec. 3.3, Type II, step 2): centre = mean of the
    per-set centres :math:`(a_s, b_s)`. The radii are eliminated (variable
    projection: :math:`r_i` = mean distance of set i to the centre), which
    supersedes the paper's start :math:`r_{is}` and has the same minimiser.

    Parameters
    ----------
    point_sets : sequence of array_like, each shape (N_i, 2)
        The m point sets [length], each with >= 3 non-collinear points.
    tol, max_iter
        As in :func:`fit_circle_geometric`.

    Returns
    -------
    MultiCircleFit
        ``centers`` holds the common centre m times.
    """
    sets = _point_sets(point_sets)
    m = len(sets)
    singles = [fit_circle_geometric(p, tol=tol, max_iter=max_iter) for p in sets]
    a_s = np.mean([f.center for f in singles], axis=0)  # Vilas & Ghosal sec. 3.3 step 2
    ri = np.concatenate([np.full(len(p), i, dtype=np.intp) for i, p in enumerate(sets)])
    c, r, it, ok = _centre_fit(
        np.concatenate(sets), np.zeros_like(ri), ri, a_s.reshape(1, 2), m, tol, max_iter
    )
    return _multi_result(sets, np.tile(c[0], (m, 1)), r.copy(), it, ok)
