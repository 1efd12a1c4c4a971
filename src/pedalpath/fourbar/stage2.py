"""Stage II of Vilas & Ghosal: the driven dyad B-C-D by circle fitting the loci of C.

Given a Stage I dyad (A, l2^i, l5^i and the crank angle theta at every path point), B follows
from eq. (5) and, for a coupler length l3 and coupler angle beta, C from eq. (6):

    C = B + (l3 / l5) R(-beta) (P - B).

In complex form ``C = B + w q`` with ``q = (P - B)/l5`` and ``w = l3 exp(-i beta)``: C is affine
in w.  C must lie on the rocker circle; the cost f is the least-squares circle-fit residual:

* one circle for all paths: driving-side types, eq. (14); coupler length (eq. 25) and coupler
  angle (Type IV) with per-path l3 resp. beta;
* circles of a common radius, per-path centres (rocker pivot adjustable, eq. 21);
* concentric circles, per-path radii (rocker length adjustable, eq. 23).

The paper runs SQP from the midpoint of every (l3, beta) cell with a Gauss-Newton circle fit
inside every cost evaluation.  Here every cell is scanned on a sub-grid, vectorized over all
Stage I dyads at once, with Gander et al.'s algebraic fit followed by two Gauss-Newton steps
started as sec. 3.3 describes (per-path fits; mean radius resp. mean centre).  The best cells
are then polished by one joint nonlinear least-squares problem over (l3, beta, circle
parameters), which has the same minimum as the paper's nested formulation.  Constraints
(15)-(18) and Grashof's crank-rocker condition on every path are checked on every cell's point.

Optionally (beyond the paper, which sets no such limit) the transmission angle mu = angle BCD
must stay in [mu_min, pi - mu_min] over the whole crank turn on every path.  By the law of
cosines in triangle BCD, ``cos mu = (l3^2 + l4^2 - |BD|^2) / (2 l3 l4)`` with
``|BD|^2 = l1^2 + l2^2 - 2 l1 l2 cos phi``; |BD| is extreme at phi = 0 and pi (crank along the
ground line AD), so over a full turn of a crank-rocker mu runs between

    cos mu(0)  = (l3^2 + l4^2 - (l1 - l2)^2) / (2 l3 l4)   (smallest mu),
    cos mu(pi) = (l3^2 + l4^2 - (l1 + l2)^2) / (2 l3 l4)   (largest mu),

and min over the turn of min(mu, pi - mu) = arccos(max(|cos mu(0)|, |cos mu(pi)|))
(:func:`transmission_cosines`, :func:`min_transmission_angle`).

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", secs. 3.1 and 3.3, eqs. (5)-(6), (14)-(25).
W. Gander, G. H. Golub, R. Strebel, "Least-squares fitting of circles and ellipses", BIT 34
(1994) 558-578, doi:10.1007/BF01934268.
H. Alt, "Der Uebertragungswinkel und seine Bedeutung fuer das Konstruieren periodischer
Getriebe", Werkstattstechnik 26 (1932) 61-64 (the transmission angle and its limit).
J. J. Uicker, G. R. Pennock, J. E. Shigley, "Theory of Machines and Mechanisms", Oxford
University Press, the four-bar's transmission angle (extremes at the crank's two positions
along the ground line; mu_min of 30-40 deg is customary).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import OptimizeResult, least_squares

from pedalpath.fourbar.stage1 import DyadCandidate

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int_]

#: Circle-fit structures.
FIT_SINGLE = "single"  # eqs. (14), (25), Type IV
FIT_COMMON_RADIUS = "common_radius"  # eq. (21)
FIT_COMMON_CENTER = "common_center"  # eq. (23)

C_L3 = "l3 outside (l2, l3_max] (eq. 15)"
C_L4L1 = "l4 <= l2 or l1 <= l2 (eq. 17)"
C_SWEEP = "rocker sweep >= pi (eq. 18)"
C_GRASHOF = "not a Grashof crank-rocker"
C_MODE = "assembly mode changes along a path"
C_TRANSMISSION = "transmission angle outside [mu_min, pi - mu_min]"
#: Every Stage II constraint, in check order (code k + 1 in :func:`check_constraints`).
STAGE2_CONSTRAINTS = (C_L3, C_L4L1, C_SWEEP, C_GRASHOF, C_MODE, C_TRANSMISSION)


def active_constraints(min_transmission_angle: float | None) -> tuple[str, ...]:
    """The constraints checked (and reported) for a transmission-angle setting: the
    paper's (15)-(18) and Grashof's always, :data:`C_TRANSMISSION` only when it is set."""
    if min_transmission_angle is None:
        return STAGE2_CONSTRAINTS[:-1]
    return STAGE2_CONSTRAINTS


def transmission_cosines(
    l1: ArrayLike, l2: ArrayLike, l3: ArrayLike, l4: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """cos mu at the two crank positions along the ground line, phi = 0 and phi = pi.

    ``cos mu = (l3^2 + l4^2 - |BD|^2) / (2 l3 l4)``, ``|BD| = l1 -+ l2`` (law of cosines in
    triangle BCD; Uicker, Pennock & Shigley, transmission angle).  For a crank-rocker these are
    the extremes of cos mu over the crank turn: ``cos mu(0) >= cos mu(phi) >= cos mu(pi)``.

    Parameters
    ----------
    l1, l2, l3, l4 : array_like
        Ground, crank, coupler and rocker lengths [m] (broadcast together).

    Returns
    -------
    c0, cpi : ndarray
        cos mu at phi = 0 (smallest mu) and at phi = pi (largest mu) [-].
    """
    a1, a2, a3, a4 = (np.asarray(v, dtype=float) for v in (l1, l2, l3, l4))
    den = 2.0 * a3 * a4
    c0 = (a3 * a3 + a4 * a4 - (a1 - a2) ** 2) / den  # |BD| = l1 - l2 at phi = 0
    cpi = (a3 * a3 + a4 * a4 - (a1 + a2) ** 2) / den  # |BD| = l1 + l2 at phi = pi
    return c0, cpi


def min_transmission_angle(
    l1: ArrayLike, l2: ArrayLike, l3: ArrayLike, l4: ArrayLike
) -> FloatArray:
    """Smallest deviation of the transmission angle from 0 or pi over a crank turn [rad].

    ``min over phi of min(mu, pi - mu) = arccos(max(|cos mu(0)|, |cos mu(pi)|))``, from
    :func:`transmission_cosines` (min(mu, pi - mu) is concave in mu, so it is least at an end
    of mu's range).  In [0, pi/2]; NaN where the loop cannot close over the whole turn (not a
    crank-rocker).

    Parameters
    ----------
    l1, l2, l3, l4 : array_like
        Ground, crank, coupler and rocker lengths [m].
    """
    c0, cpi = transmission_cosines(l1, l2, l3, l4)
    c = np.maximum(np.abs(c0), np.abs(cpi))
    return np.asarray(np.where(c <= 1.0 + 1e-12, np.arccos(np.minimum(c, 1.0)), np.nan))


@dataclass(frozen=True)
class Structure:
    """Which Stage II quantities are shared by all paths.

    Attributes
    ----------
    fit : str
        Circle structure (``"single"``, ``"common_radius"``, ``"common_center"``).
    l3_per_path, beta_per_path : bool
        Coupler length (eq. 25) resp. coupler angle (Type IV) adjustable.
    """

    fit: str
    l3_per_path: bool = False
    beta_per_path: bool = False

    def index(self, m: int) -> tuple[IntArray, IntArray, IntArray, IntArray]:
        """Per-path indices into the l3, beta, centre and radius parameters."""
        per = np.arange(m)
        zero = np.zeros(m, dtype=int)
        li = per if self.l3_per_path else zero
        bi = per if self.beta_per_path else zero
        ci = per if self.fit == FIT_COMMON_RADIUS else zero
        ri = per if self.fit == FIT_COMMON_CENTER else zero
        return li, bi, ci, ri


@dataclass(frozen=True)
class DrivenSolution:
    """A Stage II solution for one Stage I dyad.

    Attributes
    ----------
    dyad : DyadCandidate
        The Stage I dyad.
    f : float
        Circle-fit residual, eqs. (14), (21), (23), (25) [m^2].
    l3, beta : ndarray, shape (m,)
        Coupler length [m] and coupler angle in [0, 2 pi) [rad] per path.
    D : ndarray, shape (m, 2)
        Rocker pivot per path, eqs. (19), (22), (24) [m].
    l4 : ndarray, shape (m,)
        Rocker length per path [m].
    mode : ndarray, shape (m,)
        Assembly mode per path (+1: C on the counter-clockwise side of the ray D->B).
    cell : tuple of int
        The (l3, beta) cell of the start.
    polished : bool
        Whether the least-squares polish produced it (else the sub-grid point).
    result : scipy.optimize.OptimizeResult or None
        The raw polish result.
    """

    dyad: DyadCandidate
    f: float
    l3: FloatArray
    beta: FloatArray
    D: FloatArray
    l4: FloatArray
    mode: FloatArray
    cell: tuple[int, int]
    polished: bool
    result: OptimizeResult | None

    @property
    def l1(self) -> FloatArray:
        """Ground link length per path, eq. (19) [m]."""
        return np.hypot(*(self.D - self.dyad.A).T)  # Vilas & Ghosal eq. (19)

    @property
    def delta(self) -> FloatArray:
        """Ground link angle in [0, 2 pi), eq. (19) [rad]."""
        d = self.D - self.dyad.A
        return np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * np.pi)  # Vilas & Ghosal eq. (19)


@dataclass(frozen=True)
class Stage2Result:
    """Best Stage II solution and the constraint bookkeeping.

    Attributes
    ----------
    best : DrivenSolution or None
        Minimum S + f over the feasible solutions.
    solutions : tuple of DrivenSolution
        The feasible solutions of the polished cells (the sub-grid point where the polished
        point fails a constraint or is worse), best S + f first.
    starts : int
        Cells over all dyads.
    dropped : dict
        Constraint name -> number of cells it dropped.
    """

    best: DrivenSolution | None
    solutions: tuple[DrivenSolution, ...]
    starts: int
    dropped: dict[str, int]


def dyad_frames(points: FloatArray, dyad: DyadCandidate) -> tuple[NDArray[np.complex128], ...]:
    """B (eq. 5) and ``q = (P - B)/l5`` at every path point, as complex (m, N) arrays."""
    A = dyad.A[0] + 1j * dyad.A[1]
    B = A + dyad.l2[:, None] * np.exp(1j * dyad.theta)  # Vilas & Ghosal eq. (5)
    P = points[..., 0] + 1j * points[..., 1]
    return B, (P - B) / dyad.l5[:, None]


def algebraic_fit(z: NDArray[np.complex128]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Algebraic circle fit of Gander, Golub & Strebel (1994), sec. 2, batched.

    Minimizes ``||M u||`` over ``||u|| = 1`` with rows ``(x^2 + y^2, x, y, 1)`` of M and
    ``u = (a, b1, b2, c)`` (the right singular vector of the smallest singular value, here the
    eigenvector of ``M^T M``); centre ``-b / (2a)``, radius ``sqrt(|b|^2 / (4a^2) - c/a)``.

    Parameters
    ----------
    z : complex ndarray, shape (..., N)
        Points.

    Returns
    -------
    a, b, r : ndarray, shape (...)
        Centre (a, b) and radius r.
    """
    x, y = z.real, z.imag
    M = np.stack([x * x + y * y, x, y, np.ones_like(x)], axis=-1)  # Gander et al. eq. (2.2)
    _, vec = np.linalg.eigh(np.swapaxes(M, -1, -2) @ M)
    u = vec[..., :, 0]  # smallest eigenvalue first
    a = u[..., 0]
    a = np.where(np.abs(a) > 1e-300, a, 1e-300)
    xc, yc = -u[..., 1] / (2 * a), -u[..., 2] / (2 * a)  # Gander et al. eq. (2.3)
    r = np.sqrt(np.maximum(xc * xc + yc * yc - u[..., 3] / a, 0.0))
    return xc, yc, r


