"""Inputs of the fault scenarios: the case, the scenario and the pass bounds (SI).

:class:`FaultCase` (a device ready for fault simulation), :class:`Scenario` (events,
sensing, expected trips) and :class:`FaultBounds` (pass criteria, each with its reason),
used by :mod:`pedalpath.robot.safety.faultsim` and :mod:`pedalpath.robot.safety.faults` (DeJong,
Colgate & Peshkin 2011, sec. 3.9, 5.5, 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from pedalpath.robot.dynamics import model as dyn
from pedalpath.robot.dynamics.control import PathController, Theta4Reference
from pedalpath.robot.dynamics.user import UserForce
from pedalpath.robot.mechanism.device import Device
from pedalpath.robot.safety.supervisor_types import Layer, SafetyLimits

#: Foot length on the pedal when ``[safety]`` states none [m]: an adult shoe (EU 41-42).
FOOT_LENGTH = 0.26


@dataclass(frozen=True)
class FaultBounds:
    """Pass criteria of the fault scenarios (SI).

    Parameters
    ----------
    path_error : float
        Largest pedal distance from the desired path while powered [m].
    unpowered_path_error : float
        Largest pedal distance from the desired path after power is cut [m] (the phase
        is then held by its brake, so the pedal follows a constant-phase loop).  Unless
        stated (``"unpowered_path_error"`` in ``stated``), a :class:`FaultCase` replaces it by
        :func:`derive_unpowered_bound` of its own design.
    standstill_time : float
        Longest time from a stop trigger to standstill [s].
    standstill_speed : float
        |theta3'| below which the flywheel counts as stopped [rad/s].
    balance : float
        Largest relative residual of the energy books [-].
    stale_travel : float
        Longest pedal travel from the start of a stale-encoder fault to its detection [m].
        Unless stated, a :class:`FaultCase` replaces it by ``max_pedal_speed x stale_time``
        of its limits: the farthest the pedal can move, below the OVERSPEED trip, in the
        time SENSOR_STALE promises to catch a frozen encoder.
    foot_length : float
        Length of the foot on the pedal [m]: it caps the derived ``unpowered_path_error``.
    stated : frozenset of str
        The bounds the design file states (the rest are defaults or derived).
    derived : tuple of (str, str)
        The bounds derived from the design and how (empty while none is).
    """

    path_error: float = 0.010
    unpowered_path_error: float = 0.05
    standstill_time: float = 4.0
    standstill_speed: float = 0.05
    balance: float = 1e-6
    stale_travel: float = 0.010
    foot_length: float = FOOT_LENGTH
    stated: frozenset[str] = frozenset()
    derived: tuple[tuple[str, str], ...] = ()

    #: Where each bound comes from (none is taken from a standard; they are pedalpath's
    #: design rules, stated so they can be argued with).
    REASONS: ClassVar[dict[str, str]] = {
        "path_error": "design rule: 5 x DeJong's simulated accuracy (sec. 6.2: under 2 mm), "
                      "an error a user does not feel as a change of path",
        "unpowered_path_error": "design rule: half the width of a foot (~10 cm), so the foot "
                                "stays on a pedal that follows a constant-phase loop",
        "standstill_time": "design rule: about one flywheel time constant I3/b (2.9 s for "
                           "DeJong's 10 kg m^2 and 3.5 N m s, sec. 6.2) plus the brake delay, "
                           "rounded up",
        "standstill_speed": "numerical: 0.05 rad/s = 0.5 rpm counts as standing still",
        "balance": "numerical: RK4 truncation at the chosen rate (an unbooked force leaves "
                   "a residual of order 1)",
        "stale_travel": "design rule: the pedal may travel no farther before a frozen encoder "
                        "is caught than it can at the OVERSPEED limit in stale_time",
    }
    #: The ``[safety]`` key of each bound.
    KEYS: ClassVar[dict[str, str]] = {
        "path_error": "path_error_bound_mm", "unpowered_path_error":
        "unpowered_path_error_bound_mm", "standstill_time": "standstill_time_s",
        "standstill_speed": "-", "balance": "balance_tol",
        "stale_travel": "stale_travel_bound_mm",
    }

    def sources(self) -> dict[str, str]:
        """Where each bound comes from: stated in ``[safety]`` (the key), derived (how) or
        the default rule (:data:`REASONS`)."""
        out = {}
        how = dict(self.derived)
        for name in self.KEYS:
            if name in self.stated:
                out[name] = f"stated in [safety] as {self.KEYS[name]}"
            elif name in how:
                out[name] = "derived: " + how[name]
            else:
                out[name] = "default: " + self.REASONS[name]
        return out


def derive_unpowered_bound(device: Device, reference: Theta4Reference, desired_path: Any,
                           limits: SafetyLimits, theta4_inertia: float | None = None,
                           foot_length: float = FOOT_LENGTH, n_cuts: int = 72,
                           n_loop: int = 720) -> tuple[float, str]:
    """The bound on the pedal's drift from the path after a power cut, from the design [m].

    DeJong Figs. 7-8: with the phase actuator unpowered and its brake engaged the
    differential holds ``theta1 - theta2`` constant, so the pedal can only move along the
    constant-phase loop through the point where power was lost, however long the flywheel
    turns on.  The phase is free for ``brake_delay`` until its brake engages, pushed by the
    torque the phase drive no longer gives (at most ``torque_rating_4``) on the smallest
    effective theta4 inertia ``theta4_inertia``: it slips by up to
    ``delta = T4 t_d^2 / (2 m4)`` off ``f(theta3)`` (none where the inertia is not given).
    The bound is the farthest any point of the constant-phase loops of phase
    ``2 (f(theta3_c) +- delta)`` lies from the desired path (the commanded one if None),
    over cut points ``theta3_c`` all round the cycle (the power-loss scenario scans the
    whole cycle for its worst moment), capped at ``foot_length``.

    Why this rule: it does not lean on how fast the brakes stop the flywheel (brakes wear, a
    user keeps pushing): what it checks is the safety function itself, that the locked
    phase keeps the pedal on the loops the mechanism allows.  A tall path has loops that
    stray farther and is judged against them; where the loops stray farther than a foot's
    length, the foot is the limit (a pedal that moves a foot's length from where the user
    expects it is a fall, whatever the geometry says) and the brakes must stop the
    flywheel before that.  Beyond the paper.

    Parameters
    ----------
    device : Device
        The mechanism.
    reference : Theta4Reference
        The commanded path ``theta4 = f(theta3)``.
    desired_path : PathLike or None
        The desired path (``evaluate(u)``, period 1) [m]; None: the commanded one.
    limits : SafetyLimits
        ``brake_delay`` and ``torque_rating_4``.
    theta4_inertia : float, optional
        Smallest effective theta4 inertia along the path [kg m^2].
    foot_length : float
        The cap [m].
    n_cuts, n_loop : int
        Cut points and samples per loop.

    Returns
    -------
    (bound, how)
        The bound [m] and a sentence saying how it was found.
    """
    from scipy.spatial import cKDTree

    p = dyn.pack_device(device)
    th3 = 2.0 * math.pi * np.arange(n_cuts) / n_cuts
    f = np.asarray(reference.evaluate(th3), dtype=float)
    slip = 0.0
    if theta4_inertia is not None and theta4_inertia > 0.0:
        slip = limits.torque_rating_4 * limits.brake_delay ** 2 / (2.0 * theta4_inertia)
    if desired_path is not None:
        P = np.asarray(desired_path.evaluate(np.linspace(0.0, 1.0, 4001)), dtype=float)
    else:
        t = np.linspace(0.0, 2.0 * math.pi, 4001)
        ft = np.asarray(reference.evaluate(t), dtype=float)
        P = np.asarray(dyn.pedal_xz(p, np.stack([t + ft, t - ft], axis=-1)), dtype=float)
    loop = 2.0 * math.pi * np.arange(n_loop) / n_loop
    ph = (f[:, None] + slip * np.array([-1.0, -0.5, 0.0, 0.5, 1.0])[None, :])[:, :, None]
    t3, ph = np.broadcast_arrays(loop[None, None, :], ph)
    pts = np.asarray(dyn.pedal_xz(p, np.stack([t3 + ph, t3 - ph], axis=-1)),
                     dtype=float).reshape(-1, 2)  # DeJong eq. (1) inverted
    pts = pts[np.all(np.isfinite(pts), axis=1)]  # poses the A-frame cannot close: none
    worst = float(np.max(cKDTree(P).query(pts)[0])) if pts.size else 0.0
    how = (f"farthest point from the path of the constant-phase loops through {n_cuts} cut "
           f"points round the cycle, phase within {slip:.3f} rad of the path (free for "
           f"{limits.brake_delay * 1e3:.0f} ms before its brake): {worst * 1e3:.1f} mm")
    if worst > foot_length:
        return foot_length, how + f", capped at the {foot_length * 1e3:.0f} mm foot"
    return worst, how


@dataclass(frozen=True)
class FaultCase:
    """A device ready for fault simulation (all SI).

    Attributes
    ----------
    device : Device
    reference : Theta4Reference
        Commanded path ``theta4 = f(theta3)`` [rad].
    users : dict[str, UserForce]
        Pedal forces by name: "nominal", "double", "static" (standing, not pushing),
        "none" (left the pedal), "reverse" (pedalling backwards).
    controller : PathController
    limits : SafetyLimits
    bounds : FaultBounds
    desired_path : object or None
        Desired pedal path (``evaluate(u)``, period 1) for the path error [m].
    direction : int
    initial_cadence : float
        [rad/s].
    rate : float
        RK4 steps per second [Hz] (a multiple of every control rate used).
    gravity : float
        [m/s^2].
    feedforward : bool
        Add the pedal load cell's force, mapped by ``J^T`` and projected on the path
        normal with the opposite sign, to the PD torque of DeJong eq. (5) (pedalpath's
        addition; the USER_LEFT layer needs the load cell anyway).
    gain_rate : float
        The design's controller rate [Hz] (``[controller] sample_rate_hz``, default 1 kHz):
        the rate of the probe runs and of every scenario that names no rate of its own.
        The gains K, B are the design's at every rate
        (:func:`pedalpath.robot.safety.faultsim.sampled_gains`).
    theta3_start : float
        Initial theta3 [rad] (e.g. ``JointPath.theta3[0]``).
    theta4_inertia : float or None
        Smallest effective inertia the path controller drives along the path [kg m^2]
        (:func:`pedalpath.robot.dynamics.stability.effective_inertia`).  None: not known.
    rate_note : str
        Why ``rate`` differs from the one asked for (:func:`fault_rate`; "" if not).
    lowest_stable_rate : float
        Lowest control rate [Hz] at which the sampled loop of the design's gains is stable
        along the path at the initial cadence
        (:func:`pedalpath.robot.dynamics.stability.lowest_stable_rate`; NaN: not computed).
    """

    def __post_init__(self) -> None:
        """Derive the bounds this design does not state (:class:`FaultBounds`)."""
        b, lim = self.bounds, self.limits
        new: dict[str, Any] = {}
        how: list[tuple[str, str]] = []
        if "unpowered_path_error" not in b.stated:
            v, txt = derive_unpowered_bound(self.device, self.reference, self.desired_path,
                                            lim, self.theta4_inertia, b.foot_length)
            new["unpowered_path_error"] = v
            how.append(("unpowered_path_error", txt))
        if "stale_travel" not in b.stated:
            new["stale_travel"] = lim.max_pedal_speed * lim.stale_time
            how.append(("stale_travel", f"max_pedal_speed {lim.max_pedal_speed:.3g} m/s x "
                        f"stale_time {lim.stale_time * 1e3:.3g} ms"))
        if new:
            object.__setattr__(self, "bounds", replace(b, derived=tuple(how), **new))

    device: Device
    reference: Theta4Reference
    users: dict[str, UserForce]
    controller: PathController
    limits: SafetyLimits
    bounds: FaultBounds = field(default_factory=FaultBounds)
    desired_path: Any = None
    direction: int = 1
    initial_cadence: float = 9.42
    rate: float = 2000.0
    gravity: float = dyn.GRAVITY
    feedforward: bool = True
    gain_rate: float = 1000.0
    theta3_start: float = 0.0
    theta4_inertia: float | None = None
    rate_note: str = ""
    lowest_stable_rate: float = math.nan


@dataclass(frozen=True)
class Scenario:
    """One fault scenario: events, sensing and the criteria it must meet.

    Attributes
    ----------
    name, description : str
    duration : float
        Simulated time [s].
    user_events : tuple of (float, str)
        ``(time [s], user name)`` switches of the pedal force (``FaultCase.users``).
    estop_time, power_loss_time : float or None
        When the stop button is pressed / the phase motor loses power [s].
    dropout : (float, float) or None
        Encoder dropout ``(start, length)`` [s]: both readings frozen at their last values,
        unflagged (a stale sensor; the supervisor's SENSOR_STALE layer).
    control_rate : float
        Controller and supervisor sample rate [Hz].
    encoder_counts : int or None
        Counts per revolution of the theta1/theta2 encoders (None: exact).
    encoder_noise : float
        Standard deviation of the angle noise before quantization [rad].
    limits : SafetyLimits or None
        Replaces the case's limits (e.g. a lower torque rating).
    expect_trip : tuple of Layer
        One of these layers must trip (empty: no stop may trip).
    must_stop : bool
        The run must end at standstill within ``FaultBounds.standstill_time``.
    """

    name: str
    description: str
    duration: float
    user_events: tuple[tuple[float, str], ...] = ()
    estop_time: float | None = None
    power_loss_time: float | None = None
    dropout: tuple[float, float] | None = None
    control_rate: float = 1000.0
    encoder_counts: int | None = None
    encoder_noise: float = 0.0
    limits: SafetyLimits | None = None
    expect_trip: tuple[Layer, ...] = ()
    must_stop: bool = False
