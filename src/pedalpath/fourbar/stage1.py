"""Stage I of Vilas & Ghosal: the driving dyad A-B-P (crank pivot A, crank l2, length l5).

For a crank pivot A the coupler point P of the driving dyad must stay in the annulus
``|l5 - l2| <= |AP| <= l2 + l5`` and touch both circles (eqs. (1)-(2)); the distances
``l_max^i``, ``l_min^i`` of every path i from A then give l2 and l5.  The cost S(A) says how
far the paths are from sharing the dyad lengths the adjustment type keeps fixed:

* Type I, crank length adjustable (l5 shared), eqs. (7)-(8);
* Type II, l5 adjustable (l2 shared), eqs. (12)-(13);
* driven-side adjustments (l2 and l5 shared), eq. (20).

Both the ``l2 < l5`` (A outside the paths) and the ``l2 > l5`` (A inside) dyads are
formulated; which one a pivot allows follows from the winding number of the paths about it
(sec. 2: A lies inside the path if l2 > l5, outside if l2 < l5).

The search follows sec. 3.1: the box (9) is cut into cells; the paper runs SQP from each cell
midpoint inside the cell.  Here S is first evaluated, vectorized, on a ``k x k`` sub-grid of
every cell at once; cells whose best sub-grid value is below ``polish_factor * S_max`` are
then polished inside their bounds, all at once, by a vectorized Levenberg-Marquardt (S is a
sum of squares) in place of the per-cell SQP.  Constraints (10)
(monotonic crank angle along every path, with eq. (3)'s branch choice) and (11) (l5 < l5_max),
plus an optional l2 < l2_max, are applied to the polished point, as the paper allows for (11).

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", secs. 2 and 3.1-3.3, eqs. (1)-(13), (20).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import OptimizeResult

from pedalpath.geometry import dyad_annulus

FloatArray = NDArray[np.float64]

#: Stage I formulations: which dyad length is shared by all paths.
KIND_CRANK = "crank_length"  # Type I: l5 shared, l2 per path (eqs. 7-8)
KIND_L5 = "l5_length"  # Type II: l2 shared, l5 per path (eqs. 12-13)
KIND_DRIVEN = "driven"  # driven-side types: l2 and l5 shared (eq. 20)

#: Dyad cases of sec. 2: A outside the paths (l2 < l5) or inside (l2 > l5).
CASE_LT = "l2<l5"
CASE_GT = "l2>l5"

#: Names of the Stage I constraints, in the order they are checked.
C_SMAX = "S > S_max"
C_SIDE = "pivot inside some paths and outside others (sec. 2)"
C_MONO = "crank angle not monotonic (eq. 10)"
C_L5MAX = "l5 >= l5_max (eq. 11)"
C_L2MAX = "l2 >= l2_max"
C_DUP = "duplicate of another cell's optimum"
C_KEEP = "beyond the keep limit (not passed to Stage II)"
STAGE1_CONSTRAINTS = (C_SMAX, C_SIDE, C_MONO, C_L5MAX, C_L2MAX, C_DUP, C_KEEP)


@dataclass(frozen=True)
class DyadCandidate:
    """A driving dyad that passed Stage I.

    Attributes
    ----------
    A : ndarray, shape (2,)
        Crank pivot [m].
    case : str
        ``"l2<l5"`` or ``"l2>l5"``.
    sense : int
        +1 where the crank turns counter-clockwise along every path, -1 clockwise (eq. 10).
    S : float
        Stage I cost, eq. (8), (13) or (20) [m^2].
    l2, l5 : ndarray, shape (m,)
        Crank length and A-side coupler length B-P per path [m].
    theta : ndarray, shape (m, N)
        Crank angle at every path point, eq. (3) with the monotonic branch [rad].
    cell : tuple of int
        The (ix, iy) cell it came from.
    result : scipy.optimize.OptimizeResult or None
        The polish record (x, nit, fun) of the batched Levenberg-Marquardt.
    """

    A: FloatArray
    case: str
    sense: int
    S: float
    l2: FloatArray
    l5: FloatArray
    theta: FloatArray
    cell: tuple[int, int]
    result: OptimizeResult | None


@dataclass(frozen=True)
class Stage1Result:
    """All Stage I candidates and the count of starts each constraint dropped.

    Attributes
    ----------
    kind : str
        The formulation (``"crank_length"``, ``"l5_length"`` or ``"driven"``).
    candidates : tuple of DyadCandidate
        Passing dyads, best S first.
    starts : int
        Number of cells (multistart starts).
    dropped : dict
        Constraint name -> number of cells it dropped (first failing constraint).
    polished : int
        Number of cells polished.
    """

    kind: str
    candidates: tuple[DyadCandidate, ...]
    starts: int
    dropped: dict[str, int]
    polished: int


def distance_extremes(points: FloatArray, A: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Largest and smallest distance of each path from each pivot, eq. (1).

    Parameters
    ----------
    points : ndarray, shape (m, N, 2)
        Path points [m].
    A : ndarray, shape (G, 2)
        Candidate crank pivots [m].

    Returns
    -------
    lmax, lmin : ndarray, shape (G, m)
        ``max_j |A P_j|`` and ``min_j |A P_j|`` per pivot and path [m].
    """
    lmin, lmax = zip(*(dyad_annulus(p, A) for p in points), strict=True)  # Vilas & Ghosal eq. (1)
    return np.stack(lmax, axis=-1), np.stack(lmin, axis=-1)


