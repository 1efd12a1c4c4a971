r"""The periodic cubic interpolating spline of a closed path, in numpy alone.

A closed path through knots :math:`x_0 < x_1 < \dots < x_N` (values :math:`y_N = y_0`) is
interpolated by the C2 periodic cubic spline (Vilas & Ghosal sec. 2: the desired paths are
cubic splines through the given points).  Its first derivatives :math:`s_i` at the knots
solve the cyclic tridiagonal system (de Boor, *A Practical Guide to Splines*, ch. IV)

.. math:: h_i s_{i-1} + 2 (h_{i-1} + h_i) s_i + h_{i-1} s_{i+1}
          = 3 (h_i m_{i-1} + h_{i-1} m_i), \qquad h_i = x_{i+1} - x_i,\ m_i = (y_{i+1} - y_i)/h_i,

indices mod N.  The cyclic corner entries are removed by the bordering method: two
tridiagonal solves of order N - 1, then the last unknown from the last row.  On segment i the
spline is the Hermite cubic :math:`\sum_k c_{k,i} (u - x_i)^{3-k}`.

The operation order (the tridiagonal elimination of LAPACK ``dgtsv`` with its row
interchanges, the bordering, the Hermite coefficients and the evaluation by ascending powers)
is that of scipy's ``CubicSpline(bc_type="periodic")``, so the two agree to the last bit on
this machine's IEEE arithmetic; the tests hold scipy as the oracle.  The point of this module
is start-up time: ``scipy.interpolate`` costs about half a second to import.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def _solve_tridiagonal(dl: list[float], d: list[float], du: list[float],
                       rhs: list[list[float]]) -> list[list[float]]:
    """Solve the tridiagonal system (sub-, main and super-diagonal) for each column of ``rhs``.

    Gaussian elimination with partial pivoting between neighbouring rows (the algorithm of
    LAPACK ``dgtsv``), in Python floats: the systems here have a few hundred rows at most,
    and scalar IEEE arithmetic keeps the operation order exact.
    """
    n = len(d)
    dl, d, du = list(dl), list(d), list(du)
    cols = [list(c) for c in rhs]
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):  # no interchange
            if d[i] == 0.0:
                raise ZeroDivisionError("singular spline system")
            f = dl[i] / d[i]
            d[i + 1] = d[i + 1] - f * du[i]
            for c in cols:
                c[i + 1] = c[i + 1] - f * c[i]
            dl[i] = 0.0  # becomes the second super-diagonal (fill-in) entry
        else:  # interchange rows i and i + 1
            f = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - f * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -f * dl[i]
            du[i] = temp
            for c in cols:
                temp = c[i]
                c[i] = c[i + 1]
                c[i + 1] = temp - f * c[i + 1]
    if d[n - 1] == 0.0:
        raise ZeroDivisionError("singular spline system")
    for c in cols:  # back substitution with the upper factor (bandwidth 2)
        c[n - 1] = c[n - 1] / d[n - 1]
        if n > 1:
            c[n - 2] = (c[n - 2] - du[n - 2] * c[n - 1]) / d[n - 2]
        for i in range(n - 3, -1, -1):
            c[i] = (c[i] - du[i] * c[i + 1] - dl[i] * c[i + 2]) / d[i]
    return cols


def periodic_slopes(x: FloatArray, y: FloatArray) -> FloatArray:
    """First derivatives at the knots of the periodic cubic spline through ``(x, y)``.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Strictly increasing knots, n >= 4.
    y : ndarray, shape (n, d)
        Values, ``y[-1] == y[0]``.

    Returns
    -------
    ndarray, shape (n, d)
        dy/dx at each knot (``s[-1] == s[0]``).
    """
    n = x.shape[0]
    if n < 4:
        raise ValueError(f"{n} knots; expected at least 4 (3 distinct points)")
    dx = np.diff(x)
    dxr = dx[:, None]
    slope = np.diff(y, axis=0) / dxr
    m = n - 2  # order of the bordered tridiagonal system
    # rows 0 .. n-2 of the right-hand side; row 0 and row n-2 wrap around the period
    b = np.empty((n - 1, y.shape[1]))
    b[1:] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    b[0] = 3 * (dxr[0] * slope[-1] + dxr[-1] * slope[0])
    b[-1] = 3 * (dxr[-1] * slope[-2] + dxr[-2] * slope[-1])
    diag = np.empty(m)
    diag[0] = 2 * (dx[-1] + dx[0])
    diag[1:] = 2 * (dx[: m - 1] + dx[1:m])
    upper = np.empty(m - 1)  # a[i, i+1]
    upper[0] = dx[-1]
    upper[1:] = dx[: m - 2]
    lower = dx[1:m]  # a[i+1, i]
    # the border: last row (n-2) and last column of the (n-1)-order cyclic system
    a_last_first, a_last_prev, a_last_last = dx[-2], dx[-1], 2 * (dx[-1] + dx[-2])
    a_prev_last, a_first_last = dx[-3], dx[0]
    e = [0.0] * m
    e[0] = -float(a_first_last)
    e[-1] = -float(a_prev_last)
    dl, dd, du = lower.tolist(), diag.tolist(), upper.tolist()
    s1 = np.array(_solve_tridiagonal(dl, dd, du, b[:-1].T.tolist())).T
    s2 = np.array(_solve_tridiagonal(dl, dd, du, [e])[0])[:, None]
    s_last = ((b[-1] - a_last_first * s1[0] - a_last_prev * s1[-1])
              / (a_last_last + a_last_first * s2[0] + a_last_prev * s2[-1]))
    s = np.empty_like(y)
    s[:-2] = s1 + s_last * s2
    s[-2] = s_last
    s[-1] = s[0]
    return s


class PeriodicCubic:
    """Periodic cubic spline in piecewise-polynomial form (period ``x[-1] - x[0]``).

    Attributes
    ----------
    x : ndarray, shape (n,)
        Knots.
    c : ndarray, shape (4, n - 1, d)
        On segment ``i``: ``sum_k c[k, i] * (u - x[i]) ** (3 - k)``.
    """

    __slots__ = ("_coef", "_left", "_x0", "_period", "c", "x")

    def __init__(self, x: ArrayLike, y: ArrayLike) -> None:
        xx = np.ascontiguousarray(x, dtype=float)
        yy = np.ascontiguousarray(y, dtype=float)
        if xx.ndim != 1 or yy.ndim != 2 or yy.shape[0] != xx.shape[0]:
            raise ValueError(f"x {xx.shape}, y {yy.shape}; expected (n,) and (n, d)")
        if not np.all(np.diff(xx) > 0):
            raise ValueError("x: not strictly increasing")
        if not np.array_equal(yy[0], yy[-1]):
            raise ValueError("y: first and last values differ; expected a closed curve")
        s = periodic_slopes(xx, yy)
        dxr = np.diff(xx)[:, None]
        slope = np.diff(yy, axis=0) / dxr
        t = (s[:-1] + s[1:] - 2 * slope) / dxr  # Hermite form on each segment
        self.x = xx
        self.c = np.stack((t / dxr, (slope - s[:-1]) / dxr - t, s[:-1], yy[:-1]))
        # for evaluation: each power's coefficients contiguous, gathered by segment
        self._coef = tuple(np.ascontiguousarray(self.c[k]) for k in range(4))
        self._left = np.ascontiguousarray(xx[:-1])
        self._x0, self._period = float(xx[0]), float(xx[-1] - xx[0])

    def __call__(self, u: ArrayLike, der: int = 0) -> FloatArray:
        """Value (or ``der``-th derivative) at ``u``, wrapped into the period; shape
        ``np.shape(u) + (d,)``."""
        uu = np.asarray(u, dtype=float)
        w = uu.reshape(-1)
        w = w % self._period if self._x0 == 0.0 else self._x0 + (w - self._x0) % self._period
        # array methods, not the np.* wrappers: most calls are for a few points
        i = self.x.searchsorted(w, side="right")
        i -= 1  # x[i] <= w < x[i + 1]; "clip" takes the last segment for w == x[-1]
        h = (w - self._left.take(i, mode="clip"))[:, None]
        k0, k1, k2, k3 = self._coef
        c0 = k0.take(i, axis=0, mode="clip")
        c1 = k1.take(i, axis=0, mode="clip")
        c2 = k2.take(i, axis=0, mode="clip")
        c3 = k3.take(i, axis=0, mode="clip")
        # ascending powers, each term (coefficient * power) * derivative factor
        if der == 0:
            hh = h * h
            out = c3 + c2 * h + c1 * hh + c0 * (hh * h)
        elif der == 1:
            out = c2 + (c1 * h) * 2.0 + (c0 * (h * h)) * 3.0
        elif der == 2:
            out = c1 * 2.0 + (c0 * h) * 6.0
        elif der == 3:
            out = c0 * 6.0
        elif der > 3:
            out = np.zeros_like(c0)
        else:
            raise ValueError(f"der: {der}; expected a derivative order >= 0")
        return out.reshape(uu.shape + self.c.shape[2:])  # type: ignore[no-any-return]

    def jets(self, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Value, first and second derivative at the points ``u`` (shape ``(n,)``), each
        shape ``(n, d)``: the expressions of :meth:`__call__` (the same numbers), with the
        segment looked up once."""
        w = np.asarray(u, dtype=float).reshape(-1)
        w = w % self._period if self._x0 == 0.0 else self._x0 + (w - self._x0) % self._period
        i = self.x.searchsorted(w, side="right")
        i -= 1
        h = (w - self._left.take(i, mode="clip"))[:, None]
        k0, k1, k2, k3 = self._coef
        c0 = k0.take(i, axis=0, mode="clip")
        c1 = k1.take(i, axis=0, mode="clip")
        c2 = k2.take(i, axis=0, mode="clip")
        c3 = k3.take(i, axis=0, mode="clip")
        hh = h * h
        return (c3 + c2 * h + c1 * hh + c0 * (hh * h),
                c2 + (c1 * h) * 2.0 + (c0 * (h * h)) * 3.0,
                c1 * 2.0 + (c0 * h) * 6.0)

    def extrema_params(self, k: int) -> FloatArray:
        """Parameters u where component ``k`` has a zero derivative inside a segment.

        The derivative on segment i is the quadratic ``3 c0 h^2 + 2 c1 h + c2``; its real
        roots with ``0 <= h <= x[i+1] - x[i]`` (the cancellation-free form of the quadratic
        formula).
        """
        a = 3.0 * self.c[0, :, k]
        b = 2.0 * self.c[1, :, k]
        cc = self.c[2, :, k]
        width = np.diff(self.x)
        disc = b * b - 4.0 * a * cc
        ok = disc >= 0
        with np.errstate(divide="ignore", invalid="ignore"):
            q = -0.5 * (b + np.copysign(np.sqrt(np.where(ok, disc, 0.0)), b))
            r1 = np.where(a != 0, q / a, np.where(b != 0, -cc / b, np.nan))
            r2 = np.where(q != 0, cc / q, np.nan)
        roots = np.concatenate([np.where(ok, r1, np.nan), np.where(ok & (a != 0), r2, np.nan)])
        seg = np.concatenate([np.arange(width.size)] * 2)
        keep = np.isfinite(roots) & (roots >= 0) & (roots <= width[seg])
        return np.asarray(self.x[seg[keep]] + roots[keep], dtype=float)
