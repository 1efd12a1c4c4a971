r"""Kinematics of the cyclic robot in its four spaces (DeJong 2011, Fig. 6).

The four spaces are the pedal ``x = (x, z)``, the sliders ``d12 = (d1, d2)``,
the cranks ``theta12`` and the differential ``theta34``:

.. math::

    x = P(d_1, d_2), \qquad d_i = D_i(\theta_i), \qquad
    \theta_{1,2} = \theta_3 \pm \theta_4

with ``P`` the A-frame pantograph and ``D_i`` the slider-crank closure fixed in
:mod:`pedalpath.robot.device`, and the differential of DeJong eq. (1)
integrated.  Every forward map is single-valued; the crank-arm inverse
``theta_i = D_i^{-1}(d_i)`` is two-valued (``branch = +1 / -1``) and
:func:`inverse_path` picks the branch that makes each crank turn monotonically
through a whole cycle, switching exactly where the slider reaches an extreme
(a crank singularity, DeJong sec. 5.4.1).

Branch convention (pedalpath's; the paper gives no formula): with
``phi = atan2(e, d - px)`` the direction from the crank pivot to the slider pin
and ``rho`` its distance, the law of cosines gives

.. math:: \theta = \varphi + b\,\arccos\frac{r^2 + \rho^2 - L^2}{2 r \rho}, \quad b = \pm 1.

``b = +1`` puts the crank pin counter-clockwise of the pivot-slider line.

Derivatives (``w = sqrt(L^2 - v^2)``, ``v = e - r sin theta``)::

    d'  = -r sin(theta) + side * r v cos(theta) / w
    d'' = -r cos(theta) - side * r * ((r cos^2 + v sin) / w + r v^2 cos^2 / w^3)

and for the pedal height ``z = rail + k h(s)``, ``h = sqrt(a^2 - s^2/4)``,
``s = d2 - d1``::

    dz/ds = -k s / (4 h),   d2z/ds2 = -k a^2 / (4 h^3).

References
----------
.. [1] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A cyclic robot for lower
   limb exercise", J. Mech. Des. 133 (2011) 081003, doi:10.1115/1.4004648,
   sec. 5.1-5.4, eq. (1), Fig. 6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.robot.device import CrankArm, Device, theta12_from_theta34

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi

__all__ = [
    "JointPath",
    "PathLike",
    "crank_angle_from_slider",
    "cranks_from_pedal",
    "cranks_from_sliders",
    "hessian_pedal_cranks",
    "hessian_pedal_theta34",
    "inverse_path",
    "jacobian_pedal_cranks",
    "jacobian_pedal_sliders",
    "jacobian_pedal_theta34",
    "jacobian_sliders_cranks",
    "pedal_bias_cranks",
    "pedal_bias_theta34",
    "pedal_from_cranks",
    "pedal_from_sliders",
    "pedal_from_theta34",
    "slider_curvatures",
    "slider_rates",
    "sliders_from_cranks",
    "sliders_from_pedal",
]


class PathLike(Protocol):
    """Anything with ``evaluate(u, der=0) -> (..., 2)``, periodic in ``u`` with period 1.

    :class:`pedalpath.paths.Path` and :class:`pedalpath.paths.FourierPath` both qualify.
    """

    def evaluate(self, u: ArrayLike, der: int = 0) -> FloatArray: ...


# --------------------------------------------------------------------------- crank arms


def _crank_terms(crank: CrankArm, theta: FloatArray, rail_z: float) -> tuple[FloatArray, ...]:
    v = crank.offset(rail_z) - crank.radius * np.sin(theta)
    w = np.sqrt(crank.rod_length**2 - v * v)
    return v, w


def _slider_rate(crank: CrankArm, theta: ArrayLike, rail_z: float) -> FloatArray:
    th = np.asarray(theta, dtype=float)
    v, w = _crank_terms(crank, th, rail_z)
    r = crank.radius
    return -r * np.sin(th) + crank.side * r * v * np.cos(th) / w  # d' (module docstring)


def _slider_curvature(crank: CrankArm, theta: ArrayLike, rail_z: float) -> FloatArray:
    th = np.asarray(theta, dtype=float)
    v, w = _crank_terms(crank, th, rail_z)
    r = crank.radius
    c, s = np.cos(th), np.sin(th)
    return -r * c - crank.side * r * ((r * c * c + v * s) / w + r * v * v * c * c / w**3)  # d''


def sliders_from_cranks(
    device: Device, theta1: ArrayLike, theta2: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Slider positions from crank angles (slider-crank closure, DeJong 2011 sec. 5.1).

    Parameters
    ----------
    device : Device
    theta1, theta2 : array_like
        Crank angles [rad] (broadcast together).

    Returns
    -------
    d1, d2 : ndarray
        Slider positions on the rail [m].
    """
    t1, t2 = np.broadcast_arrays(np.asarray(theta1, float), np.asarray(theta2, float))
    return (
        device.crank1.slider_position(t1, device.rail_z),
        device.crank2.slider_position(t2, device.rail_z),
    )


