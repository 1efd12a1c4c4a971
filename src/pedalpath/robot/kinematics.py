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
:func:`pedalpath.robot.jointpath.inverse_path` picks the branch that makes each
crank turn monotonically through a whole cycle, switching exactly where the slider
reaches an extreme (a crank singularity, DeJong sec. 5.4.1).

This module holds the point maps, Jacobians and Hessians; the path-level part
(:class:`~pedalpath.robot.jointpath.SliderProfile`,
:func:`~pedalpath.robot.jointpath.slider_profile`,
:class:`~pedalpath.robot.jointpath.JointPath`,
:func:`~pedalpath.robot.jointpath.inverse_path`,
:class:`~pedalpath.robot.jointpath.PathLike`) is in :mod:`pedalpath.robot.jointpath`
and re-exported here.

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
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.robot.device import CrankArm, Device, theta12_from_theta34

if TYPE_CHECKING:  # at run time these come from __getattr__ (bottom of this module)
    from pedalpath.robot.jointpath import JointPath as JointPath
    from pedalpath.robot.jointpath import PathLike as PathLike
    from pedalpath.robot.jointpath import SliderProfile as SliderProfile
    from pedalpath.robot.jointpath import _path_sliders as _path_sliders
    from pedalpath.robot.jointpath import inverse_path as inverse_path
    from pedalpath.robot.jointpath import slider_profile as slider_profile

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


# --------------------------------------------------------------------------- path level
# The path-level part (SliderProfile, slider_profile, JointPath, inverse_path, PathLike)
# lives in pedalpath.robot.jointpath, which imports this module; its names are re-exported
# here lazily (PEP 562) so that either module may be imported first without a cycle.

_JOINTPATH_NAMES = frozenset(
    {"JointPath", "PathLike", "SliderProfile", "inverse_path", "slider_profile", "_path_sliders"}
)


def __getattr__(name: str) -> Any:
    if name in _JOINTPATH_NAMES:
        from pedalpath.robot import jointpath

        value = getattr(jointpath, name)
        globals()[name] = value  # later look-ups are plain module attributes
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | _JOINTPATH_NAMES)