def fit_circles(
    C: NDArray[np.complex128], fit: str, iterations: int = 2
) -> tuple[NDArray[np.complex128], FloatArray, FloatArray]:
    """Batched least-squares circle fits of the loci of C with Gauss-Newton refinement.

    Parameters
    ----------
    C : complex ndarray, shape (G, m, N)
        Points of m paths for G candidates.
    fit : str
        ``"single"`` (eq. 14), ``"common_radius"`` (eq. 21) or ``"common_center"`` (eq. 23).
    iterations : int
        Gauss-Newton steps on the geometric residual.

    Returns
    -------
    centers : complex ndarray, shape (G, m)
        Centre used for each path.
    radii : ndarray, shape (G, m)
        Radius used for each path.
    f : ndarray, shape (G,)
        Sum of squared geometric residuals, the cost f.

    Notes
    -----
    Starting values as in sec. 3.3: one algebraic fit of all points for a single circle; per
    path fits for the others, with the mean radius (eq. 21, Step 2) or the mean centre
    (eq. 23, Step 2).
    """
    G, m, n = C.shape
    if fit == FIT_SINGLE:
        a, b, r = algebraic_fit(C.reshape(G, m * n))
        centers = np.repeat((a + 1j * b)[:, None], m, axis=1)
        radii = np.repeat(r[:, None], m, axis=1)
        ci = np.zeros(m, dtype=int)
        ri = np.zeros(m, dtype=int)
    else:
        a, b, r = algebraic_fit(C)  # Step 1, (G, m)
        if fit == FIT_COMMON_RADIUS:
            centers = a + 1j * b
            radii = np.repeat(r.mean(axis=1, keepdims=True), m, axis=1)  # eq. (21) Step 2
            ci, ri = np.arange(m), np.zeros(m, dtype=int)
        else:
            centers = np.repeat((a + 1j * b).mean(axis=1, keepdims=True), m, axis=1)  # eq. (23)
            radii = r
            ci, ri = np.zeros(m, dtype=int), np.arange(m)
    nc, nr = ci.max() + 1, ri.max() + 1
    Ec = np.eye(nc)[ci]  # (m, nc) one-hot
    Er = np.eye(nr)[ri]
    for _ in range(iterations):
        d = C - centers[:, :, None]
        dist = np.abs(d)
        dist = np.where(dist > 0, dist, 1e-300)
        res = dist - radii[:, :, None]  # Vilas & Ghosal eqs. (14), (21), (23)
        nx, ny = (d.real / dist), (d.imag / dist)
        # Normal equations assembled block-wise per path (points of one path share columns).
        sxx, syy, sxy = (nx * nx).sum(-1), (ny * ny).sum(-1), (nx * ny).sum(-1)
        sx, sy = nx.sum(-1), ny.sum(-1)
        gx, gy, g1 = (nx * res).sum(-1), (ny * res).sum(-1), res.sum(-1)
        P = 2 * nc + nr
        H = np.zeros((G, P, P))
        g = np.zeros((G, P))
        ac, bc = slice(0, 2 * nc, 2), slice(1, 2 * nc, 2)
        rc = slice(2 * nc, P)
        H[:, ac, ac] = np.einsum("gi,ik,il->gkl", sxx, Ec, Ec)
        H[:, bc, bc] = np.einsum("gi,ik,il->gkl", syy, Ec, Ec)
        H[:, ac, bc] = np.einsum("gi,ik,il->gkl", sxy, Ec, Ec)
        H[:, bc, ac] = H[:, ac, bc].transpose(0, 2, 1)
        H[:, ac, rc] = np.einsum("gi,ik,il->gkl", sx, Ec, Er)
        H[:, bc, rc] = np.einsum("gi,ik,il->gkl", sy, Ec, Er)
        H[:, rc, ac] = H[:, ac, rc].transpose(0, 2, 1)
        H[:, rc, bc] = H[:, bc, rc].transpose(0, 2, 1)
        H[:, rc, rc] = np.einsum("i,ik,il->kl", np.full(m, float(n)), Er, Er)[None]
        g[:, ac] = -np.einsum("gi,ik->gk", gx, Ec)  # J = [-nx, -ny, -1]
        g[:, bc] = -np.einsum("gi,ik->gk", gy, Ec)
        g[:, rc] = -np.einsum("gi,ik->gk", g1, Er)
        H += 1e-12 * np.eye(P) * np.maximum(1.0, np.abs(H).max(axis=(1, 2)))[:, None, None]
        step = -np.linalg.solve(H, g[..., None])[..., 0]  # Gauss-Newton (Gander et al. sec. 3)
        centers = centers + (step[:, ac] + 1j * step[:, bc]) @ Ec.T
        radii = radii + step[:, rc] @ Er.T
    res = np.abs(C - centers[:, :, None]) - radii[:, :, None]
    return centers, radii, np.sum(res * res, axis=(1, 2))


