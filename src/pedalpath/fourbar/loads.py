r"""Joint loads of a four-bar with coupler point: kinetostatics over one crank turn.

The mechanism is Vilas & Ghosal's (Fig. 1, positions by eqs. (26)-(29)): ground AD, crank AB
(link 2), coupler BC carrying the pedal point P (link 3), rocker DC (link 4).  The crank turns
at a constant speed ``omega`` (from the cadence) and the user pushes on P with a force of the
cycle angle, DeJong's Fig. 3 shape (sec. 3.4, 6.1;
:class:`pedalpath.robot.dynamics.user.UserForceShape`, not written again here), optionally
scaled to a mean power as the robot does.
Gravity acts along -y of the design file (y up: the height of the paths).

Beyond both papers: the inverse-dynamics (kinetostatic) force analysis of the four-bar
(Uicker, Pennock & Shigley, dynamic force analysis; R. L. Norton, *Design of Machinery*,
ch. 11, the four-bar's matrix solution).  Each moving link i has mass m_i, centre of mass G_i
fixed in the link and inertia I_i about it; Newton-Euler for the three links,

.. math::

    F_A - F_B + m_2 g = m_2 a_{G2}, \quad
    (A - G_2) \times F_A - (B - G_2) \times F_B + T = I_2 \alpha_2 = 0,

    F_B - F_C + m_3 g + F_u = m_3 a_{G3}, \quad
    (B - G_3) \times F_B - (C - G_3) \times F_C + (P - G_3) \times F_u = I_3 \alpha_3,

    F_C - F_D + m_4 g = m_4 a_{G4}, \quad
    (C - G_4) \times F_C - (D - G_4) \times F_D = I_4 \alpha_4,

is a 9 x 9 linear system in the joint forces and the crank torque T, solved at every crank
angle at once.  Joint forces are "first on second" (:data:`JOINTS`): ``F_A`` ground on crank
at A, ``F_B`` crank on coupler at B, ``F_C`` coupler on rocker at C, ``F_D`` rocker on
ground at D (the load on the frame's bearing there).  ``T`` is the torque the drive (motor,
brake, flywheel) applies to the crank, counter-clockwise positive; with a user doing work its
power ``T omega`` is negative on average (the drive absorbs the user's power).

The check is the power balance of the whole linkage (virtual work; Norton ch. 11, energy
method), in which the joint forces do no net work:
``T omega + F_u . v_P + sum m_i g . v_Gi = dK/dt = sum (m_i a_Gi . v_Gi + I_i alpha_i
omega_i)``.  The flywheel on the crank that keeps the speed within ``omega (1 +- C_s / 2)``
is ``I = dE_max / (C_s omega^2)``, dE_max the largest swing of the integral of the torque
about its mean (Norton ch. 11.11; Uicker, Pennock & Shigley, flywheels).

All quantities SI: lengths [m], angles [rad], forces [N], torques [N m], powers [W].

References
----------
.. [1] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker
   type mechanisms for approximate multi-path generation", Fig. 1, eqs. (10), (26)-(29).
.. [2] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A Cyclic Robot for Lower Limb Exercise",
   2011, doi:10.1115/1.4004648, sec. 3.4, 6.1, Fig. 3 (the user's force).
.. [3] J. J. Uicker, G. R. Pennock, J. E. Shigley, "Theory of Machines and Mechanisms",
   Oxford University Press (2005): dynamic force analysis, flywheels.
.. [4] R. L. Norton, "Design of Machinery", McGraw-Hill, ch. 11 (dynamic force analysis of
   the four-bar, energy methods, flywheels, sec. 11.11).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.fourbar.flywheel import energy_fluctuation, flywheel_inertia
from pedalpath.fourbar.kinematics import FourBar, positions
from pedalpath.fourbar.link_masses import LinkInertia, LinkInertias, slender_links

if TYPE_CHECKING:  # pragma: no cover
    from pedalpath.robot.dynamics.user import ForceModel

__all__ = ["JOINTS", "PIVOTS", "STANDARD_GRAVITY", "FourBarLoads", "LinkInertia",
           "LinkInertias", "crank_sense", "energy_fluctuation", "flywheel_inertia",
           "fourbar_loads", "slender_links"]  # mass properties and flywheel re-exported

FloatArray = NDArray[np.float64]
STANDARD_GRAVITY = 9.80665  # [m/s^2], the robot model's
#: The joints in the order of :attr:`FourBarLoads.joint_forces`: "first on second".
JOINTS: tuple[str, ...] = ("ground_crank", "crank_coupler", "coupler_rocker", "rocker_ground")
#: Their pivots (Vilas & Ghosal Fig. 1).
PIVOTS: tuple[str, ...] = ("A", "B", "C", "D")


@dataclass(frozen=True, slots=True)
class FourBarLoads:
    """Joint loads over one crank turn at constant crank speed (:func:`fourbar_loads`).

    Attributes
    ----------
    phi : ndarray, shape (N,)
        Crank angles from AD, equally spaced over one turn [rad].
    omega : float
        Crank speed [rad/s], positive counter-clockwise.
    joint_forces : ndarray, shape (4, N, 2)
        Force at A, B, C, D [N], "first on second" in the order of :data:`JOINTS`.
    crank_torque : ndarray, shape (N,)
        Torque the drive applies to the crank, counter-clockwise positive [N m].
    user_force : ndarray, shape (N, 2)
        Force of the user on the pedal point P [N] (zero without a user).
    user_power, gravity_power, kinetic_power : ndarray, shape (N,)
        Power of the user's force ``F_u . v_P``, of gravity on the links, and the rate of
        the links' kinetic energy dK/dt [W].
    user_scale : float
        Factor applied to the force model (1 unless a mean power was asked) [-].
    energy_fluctuation : float
        dE_max: largest swing of the integral of the crank torque about its mean [J].
    speed_fluctuation : float
        Coefficient of speed fluctuation C_s = (omega_max - omega_min) / omega [-].
    flywheel_inertia : float
        Crank flywheel inertia for that C_s, ``dE_max / (C_s omega^2)`` [kg m^2].
    virtual_work_residual : float
        Largest imbalance of the power balance over the turn, relative to its largest term.
    links : LinkInertias
        The mass properties used.
    """

    phi: FloatArray
    omega: float
    joint_forces: FloatArray
    crank_torque: FloatArray
    user_force: FloatArray
    user_power: FloatArray
    gravity_power: FloatArray
    kinetic_power: FloatArray
    user_scale: float
    energy_fluctuation: float
    speed_fluctuation: float
    flywheel_inertia: float
    virtual_work_residual: float
    links: LinkInertias

    @property
    def peak_forces(self) -> FloatArray:
        """Largest force magnitude at A, B, C, D over the turn [N], shape (4,)."""
        return np.asarray(np.max(np.hypot(self.joint_forces[..., 0],
                                          self.joint_forces[..., 1]), axis=1))

    @property
    def crank_power(self) -> FloatArray:
        """Power of the drive on the crank ``T omega`` [W], shape (N,)."""
        return self.crank_torque * self.omega

    @property
    def torque_peak(self) -> float:
        """Largest |T| over the turn [N m]."""
        return float(np.max(np.abs(self.crank_torque)))

    @property
    def torque_rms(self) -> float:
        """Root mean square of T over the turn [N m]."""
        return float(np.sqrt(np.mean(self.crank_torque**2)))

    @property
    def mean_user_power(self) -> float:
        """Mean power of the user's force over the turn [W]."""
        return float(np.mean(self.user_power))


