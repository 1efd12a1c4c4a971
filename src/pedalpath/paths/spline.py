"""Closed planar pedal paths as periodic cubic splines (:class:`Path`, :class:`FourierPath`).

The spline is :class:`pedalpath.paths._cubic.PeriodicCubic` (numpy only: scipy.interpolate
would double the start-up time of every command that reads a design).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.paths._cubic import PeriodicCubic
from pedalpath.paths.points import MAX_POINTS as MAX_POINTS
from pedalpath.paths.points import validate_points

FloatArray = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)  # nodes/weights on [-1, 1]
_SAMPLES_PER_SEGMENT = 16  # dense sampling for closest()

def project_near(evaluate: Callable[[FloatArray, int], FloatArray], points: FloatArray,
                 u0: FloatArray, *, iterations: int, max_step: float,
                 jets: Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]
                 | None = None) -> tuple[FloatArray, FloatArray]:
    """Closest point of a closed curve ``evaluate(u, der)`` to each point, by Newton from ``u0``.

    Minimises ``|c(u) - p|^2`` (the path error of a pedal point, DeJong 2011 sec. 5.5):
    ``g = (c - p) . c'``, ``g' = c' . c' + (c - p) . c''``, ``u <- u - g / g'`` (no step where
    ``g' <= 0``), each step clipped to ``max_step``, at most ``iterations`` steps; a point stops
    once its own step is below 1e-14.  Vectorised over the points (numpy only: a command that
    checks a path needs no compiled kernel).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(u, der)`` -> shape ``(n, 2)`` [length / 1^der], periodic in u.
    points : ndarray, shape (n, 2)
        Points [length].
    u0 : ndarray, shape (n,)
        Start parameters.
    iterations : int
        Most Newton steps.
    max_step : float
        Largest step in u.
    jets : callable, optional
        ``jets(u)`` -> ``evaluate(u, 0), evaluate(u, 1), evaluate(u, 2)`` in one call (the
        same numbers, faster).

    Returns
    -------
    (u, distance) : tuple of ndarray, shape (n,)
        ``u`` not reduced mod 1; distance [length].
    """
    u = np.array(u0, dtype=float).reshape(-1)
    active = np.arange(u.size)
    for _ in range(iterations):
        if active.size == 0:
            break
        ua, pa = u[active], points[active]
        if jets is None:
            c, d1, d2 = evaluate(ua, 0), evaluate(ua, 1), evaluate(ua, 2)
        else:
            c, d1, d2 = jets(ua)
        r = c - pa
        g = np.einsum("ij,ij->i", r, d1)
        gg = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", r, d2)
        ok = gg > 0.0
        step = np.where(ok, g / np.where(ok, gg, 1.0), 0.0)
        np.clip(step, -max_step, max_step, out=step)
        u[active] = ua - step
        active = active[np.abs(step) >= 1e-14]
    dist = np.hypot(*(evaluate(u, 0) - points).T)
    return u, dist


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
    _spline: PeriodicCubic = field(init=False, repr=False, compare=False)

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
        object.__setattr__(self, "_spline", PeriodicCubic(t, closed))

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

    def jets(self, u: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Point, first and second u-derivative at the points ``u`` (shape ``(n,)``; taken mod
        1), each shape ``(n, 2)``: :meth:`evaluate` for ``der`` 0, 1 and 2 in one look-up."""
        uu = np.mod(np.asarray(u, dtype=float).reshape(-1), 1.0)
        return self._spline.jets(uu)  # type: ignore[no-any-return]

    def project_near(self, points: ArrayLike, u0: ArrayLike, *, iterations: int = 6,
                     max_step: float | None = None) -> tuple[FloatArray, FloatArray]:
        """Parameter and distance of the closest spline point to each point, near ``u0``.

        Newton on ``|c(u) - p|^2`` from ``u0`` (a local search: the caller's start must
        lie in the right basin), each step at most ``max_step`` (default ``2 / len(u0)``),
        at most ``iterations`` steps (:func:`project_near`).

        Parameters
        ----------
        points : array_like, shape (n, 2)
            Points [length].
        u0 : array_like, shape (n,)
            Start parameters.
        iterations : int
            Most Newton steps.
        max_step : float, optional
            Largest step in u.

        Returns
        -------
        (u, distance) : tuple of ndarray, shape (n,)
            ``u`` not reduced mod 1; distance [length].
        """
        P = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        u = np.ascontiguousarray(u0, dtype=float).reshape(-1)
        if u.shape[0] != P.shape[0]:
            raise DesignError(f"u0: {u.shape[0]} parameters for {P.shape[0]} points; expected "
                              "one per point", field="u0")
        step = 2.0 / max(u.size, 1) if max_step is None else float(max_step)
        return project_near(self.evaluate, P, u, iterations=int(iterations), max_step=step,
                            jets=self.jets)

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
            u = np.concatenate([self._spline.extrema_params(k), self._knots])
            v = self._spline(np.mod(u, 1.0))[:, k]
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