def check_constraints(
    A: FloatArray,
    l2: FloatArray,
    B: NDArray[np.complex128],
    C: NDArray[np.complex128],
    l3: FloatArray,
    centers: NDArray[np.complex128],
    radii: FloatArray,
    l3_max: float,
    min_transmission_angle: float | None = None,
) -> tuple[IntArray, FloatArray]:
    """First failing Stage II constraint per candidate (0 = feasible) and assembly modes.

    Parameters
    ----------
    A : ndarray, shape (2,)
        Crank pivot [m].
    l2 : ndarray, shape (m,)
        Crank lengths [m].
    B, C : complex ndarray, shape (m, N) and (G, m, N)
        Crank pins and rocker pins [m].
    l3 : ndarray, shape (G, m)
        Coupler lengths [m].
    centers, radii : shape (G, m)
        Rocker pivots D and rocker lengths l4 [m].
    l3_max : float
        Upper limit on l3, eq. (15) [m].
    min_transmission_angle : float or None
        mu_min [rad]: the transmission angle must stay in [mu_min, pi - mu_min] over the
        whole crank turn on every path (beyond the paper); None: not checked.

    Returns
    -------
    code : ndarray of int, shape (G,)
        1 + index into :data:`STAGE2_CONSTRAINTS` of the first violated constraint, 0 if none.
    mode : ndarray, shape (G, m)
        Majority assembly mode per path.
    """
    Az = A[0] + 1j * A[1]
    l1 = np.abs(centers - Az)  # Vilas & Ghosal eq. (19)
    l4 = radii
    code = np.zeros(C.shape[0], dtype=int)

    def mark(bad: NDArray[np.bool_], k: int) -> None:
        code[(code == 0) & bad] = k

    mark(np.any((l3 <= l2) | (l3 > l3_max * (1 + 1e-12)), axis=1), 1)  # eq. (15)
    mark(np.any((l4 <= l2) | (l1 <= l2), axis=1), 2)  # eq. (17)
    dc = C - centers[:, :, None]
    ref = dc.mean(axis=2, keepdims=True)
    ref = ref / np.where(np.abs(ref) > 0, np.abs(ref), 1.0)
    psi = np.angle(dc * np.conj(ref))
    mark(np.any(psi.max(axis=2) - psi.min(axis=2) >= np.pi, axis=1), 3)  # eq. (18)
    links = np.stack([l1, l3, l4], axis=-1)
    longest = links.max(axis=-1)
    others = links.sum(axis=-1) - longest
    crank_rocker = (l2 < links.min(axis=-1)) & (l2 + longest < others)  # Grashof, crank shortest
    mark(np.any(~crank_rocker, axis=1), 4)
    side = np.sign(np.imag(np.conj(B[None] - centers[:, :, None]) * dc))  # cross(B-D, C-D)
    mode = np.where(side.sum(axis=2) >= 0, 1.0, -1.0)
    mark(np.any(np.any(side != mode[:, :, None], axis=2), axis=1), 5)
    if min_transmission_angle is not None:
        c0, cpi = transmission_cosines(l1, l2, l3, l4)  # extremes of cos mu over the turn
        cmax = np.cos(min_transmission_angle)
        mark(np.any((c0 > cmax) | (cpi < -cmax), axis=1), 6)  # |cos mu| <= cos mu_min
    return code, mode