def crank_angle_from_slider(
    crank: CrankArm, d: ArrayLike, rail_z: float, branch: ArrayLike = 1
) -> FloatArray:
    """Crank angle for slider position ``d`` on ``branch`` (+1 / -1), in (-pi, 3 pi).

    Law of cosines on the triangle pivot - crank pin - slider pin (module
    docstring).  Positions beyond the stroke give NaN.

    Parameters
    ----------
    crank : CrankArm
    d : array_like
        Slider position [m].
    rail_z : float
        Rail height [m].
    branch : array_like of {+1, -1}
        Which of the two assemblies (module docstring).
    """
    dd = np.asarray(d, dtype=float)
    X = dd - crank.pivot[0]
    e = crank.offset(rail_z)
    rho = np.hypot(X, e)
    phi = np.arctan2(e, X)
    r, L = crank.radius, crank.rod_length
    with np.errstate(invalid="ignore", divide="ignore"):
        c = (r * r + rho * rho - L * L) / (2.0 * r * rho)  # law of cosines
    c = np.where(np.abs(c) <= 1.0 + 1e-12, np.clip(c, -1.0, 1.0), np.nan)
    return phi + np.asarray(branch, dtype=float) * np.arccos(c)


def cranks_from_sliders(
    device: Device, d1: ArrayLike, d2: ArrayLike, branch1: ArrayLike = 1, branch2: ArrayLike = 1
) -> tuple[FloatArray, FloatArray]:
    """Crank angles [rad] from slider positions [m] on the given branches (+1 / -1).

    Inverse of :func:`sliders_from_cranks`; see :func:`crank_angle_from_slider`.
    """
    return (
        crank_angle_from_slider(device.crank1, d1, device.rail_z, branch1),
        crank_angle_from_slider(device.crank2, d2, device.rail_z, branch2),
    )


# --------------------------------------------------------------------------- pantograph


def pedal_from_sliders(device: Device, d1: ArrayLike, d2: ArrayLike) -> FloatArray:
    """Pedal ``(x, z)`` [m], shape ``(..., 2)``, from slider positions [m] (A-frame).

    ``x = (d1 + d2)/2``, ``z = rail_z + ratio sqrt(a^2 - (d2 - d1)^2/4)``
    (:mod:`pedalpath.robot.device`; DeJong 2011 sec. 5.1).  NaN height where the
    A-frame cannot close.
    """
    a1, a2 = np.broadcast_arrays(np.asarray(d1, float), np.asarray(d2, float))
    with np.errstate(invalid="ignore"):
        z = device.rail_z + device.pantograph.height(a2 - a1)
    return np.stack([0.5 * (a1 + a2), z], axis=-1)


