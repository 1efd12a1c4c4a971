"""Stage III (beyond Vilas & Ghosal): joint refinement on the true path error.

Stages I and II fit the driving and the driven dyad separately on surrogate costs (S, f).
Stage III takes their mechanism and adjusts *all* parameters, shared and per path, plus one
crank angle per given point, to minimize the distance of every path point to the coupler
curve the mechanism actually traces (the four-bar position analysis of eqs. (26)-(29) in the
circle-intersection form).  With a free crank angle per point the residual
``P(theta_j) - P_j`` is differentiable, and its minimum over theta_j is the distance to the
curve (the quantity eq. (30) approximates with 100 samples).

Objectives: ``"lsq"`` (sum of squared distances) and ``"minimax"`` (largest distance, by a
smooth p-norm continuation p = 8, 32, 128 started from the ``"lsq"`` result).  Both use a
Levenberg-Marquardt whose crank-angle block is eliminated by a Schur complement (each point's
residual depends on its own crank angle only), so an iteration costs an ``n_par x n_par``
solve.  Constraints kept: Grashof crank-rocker with the
crank shortest on every path (as smooth inequalities), l5 < l5_max, l2 < l2_max, l3 <= l3_max,
A inside the Stage I box, and optionally (beyond the paper) the transmission angle within
[mu_min, pi - mu_min] over the whole crank turn on every path, as the two smooth closed-form
inequalities ``cos mu_min - cos mu(0) >= 0`` and ``cos mu(pi) + cos mu_min >= 0``
(:func:`pedalpath.fourbar.stage2.transmission_cosines`: for a crank-rocker the extremes of
mu are at the crank angles phi = 0 and pi from the ground line); the rocker sweep (eq. 18)
is checked on the result.

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", eqs. (26)-(32).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import OptimizeResult

from pedalpath.fourbar.stage2 import transmission_cosines

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Parameter groups of the full mechanism, in vector order.
GROUPS = ("A", "l2", "l5", "l3", "beta", "D", "l4")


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
    """Coupler point at absolute crank angles, eqs. (28)-(29) in circle-intersection form.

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
    B = A + mech.l2[:, None] * np.exp(1j * theta)  # Vilas & Ghosal eq. (28), B
    v = D - B
    inv = 1.0 / np.abs(v) ** 2
    l3 = mech.l3[:, None]
    a = 0.5 * ((l3**2 - mech.l4[:, None] ** 2) * inv + 1.0)
    h2 = l3**2 * inv - a * a
    h = mech.mode[:, None] * np.sqrt(np.where(h2 > -1e-12, np.maximum(h2, 0.0), np.nan))
    C = B + (a - 1j * h) * v  # C on the circles (B, l3) and (D, l4), eqs. (26)-(28)
    return B + (mech.l5 / mech.l3)[:, None] * np.exp(1j * mech.beta)[:, None] * (C - B)  # (29)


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
        If True, the distance to the continuous curve: the best of 4096 samples refined by a
        golden-section search between its neighbours.

    Returns
    -------
    ndarray, shape (m, N)
        e_j^k [m].
    """
    m = mech.l2.size
    delta = np.arctan2(mech.D[:, 1] - mech.A[1], mech.D[:, 0] - mech.A[0])
    k = 4096 if exact else n_samples
    phi = 2 * np.pi * np.arange(k) / k
    theta = delta[:, None] + phi[None]
    curve = trace(mech, theta)  # (m, k)
    P = points[..., 0] + 1j * points[..., 1]  # (m, N)
    d = np.abs(P[:, :, None] - curve[:, None, :])  # Vilas & Ghosal eq. (30), e_ji
    e = np.nanmin(d, axis=2)
    if not exact:
        return e
    j = np.nanargmin(d, axis=2)
    lo = theta[np.arange(m)[:, None], j] - 2 * np.pi / k
    hi = lo + 4 * np.pi / k
    g = (np.sqrt(5.0) - 1) / 2

    def dist(t: FloatArray) -> FloatArray:
        return np.abs(P - _trace_each(mech, t))

    for _ in range(30):  # golden-section search, vectorized over all points
        t1, t2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(t1) < dist(t2)
        hi = np.where(left, t2, hi)
        lo = np.where(left, lo, t1)
    return np.fmin(e, dist(0.5 * (lo + hi)))


def _trace_each(mech: MechanismArrays, theta: FloatArray) -> ComplexArray:
    """:func:`trace` for an (m, N) array of angles (one per point)."""
    return trace(mech, theta)


def crank_at_points(mech: MechanismArrays, points: FloatArray) -> FloatArray:
    """Crank angle of the curve point closest to each given point (1024 samples) [rad]."""
    k = 1024
    theta = 2 * np.pi * np.arange(k) / k
    curve = trace(mech, np.broadcast_to(theta, (mech.l2.size, k)))
    P = points[..., 0] + 1j * points[..., 1]
    d = np.abs(P[:, :, None] - curve[:, None, :])
    d = np.where(np.isnan(d), np.inf, d)
    return theta[np.argmin(d, axis=2)]


@dataclass(frozen=True)
class Layout:
    """Which parameter groups are per path (the adjusted one) in the Stage III vector."""

    per_path: str  # one of "l2", "l5", "l3", "beta", "D", "l4"
    m: int

    def sizes(self) -> dict[str, int]:
        """Entries per group."""
        out = {}
        for g in GROUPS:
            n = self.m if g == self.per_path else 1
            out[g] = 2 * n if g in ("A", "D") else n
        out["A"] = 2
        return out

    def pack(self, mech: MechanismArrays) -> FloatArray:
        """Parameter vector (shared groups taken from path 0)."""
        parts = []
        for g in GROUPS:
            val = np.asarray(getattr(mech, g), dtype=float)
            if g == "A":
                parts.append(val.ravel())
            elif g == self.per_path:
                parts.append(val.ravel())
            else:
                parts.append(val[:1].ravel())
        return np.concatenate(parts)

    def unpack(self, x: FloatArray, mode: FloatArray) -> MechanismArrays:
        """Mechanism from a parameter vector."""
        vals: dict[str, FloatArray] = {}
        pos = 0
        for g, n in self.sizes().items():
            vals[g] = x[pos : pos + n]
            pos += n
        m = self.m
        D = vals["D"].reshape(-1, 2)
        return MechanismArrays(
            A=vals["A"],
            l2=np.broadcast_to(vals["l2"], (m,)).copy(),
            l3=np.broadcast_to(vals["l3"], (m,)).copy(),
            l4=np.broadcast_to(vals["l4"], (m,)).copy(),
            l5=np.broadcast_to(vals["l5"], (m,)).copy(),
            beta=np.broadcast_to(vals["beta"], (m,)).copy(),
            D=np.broadcast_to(D, (m, 2)).copy(),
            mode=mode,
        )


def inequalities(
    mech: MechanismArrays,
    l5_max: float | None,
    l2_max: float | None,
    l3_max: float | None,
    min_transmission_angle: float | None = None,
) -> FloatArray:
    """Smooth constraint values g >= 0: Grashof crank-rocker per path, the length limits and
    (when ``min_transmission_angle`` = mu_min [rad] is set) the transmission angle.

    The crank-rocker condition ``l2 + l_max < sum of the other two`` with l2 the shortest is
    written as ``l2 < l_k`` and ``l1 + l3 + l4 - 2 l_k - l2 > 0`` for every k in (l1, l3, l4),
    which together are equivalent and smooth.  The transmission angle stays in
    [mu_min, pi - mu_min] over the turn iff ``cos mu_min - cos mu(0) >= 0`` and
    ``cos mu(pi) + cos mu_min >= 0`` on every path (law of cosines in triangle BCD at the
    crank's two positions along the ground line; Uicker, Pennock & Shigley).
    """
    l1 = np.hypot(mech.D[:, 0] - mech.A[0], mech.D[:, 1] - mech.A[1])
    links = np.stack([l1, mech.l3, mech.l4])
    tot = links.sum(axis=0)
    g = [(links - mech.l2).ravel(), (tot - 2 * links - mech.l2).ravel()]
    if l5_max is not None:
        g.append(l5_max - mech.l5)
    if l2_max is not None:
        g.append(l2_max - mech.l2)
    if l3_max is not None:
        g.append(l3_max - mech.l3)
    if min_transmission_angle is not None:
        c0, cpi = transmission_cosines(l1, mech.l2, mech.l3, mech.l4)  # mu at phi = 0, pi
        cmax = np.cos(min_transmission_angle)
        g += [cmax - c0, cpi + cmax]  # |cos mu| <= cos mu_min over the whole turn
    return np.concatenate(g)


@dataclass(frozen=True)
class RefineResult:
    """Outcome of :func:`refine`.

    Attributes
    ----------
    mechanism : MechanismArrays
        Refined mechanism (the start where refinement did not help or broke a constraint).
    improved : bool
        Whether the refined mechanism was accepted.
    objective_start, objective_end : float
        Objective of the start and of the result (RMS resp. max distance) [m].
    message : str
        Why it was (not) accepted.
    raw : tuple of scipy.optimize.OptimizeResult
        Raw solver results (the least-squares run, then one per p-norm stage for minimax).
    """

    mechanism: MechanismArrays
    improved: bool
    objective_start: float
    objective_end: float
    message: str
    raw: tuple[OptimizeResult, ...]


def refine(
    mech: MechanismArrays,
    points: FloatArray,
    per_path: str,
    *,
    objective: str = "lsq",
    box: tuple[float, float, float, float] | None = None,
    l5_max: float | None = None,
    l2_max: float | None = None,
    l3_max: float | None = None,
    min_transmission_angle: float | None = None,
) -> RefineResult:
    """Joint refinement of all parameters on the distance of the points to the curves.

    Parameters
    ----------
    mech : MechanismArrays
        Start (the Stage II mechanism).
    points : ndarray, shape (m, N, 2)
        Target points [m].
    per_path : str
        The adjusted group: ``"l2"``, ``"l5"``, ``"D"``, ``"l4"``, ``"l3"`` or ``"beta"``.
    objective : {"lsq", "minimax"}
        Sum of squared distances or largest distance.
    box : (xmin, xmax, ymin, ymax), optional
        Bounds on A [m].
    l5_max, l2_max, l3_max : float, optional
        Length limits [m].
    min_transmission_angle : float, optional
        mu_min [rad]: keep the transmission angle in [mu_min, pi - mu_min] over the whole
        crank turn on every path (see :func:`inequalities`); None: no such constraint.

    Returns
    -------
    RefineResult
    """
    m, n = points.shape[:2]
    L = float(np.ptp(points.reshape(-1, 2), axis=0).max())  # length scale
    lay = Layout(per_path, m)
    P = (points[..., 0] + 1j * points[..., 1]) / L
    scaled = MechanismArrays(
        mech.A / L, mech.l2 / L, mech.l3 / L, mech.l4 / L, mech.l5 / L, mech.beta, mech.D / L,
        mech.mode,
    )
    theta0 = crank_at_points(scaled, points / L)
    p0 = lay.pack(scaled)
    npar = p0.size
    is_angle = np.zeros(npar, dtype=bool)
    pos = 0
    for g, k in lay.sizes().items():
        is_angle[pos : pos + k] = g == "beta"
        pos += k
    lim = (
        None if l5_max is None else l5_max / L,
        None if l2_max is None else l2_max / L,
        None if l3_max is None else l3_max / L,
        min_transmission_angle,
    )
    rho, margin = 100.0, 1e-3  # penalty weight and margin on the normalized inequalities

    def model(z: FloatArray) -> tuple[ComplexArray, FloatArray]:
        me = lay.unpack(z[:npar], mech.mode)
        th = z[npar:].reshape(m, n)
        Pm = trace(me, th)
        return Pm - P, inequalities(me, *lim)

    def resid(z: FloatArray) -> FloatArray:
        d, g = model(z)
        d = np.where(np.isnan(d), 10.0, d)
        return np.concatenate([d.real.ravel(), d.imag.ravel(), rho * np.minimum(g - margin, 0.0)])

    lo = np.full(npar + m * n, -np.inf)
    hi = np.full(npar + m * n, np.inf)
    if box is not None:
        lo[:2] = [box[0] / L, box[2] / L]
        hi[:2] = [box[1] / L, box[3] / L]
    z0 = np.concatenate([p0, theta0.ravel()])
    z0[:2] = np.clip(z0[:2], lo[:2], hi[:2])
    start_e = point_errors(scaled, points / L, exact=True)

    def obj(e: FloatArray) -> float:
        return float(np.sqrt(np.mean(e**2))) if objective == "lsq" else float(e.max())

    o_start = obj(start_e)
    raw: list[OptimizeResult] = []
    res = _structured_lm(resid, z0, npar, m * n, lo[:npar], hi[:npar])
    raw.append(res)
    z = res.x
    if objective == "minimax":
        # Smooth p-norm continuation: minimize sum (e_j / s)^p, p = 8, 32, 128, each started from
        # the previous optimum; s (the current largest error) keeps the weights O(1).  The
        # residual of point j is (P_j - P(theta_j)) (e_j / s)^((p - 2) / 2), so the same
        # structured Levenberg-Marquardt applies.  The best max error seen is kept.
        best_z, best_max = z, float(np.abs(model(z)[0]).max())
        for p_exp in (8.0, 32.0, 128.0):
            s_ref = best_max

            def resid_p(zz: FloatArray, p_exp: float = p_exp, s_ref: float = s_ref) -> FloatArray:
                d, g = model(zz)
                d = np.where(np.isnan(d), 10.0, d)
                wt = (np.abs(d) / s_ref) ** ((p_exp - 2.0) / 2.0)
                dw = d * wt
                pen = rho * np.minimum(g - margin, 0.0)
                return np.concatenate([dw.real.ravel(), dw.imag.ravel(), pen])

            res_p = _structured_lm(resid_p, best_z, npar, m * n, lo[:npar], hi[:npar], 40)
            raw.append(res_p)
            d_p, g_p = model(res_p.x)
            e_p = float(np.abs(d_p).max())
            if np.isfinite(e_p) and e_p < best_max and np.all(g_p > 0):
                best_z, best_max = res_p.x, e_p
        z = best_z
    out = lay.unpack(z[:npar], mech.mode)
    out = MechanismArrays(
        out.A * L, out.l2 * L, out.l3 * L, out.l4 * L, out.l5 * L, np.mod(out.beta, 2 * np.pi),
        out.D * L, out.mode,
    )
    g_end = inequalities(out, l5_max, l2_max, l3_max, min_transmission_angle)
    e_end = point_errors(out, points, exact=True) / L
    o_end = obj(e_end)
    if not np.all(g_end > 0):
        return RefineResult(mech, False, o_start * L, o_start * L,
                            "refined mechanism violates a constraint; kept Stage II", tuple(raw))
    if not np.isfinite(o_end) or o_end >= o_start:
        return RefineResult(mech, False, o_start * L, o_start * L,
                            "refinement did not lower the objective; kept Stage II", tuple(raw))
    return RefineResult(out, True, o_start * L, o_end * L, "refined", tuple(raw))


def _structured_lm(
    resid: Callable[[FloatArray], FloatArray],
    z0: FloatArray,
    npar: int,
    npts: int,
    lo: FloatArray,
    hi: FloatArray,
    max_iter: int = 300,
) -> OptimizeResult:
    """Levenberg-Marquardt for residuals ``[dx (npts), dy (npts), penalties]`` of
    ``z = [parameters (npar), one crank angle per point (npts)]``.

    Point j's residuals depend on the parameters and on its own crank angle only, so the
    crank-angle block of the normal equations is diagonal and is eliminated by a Schur
    complement: each iteration solves an ``npar x npar`` system.  The Jacobian is by central
    differences (all crank angles perturbed at once).  Parameters are projected on
    ``[lo, hi]``.
    """
    z = z0.copy()
    r = resid(z)
    cost = float(r @ r)
    lam = 1e-3
    h = 1e-7
    nfev = 1
    nit = 0
    message = "maximum iterations reached"
    status = 0
    for nit in range(1, max_iter + 1):  # noqa: B007
        Jp = np.empty((r.size, npar))
        for k in range(npar):
            e = np.zeros_like(z)
            e[k] = h
            Jp[:, k] = (resid(z + e) - resid(z - e)) / (2 * h)
        e = np.zeros_like(z)
        e[npar:] = h
        dth = (resid(z + e) - resid(z - e)) / (2 * h)
        nfev += 2 * npar + 2
        ax, ay = dth[:npts], dth[npts : 2 * npts]
        Hpp = Jp.T @ Jp
        Hpt = Jp[:npts].T * ax + Jp[npts : 2 * npts].T * ay  # (npar, npts)
        Htt = ax * ax + ay * ay
        gp = Jp.T @ r
        gt = ax * r[:npts] + ay * r[npts : 2 * npts]
        improved = False
        for _ in range(30):
            Htl = Htt * (1 + lam) + 1e-18
            Hppl = Hpp + lam * np.diag(np.diag(Hpp)) + 1e-18 * np.eye(npar)
            Sch = Hppl - (Hpt / Htl) @ Hpt.T  # Schur complement of the crank-angle block
            rhs = -(gp - Hpt @ (gt / Htl))
            try:
                dp = np.linalg.solve(Sch, rhs)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            dt = -(gt + Hpt.T @ dp) / Htl
            zn = z + np.concatenate([dp, dt])
            zn[:npar] = np.clip(zn[:npar], lo, hi)
            rn = resid(zn)
            nfev += 1
            cn = float(rn @ rn)
            if np.isfinite(cn) and cn < cost:
                improved = True
                break
            lam *= 4
        if not improved:
            message, status = "no further decrease", 2
            break
        rel = (cost - cn) / max(cost, 1e-300)
        step = float(np.abs(zn - z).max())
        z, r, cost = zn, rn, cn
        lam = max(lam / 3, 1e-12)
        if rel < 1e-12 or step < 1e-13 or cost < 1e-28:
            message, status = "converged", 1
            break
    return OptimizeResult(
        x=z, fun=r, cost=0.5 * cost, nit=nit, nfev=nfev, success=status > 0, status=status,
        message=message,
    )