def _residuals(
    x: FloatArray,
    B: NDArray[np.complex128],
    q: NDArray[np.complex128],
    idx: tuple[IntArray, IntArray, IntArray, IntArray],
    counts: tuple[int, int, int, int],
) -> tuple[FloatArray, FloatArray]:
    """Joint Stage II residuals and Jacobian over (l3, beta, centres, radii)."""
    li, bi, ci, ri = idx
    nl, nb, nc, nr = counts
    l3 = x[:nl]
    beta = x[nl : nl + nb]
    cen = x[nl + nb : nl + nb + 2 * nc : 2] + 1j * x[nl + nb + 1 : nl + nb + 2 * nc : 2]
    rad = x[nl + nb + 2 * nc :]
    rot = np.exp(-1j * beta[bi])[:, None] * q  # R(-beta) q
    C = B + l3[li][:, None] * rot  # Vilas & Ghosal eq. (6)
    d = C - cen[ci][:, None]
    dist = np.abs(d)
    n = d / np.where(dist > 0, dist, 1e-300)
    res = (dist - rad[ri][:, None]).ravel()  # eqs. (14), (21), (23), (25)
    m, N = B.shape
    J = np.zeros((m, N, x.size))
    rows = np.arange(m)
    dl3 = np.real(np.conj(n) * rot)
    dbeta = np.real(np.conj(n) * (-1j) * l3[li][:, None] * rot)
    for i in rows:
        J[i, :, li[i]] += dl3[i]
        J[i, :, nl + bi[i]] += dbeta[i]
        J[i, :, nl + nb + 2 * ci[i]] = -n[i].real
        J[i, :, nl + nb + 2 * ci[i] + 1] = -n[i].imag
        J[i, :, nl + nb + 2 * nc + ri[i]] = -1.0
    return res, J.reshape(m * N, x.size)