@dataclass(frozen=True, slots=True)
class _Motion:
    """Positions, velocities and accelerations at the crank angles (arrays (N, 2) / (N,))."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    P: FloatArray
    vP: FloatArray
    w: tuple[float | FloatArray, FloatArray, FloatArray]  # omega_2, omega_3, omega_4
    al: tuple[float | FloatArray, FloatArray, FloatArray]  # alpha_2 (= 0), alpha_3, alpha_4
    G: tuple[FloatArray, FloatArray, FloatArray]  # centres of mass of links 2, 3, 4
    vG: tuple[FloatArray, FloatArray, FloatArray]
    aG: tuple[FloatArray, FloatArray, FloatArray]


def _perp(v: FloatArray) -> FloatArray:
    """k x v (a quarter turn counter-clockwise)."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(np.sum(a * b, axis=-1))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


def _body_point(origin: FloatArray, toward: FloatArray, local: tuple[float, float]
                ) -> FloatArray:
    """A point fixed in a link, given in the link frame (origin, x towards ``toward``)."""
    e = toward - origin
    e = e / np.linalg.norm(e, axis=-1, keepdims=True)
    return np.asarray(origin + local[0] * e + local[1] * _perp(e))


def _rigid(o: FloatArray, vo: FloatArray, ao: FloatArray, w: float | FloatArray,
           al: float | FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Velocity and acceleration of point q of a link moving with point o, w, alpha."""
    r = q - o
    w_ = np.asarray(w)[..., None]
    al_ = np.asarray(al)[..., None]
    return vo + w_ * _perp(r), ao + al_ * _perp(r) - w_**2 * r


def _motion(fb: FourBar, phi: FloatArray, omega: float, links: LinkInertias) -> _Motion:
    """Velocity and acceleration analysis at constant crank speed: the loop closure of eq. (28)
    differentiated once and twice (Uicker, Pennock & Shigley)."""
    pos = positions(fb, phi)  # Vilas & Ghosal eqs. (26)-(29)
    if not np.all(pos.valid):
        raise DesignError(f"fb: the loop does not close at every crank angle (class "
                          f"{fb.grashof().name}); expected a crank that turns fully",
                          field="fb")
    n = phi.size
    A = np.broadcast_to(np.asarray(fb.A, dtype=float), (n, 2))
    D = np.broadcast_to(np.asarray(fb.D, dtype=float), (n, 2))
    B, C, P = pos.B, pos.C, pos.P
    b, c, r = B - A, C - B, C - D
    vB = omega * _perp(b)
    aB = -(omega**2) * b
    det = c[:, 1] * r[:, 0] - c[:, 0] * r[:, 1]  # zero only at a toggle (c parallel to r)
    # v_B + w3 k x c = w4 k x r, solved for (w3, w4) by Cramer's rule
    w3 = _dot(vB, r) / det
    w4 = _dot(vB, c) / det
    q = -aB + (w3**2)[:, None] * c - (w4**2)[:, None] * r
    al3 = -_dot(q, r) / det
    al4 = -_dot(q, c) / det
    still = np.zeros((n, 2))
    G2 = _body_point(A, B, links.crank.com)
    G3 = _body_point(B, C, links.coupler.com)
    G4 = _body_point(D, C, links.rocker.com)
    vG2, aG2 = _rigid(A, still, still, omega, 0.0, G2)
    vG3, aG3 = _rigid(B, vB, aB, w3, al3, G3)
    vG4, aG4 = _rigid(D, still, still, w4, al4, G4)
    vP, _ = _rigid(B, vB, aB, w3, al3, P)
    return _Motion(A, B, C, D, P, vP, (omega, w3, w4), (0.0, al3, al4), (G2, G3, G4),
                   (vG2, vG3, vG4), (aG2, aG3, aG4))


def _solve(mo: _Motion, links: LinkInertias, fu: FloatArray, g: FloatArray
           ) -> tuple[FloatArray, FloatArray]:
    """The 9 x 9 Newton-Euler system per angle -> joint forces (4, N, 2) and T (N,): the
    four-bar's matrix solution of Norton ch. 11 (the module docstring's equations)."""
    n = mo.B.shape[0]
    M = np.zeros((n, 9, 9))
    rhs = np.zeros((n, 9))
    eye = np.eye(2)
    pins = (mo.A, mo.B, mo.C, mo.D)
    bodies = (links.crank, links.coupler, links.rocker)
    for k, body in enumerate(bodies):  # link k + 2 carries joints k (+) and k + 1 (-)
        r0, r1 = 3 * k, 3 * k + 2
        M[:, r0:r0 + 2, 2 * k:2 * k + 2] = eye  # Newton: F_in - F_out = m a - m g (- F_u)
        M[:, r0:r0 + 2, 2 * k + 2:2 * k + 4] = -eye
        rhs[:, r0:r0 + 2] = body.mass * (mo.aG[k] - g)
        for j, sgn in ((k, 1.0), (k + 1, -1.0)):  # Euler about G: sum (pin - G) x F
            d = pins[j] - mo.G[k]
            M[:, r1, 2 * j] = -sgn * d[:, 1]
            M[:, r1, 2 * j + 1] = sgn * d[:, 0]
        rhs[:, r1] = body.inertia * np.asarray(mo.al[k])
    M[:, 2, 8] = 1.0  # the drive's torque on the crank
    rhs[:, 3:5] -= fu  # the user's force on the coupler at P
    rhs[:, 5] -= _cross(mo.P - mo.G[1], fu)
    x = np.asarray(np.linalg.solve(M, rhs[..., None])[..., 0], dtype=np.float64)
    forces = np.ascontiguousarray(np.moveaxis(x[:, :8].reshape(n, 4, 2), 1, 0))
    return forces, np.ascontiguousarray(x[:, 8])


def fourbar_loads(fb: FourBar, links: LinkInertias, omega: float,
                  user: ForceModel | None = None, *, center: ArrayLike | None = None,
                  user_power: float | None = None, speed_fluctuation: float = 0.05,
                  n: int = 360, gravity: float = STANDARD_GRAVITY) -> FourBarLoads:
    """Kinetostatic joint loads, crank torque and flywheel of a four-bar over one turn.

    Positions by Vilas & Ghosal eqs. (26)-(29); the user's force at P from DeJong's Fig. 3
    shape at the cycle angle of P (sec. 6.1); the Newton-Euler system of the module
    docstring (Uicker, Pennock & Shigley; Norton ch. 11), the power-balance residual and
    the flywheel of Norton ch. 11.11.

    Parameters
    ----------
    fb : FourBar
        A mechanism whose crank turns fully.
    links : LinkInertias
        Mass properties of the moving links (:func:`slender_links`).
    omega : float
        Constant crank speed [rad/s], positive counter-clockwise; nonzero.
    user : ForceModel, optional
        ``user.force(alpha) -> (..., 2)``: the user's force on P [N] at cycle angles alpha
        [rad] (:class:`pedalpath.robot.dynamics.user.UserForceShape`); None: no user.
    center : array_like, shape (2,), optional
        Centre of the cycle angle [m] (the desired path's centroid); default the coupler
        curve's centroid.
    user_power : float, optional
        Scale the user's force to this mean power [W] (> 0); None keeps its magnitude.
    speed_fluctuation : float
        Coefficient of speed fluctuation C_s for the flywheel, in (0, 1) [-].
    n : int
        Crank angles over the turn, >= 16.
    gravity : float
        Acceleration of gravity along -y [m/s^2].

    Returns
    -------
    FourBarLoads

    Raises
    ------
    DesignError
        A crank that cannot turn fully, a bad argument, or a mean power asked of a force that
        does no positive work on this mechanism turning this way.
    """
    _check_args(omega, speed_fluctuation, n, gravity, user_power)
    phi = np.linspace(0.0, 2.0 * math.pi, int(n), endpoint=False)
    mo = _motion(fb, phi, float(omega), links)
    fu, scale = _user_force(mo, user, center, user_power, float(omega))
    g = np.array([0.0, -float(gravity)])
    forces, torque = _solve(mo, links, fu, g)
    bodies = (links.crank, links.coupler, links.rocker)
    p_user = _dot(fu, mo.vP)
    p_grav = sum(b.mass * _dot(np.broadcast_to(g, v.shape), v) for b, v in zip(
        bodies, mo.vG, strict=True))
    k_rate = sum(b.mass * _dot(a, v) + b.inertia * np.asarray(al) * np.asarray(w)
                 for b, a, v, al, w in zip(bodies, mo.aG, mo.vG, mo.al, mo.w, strict=True))
    # the power balance in which the joint forces do no net work (virtual work, Norton ch. 11)
    p_crank = torque * float(omega)
    terms = np.abs(p_crank) + np.abs(p_user) + np.abs(p_grav) + np.abs(k_rate)
    big = float(np.max(terms))
    resid = float(np.max(np.abs(p_crank + p_user + p_grav - k_rate)) / big) if big > 0 else 0.0
    de = energy_fluctuation(torque)
    return FourBarLoads(
        phi=phi, omega=float(omega), joint_forces=forces, crank_torque=torque, user_force=fu,
        user_power=p_user, gravity_power=np.asarray(p_grav) + np.zeros(phi.size),
        kinetic_power=np.asarray(k_rate) + np.zeros(phi.size), user_scale=scale,
        energy_fluctuation=de, speed_fluctuation=float(speed_fluctuation),
        flywheel_inertia=flywheel_inertia(torque, omega, speed_fluctuation),
        virtual_work_residual=resid, links=links)


def _check_args(omega: float, cs: float, n: int, gravity: float,
                user_power: float | None) -> None:
    checks = (("omega", omega, math.isfinite(omega) and omega != 0.0,
               "a finite nonzero crank speed [rad/s]"),
              ("speed_fluctuation", cs, 0.0 < cs < 1.0, "a coefficient in (0, 1)"),
              ("n", n, isinstance(n, int | np.integer) and not isinstance(n, bool) and n >= 16,
               "an integer >= 16"),
              ("gravity", gravity, math.isfinite(gravity) and gravity >= 0.0,
               "a finite acceleration >= 0 [m/s^2]"),
              ("user_power", user_power,
               user_power is None or (math.isfinite(user_power) and user_power > 0.0),
               "a mean power > 0 [W] or None"))
    for name, v, ok, expected in checks:
        if not ok:
            raise DesignError(f"{name}: {v!r}; expected {expected}", field=name)


def _centroid(P: FloatArray) -> FloatArray:
    """Area centroid of the closed polygon P (Green's theorem); the mean if it has no area."""
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = 0.5 * float(np.sum(cr))
    if abs(area) <= 1e-12 * float(np.ptp(x) * np.ptp(y) + 1e-300):
        return np.asarray(P.mean(axis=0))
    return np.array([np.sum((x + xn) * cr), np.sum((y + yn) * cr)]) / (6.0 * area)


def _user_force(mo: _Motion, user: ForceModel | None, center: ArrayLike | None,
                user_power: float | None, omega: float) -> tuple[FloatArray, float]:
    """The user's force on P [N] (N, 2) and the factor applied to the model."""
    if user is None:
        return np.zeros_like(mo.P), 1.0
    from pedalpath.robot.dynamics.user import cycle_angle

    c = _centroid(mo.P) if center is None else np.asarray(center, dtype=float)
    f = np.asarray(user.force(cycle_angle(mo.P, c)), dtype=float)  # DeJong sec. 6.1
    if user_power is None:
        return f, 1.0
    mean = float(np.mean(_dot(f, mo.vP)))  # equal steps in time at constant crank speed
    if not mean > 0.0:
        work = mean * 2.0 * math.pi / abs(omega)
        raise DesignError(
            f"user_power: {user_power:g} W asked, but the force does {work:.3g} J of work per "
            "crank turn on this mechanism turning this way; expected a force doing positive "
            "work (move its peak, or run the path the other way)", field="user_power")
    scale = user_power / mean
    return scale * f, scale


def crank_sense(fb: FourBar, points: ArrayLike) -> int:
    """The crank sense, +1 counter-clockwise or -1, in which P visits ``points`` in order.

    The sense of Vilas & Ghosal's monotonic crank angle, constraint (10): each point is
    given the crank angle of the nearest of 720 coupler-curve samples (eqs. (26)-(29)), and
    the sign of the sum of the wrapped steps between consecutive points is the sense.

    Parameters
    ----------
    fb : FourBar
        The mechanism.
    points : array_like, shape (N, 2)
        The desired path's points in order [m], N >= 2.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if p.shape[0] < 2:
        raise DesignError(f"points: {p.shape[0]} points; expected at least 2 [x, y] [m]",
                          field="points")
    p = p[:: max(1, p.shape[0] // 200)]
    phi = np.linspace(0.0, 2.0 * math.pi, 720, endpoint=False)
    curve = positions(fb, phi).P
    d = np.hypot(p[:, None, 0] - curve[None, :, 0], p[:, None, 1] - curve[None, :, 1])
    ph = phi[np.nanargmin(d, axis=1)]
    steps = np.angle(np.exp(1j * np.diff(np.append(ph, ph[0]))))
    return 1 if float(np.sum(steps)) >= 0.0 else -1