def _pair_sum(x: FloatArray) -> FloatArray:
    """``sum_{i<j} (x_i - x_j)^2`` over the last axis, as ``m * sum (x - mean)^2``."""
    m = x.shape[-1]
    return m * np.sum((x - x.mean(axis=-1, keepdims=True)) ** 2, axis=-1)


def stage1_cost(lmax: FloatArray, lmin: FloatArray, kind: str, case: str = CASE_LT) -> FloatArray:
    """Stage I cost S from the distance extremes, vectorized over pivots.

    Parameters
    ----------
    lmax, lmin : ndarray, shape (..., m)
        Distance extremes of every path from the pivot, eq. (1) [m].
    kind : str
        ``"crank_length"`` (eq. 8), ``"l5_length"`` (eq. 13) or ``"driven"`` (eq. 20).
    case : str
        ``"l2<l5"`` or ``"l2>l5"``.

    Returns
    -------
    ndarray, shape (...)
        S [m^2].

    Notes
    -----
    With ``l_5^i = (l_max^i + l_min^i)/2`` and ``l_5 = max_i l_5^i`` (eq. 7), the second sum of
    eq. (8) is ``sum_k (l_21^k - l_2^k)^2 = sum_k (l_5^k - l_5)^2``; eq. (13) likewise gives
    ``sum_k (l_2^k - l_2)^2``.  For ``l2 > l5`` the half-sum and the half-difference exchange
    roles (sec. 3.3, last paragraph).
    """
    if kind == KIND_DRIVEN:
        return _pair_sum(lmax) + _pair_sum(lmin)  # Vilas & Ghosal eq. (20)
    use_sum = (kind == KIND_CRANK) == (case == CASE_LT)
    shared = 0.5 * (lmax + lmin) if use_sum else 0.5 * (lmax - lmin)  # eq. (7) / eq. (12)
    top = shared.max(axis=-1, keepdims=True)
    return _pair_sum(shared) + np.sum((top - shared) ** 2, axis=-1)  # eqs. (8), (13)