def polish(
    B: NDArray[np.complex128],
    q: NDArray[np.complex128],
    structure: Structure,
    l3: FloatArray,
    beta: FloatArray,
    centers: NDArray[np.complex128],
    radii: FloatArray,
    l3_bounds: tuple[float, float],
    transmission: tuple[FloatArray, FloatArray, float] | None = None,
) -> OptimizeResult:
    """Joint least squares over (l3, beta, circle) from a sub-grid start.

    Minimizing jointly over the Stage II variables and the circle parameters has the same
    minimum as the paper's nested problem (SQP over (l3, beta) with a Gauss-Newton circle fit
    inside, eqs. (14), (21), (23), (25)).  ``l3`` is bounded to ``l3_bounds``.

    ``transmission = (A, l2, mu_min)`` (crank pivot [m], crank lengths per path [m], limit
    [rad]): where the plain polish ends outside the transmission-angle limit, it is redone
    with penalty residuals ``rho min(g - margin, 0)`` on ``g = cos mu_min - cos mu(0)`` and
    ``cos mu(pi) + cos mu_min`` per path (:func:`transmission_cosines`), so that it can end on
    the limit instead of outside it (a feasible unconstrained optimum is kept as it is).  The
    result's ``fit_cost`` is the circle-fit cost f alone.
    """
    m = B.shape[0]
    idx = structure.index(m)
    li, bi, ci, ri = idx
    counts = (li.max() + 1, bi.max() + 1, ci.max() + 1, ri.max() + 1)
    nl, nb, nc, nr = counts
    cen0 = np.array([centers[np.argmax(ci == k)] for k in range(nc)])
    x0 = np.concatenate(
        [
            [l3[np.argmax(li == k)] for k in range(nl)],
            [beta[np.argmax(bi == k)] for k in range(nb)],
            np.column_stack([cen0.real, cen0.imag]).ravel(),
            [radii[np.argmax(ri == k)] for k in range(nr)],
        ]
    )
    lo = np.full(x0.size, -np.inf)
    hi = np.full(x0.size, np.inf)
    lo[:nl], hi[:nl] = l3_bounds
    x0[:nl] = np.clip(x0[:nl], lo[:nl], hi[:nl])
    def fun(x: FloatArray) -> FloatArray:
        return _residuals(x, B, q, idx, counts)[0]

    def jac(x: FloatArray) -> FloatArray:
        return _residuals(x, B, q, idx, counts)[1]

    res = least_squares(fun, x0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac")
    res.layout = (idx, counts)
    res.fit_cost = 2 * res.cost
    if transmission is None:
        return res
    A, l2, mu_min = transmission
    Az = A[0] + 1j * A[1]
    cmax = float(np.cos(mu_min))
    margin = 1e-3  # on cos mu: about 0.1 deg inside the limit at mu_min = 30 deg
    rho = 10.0 * np.sqrt(B.size) * float(np.max(radii))  # penalty weight, length-scaled

    def gvals(x: FloatArray) -> FloatArray:
        l3x, _, cen, rad = unpack(x, m, structure)
        c0, cpi = transmission_cosines(np.abs(cen - Az), l2, l3x, rad)
        return np.concatenate([cmax - c0, cpi + cmax])  # |cos mu| <= cos mu_min at 0, pi

    if np.all(gvals(res.x) >= 0):
        return res  # the unconstrained optimum meets the limit

    def penalty(x: FloatArray) -> FloatArray:
        return np.asarray(rho * np.minimum(gvals(x) - margin, 0.0))

    def fun_t(x: FloatArray) -> FloatArray:
        return np.concatenate([_residuals(x, B, q, idx, counts)[0], penalty(x)])

    def jac_t(x: FloatArray) -> FloatArray:
        h = 1e-7 * np.maximum(1.0, np.abs(x))
        Jp = np.empty((2 * m, x.size))
        for k in range(x.size):  # central differences on the 2 m penalty rows
            e = np.zeros_like(x)
            e[k] = h[k]
            Jp[:, k] = (penalty(x + e) - penalty(x - e)) / (2 * h[k])
        return np.vstack([_residuals(x, B, q, idx, counts)[1], Jp])

    rt = least_squares(fun_t, x0, jac=jac_t, bounds=(lo, hi), method="trf", x_scale="jac")
    rt.layout = (idx, counts)
    rt.fit_cost = float(np.sum(rt.fun[: B.size] ** 2))
    return rt


def unpack(
    x: FloatArray, m: int, structure: Structure
) -> tuple[FloatArray, FloatArray, NDArray[np.complex128], FloatArray]:
    """Per-path l3, beta, centre and radius from a :func:`polish` vector."""
    li, bi, ci, ri = structure.index(m)
    nl, nb, nc = li.max() + 1, bi.max() + 1, ci.max() + 1
    l3 = x[:nl][li]
    beta = x[nl : nl + nb][bi]
    cen = (x[nl + nb : nl + nb + 2 * nc : 2] + 1j * x[nl + nb + 1 : nl + nb + 2 * nc : 2])[ci]
    rad = x[nl + nb + 2 * nc :][ri]
    return l3, beta, cen, rad


def run_stage2(
    points: FloatArray,
    dyads: Sequence[DyadCandidate],
    structure: Structure,
    *,
    l3_range: tuple[float, float],
    l3_cells: int,
    beta_cells: int,
    subgrid: tuple[int, int] = (2, 6),
    n_polish: int = 6,
    progress: Callable[[str, int, int], None] | None = None,
    min_transmission_angle: float | None = None,
) -> Stage2Result:
    """Stage II over every Stage I dyad (secs. 3.1, 3.3).

    Parameters
    ----------
    points : ndarray, shape (m, N, 2)
        Paths [m].
    dyads : sequence of DyadCandidate
        Stage I output.
    structure : Structure
        What the adjustment type shares.
    l3_range : (l3_min, l3_max)
        Search interval of l3; ``l3_max`` is the bound of eq. (15) [m].
    l3_cells, beta_cells : int
        Sub-intervals of l3 and of beta in [0, 2 pi) (eq. 16); one start per cell.
    subgrid : (int, int)
        Sub-grid points per cell in l3 and beta for the vectorized scan.
    n_polish : int
        Number of best (S + f) feasible cells polished by least squares.
    progress : callable, optional
        ``progress("stage2", done, total)``.
    min_transmission_angle : float or None
        mu_min [rad]: drop candidates whose transmission angle leaves [mu_min, pi - mu_min]
        anywhere over the crank turn on any path (:data:`C_TRANSMISSION`); None (the
        paper): no such constraint, and it is absent from ``dropped``.

    Returns
    -------
    Stage2Result
    """
    mu_min = min_transmission_angle
    lo, hi = l3_range
    kl, kb = subgrid
    hl, hb = (hi - lo) / l3_cells, 2 * np.pi / beta_cells
    l3g = lo + hl * (np.arange(l3_cells)[:, None] + (np.arange(kl) + 0.5)[None] / kl).ravel()
    bg = hb * (np.arange(beta_cells)[:, None] + (np.arange(kb) + 0.5)[None] / kb).ravel()
    L3, BETA = np.meshgrid(l3g, bg, indexing="ij")  # (l3_cells*kl, beta_cells*kb)
    w = L3 * np.exp(-1j * BETA)  # w = l3 exp(-i beta), eq. (6)
    ncell = l3_cells * beta_cells
    cell_l3 = np.arange(L3.shape[0]) // kl
    cell_b = np.arange(L3.shape[1]) // kb
    dropped = dict.fromkeys(active_constraints(mu_min), 0)
    m = points.shape[0]
    # (feasible?, S+f, dyad, cell, l3 per path, beta per path); feasible ones sort first
    table: list[tuple[int, float, int, int, FloatArray, FloatArray]] = []
    frames = [dyad_frames(points, d) for d in dyads]
    for k, dyad in enumerate(dyads):
        if progress is not None:
            progress("stage2", k, len(dyads) + n_polish)
        B, q = frames[k]
        Wl3, Wb, cells = _starts(B, q, structure, L3, BETA, w, cell_l3, cell_b, beta_cells)
        W = Wl3 * np.exp(-1j * Wb)  # (G, m)
        C = B[None] + W[:, :, None] * q[None]  # Vilas & Ghosal eq. (6), (G, m, N)
        centers, radii, f = fit_circles(C, structure.fit)
        code, _ = check_constraints(dyad.A, dyad.l2, B, C, Wl3, centers, radii, hi, mu_min)
        for c in range(ncell):
            sel = np.flatnonzero(cells == c)
            if sel.size == 0:
                continue
            feas = sel[code[sel] == 0]
            if feas.size:
                g = feas[np.argmin(f[feas])]
                table.append((0, dyad.S + float(f[g]), k, c, Wl3[g], Wb[g]))
            else:
                g = sel[np.argmin(f[sel])]
                table.append((int(code[g]), dyad.S + float(f[g]), k, c, Wl3[g], Wb[g]))
    # Polish order: feasible before infeasible; within those, the best start of every
    # (dyad, l3 cell) group first, so that the polished starts cover distinct basins.
    table.sort(key=lambda e: (e[0] != 0, e[1]))
    seen: dict[tuple[int, int, bool], int] = {}
    rank = []
    for e in table:
        g = (e[2], e[3] // beta_cells, e[0] != 0)
        rank.append(seen.get(g, 0))
        seen[g] = rank[-1] + 1
    order = sorted(range(len(table)), key=lambda i: (table[i][0] != 0, rank[i] > 0, table[i][1]))
    table = [table[i] for i in order]
    n_try = n_polish + max(2, n_polish // 2)  # the best feasible starts, then infeasible ones
    solutions: list[DrivenSolution] = []
    polished = 0
    for t, (code0, _, k, c, l3v, betav) in enumerate(table):
        if code0 != 0:
            dropped[STAGE2_CONSTRAINTS[code0 - 1]] += 1
        if (code0 == 0 and t >= n_polish and solutions) or (code0 != 0 and polished >= n_try):
            continue
        dyad = dyads[k]
        B, q = frames[k]
        Cg = B[None] + (l3v * np.exp(-1j * betav))[None, :, None] * q[None]
        centers, radii, f = fit_circles(Cg, structure.fit)
        cij = divmod(c, beta_cells)
        sol = _solution(dyad, B, q, l3v, betav, centers[0], radii[0], float(f[0]), cij, None, hi,
                        mu_min)
        if polished < n_try:
            polished += 1
            if progress is not None:
                progress("stage2", len(dyads) + min(polished, n_polish), len(dyads) + n_polish)
            res = polish(B, q, structure, l3v, betav, centers[0], radii[0], (lo, hi),
                         None if mu_min is None else (dyad.A, dyad.l2, mu_min))
            l3p, betap, cenp, radp = unpack(res.x, m, structure)
            better = _solution(dyad, B, q, l3p, betap, cenp, radp, res.fit_cost, cij, res, hi,
                               mu_min)
            if better is not None and (sol is None or better.f <= sol.f):
                sol = better
        if sol is not None:
            if code0 != 0:
                dropped[STAGE2_CONSTRAINTS[code0 - 1]] -= 1  # the polish made it feasible
            solutions.append(sol)
    if progress is not None:
        progress("stage2", len(dyads) + n_polish, len(dyads) + n_polish)
    solutions.sort(key=lambda s: s.dyad.S + s.f)
    best = solutions[0] if solutions else None
    return Stage2Result(best, tuple(solutions), len(dyads) * ncell, dropped)


def _vertex(fm: FloatArray, f0: FloatArray, fp: FloatArray) -> FloatArray:
    """Offset (in grid steps, within [-1, 1]) of the parabola through three samples."""
    den = fm - 2 * f0 + fp
    off = 0.5 * (fm - fp) / np.where(den > 0, den, 1.0)
    return np.where(den > 0, np.clip(off, -1.0, 1.0), 0.0)


def _starts(
    B: NDArray[np.complex128],
    q: NDArray[np.complex128],
    structure: Structure,
    L3: FloatArray,
    BETA: FloatArray,
    w: NDArray[np.complex128],
    cell_l3: IntArray,
    cell_b: IntArray,
    beta_cells: int,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Sub-grid starts (l3 and beta per path, shape (G, m)) and their cell index.

    Shared l3 and beta: the sub-grid itself.  Per-path l3 (eq. 25) or beta (Type IV): every
    path is first fitted with its own circle at every sub-grid point; within each cell, each
    path takes the sub-grid value of its adjustable parameter that fits it best (refined by
    parabolic interpolation between the neighbouring sub-grid values), for every sub-grid
    value of the shared one.
    """
    m = B.shape[0]
    nl, nb = L3.shape
    if not (structure.l3_per_path or structure.beta_per_path):
        cells = (cell_l3[:, None] * beta_cells + cell_b[None, :]).ravel()
        return (
            np.repeat(L3.ravel()[:, None], m, axis=1),
            np.repeat(BETA.ravel()[:, None], m, axis=1),
            cells,
        )
    C = B[None] + w.ravel()[:, None, None] * q[None]
    a, b, r = algebraic_fit(C)  # one circle per path (Gander et al.), (G, m)
    res = np.abs(C - (a + 1j * b)[..., None]) - r[..., None]
    fi = np.sum(res * res, axis=2).reshape(nl, nb, m)
    if structure.beta_per_path:  # for each l3 value and beta cell: best beta per path
        out_l3: list[FloatArray] = []
        out_b: list[FloatArray] = []
        cell_list: list[IntArray] = []
        for cb in range(beta_cells):
            cols = np.flatnonzero(cell_b == cb)
            pick = cols[np.argmin(fi[:, cols, :], axis=1)]  # (nl, m)
            rows = np.arange(nl)[:, None]
            paths = np.arange(m)[None, :]
            fm, f0, fp = (fi[rows, (pick + s) % nb, paths] for s in (-1, 0, 1))
            step = BETA[0, 1] - BETA[0, 0]
            out_l3.append(np.repeat(L3[:, 0][:, None], m, axis=1))
            out_b.append(BETA[0][pick] + step * _vertex(fm, f0, fp))
            cell_list.append(cell_l3 * beta_cells + cb)
        return np.concatenate(out_l3), np.concatenate(out_b), np.concatenate(cell_list)
    out_l3, out_b, cell_list = [], [], []
    for cl in range(int(cell_l3.max()) + 1):  # for each beta value and l3 cell: best l3 per path
        rows = np.flatnonzero(cell_l3 == cl)
        pick = rows[np.argmin(fi[rows, :, :], axis=0)]  # (nb, m)
        cols = np.arange(nb)[:, None]
        paths = np.arange(m)[None, :]
        inner = np.clip(pick, 1, nl - 2)
        fm, f0, fp = (fi[inner + s, cols, paths] for s in (-1, 0, 1))
        step = L3[1, 0] - L3[0, 0] if nl > 1 else 0.0
        shift = np.where(pick == inner, _vertex(fm, f0, fp), 0.0)
        out_l3.append(L3[:, 0][pick] + step * shift)
        out_b.append(np.repeat(BETA[0][:, None], m, axis=1))
        cell_list.append(cl * beta_cells + cell_b)
    return np.concatenate(out_l3), np.concatenate(out_b), np.concatenate(cell_list)


def _solution(
    dyad: DyadCandidate,
    B: NDArray[np.complex128],
    q: NDArray[np.complex128],
    l3: FloatArray,
    beta: FloatArray,
    centers: NDArray[np.complex128],
    radii: FloatArray,
    f: float,
    cell_ij: tuple[int, int],
    res: OptimizeResult | None,
    l3_max: float,
    min_transmission_angle: float | None = None,
) -> DrivenSolution | None:
    """A checked :class:`DrivenSolution`, or None where a constraint fails."""
    C = B + (l3 * np.exp(-1j * beta))[:, None] * q  # Vilas & Ghosal eq. (6)
    code, mode = check_constraints(
        dyad.A, dyad.l2, B, C[None], l3[None], centers[None], radii[None], l3_max,
        min_transmission_angle,
    )
    if code[0] != 0:
        return None
    D = np.column_stack([centers.real, centers.imag])  # eqs. (19), (22), (24)
    return DrivenSolution(
        dyad,
        f,
        l3.copy(),
        np.mod(beta, 2 * np.pi),  # eq. (16)
        D,
        radii.copy(),
        mode[0],
        cell_ij,
        res is not None,
        res,
    )