def sliders_from_pedal(device: Device, x: ArrayLike, z: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Slider positions [m] that put the pedal at ``(x, z)`` [m] (A-frame inverse).

    ``s = 2 sqrt(a^2 - ((z - rail_z)/ratio)^2)``, ``d1 = x - s/2``, ``d2 = x + s/2``
    (slider 1 is the one at smaller x).  NaN where the pedal is below the rail
    or above the apex reach ``ratio * a``.
    """
    xx, zz = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
    pg = device.pantograph
    h = (zz - device.rail_z) / pg.ratio
    with np.errstate(invalid="ignore"):
        s = np.where(h >= 0.0, 2.0 * np.sqrt(pg.link_length**2 - h * h), np.nan)
    return xx - 0.5 * s, xx + 0.5 * s


def _height_slopes(device: Device, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(dz/ds, d2z/ds2) of the A-frame height at separation ``s`` (module docstring)."""
    pg = device.pantograph
    with np.errstate(invalid="ignore"):
        h = np.sqrt(pg.link_length**2 - 0.25 * s * s)
    return -pg.ratio * s / (4.0 * h), -pg.ratio * pg.link_length**2 / (4.0 * h**3)


# --------------------------------------------------------------------------- compositions


def pedal_from_cranks(device: Device, theta1: ArrayLike, theta2: ArrayLike) -> FloatArray:
    """Pedal ``(x, z)`` [m], shape ``(..., 2)``, from crank angles [rad]."""
    d1, d2 = sliders_from_cranks(device, theta1, theta2)
    return pedal_from_sliders(device, d1, d2)


def pedal_from_theta34(device: Device, theta3: ArrayLike, theta4: ArrayLike) -> FloatArray:
    """Pedal ``(x, z)`` [m] from differential angles [rad] (DeJong eq. (1) integrated)."""
    t1, t2 = theta12_from_theta34(theta3, theta4)  # DeJong 2011, eq. (1)
    return pedal_from_cranks(device, t1, t2)


def cranks_from_pedal(
    device: Device,
    x: ArrayLike,
    z: ArrayLike,
    branch1: ArrayLike = 1,
    branch2: ArrayLike = 1,
) -> tuple[FloatArray, FloatArray]:
    """Crank angles [rad] putting the pedal at ``(x, z)`` [m] on the given branches."""
    d1, d2 = sliders_from_pedal(device, x, z)
    return cranks_from_sliders(device, d1, d2, branch1, branch2)


# --------------------------------------------------------------------------- Jacobians


def slider_rates(
    device: Device, theta1: ArrayLike, theta2: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """``(dd1/dtheta1, dd2/dtheta2)`` [m/rad]; zero at the crank singularities."""
    t1, t2 = np.broadcast_arrays(np.asarray(theta1, float), np.asarray(theta2, float))
    return (
        _slider_rate(device.crank1, t1, device.rail_z),
        _slider_rate(device.crank2, t2, device.rail_z),
    )


def slider_curvatures(
    device: Device, theta1: ArrayLike, theta2: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """``(d2 d1/dtheta1^2, d2 d2/dtheta2^2)`` [m/rad^2]."""
    t1, t2 = np.broadcast_arrays(np.asarray(theta1, float), np.asarray(theta2, float))
    return (
        _slider_curvature(device.crank1, t1, device.rail_z),
        _slider_curvature(device.crank2, t2, device.rail_z),
    )


def jacobian_sliders_cranks(device: Device, theta1: ArrayLike, theta2: ArrayLike) -> FloatArray:
    """``d(d12)/d(theta12)`` [m/rad], shape ``(..., 2, 2)``, diagonal."""
    r1, r2 = slider_rates(device, theta1, theta2)
    J = np.zeros(r1.shape + (2, 2))
    J[..., 0, 0] = r1
    J[..., 1, 1] = r2
    return J


def jacobian_pedal_sliders(device: Device, d1: ArrayLike, d2: ArrayLike) -> FloatArray:
    """``d(x, z)/d(d1, d2)`` [-], shape ``(..., 2, 2)`` (rows x, z; columns d1, d2)."""
    a1, a2 = np.broadcast_arrays(np.asarray(d1, float), np.asarray(d2, float))
    gz, _ = _height_slopes(device, a2 - a1)
    J = np.empty(a1.shape + (2, 2))
    J[..., 0, 0] = 0.5
    J[..., 0, 1] = 0.5
    J[..., 1, 0] = -gz  # z depends on s = d2 - d1
    J[..., 1, 1] = gz
    return J


def jacobian_pedal_cranks(device: Device, theta1: ArrayLike, theta2: ArrayLike) -> FloatArray:
    """``d(x, z)/d(theta1, theta2)`` [m/rad], shape ``(..., 2, 2)``.

    ``det = -dz/ds * d1' * d2'`` vanishes exactly at the crank singularities.
    """
    d1, d2 = sliders_from_cranks(device, theta1, theta2)
    r1, r2 = slider_rates(device, theta1, theta2)
    J = jacobian_pedal_sliders(device, d1, d2)
    J[..., :, 0] *= r1[..., None]
    J[..., :, 1] *= r2[..., None]
    return J


_M34 = np.array([[1.0, 1.0], [1.0, -1.0]])  # d(theta12)/d(theta34), DeJong eq. (1) inverted


def jacobian_pedal_theta34(device: Device, theta3: ArrayLike, theta4: ArrayLike) -> FloatArray:
    """``d(x, z)/d(theta3, theta4)`` [m/rad], shape ``(..., 2, 2)`` (DeJong eq. (1))."""
    t1, t2 = theta12_from_theta34(theta3, theta4)
    return jacobian_pedal_cranks(device, t1, t2) @ _M34  # DeJong 2011, eq. (1)


def hessian_pedal_cranks(device: Device, theta1: ArrayLike, theta2: ArrayLike) -> FloatArray:
    """Second derivatives ``H[..., k, i, j] = d2 x_k / (d theta_i d theta_j)`` [m/rad^2]."""
    d1, d2 = sliders_from_cranks(device, theta1, theta2)
    r1, r2 = slider_rates(device, theta1, theta2)
    c1, c2 = slider_curvatures(device, theta1, theta2)
    gz, gzz = _height_slopes(device, d2 - d1)
    H = np.zeros(d1.shape + (2, 2, 2))
    H[..., 0, 0, 0] = 0.5 * c1
    H[..., 0, 1, 1] = 0.5 * c2
    H[..., 1, 0, 0] = gzz * r1 * r1 - gz * c1  # z = g(d2 - d1)
    H[..., 1, 1, 1] = gzz * r2 * r2 + gz * c2
    H[..., 1, 0, 1] = H[..., 1, 1, 0] = -gzz * r1 * r2
    return H


def hessian_pedal_theta34(device: Device, theta3: ArrayLike, theta4: ArrayLike) -> FloatArray:
    """``d2 x_k / (d theta_a d theta_b)`` for ``a, b in {3, 4}`` [m/rad^2], ``(..., 2, 2, 2)``."""
    t1, t2 = theta12_from_theta34(theta3, theta4)
    H = hessian_pedal_cranks(device, t1, t2)
    return np.einsum("ia,...kij,jb->...kab", _M34, H, _M34)  # chain rule, DeJong eq. (1)


def pedal_bias_cranks(
    device: Device, theta1: ArrayLike, theta2: ArrayLike, omega1: ArrayLike, omega2: ArrayLike
) -> FloatArray:
    """Velocity-product term ``(dJ/dt) theta12'`` [m/s^2] of ``x'' = J theta'' + (dJ/dt) theta'``.

    Parameters
    ----------
    theta1, theta2 : array_like
        Crank angles [rad].
    omega1, omega2 : array_like
        Crank rates [rad/s].
    """
    H = hessian_pedal_cranks(device, theta1, theta2)
    w = np.stack(np.broadcast_arrays(np.asarray(omega1, float), np.asarray(omega2, float)), -1)
    return np.einsum("...kij,...i,...j->...k", H, w, w)


def pedal_bias_theta34(
    device: Device, theta3: ArrayLike, theta4: ArrayLike, omega3: ArrayLike, omega4: ArrayLike
) -> FloatArray:
    """``(dJ34/dt) theta34'`` [m/s^2]; the same acceleration as :func:`pedal_bias_cranks`."""
    t1, t2 = theta12_from_theta34(theta3, theta4)
    w1, w2 = theta12_from_theta34(omega3, omega4)  # DeJong 2011, eq. (1)
    return pedal_bias_cranks(device, t1, t2, w1, w2)


# --------------------------------------------------------------------------- path sampling


def _path_sliders(
    device: Device, path: PathLike, u: FloatArray, der: int = 0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Pedal (..., 2) and slider positions d (2, ...) with u-derivatives up to ``der`` (<= 2).

    Returns ``pedal``, ``d`` of shape (der + 1, 2, ...) and the separation s.
    """
    p0 = path.evaluate(u)
    pg = device.pantograph
    h = (p0[..., 1] - device.rail_z) / pg.ratio
    with np.errstate(invalid="ignore"):
        s = np.where(h >= 0.0, 2.0 * np.sqrt(pg.link_length**2 - h * h), np.nan)
    out = [np.stack([p0[..., 0] - 0.5 * s, p0[..., 0] + 0.5 * s])]
    if der >= 1:
        p1 = path.evaluate(u, 1)
        h1 = p1[..., 1] / pg.ratio
        s1 = -4.0 * h * h1 / s  # s^2 = 4 (a^2 - h^2)
        out.append(np.stack([p1[..., 0] - 0.5 * s1, p1[..., 0] + 0.5 * s1]))
        if der >= 2:
            p2 = path.evaluate(u, 2)
            h2 = p2[..., 1] / pg.ratio
            s2 = (-4.0 * (h1 * h1 + h * h2) - s1 * s1) / s  # d/du of s s' = -4 h h'
            out.append(np.stack([p2[..., 0] - 0.5 * s2, p2[..., 0] + 0.5 * s2]))
    return p0, np.stack(out), s


def _turning_points(d: FloatArray) -> NDArray[np.intp]:
    """Indices k where the cyclic sequence ``d`` turns (diff changes sign after k)."""
    step = np.diff(d, append=d[:1])
    sgn = np.where(np.abs(step) > 1e-12, np.sign(step), 0.0)  # ignore rounding-level noise
    nz = np.flatnonzero(sgn)
    if nz.size == 0:
        return np.zeros(0, dtype=np.intp)
    s = sgn[nz]
    change = np.flatnonzero(s != np.roll(s, -1))
    return nz[(change + 1) % nz.size]


def _refine_extremes(
    device: Device,
    path: PathLike,
    k: NDArray[np.intp],
    n: int,
    which: NDArray[np.intp],
    sign: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Extremes of ``sign * d_which(u)`` near sample indices ``k``: returns (u*, d*).

    Dense local sampling of the bracket ``u_k +- 1/n`` followed by safeguarded
    Newton steps on ``dd/du = 0`` (a step is kept only if it improves the value).
    """
    rows = np.arange(k.size)
    m = 65
    grid = (k / n)[:, None] + np.linspace(-1.0, 1.0, m)[None, :] / n
    _, D, _ = _path_sliders(device, path, grid)
    vals = sign[:, None] * D[0][which, rows]
    j = np.argmin(vals, axis=1)
    u = grid[rows, j]
    best = vals[rows, j]
    h = 2.0 / ((m - 1) * n)
    lo, hi = u - h, u + h
    for _ in range(20):
        _, D, _ = _path_sliders(device, path, u, der=2)
        g, gg = sign * D[1][which, rows], sign * D[2][which, rows]
        step = np.where(gg > 0.0, g / np.where(gg > 0.0, gg, 1.0), 0.0)
        un = np.clip(u - step, lo, hi)
        _, Dn, _ = _path_sliders(device, path, un)
        fn = sign * Dn[0][which, rows]
        ok = fn <= best
        moved = np.where(ok, np.abs(un - u), 0.0)
        u = np.where(ok, un, u)
        best = np.where(ok, fn, best)
        if np.all(moved < 1e-13):  # quadratic convergence: d is then exact to rounding
            break
    return np.mod(u, 1.0), sign * best


@dataclass(frozen=True)
class SliderProfile:
    """Slider positions along a path, sampled at ``n`` equal steps of the path parameter.

    Attributes
    ----------
    u : ndarray (n,)
        Path parameter in [0, 1).
    pedal : ndarray (n, 2)
        Desired pedal positions [m].
    d : ndarray (2, n)
        Slider positions [m] (NaN where the A-frame cannot reach the pedal height).
    separation : ndarray (n,)
        ``d2 - d1`` [m].
    extreme_u : ndarray (2, 2)
        ``[slider, (min, max)]`` path parameter of each slider's extreme (refined).
    extreme_d : ndarray (2, 2)
        The extreme slider positions [m].
    turning : tuple of ndarray
        Sample indices of every turning point of each slider (2 for a valid path).
    """

    u: FloatArray
    pedal: FloatArray
    d: FloatArray
    separation: FloatArray
    extreme_u: FloatArray
    extreme_d: FloatArray
    turning: tuple[NDArray[np.intp], NDArray[np.intp]]


def slider_profile(device: Device, path: PathLike, n: int = 720) -> SliderProfile:
    """Sample the desired path and map it to slider space (A-frame inverse).

    The extremes of each slider are refined by Newton's method on ``dd/du = 0``
    using the path's analytic derivatives, so a device dimensioned from them
    touches the boundaries to rounding.
    """
    if not isinstance(n, int | np.integer) or n < 16:
        raise DesignError(f"n: {n!r}; expected an integer >= 16 samples per cycle", field="n")
    u = np.arange(n) / n
    pedal, D, s = _path_sliders(device, path, u)
    d = D[0]
    ext_u = np.full((2, 2), np.nan)
    ext_d = np.full((2, 2), np.nan)
    if np.all(np.isfinite(d)):
        k = np.array([np.argmin(d[0]), np.argmax(d[0]), np.argmin(d[1]), np.argmax(d[1])])
        which = np.array([0, 0, 1, 1])
        sign = np.array([1.0, -1.0, 1.0, -1.0])
        uu, dd = _refine_extremes(device, path, k, n, which, sign)
        ext_u, ext_d = uu.reshape(2, 2), dd.reshape(2, 2)
    turning = (_turning_points(d[0]), _turning_points(d[1]))
    return SliderProfile(u, pedal, d, s, ext_u, ext_d, turning)


def _in_cyclic(u: FloatArray, a: float, b: float) -> NDArray[np.bool_]:
    """``u`` in the cyclic half-open interval [a, b) of the unit circle."""
    return np.mod(u - a, 1.0) < np.mod(b - a, 1.0)


# --------------------------------------------------------------------------- inverse path


@dataclass(frozen=True)
class JointPath:
    """A desired pedal path in all four spaces (DeJong 2011, Fig. 6).

    Attributes
    ----------
    u : ndarray (n,)
        Cycle parameter (the path's own parameter), equal steps in [0, 1).
    pedal : ndarray (n, 2)
        Pedal positions the joint values realise [m] (the desired path, moved
        by at most ``snap`` onto the device's boundaries).
    d1, d2 : ndarray (n,)
        Slider positions [m].
    theta1, theta2 : ndarray (n,)
        Crank angles [rad], unwrapped, strictly monotonic in ``direction``;
        ``theta1[0]`` in [0, 2 pi), ``theta1[0] - theta2[0]`` in [-pi, pi).
    theta3, theta4 : ndarray (n,)
        ``(theta1 + theta2)/2`` and ``(theta1 - theta2)/2`` [rad] (DeJong eq. (1)), continuous.
    contact_u : ndarray (4,)
        Path parameter of the four boundary contacts, in the order
        slider 1 at its minimum, slider 1 at its maximum, slider 2 min, slider 2 max.
    contact_theta : ndarray (4, 2)
        ``(theta1, theta2)`` [rad] at each contact (same unwrapping as the samples).
    direction : int
        +1: the cranks turn counter-clockwise (theta increasing) as u increases.
    snap : float
        Largest pedal displacement applied to make the path touch the
        boundaries exactly [m] (0 for a device dimensioned for this path).
    """

    u: FloatArray
    pedal: FloatArray
    d1: FloatArray
    d2: FloatArray
    theta1: FloatArray
    theta2: FloatArray
    theta3: FloatArray
    theta4: FloatArray
    contact_u: FloatArray
    contact_theta: FloatArray
    direction: int
    snap: float

    @property
    def phase(self) -> FloatArray:
        """``theta1 - theta2`` [rad] along the path (DeJong sec. 5.2, Fig. 8b)."""
        return self.theta1 - self.theta2

    @property
    def contact_theta3(self) -> FloatArray:
        """theta3 [rad] at the four contacts (order of :attr:`contact_u`)."""
        return 0.5 * (self.contact_theta[:, 0] + self.contact_theta[:, 1])

    @property
    def n(self) -> int:
        return int(self.u.size)


def _stroke_map(
    crank: CrankArm, rail_z: float, lo_p: float, hi_p: float
) -> tuple[float, float, float, float]:
    lo, hi = crank.stroke(rail_z)
    return lo, hi, lo - lo_p, hi - hi_p


def _branch(crank: CrankArm, increasing: NDArray[np.bool_], direction: int) -> FloatArray:
    """Branch giving theta moving in ``direction`` while d rises (``increasing``) or falls.

    On branch +1, theta - phi runs from 0 (rho = L + r, fully extended) to pi
    (fully folded) as theta increases, so rho falls; for ``side = +1`` that is
    d falling, for ``side = -1`` d rising.
    """
    sgn = np.where(increasing, 1.0, -1.0)
    return -crank.side * direction * sgn


def _theta_samples(
    crank: CrankArm, rail_z: float, d: FloatArray, u: FloatArray, u_min: float, u_max: float,
    direction: int,
) -> FloatArray:
    inc = _in_cyclic(u, u_min, u_max)
    return crank_angle_from_slider(crank, d, rail_z, _branch(crank, inc, direction))


def _unwrap_to(raw: FloatArray, ref: FloatArray) -> FloatArray:
    return raw + TWO_PI * np.round((ref - raw) / TWO_PI)


def inverse_path(
    device: Device,
    path: PathLike,
    n: int = 720,
    *,
    direction: int = 1,
    contact_tol: float = 1e-4,
    profile: SliderProfile | None = None,
) -> JointPath:
    """The desired path in slider, crank and differential space (DeJong 2011 Fig. 6).

    Each crank's branch switches exactly at its slider's extremes (refined
    contacts), so both cranks turn monotonically once round per cycle (DeJong
    sec. 5.4.1).  The path is first moved onto the device's boundaries: each
    slider's range along the path is mapped affinely onto the crank's stroke,
    which moves the pedal by at most ``snap <= contact_tol``.

    Parameters
    ----------
    device : Device
    path : PathLike
        Closed pedal path [m] (e.g. :class:`pedalpath.paths.Path`).
    n : int
        Samples per cycle (equal steps of the path parameter).
    direction : {+1, -1}
        Crank rotation sense as the path is traversed.
    contact_tol : float
        Largest accepted gap between a slider's range along the path and the
        crank's stroke [m].
    profile : SliderProfile, optional
        A :func:`slider_profile` of this path with ``n`` samples (reused, not recomputed;
        it depends on the pantograph and rail only).

    Returns
    -------
    JointPath

    Raises
    ------
    DesignError
        If the path is not valid on the device (use
        :func:`pedalpath.robot.workspace.check_path` for the full diagnosis).
    """
    if direction not in (1, -1):
        raise DesignError(f"direction: {direction!r}; expected +1 or -1", field="direction")
    prof = profile if profile is not None and profile.u.size == n else slider_profile(
        device, path, n)
    reasons = []
    if not np.all(np.isfinite(prof.d)):
        reasons.append("the pantograph cannot reach the path height")
    else:
        for i in range(2):
            if prof.turning[i].size != 2:
                reasons.append(
                    f"slider {i + 1} turns {prof.turning[i].size} times per cycle (expected 2)"
                )
    cranks = (device.crank1, device.crank2)
    maps = []
    if not reasons:
        for i in range(2):
            lo, hi, glo, ghi = _stroke_map(
                cranks[i], device.rail_z, prof.extreme_d[i, 0], prof.extreme_d[i, 1]
            )
            if max(abs(glo), abs(ghi)) > contact_tol:
                reasons.append(
                    f"slider {i + 1} range [{prof.extreme_d[i, 0]:.4f}, {prof.extreme_d[i, 1]:.4f}]"
                    f" m does not match the stroke [{lo:.4f}, {hi:.4f}] m"
                )
            maps.append((lo, hi))
    if reasons:
        raise DesignError(
            "path: not valid on this device (" + "; ".join(reasons) + "); expected a path that "
            "touches each of the four crank-singularity boundaries once per cycle",
            field="path",
        )
    u = prof.u
    dd = np.empty_like(prof.d)
    for i in range(2):
        lo, hi = maps[i]
        plo, phi = prof.extreme_d[i]
        dd[i] = lo + (prof.d[i] - plo) * (hi - lo) / (phi - plo)  # snap onto the stroke
        dd[i] = np.clip(dd[i], lo, hi)
    pedal = pedal_from_sliders(device, dd[0], dd[1])
    snap = float(np.max(np.hypot(*(pedal - prof.pedal).T)))

    th = []
    for i in range(2):
        raw = _theta_samples(
            cranks[i], device.rail_z, dd[i], u, prof.extreme_u[i, 0], prof.extreme_u[i, 1],
            direction,
        )
        th.append(np.unwrap(raw))
    t1, t2 = th
    # normalise: theta1[0] in [0, 2 pi), phase theta1[0] - theta2[0] in [-pi, pi)
    t1 = t1 - TWO_PI * np.floor(t1[0] / TWO_PI)
    t2 = t2 + TWO_PI * np.round((t1[0] - t2[0]) / TWO_PI)
    if t1[0] - t2[0] >= math.pi:
        t2 = t2 + TWO_PI

    # the contacts: exact joint angles at the refined extremes
    cu = prof.extreme_u.reshape(4)
    _, Dc, _ = _path_sliders(device, path, cu)
    ct = np.empty((4, 2))
    for i in range(2):
        lo, hi = maps[i]
        plo, phi = prof.extreme_d[i]
        dci = np.clip(lo + (Dc[0][i] - plo) * (hi - lo) / (phi - plo), lo, hi)
        raw = _theta_samples(
            cranks[i], device.rail_z, dci, cu, prof.extreme_u[i, 0], prof.extreme_u[i, 1],
            direction,
        )
        ref = np.interp(cu, np.append(u, 1.0), np.append((t1, t2)[i], (t1, t2)[i][0]
                        + direction * TWO_PI))
        ct[:, i] = _unwrap_to(raw, ref)
    t3, t4 = 0.5 * (t1 + t2), 0.5 * (t1 - t2)  # DeJong 2011, eq. (1) integrated
    return JointPath(u, pedal, dd[0], dd[1], t1, t2, t3, t4, cu, ct, direction, snap)