def dyad_lengths(
    lmax: FloatArray, lmin: FloatArray, kind: str, case: str
) -> tuple[FloatArray, FloatArray]:
    """Crank length l2 and length l5 per path for one pivot, eqs. (7), (12) and sec. 3.3.

    Parameters
    ----------
    lmax, lmin : ndarray, shape (..., m)
        Distance extremes, eq. (1) [m].
    kind, case : str
        Formulation and dyad case.

    Returns
    -------
    l2, l5 : ndarray, shape (..., m)
        [m].

    Notes
    -----
    The paper allows either ``l_21 = l_max - l_5`` or ``l_22 = l_5 - l_min`` (footnote 2).
    We take the one tangent to the *inner* circle, ``l_2^i = l_5 - l_min^i`` (Type I) and
    ``l_5^i = l_2 + l_min^i`` (Type II), because it is the choice for which every path point
    is reachable (the outer circle then encloses ``l_max^i``); it is also the choice that
    reproduces the crank lengths printed in sec. 5.1.
    """
    lmax = np.asarray(lmax, dtype=float)
    lmin = np.asarray(lmin, dtype=float)
    hs = 0.5 * (lmax + lmin)
    hd = 0.5 * (lmax - lmin)
    if kind == KIND_DRIVEN:
        big = lmax.max(axis=-1, keepdims=True)
        small = lmin.min(axis=-1, keepdims=True)
        a = np.broadcast_to(0.5 * (big - small), lmax.shape)  # sec. 3.3, l2 (l2 < l5)
        b = np.broadcast_to(0.5 * (big + small), lmax.shape)  # sec. 3.3, l5
        return (a.copy(), b.copy()) if case == CASE_LT else (b.copy(), a.copy())
    if kind == KIND_CRANK:
        if case == CASE_LT:
            l5 = np.broadcast_to(hs.max(axis=-1, keepdims=True), lmax.shape)  # eq. (7)
            return l5 - lmin, l5.copy()  # eq. (7), l_22 = l5 - l_min
        l5 = np.broadcast_to(hd.max(axis=-1, keepdims=True), lmax.shape)
        return lmin + l5, l5.copy()  # l2 > l5: l2 = l_min + l5
    if case == CASE_LT:
        l2 = np.broadcast_to(hd.max(axis=-1, keepdims=True), lmax.shape)  # eq. (12)
        return l2.copy(), l2 + lmin  # eq. (12), l_52 = l2 + l_min
    l2 = np.broadcast_to(hs.max(axis=-1, keepdims=True), lmax.shape)
    return l2.copy(), l2 - lmin  # l2 > l5: l5 = l2 - l_min


def crank_angles(
    points: FloatArray, A: FloatArray, l2: float, l5: float, sense: int
) -> tuple[FloatArray, bool]:
    """Crank angle along one path on the branch of eq. (3) that turns in ``sense``.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Path points in order [m].
    A : ndarray, shape (2,)
        Crank pivot [m].
    l2, l5 : float
        Dyad lengths [m].
    sense : int
        +1 counter-clockwise crank, -1 clockwise (the two conditions of eq. (10)).

    Returns
    -------
    theta : ndarray, shape (N,)
        Crank angle in [0, 2 pi) [rad] (eq. 3).
    ok : bool
        Whether constraint (10) holds in that sense, including the closing step N -> 1, with
        exactly one crank turn per path.

    Notes
    -----
    ``theta = alpha +- gamma`` (eqs. 3-4); the sign flips where the path touches the outer and
    the inner workspace circle (the points of largest and smallest ``|AP|``), sec. 2.  The two
    assignments of the signs to the two arcs are mirror-image dyads whose cranks turn in
    opposite senses; the one turning in ``sense`` is returned.
    """
    d = points - A
    lp = np.hypot(d[:, 0], d[:, 1])
    alpha = np.arctan2(d[:, 1], d[:, 0])  # Vilas & Ghosal eq. (3), alpha_i
    cosg = (l2 * l2 + lp * lp - l5 * l5) / (2.0 * l2 * lp)
    gamma = np.arccos(np.clip(cosg, -1.0, 1.0))  # Vilas & Ghosal eq. (4)
    n = lp.size
    jmax, jmin = int(np.argmax(lp)), int(np.argmin(lp))
    idx = np.arange(n)
    on_arc = ((idx - jmax) % n) < ((jmin - jmax) % n)  # from the l_max touch to the l_min one
    branch = np.where(on_arc, 1.0, -1.0)
    fallback = np.mod(alpha + branch * gamma, 2 * np.pi)
    for s in (1.0, -1.0):
        theta = alpha + s * branch * gamma  # Vilas & Ghosal eq. (3)
        step = np.angle(np.exp(1j * (np.roll(theta, -1) - theta)))
        if np.all(sense * step > 0.0) and abs(step.sum() - sense * 2 * np.pi) < 1e-6:
            return np.mod(theta, 2 * np.pi), True  # Vilas & Ghosal eq. (10)
    return fallback, False


