r"""Closed planar pedal paths as periodic cubic splines, and named shapes.

A :class:`Path` holds N ordered points of a closed curve (the first point is not
repeated at the end) and interpolates them with a periodic cubic spline
:math:`c(u) = (x(u), y(u))`. The parameter :math:`u \in [0, 1)` is the
normalised cumulative chord length: the given point k sits at
:math:`u_k = \sum_{j<k} \lVert p_{j+1} - p_j \rVert / L_{\text{polygon}}`.
Vilas & Ghosal (sec. 2 and 5.1) specify each desired coupler path by 20 points
and "refine" it to 50 "using spline interpolation": that is
``path.resample(50)``.

Geometry of the spline is computed exactly or to rounding: arc length by
8-point Gauss-Legendre per spline segment (the speed is smooth there), signed
area and centroid by Green's theorem (polynomial integrands, exact), bounds from
the roots of the derivative splines, distances by dense sampling followed by a
safeguarded Newton polish on :math:`(c(u) - p)\cdot c'(u) = 0`.

The named shapes (:func:`ellipse`, :func:`d_stride`, :func:`stair_climber`,
:func:`ski`, :func:`bicycle_circle`, :func:`superellipse`) and :func:`path_from_csv`
live in :mod:`pedalpath.shapes` and are re-exported here.

References
----------
.. [1] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar
   crank-rocker type mechanisms for approximate multi-path generation", sec. 2, 5.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline, PPoly

from pedalpath.exceptions import DesignError

__all__ = [
    "MAX_COORDINATE",
    "MAX_CSV_BYTES",
    "MAX_POINTS",
    "FourierPath",
    "Path",
    "bicycle_circle",
    "d_stride",
    "ellipse",
    "path_from_csv",
    "ski",
    "stair_climber",
    "superellipse",
    "validate_points",
]

FloatArray = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)  # nodes/weights on [-1, 1]
_DUP_RTOL = 1e-12  # points closer than this times the path size are duplicates
_SAMPLES_PER_SEGMENT = 16  # dense sampling for closest()
MAX_POINTS = 100_000  # points in one path read from a file (design file or CSV)
MAX_COORDINATE = 1e100  # larger coordinates are refused (their squares would overflow)


# --------------------------------------------------------------------------- validation


def _segments_intersect(p: FloatArray) -> tuple[int, int] | None:
    """First pair (i, j), i < j, of non-adjacent closed-polygon edges that touch.

    Sweep in x: only edge pairs whose x-ranges overlap are generated
    (vectorized with ``searchsorted``), then filtered by y-overlap and tested
    with orientation signs (proper crossings and touching/collinear overlaps).
    """
    n = len(p)
    a, b = p, np.roll(p, -1, axis=0)  # edge k: p[k] -> p[k+1]
    scale = float(np.abs(p).max()) + 1.0
    tol = 1e-12 * scale
    lo, hi = np.minimum(a, b) - tol, np.maximum(a, b) + tol
    order = np.argsort(lo[:, 0], kind="stable")
    xs = lo[order, 0]
    end = np.searchsorted(xs, hi[order, 0], side="right")
    k = np.arange(n)
    counts = np.maximum(end - k - 1, 0)
    total = int(counts.sum())
    if total == 0:
        return None
    first = np.repeat(k, counts)
    offs = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    e1, e2 = order[first], order[first + 1 + offs]
    i, j = np.minimum(e1, e2), np.maximum(e1, e2)
    keep = (j > i + 1) & ~((i == 0) & (j == n - 1))
    keep &= (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1])
    i, j = i[keep], j[keep]
    if len(i) == 0:
        return None
    A, B, C, D = a[i], b[i], a[j], b[j]

    def orient(o: FloatArray, q: FloatArray, r: FloatArray) -> FloatArray:
        return (q[:, 0] - o[:, 0]) * (r[:, 1] - o[:, 1]) - (q[:, 1] - o[:, 1]) * (r[:, 0] - o[:, 0])

    def inside(o: FloatArray, q: FloatArray, r: FloatArray) -> NDArray[np.bool_]:
        # r (collinear with o-q) lies within the bounding box of o-q
        return np.all((np.minimum(o, q) - tol <= r) & (r <= np.maximum(o, q) + tol), axis=1)

    eps = 1e-12 * scale * scale
    o1, o2, o3, o4 = orient(A, B, C), orient(A, B, D), orient(C, D, A), orient(C, D, B)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    touch = (
        ((np.abs(o1) <= eps) & inside(A, B, C))
        | ((np.abs(o2) <= eps) & inside(A, B, D))
        | ((np.abs(o3) <= eps) & inside(C, D, A))
        | ((np.abs(o4) <= eps) & inside(C, D, B))
    )
    hit = np.flatnonzero(proper | touch)
    if len(hit) == 0:
        return None
    best = hit[np.lexsort((j[hit], i[hit]))[0]]
    return int(i[best]), int(j[best])


def as_xy_array(points: ArrayLike, field: str = "points") -> FloatArray:
    """``points`` as a new ``(N, 2)`` float array, or a DesignError naming ``field``."""
    try:
        p = np.array(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DesignError(
            f"{field}: cannot be read as numbers ({exc}); expected an (N, 2) array", field=field
        ) from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise DesignError(
            f"{field}: shape {p.shape} is not (N, 2); expected N rows of (x, y)", field=field
        )
    return p


def validate_points(points: ArrayLike, *, field: str = "points") -> FloatArray:
    """Check and normalise the points of a closed path.

    Rules (each violation raises :class:`DesignError` naming ``field`` and the
    index): shape (N, 2); finite, of magnitude at most :data:`MAX_COORDINATE`; an
    exact closing duplicate (last point equal to the first) is dropped silently,
    any other pair of consecutive points closer than 1e-12 times the path size is
    an error; at least 4 distinct
    points; the closed polygon must not intersect itself (the two edge indices
    are given; edge k joins point k to point k+1).

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Ordered points of the closed path [length].
    field : str, optional
        Name used in error messages (e.g. ``"paths[2].points"``).

    Returns
    -------
    ndarray, shape (N, 2) or (N-1, 2)
        The validated points (a copy, float64).
    """
    p = as_xy_array(points, field)
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DesignError(
            f"{field}[{i}]: {p[i].tolist()} is not finite; expected finite coordinates",
            field=field,
        )
    huge = (np.abs(p) > MAX_COORDINATE).any(axis=1)
    if huge.any():  # squares and spline coefficients would overflow
        i = int(np.flatnonzero(huge)[0])
        raise DesignError(
            f"{field}[{i}]: {p[i].tolist()} is out of range; expected coordinates of "
            f"magnitude at most {MAX_COORDINATE:g}",
            field=field,
        )
    if len(p) >= 2 and np.array_equal(p[0], p[-1]):
        p = p[:-1]  # exact closing duplicate: the path is closed implicitly
    if len(p) < 4:
        raise DesignError(
            f"{field}: {len(p)} points; expected at least 4 distinct points of a closed path",
            field=field,
        )
    # the geometric tests below are scale-free: run them on the points divided by their
    # largest coordinate, so that neither huge (1e300) nor tiny (1e-300) coordinates
    # overflow or underflow in the products of the crossing test
    big = float(np.abs(p).max())
    q = p / big if big > 0 else p
    size = float(np.ptp(q, axis=0).max())
    step = np.hypot(*(np.roll(q, -1, axis=0) - q).T)
    dup = step <= _DUP_RTOL * max(size, 1e-300)
    if dup.any():
        i = int(np.flatnonzero(dup)[0])
        j = (i + 1) % len(p)
        hint = "; do not repeat the first point at the end" if j == 0 else ""
        raise DesignError(
            f"{field}[{j}]: {p[j].tolist()} repeats point {i}{hint}; "
            "expected distinct consecutive points",
            field=field,
        )
    hit = _segments_intersect(q)
    if hit is not None:
        i, j = hit
        raise DesignError(
            f"{field}: edge {i} (points {i}-{(i + 1) % len(p)}) crosses edge {j} "
            f"(points {j}-{(j + 1) % len(p)}); expected a simple (non-self-intersecting) loop",
            field=field,
        )
    return p


# --------------------------------------------------------------------------- Fourier


@dataclass(frozen=True)
class FourierPath:
    r"""Truncated Fourier series of a closed path in the spline parameter u.

    .. math:: c(u) = \sum_{k=0}^{K} A_k \cos(2\pi k u) + B_k \sin(2\pi k u)

    Attributes
    ----------
    coefficients : ndarray, shape (K+1, 2, 2)
        ``coefficients[k, 0]`` = :math:`A_k` (x, y) and ``coefficients[k, 1]`` =
        :math:`B_k` (x, y) [length]; :math:`B_0 = 0`.
    max_error : float
        Largest distance between the series and the spline at equal u, on a
        grid of 64 N + 16 K points [length].
    """

    coefficients: FloatArray
    max_error: float

    @property
    def order(self) -> int:
        """Highest harmonic K."""
        return int(self.coefficients.shape[0] - 1)

    def evaluate(self, u: ArrayLike, der: int = 0) -> FloatArray:
        """Series value (or ``der``-th u-derivative) at ``u`` [length], shape (..., 2)."""
        uu = np.asarray(u, dtype=float)
        w = 2.0 * np.pi * np.arange(self.order + 1)
        ph = uu[..., None] * w + der * np.pi / 2.0  # d/du cos(wu) = w cos(wu + pi/2)
        f = w**der if der else np.ones_like(w)
        c = np.cos(ph) * f
        s = np.sin(ph) * f
        return c @ self.coefficients[:, 0] + s @ self.coefficients[:, 1]


# --------------------------------------------------------------------------- Path


@dataclass(frozen=True)
class Path:
    """A closed planar path through ordered points (first point not repeated).

    Construct with :meth:`from_points` (or directly; both validate, see
    :func:`validate_points`).

    Attributes
    ----------
    points : ndarray, shape (N, 2)
        The given points [length].
    name : str
        Label for reports and plots.
    """

    points: FloatArray
    name: str = ""
    _knots: FloatArray = field(init=False, repr=False, compare=False)
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._build(validate_points(self.points))

    @classmethod
    def _trusted(cls, points: FloatArray, name: str) -> Path:
        """Path from points already known to be valid (validated or similarity-mapped)."""
        obj = cls.__new__(cls)
        object.__setattr__(obj, "name", name)
        obj._build(np.array(points, dtype=float))
        return obj

    def _build(self, p: FloatArray) -> None:
        p.setflags(write=False)
        object.__setattr__(self, "points", p)
        closed = np.vstack([p, p[:1]])
        chord = np.hypot(*np.diff(closed, axis=0).T)
        t = np.concatenate([[0.0], np.cumsum(chord)])
        t /= t[-1]  # Vilas & Ghosal sec. 2 spline; normalised cumulative chord length
        object.__setattr__(self, "_knots", t)
        object.__setattr__(self, "_spline", CubicSpline(t, closed, axis=0, bc_type="periodic"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Path):
            return NotImplemented
        return self.name == other.name and np.array_equal(self.points, other.points)

    __hash__ = None  # type: ignore[assignment]

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_points(cls, points: ArrayLike, name: str = "", *, field: str = "points") -> Path:
        """Validated path from ordered points (see :func:`validate_points`).

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Ordered points of the closed path [length]; an exact closing
            duplicate is dropped.
        name : str, optional
            Label.
        field : str, optional
            Name used in error messages.
        """
        return cls._trusted(validate_points(points, field=field), name)

    # ------------------------------------------------------------------ basic properties
    @property
    def n_points(self) -> int:
        """Number of given points N."""
        return int(self.points.shape[0])

    def evaluate(self, u: ArrayLike, der: int = 0) -> FloatArray:
        """Spline point (``der=0``) or u-derivative (1..3) at ``u`` (taken mod 1).

        Returns shape ``np.shape(u) + (2,)`` [length / 1^der].
        """
        uu = np.mod(np.asarray(u, dtype=float), 1.0)
        return np.asarray(self._spline(uu, der), dtype=float)

    def param_of_points(self) -> FloatArray:
        """Spline parameter u of each given point, shape (N,), u[0] = 0."""
        return self._knots[:-1].copy()

    def _speed(self, u: FloatArray) -> FloatArray:
        d = self.evaluate(u, 1)
        return np.hypot(d[..., 0], d[..., 1])

    def _gl(self) -> tuple[FloatArray, FloatArray]:
        """Gauss-Legendre nodes (S, 8) and weights per spline segment."""
        t = self._knots
        h = np.diff(t)[:, None]
        nodes = t[:-1, None] + 0.5 * h * (_GL_X + 1.0)
        return nodes, 0.5 * h * _GL_W

    @property
    def length(self) -> float:
        """Arc length of the periodic spline [length] (8-point Gauss-Legendre per segment)."""
        nodes, w = self._gl()
        return float(np.sum(w * self._speed(nodes)))

    def arclength(self, u: ArrayLike) -> FloatArray:
        """Arc length from u = 0 to ``u`` in [0, 1] along the spline [length]."""
        uu = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        nodes, w = self._gl()
        cum = np.concatenate([[0.0], np.cumsum(np.sum(w * self._speed(nodes), axis=1))])
        k = np.clip(np.searchsorted(self._knots, uu, side="right") - 1, 0, len(self._knots) - 2)
        t0 = self._knots[k]
        h = (uu - t0)[..., None]
        part = np.sum(0.5 * h * _GL_W * self._speed(t0[..., None] + 0.5 * h * (_GL_X + 1.0)), -1)
        return cum[k] + part

    # ------------------------------------------------------------------ resampling
    def resample(
        self, n: int, *, by: Literal["parameter", "arclength"] = "parameter"
    ) -> FloatArray:
        """``n`` points of the spline starting at the first given point.

        Parameters
        ----------
        n : int
            Number of points (>= 4).
        by : {"parameter", "arclength"}
            ``"parameter"``: equal steps in u (the spline refinement of Vilas &
            Ghosal sec. 5.1, 20 -> 50 points); ``"arclength"``: equal arc length.

        Returns
        -------
        ndarray, shape (n, 2) [length]
        """
        if not isinstance(n, int | np.integer) or n < 4:
            raise DesignError(f"n: {n!r} is not an integer >= 4; expected the number of points")
        if by == "parameter":
            return self.evaluate(np.arange(n) / n)
        if by == "arclength":
            return self.evaluate(self.param_at_arclength(self.length * np.arange(n) / n))
        raise DesignError(
            f'by: {by!r} is not a resampling rule; expected "parameter" or "arclength"'
        )

    def resampled(
        self, n: int, *, by: Literal["parameter", "arclength"] = "parameter"
    ) -> Path:
        """:class:`Path` through :meth:`resample` ``(n, by=by)``, same name."""
        return Path(self.resample(n, by=by), self.name)

    def param_at_arclength(self, s: ArrayLike) -> FloatArray:
        """Parameter u where the arc length from u = 0 equals ``s`` [length] (mod length)."""
        total = self.length
        ss = np.mod(np.asarray(s, dtype=float), total)
        u = ss / total
        for _ in range(30):  # Newton on arclength(u) - s; speed > 0 everywhere
            du = (self.arclength(u) - ss) / self._speed(u)
            u = np.clip(u - du, 0.0, 1.0)
            if np.all(np.abs(du) < 1e-15):
                break
        return u

    # ------------------------------------------------------------------ local frame
    def tangents(self, u: ArrayLike) -> FloatArray:
        """Unit tangents in the direction of travel at ``u``, shape (..., 2)."""
        d = self.evaluate(u, 1)
        return d / np.hypot(d[..., 0], d[..., 1])[..., None]

    def normals(self, u: ArrayLike) -> FloatArray:
        """Unit normals: tangent rotated by +90 deg (left of travel), shape (..., 2).

        For a counter-clockwise path they point inward.
        """
        t = self.tangents(u)
        return np.stack([-t[..., 1], t[..., 0]], axis=-1)

    def curvature(self, u: ArrayLike) -> FloatArray:
        """Signed curvature at ``u`` [1/length] (positive turning left)."""
        d1, d2 = self.evaluate(u, 1), self.evaluate(u, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return cross / np.hypot(d1[..., 0], d1[..., 1]) ** 3

    # ------------------------------------------------------------------ area, centroid, bounds
    def _green(self) -> tuple[float, float, float]:
        nodes, w = self._gl()
        c, d = self.evaluate(nodes), self.evaluate(nodes, 1)
        x, y, dx, dy = c[..., 0], c[..., 1], d[..., 0], d[..., 1]
        area = 0.5 * float(np.sum(w * (x * dy - y * dx)))  # Green's theorem
        mx = 0.5 * float(np.sum(w * x * x * dy))  # integral of x dA = contour x^2/2 dy
        my = -0.5 * float(np.sum(w * y * y * dx))  # integral of y dA = -contour y^2/2 dx
        return area, mx, my

    @property
    def signed_area(self) -> float:
        """Area enclosed by the spline [length^2], positive if counter-clockwise."""
        return self._green()[0]

    @property
    def orientation(self) -> int:
        """+1 counter-clockwise, -1 clockwise."""
        return 1 if self.signed_area > 0 else -1

    @property
    def centroid(self) -> FloatArray:
        """Centroid of the region enclosed by the spline [length], shape (2,)."""
        a, mx, my = self._green()
        return np.array([mx / a, my / a])

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the spline [length] (exact: derivative roots)."""
        out: list[float] = []
        for k in range(2):
            s = PPoly(self._spline.c[:, :, k], self._spline.x)
            r = s.derivative().roots(extrapolate=False)
            u = np.concatenate([r[np.isfinite(r)], self._knots])
            v = s(np.mod(u, 1.0))
            out += [float(v.min()), float(v.max())]
        return out[0], out[1], out[2], out[3]

    # ------------------------------------------------------------------ distances
    def closest(self, pts: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Closest spline parameter and distance for each point.

        Dense sampling (16 samples per spline segment) picks a start, then a
        safeguarded Newton iteration on :math:`g(u) = (c(u) - p)\\cdot c'(u)`
        within one sample spacing polishes it (bisection when Newton leaves the
        bracket).

        Parameters
        ----------
        pts : array_like, shape (M, 2) or (2,)
            Query points [length].

        Returns
        -------
        u : ndarray, shape (M,)
            Parameter of the closest spline point.
        dist : ndarray, shape (M,)
            Distance to the spline [length].
        """
        q = np.asarray(pts, dtype=float)
        if q.shape[-1:] != (2,):
            raise DesignError(f"pts: shape {q.shape} is not (M, 2); expected query points")
        q2 = q.reshape(-1, 2)
        s = _SAMPLES_PER_SEGMENT * self.n_points
        us = np.arange(s) / s
        cs = self.evaluate(us)
        best = np.empty(len(q2), dtype=np.intp)
        chunk = max(1, 4_000_000 // s)
        for i in range(0, len(q2), chunk):
            d2 = ((q2[i : i + chunk, None, :] - cs[None, :, :]) ** 2).sum(-1)
            best[i : i + chunk] = np.argmin(d2, axis=1)
        u0 = us[best]
        h = 1.0 / s
        lo, hi, u = u0 - h, u0 + h, u0.copy()
        for _ in range(40):
            c, d1, d2 = self.evaluate(u), self.evaluate(u, 1), self.evaluate(u, 2)
            r = c - q2
            g = np.sum(r * d1, axis=1)
            gp = np.sum(d1 * d1, axis=1) + np.sum(r * d2, axis=1)
            lo = np.where(g < 0, u, lo)
            hi = np.where(g >= 0, u, hi)
            with np.errstate(divide="ignore", invalid="ignore"):
                un = u - g / gp
            bad = ~(gp > 0) | ~(un > lo) | ~(un < hi)
            un = np.where(bad, 0.5 * (lo + hi), un)
            done = np.abs(un - u) < 1e-15
            u = un
            if done.all():
                break
        dist = np.linalg.norm(self.evaluate(u) - q2, axis=1)
        d0 = np.linalg.norm(cs[best] - q2, axis=1)
        keep = d0 < dist  # polish never makes it worse
        u = np.mod(np.where(keep, u0, u), 1.0)
        dist = np.where(keep, d0, dist)
        return u.reshape(q.shape[:-1]), dist.reshape(q.shape[:-1])

    def distance(self, pts: ArrayLike) -> FloatArray:
        """Distance from each point to the spline [length], shape (M,)."""
        return self.closest(pts)[1]

    # ------------------------------------------------------------------ Fourier
    def fourier(self, order: int) -> FourierPath:
        """Fourier series of x(u), y(u) up to harmonic ``order``.

        Coefficients from the FFT of the spline sampled at M = 64 N + 16 K equal
        u-steps (the spline is C2, so aliasing is below 1e-8 of the size for
        M > 64 N). The series is the least-squares (L2 in u) truncation.
        Note: only a *circle* with evenly spaced points is exactly first-order in
        u; an ellipse sampled evenly in angle is not (the chord-length parameter
        is not proportional to the angle) and needs higher orders.
        """
        if not isinstance(order, int | np.integer) or order < 0:
            raise DesignError(f"order: {order!r} is not an integer >= 0; expected a harmonic count")
        m = 64 * self.n_points + 16 * int(order)
        u = np.arange(m) / m
        c = self.evaluate(u)
        f = np.fft.rfft(c, axis=0) / m
        k = min(int(order), f.shape[0] - 1)
        coef = np.zeros((int(order) + 1, 2, 2))
        coef[0, 0] = f[0].real
        coef[1 : k + 1, 0] = 2.0 * f[1 : k + 1].real
        coef[1 : k + 1, 1] = -2.0 * f[1 : k + 1].imag
        fp = FourierPath(coef, 0.0)
        err = float(np.max(np.linalg.norm(fp.evaluate(u) - c, axis=1)))
        return FourierPath(coef, err)

    # ------------------------------------------------------------------ transforms
    def scaled(self, factor: float) -> Path:
        """Path scaled about the origin by ``factor`` (> 0)."""
        if not (math.isfinite(factor) and factor > 0):
            raise DesignError(f"factor: {factor!r} is not a positive finite number")
        return Path._trusted(self.points * factor, self.name)

    def translated(self, dx: float, dy: float) -> Path:
        """Path shifted by (dx, dy) [length]."""
        if not (math.isfinite(dx) and math.isfinite(dy)):
            raise DesignError(f"dx, dy: ({dx!r}, {dy!r}) are not finite numbers")
        return Path._trusted(self.points + np.array([dx, dy], dtype=float), self.name)

    def rotated(self, angle: float, center: ArrayLike = (0.0, 0.0)) -> Path:
        """Path rotated by ``angle`` [rad] (counter-clockwise) about ``center``."""
        c = np.asarray(center, dtype=float)
        ca, sa = math.cos(angle), math.sin(angle)
        R = np.array([[ca, -sa], [sa, ca]])
        if not (math.isfinite(angle) and np.isfinite(c).all()):
            raise DesignError(f"angle, center: {angle!r}, {c.tolist()} are not finite")
        return Path._trusted((self.points - c) @ R.T + c, self.name)

    def reversed(self) -> Path:
        """Same curve traversed the other way, still starting at the first point."""
        return Path._trusted(np.vstack([self.points[:1], self.points[:0:-1]]), self.name)



# --------------------------------------------------------------------------- re-exports
# Named shapes and the CSV reader live in pedalpath.shapes, which imports Path from here:
# importing them at the very end (after Path exists) avoids a cycle at import time.
from pedalpath.shapes import MAX_CSV_BYTES as MAX_CSV_BYTES  # noqa: E402
from pedalpath.shapes import bicycle_circle as bicycle_circle  # noqa: E402
from pedalpath.shapes import d_stride as d_stride  # noqa: E402
from pedalpath.shapes import ellipse as ellipse  # noqa: E402
from pedalpath.shapes import path_from_csv as path_from_csv  # noqa: E402
from pedalpath.shapes import ski as ski  # noqa: E402
from pedalpath.shapes import stair_climber as stair_climber  # noqa: E402
from pedalpath.shapes import superellipse as superellipse  # noqa: E402
