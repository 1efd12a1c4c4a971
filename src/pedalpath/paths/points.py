"""Validation of the points of a closed planar path (the rules of :class:`pedalpath.paths.Path`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError

FloatArray = NDArray[np.float64]

_DUP_RTOL = 1e-12  # points closer than this times the path size are duplicates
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
    """``points`` as a new ``(N, 2)`` float array, or a DesignError naming ``field``.

    Parameters
    ----------
    points : array_like
        Points, shape (N, 2).
    field : str
        Design key named in the error message.
    """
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