def _check_case(
    points: FloatArray,
    A: FloatArray,
    lmax: FloatArray,
    lmin: FloatArray,
    kind: str,
    case: str,
    sense: int,
    l5_max: float | None,
    l2_max: float | None,
) -> tuple[int, FloatArray, FloatArray, FloatArray]:
    """Index of the first failing Stage I constraint (0 = passes) and the dyad data."""
    l2, l5 = dyad_lengths(lmax, lmin, kind, case)
    m, n = points.shape[:2]
    theta = np.empty((m, n))
    mono = True
    for i in range(m):
        theta[i], ok = crank_angles(points[i], A, float(l2[i]), float(l5[i]), sense)
        mono = mono and ok
    if not mono:
        return 1, l2, l5, theta
    if l5_max is not None and np.any(l5 >= l5_max):  # Vilas & Ghosal eq. (11)
        return 2, l2, l5, theta
    if l2_max is not None and np.any(l2 >= l2_max):  # sec. 5.1, l2^i < 20 cm
        return 3, l2, l5, theta
    return 0, l2, l5, theta


def winding_numbers(points: FloatArray, A: FloatArray) -> NDArray[np.int_]:
    """Winding number of every closed path about the point A, shape (m,)."""
    z = (points[..., 0] - A[0]) + 1j * (points[..., 1] - A[1])
    turn = np.angle(np.roll(z, -1, axis=1) / z).sum(axis=1)
    return np.rint(turn / (2 * np.pi)).astype(int)


def dyad_case(points: FloatArray, A: FloatArray) -> str | None:
    """The dyad case a pivot allows (sec. 2): ``"l2>l5"`` if A is inside every path,
    ``"l2<l5"`` if outside every path, None if inside some and outside others.

    With l2 > l5 the angle of AP follows the crank through a full turn, so A must be inside
    the path; with l2 < l5 it follows the coupler, which only oscillates, so A is outside.
    """
    w = winding_numbers(points, A)
    if np.all(w == 0):
        return CASE_LT
    if np.all(np.abs(w) == 1):
        return CASE_GT
    return None


