r"""The desired path in differential space as a Fourier series (DeJong 2011, sec. 5.5).

In theta34 space the path is close to sinusoidal (DeJong Fig. 6), so the
controller's reference is the truncated series

.. math:: \theta_4 = f(\theta_3) = a_0 + \sum_{k=1}^{K} a_k \cos k\theta_3 + b_k \sin k\theta_3,

2 pi-periodic in theta3 because theta3 advances by exactly one turn per cycle.
DeJong model it "as a three-term Fourier series, with maximum error under a
third of a millimeter".  "Three-term" is ambiguous: three coefficients
(``a0, a1, b1``: order 1) or three harmonics (order 3, seven coefficients);
:func:`choose_order` tabulates the pedal error of every order so both readings
can be reported.

The fit is least squares in theta3 with trapezoid weights (the continuous L2
norm over one turn of theta3).  The pedal error of a model is measured two
ways: ``path`` error, the distance from the modelled pedal point to the
desired path (the quantity a path controller sees; Newton projection on the
path spline), and ``pointwise`` error, the distance to the desired point at the
same theta3.

References
----------
.. [1] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A Cyclic Robot for Lower
   Limb Exercise", 2011, doi:10.1115/1.4004648, sec. 5.5.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError
from pedalpath.paths.spline import project_near
from pedalpath.robot.dynamics.control import (
    Theta4Reference,
    fit_fourier,
    fit_fourier_columns,
    fourier_fit_matrix,
)
from pedalpath.robot.mechanism.device import Device
from pedalpath.robot.mechanism.jointpath import JointPath, PathLike, inverse_path
from pedalpath.robot.mechanism.slidercrank_maps import pedal_from_theta34

FloatArray = NDArray[np.float64]

__all__ = [
    "DEJONG_TOLERANCE",
    "FourierOrderError",
    "Theta4Fourier",
    "choose_order",
    "fit_theta4_fourier",
    "pedal_errors",
]

DEJONG_TOLERANCE = 0.33e-3  # [m] DeJong 2011 sec. 5.5: "under a third of a millimeter"


@dataclass(frozen=True)
class Theta4Fourier:
    """``theta4 = f(theta3)`` as a truncated Fourier series (DeJong 2011, sec. 5.5).

    Attributes
    ----------
    a0 : float
        Mean phase term [rad].
    a, b : ndarray (K,)
        Cosine and sine coefficients of harmonics 1..K [rad].
    max_path_error : float
        Largest distance of the modelled pedal from the desired path [m]
        (NaN if not measured).
    max_pointwise_error : float
        Largest distance from the desired point at the same theta3 [m].
    """

    a0: float
    a: FloatArray
    b: FloatArray
    max_path_error: float = float("nan")
    max_pointwise_error: float = float("nan")

    @property
    def order(self) -> int:
        """Highest harmonic K."""
        return int(self.a.size)

    @property
    def n_coefficients(self) -> int:
        """``2 K + 1``."""
        return 2 * self.order + 1

    @property
    def coefficients(self) -> FloatArray:
        """``[a0, a1, b1, ..., aK, bK]`` [rad]."""
        return np.concatenate([[self.a0], np.column_stack([self.a, self.b]).ravel()])

    def reference(self) -> Theta4Reference:
        """The same series as the controller's
        :class:`~pedalpath.robot.dynamics.control.Theta4Reference`
        (exact coefficients; the one evaluation of the theta4 model)."""
        return Theta4Reference(np.concatenate([[self.a0], self.a]),
                               np.concatenate([[0.0], self.b]))

    def evaluate(self, theta3: ArrayLike) -> FloatArray:
        """theta4 [rad] at ``theta3`` [rad] (DeJong 2011, sec. 5.5)."""
        return self.derivative(theta3, 0)

    def derivative(self, theta3: ArrayLike, order: int = 1) -> FloatArray:
        """``d^m theta4 / d theta3^m`` at ``theta3`` [rad] (``m = order >= 0``)."""
        if not isinstance(order, int | np.integer) or order < 0:
            raise DesignError(f"order: {order!r}; expected an integer >= 0", field="order")
        return self.reference().derivative(theta3, int(order))


def _fit(
    theta3: FloatArray, theta4: FloatArray, order: int
) -> tuple[float, FloatArray, FloatArray]:
    return fit_fourier(np.asarray(theta3, dtype=float), np.asarray(theta4, dtype=float), order)


def pedal_errors(
    device: Device, path: PathLike, joint_path: JointPath, model: Theta4Fourier
) -> tuple[FloatArray, FloatArray]:
    """Path and pointwise pedal errors [m] of ``model`` at each sample of ``joint_path``.

    The error of DeJong's theta34 Fourier path model at the pedal ('maximum error under a third of a
    millimeter', sec. 5.5).

    The path error is the distance to the desired ``path`` (Newton projection
    on its parameter, started from the sample's own parameter).

    Parameters
    ----------
    device : Device
        The mechanism.
    path : PathLike
        The desired path [m].
    joint_path : JointPath
        The path in joint space.
    model : Theta4Fourier
        The Fourier reference.

    Returns
    -------
    (path_error, pointwise_error) : tuple of ndarray
        [m] per sample.
    """
    t3 = joint_path.theta3
    xm = pedal_from_theta34(device, t3, model.evaluate(t3))
    pointwise = np.hypot(*(xm - joint_path.pedal).T)
    _u, dist = project_near(path.evaluate, np.ascontiguousarray(xm), joint_path.u,
                            iterations=6, max_step=2.0 / max(joint_path.u.size, 1),
                            jets=getattr(path, "jets", None))
    return np.minimum(dist, pointwise), pointwise


def fit_theta4_fourier(
    device: Device, joint_path: JointPath, order: int, path: PathLike | None = None
) -> Theta4Fourier:
    """Least-squares Fourier model ``theta4 = f(theta3)`` of ``order`` harmonics (sec. 5.5).

    Parameters
    ----------
    device : Device
    joint_path : JointPath
        From :func:`pedalpath.robot.mechanism.jointpath.inverse_path`.
    order : int
        Number of harmonics K >= 0 (2K + 1 coefficients).
    path : PathLike, optional
        The desired path; when given, :attr:`Theta4Fourier.max_path_error` is
        measured against it, otherwise against the joint path's own samples.
    """
    if not isinstance(order, int | np.integer) or order < 0:
        raise DesignError(f"order: {order!r}; expected an integer >= 0 harmonics", field="order")
    if 2 * order + 1 > joint_path.n // 2:
        raise DesignError(
            f"order: {order} needs more than {joint_path.n} samples; expected order <= "
            f"{(joint_path.n // 2 - 1) // 2}",
            field="order",
        )
    a0, a, b = _fit(joint_path.theta3, joint_path.theta4, int(order))
    model = Theta4Fourier(a0, a, b)
    if path is None:
        t3 = joint_path.theta3
        xm = pedal_from_theta34(device, t3, model.evaluate(t3))
        pw = np.hypot(*(xm - joint_path.pedal).T)
        return Theta4Fourier(a0, a, b, float("nan"), float(pw.max()))
    pe, pw = pedal_errors(device, path, joint_path, model)
    return Theta4Fourier(a0, a, b, float(pe.max()), float(pw.max()))


@dataclass(frozen=True)
class FourierOrderError:
    """Pedal error of the order-K model (one row of :func:`choose_order`'s table).

    Attributes
    ----------
    order : int
        Harmonics K.
    n_coefficients : int
        ``2K + 1``.
    max_path_error, max_pointwise_error : float
        [m], see :class:`Theta4Fourier`.
    """

    order: int
    n_coefficients: int
    max_path_error: float
    max_pointwise_error: float


def _worse(a: float, b: float) -> bool:
    """Whether error ``a`` is worse than ``b`` (NaN worst of all)."""
    return (math.isnan(a) and not math.isnan(b)) or a > b


#: Orders whose pedal errors :func:`choose_order` measures together (one projection of all
#: their pedal points: numpy's per-call cost, not the points, dominates at 720 samples).
_ORDER_BATCHES = ((0, 4), (4, 8), (8, None))


def _fitted_orders(device: Device, path: PathLike, jp: JointPath,
                   top: int) -> Iterator[Theta4Fourier]:
    """:func:`fit_theta4_fourier` of orders 0..``top`` (DeJong 2011, sec. 5.5) in order, the
    pedal errors of a batch of orders measured at once: the same numbers as one order at a
    time (each point's Newton projection is its own)."""
    t3, m = np.asarray(jp.theta3, dtype=float), jp.theta3.size
    t4 = np.asarray(jp.theta4, dtype=float)
    step = 2.0 / max(jp.u.size, 1)
    A, sw = fourier_fit_matrix(t3, top)
    # the series' terms at every sample, once for all orders (Theta4Reference.derivative's
    # own expressions, the columns of a lower order a slice of these)
    ph = np.arange(top + 1) * t3[:, None]
    cos, sin = np.cos(ph), np.sin(ph)
    for lo, hi in _ORDER_BATCHES:
        ks = list(range(lo, top + 1 if hi is None else min(hi, top + 1)))
        if not ks:
            return
        fits = [Theta4Fourier(*fit_fourier_columns(A, sw, t4, k)) for k in ks]
        th4 = np.concatenate([cos[:, :f.order + 1] @ f.reference().cos
                              + sin[:, :f.order + 1] @ f.reference().sin for f in fits])
        xm = pedal_from_theta34(device, np.tile(t3, len(ks)), th4)
        pw = np.hypot(*(xm - np.tile(jp.pedal, (len(ks), 1))).T)
        _u, dist = project_near(path.evaluate, np.ascontiguousarray(xm),
                                np.tile(jp.u, len(ks)), iterations=6, max_step=step,
                                jets=getattr(path, "jets", None))
        pe = np.minimum(dist, pw)
        for i, f in enumerate(fits):
            yield Theta4Fourier(f.a0, f.a, f.b, float(pe[i * m:(i + 1) * m].max()),
                                float(pw[i * m:(i + 1) * m].max()))


def choose_order(
    device: Device,
    path: PathLike,
    tol: float = DEJONG_TOLERANCE,
    *,
    max_order: int = 12,
    joint_path: JointPath | None = None,
    n: int = 720,
) -> tuple[Theta4Fourier, tuple[FourierOrderError, ...]]:
    """Lowest-order model whose path error is within ``tol`` (DeJong 2011, sec. 5.5).

    Parameters
    ----------
    device : Device
    path : PathLike
        Desired pedal path [m].
    tol : float
        Pedal-position tolerance [m] (default 0.33 mm, DeJong's figure).
    max_order : int
        Highest order tried.
    joint_path : JointPath, optional
        Reuse an existing :func:`inverse_path` result.
    n : int
        Samples per cycle if ``joint_path`` is not given.

    Returns
    -------
    model : Theta4Fourier
        The chosen model; if no order up to ``max_order`` meets ``tol``, the
        most accurate one (compare its ``max_path_error`` with ``tol``; an order whose
        error is NaN, its pedal out of the A-frame's reach, is never the most accurate
        while another's is finite).
    table : tuple of FourierOrderError
        Orders 0..``max_order`` (stops early once the error falls below tol / 100).
    """
    if not (isinstance(tol, int | float) and np.isfinite(tol) and tol > 0):
        raise DesignError(f"tol: {tol!r}; expected a positive tolerance [m]", field="tol")
    jp = joint_path if joint_path is not None else inverse_path(device, path, n)
    rows: list[FourierOrderError] = []
    chosen: Theta4Fourier | None = None
    best: Theta4Fourier | None = None
    top = min(int(max_order), (jp.n // 2 - 1) // 2)
    for m in _fitted_orders(device, path, jp, top):
        k = m.order
        rows.append(FourierOrderError(k, 2 * k + 1, m.max_path_error, m.max_pointwise_error))
        # a NaN error (the model's pedal leaves the A-frame's reach somewhere) is worse than
        # any finite one: NaN compares false, and would keep an unassemblable order 0
        if best is None or _worse(best.max_path_error, m.max_path_error):
            best = m
        if chosen is None and m.max_path_error <= tol:
            chosen = m
        if m.max_path_error <= tol / 100.0 and k >= 3:
            break
    assert best is not None
    return (chosen if chosen is not None else best), tuple(rows)