def _residuals_batch(
    points: FloatArray, kind: str, case: str, A: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """S = ||r||^2 as residuals r (G, R) and their Jacobian (G, R, 2), eqs. (8), (13), (20).

    Driven side: ``r = (l_max^i - l_max^j, l_min^i - l_min^j)`` over pairs i < j.  Driving
    side: ``r = (x_i - x_j over pairs, max(x) - x_k)`` with x the shared half-sum or
    half-difference.  Piecewise smooth: the gradient runs through the extreme points.
    """
    d = points[None] - A[:, None, None, :]  # (G, m, N, 2)
    dist = np.hypot(d[..., 0], d[..., 1])
    G, m = dist.shape[:2]
    gi, pi = np.meshgrid(np.arange(G), np.arange(m), indexing="ij")
    jmax, jmin = dist.argmax(axis=2), dist.argmin(axis=2)
    lmax, lmin = dist[gi, pi, jmax], dist[gi, pi, jmin]
    umax = -d[gi, pi, jmax] / lmax[..., None]  # d l_max / dA, (G, m, 2)
    umin = -d[gi, pi, jmin] / np.maximum(lmin, 1e-300)[..., None]
    iu, ju = np.triu_indices(m, 1)
    if kind == KIND_DRIVEN:
        r = np.concatenate([lmax[:, iu] - lmax[:, ju], lmin[:, iu] - lmin[:, ju]], axis=1)
        J = np.concatenate([umax[:, iu] - umax[:, ju], umin[:, iu] - umin[:, ju]], axis=1)
        return r, J
    sgn = 1.0 if (kind == KIND_CRANK) == (case == CASE_LT) else -1.0
    x = 0.5 * (lmax + sgn * lmin)
    dx = 0.5 * (umax + sgn * umin)
    top = x.argmax(axis=1)
    xt = x[np.arange(G), top][:, None]
    dxt = dx[np.arange(G), top][:, None]
    r = np.concatenate([x[:, iu] - x[:, ju], xt - x], axis=1)
    J = np.concatenate([dx[:, iu] - dx[:, ju], dxt - dx], axis=1)
    return r, J


def polish_pivots(
    points: FloatArray,
    kind: str,
    case: str,
    X0: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    iterations: int = 40,
) -> tuple[FloatArray, int]:
    """Minimize S in every cell at once: Levenberg-Marquardt projected on the cell bounds.

    This replaces the paper's per-cell SQP (sec. 3.1) by one vectorized iteration over all
    cells; S is a sum of squares (:func:`_residuals_batch`), so Gauss-Newton steps apply.

    Returns
    -------
    X : ndarray, shape (G, 2)
        Polished pivots [m].
    nit : int
        Iterations run.
    """
    X = X0.copy()
    r, J = _residuals_batch(points, kind, case, X)
    S = np.sum(r * r, axis=1)
    lam = np.full(X.shape[0], 1e-3)
    it = 0
    for it in range(1, iterations + 1):  # noqa: B007
        H = np.einsum("gri,grj->gij", J, J)
        g = np.einsum("gri,gr->gi", J, r)
        Hd = H + (lam[:, None, None] + 1e-30) * (np.eye(2) * (H + 1e-30))
        det = Hd[:, 0, 0] * Hd[:, 1, 1] - Hd[:, 0, 1] * Hd[:, 1, 0]
        det = np.where(np.abs(det) > 1e-300, det, 1e-300)
        step = -np.column_stack(
            [Hd[:, 1, 1] * g[:, 0] - Hd[:, 0, 1] * g[:, 1],
             Hd[:, 0, 0] * g[:, 1] - Hd[:, 1, 0] * g[:, 0]]
        ) / det[:, None]
        Xn = np.clip(X + step, lo, hi)
        rn, Jn = _residuals_batch(points, kind, case, Xn)
        Sn = np.sum(rn * rn, axis=1)
        ok = Sn < S
        X[ok], r[ok], J[ok], S[ok] = Xn[ok], rn[ok], Jn[ok], Sn[ok]
        lam = np.where(ok, lam / 3, lam * 4)
        if np.all(lam > 1e8):
            break
    return X, it


def run_stage1(
    points: FloatArray,
    kind: str,
    *,
    box: tuple[float, float, float, float],
    cells: tuple[int, int],
    s_max: float,
    l5_max: float | None = None,
    l2_max: float | None = None,
    cases: tuple[str, ...] = (CASE_LT, CASE_GT),
    senses: tuple[int, ...] = (1, -1),
    subgrid: int = 4,
    polish_factor: float = 10.0,
    keep: int | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> Stage1Result:
    """Stage I multistart search for the crank pivot A (sec. 3.1, constraints (9)-(11)).

    Parameters
    ----------
    points : ndarray, shape (m, N, 2)
        Paths, equal point counts, in traversal order [m].
    kind : str
        ``"crank_length"`` (eq. 8), ``"l5_length"`` (eq. 13) or ``"driven"`` (eq. 20).
    box : (xmin, xmax, ymin, ymax)
        Search box of A, eq. (9) [m].
    cells : (nx, ny)
        Sub-intervals per axis; one start per cell.
    s_max : float
        Largest S passed to Stage II [m^2].
    l5_max, l2_max : float or None
        Upper limits on l5 (eq. 11) and on the crank length [m].
    cases : tuple of str
        Dyad cases to consider.
    senses : tuple of int
        Crank senses to consider (+1 counter-clockwise, -1 clockwise); every path of a
        candidate turns the crank in the same sense.
    subgrid : int
        Sub-grid points per cell and axis for the vectorized scan.
    polish_factor : float
        Cells whose best sub-grid S is below ``polish_factor * s_max`` are polished.
    keep : int or None
        Most candidates returned: the ``keep // 2`` best by S and the rest spread evenly over
        the others (for m = 1, S = 0 everywhere and every cell passes).
    progress : callable, optional
        ``progress("stage1", done, total)``.

    Returns
    -------
    Stage1Result
    """
    xmin, xmax, ymin, ymax = box
    nx, ny = cells
    k = subgrid
    hx, hy = (xmax - xmin) / nx, (ymax - ymin) / ny
    off = (np.arange(k) + 0.5) / k
    gx = xmin + hx * (np.arange(nx)[:, None] + off[None, :]).ravel()  # (nx*k,)
    gy = ymin + hy * (np.arange(ny)[:, None] + off[None, :]).ravel()
    X, Y = np.meshgrid(gx, gy, indexing="ij")  # (nx*k, ny*k)
    grid = np.column_stack([X.ravel(), Y.ravel()])
    S = np.empty((len(cases), grid.shape[0]))
    chunk = max(1, 2_000_000 // max(1, points.shape[0] * points.shape[1]))
    for s0 in range(0, grid.shape[0], chunk):
        lmax, lmin = distance_extremes(points, grid[s0 : s0 + chunk])
        for c, case in enumerate(cases):
            S[c, s0 : s0 + chunk] = stage1_cost(lmax, lmin, kind, case)
    Sc = S.min(axis=0).reshape(nx, k, ny, k).transpose(0, 2, 1, 3).reshape(nx, ny, k * k)
    best_sub = Sc.argmin(axis=2)
    best_S = Sc.min(axis=2)
    dropped = dict.fromkeys(STAGE1_CONSTRAINTS, 0)
    todo = np.argwhere(best_S < polish_factor * s_max)
    dropped[C_SMAX] += nx * ny - len(todo)
    found: list[DyadCandidate] = []
    sub = best_sub[todo[:, 0], todo[:, 1]]
    X0 = np.column_stack([gx[todo[:, 0] * k + sub // k], gy[todo[:, 1] * k + sub % k]])
    LO = np.column_stack([xmin + todo[:, 0] * hx, ymin + todo[:, 1] * hy])
    HI = LO + [hx, hy]
    sides = [dyad_case(points, x0) for x0 in X0]
    Xp = X0.copy()
    results: list[OptimizeResult | None] = [None] * len(todo)
    for case in cases:
        sel = np.flatnonzero([sd == case for sd in sides])
        if sel.size:
            xs, nit = polish_pivots(points, kind, case, X0[sel], LO[sel], HI[sel])
            Xp[sel] = xs
            for j, i in enumerate(sel):
                results[i] = OptimizeResult(x=xs[j], nit=int(nit), method="batched LM")
    for t, (ix, iy) in enumerate(todo):
        if progress is not None:
            progress("stage1", t, len(todo))
        side = sides[t]
        if side is None or side not in cases:
            dropped[C_SIDE] += 1
            continue
        case_t: str = side
        a = Xp[t]
        res = results[t]
        assert res is not None
        lmx, lmn = distance_extremes(points, a[None, :])
        res.fun = s_val = float(stage1_cost(lmx, lmn, kind, case_t)[0])
        if not s_val <= s_max:
            dropped[C_SMAX] += 1
            continue
        if dyad_case(points, a) != case_t:
            dropped[C_SIDE] += 1
            continue
        worst = 0
        accepted: list[DyadCandidate] = []
        for sense in senses:
            fail, l2, l5, theta = _check_case(
                points, a, lmx[0], lmn[0], kind, case_t, sense, l5_max, l2_max
            )
            if fail:
                worst = max(worst, fail + 1)
                continue
            accepted.append(
                DyadCandidate(a, case_t, sense, s_val, l2, l5, theta, (int(ix), int(iy)), res)
            )
        if accepted:
            found.extend(accepted)
        else:
            dropped[STAGE1_CONSTRAINTS[worst]] += 1
    if progress is not None:
        progress("stage1", len(todo), len(todo))
    found.sort(key=lambda c: c.S)
    unique: list[DyadCandidate] = []
    scale = max(hx, hy)
    for cand in found:
        if any(
            u.case == cand.case
            and u.sense == cand.sense
            and np.hypot(*(u.A - cand.A)) < 1e-6 * scale
            for u in unique
        ):
            dropped[C_DUP] += 1
            continue
        unique.append(cand)
    if keep is not None and len(unique) > keep:
        head = keep // 2
        rest = unique[head:]
        pick = np.unique(np.round(np.linspace(0, len(rest) - 1, keep - head)).astype(int))
        dropped[C_KEEP] += len(unique) - head - pick.size
        unique = unique[:head] + [rest[i] for i in pick]
    return Stage1Result(kind, tuple(unique), nx * ny, dropped, len(todo))
