"""Inputs of the fault scenarios: the case, the scenario and the pass bounds (SI).

:class:`FaultCase` (a device ready for fault simulation), :class:`Scenario` (events,
sensing, expected trips) and :class:`FaultBounds` (pass criteria, each with its reason),
used by :mod:`pedalpath.robot.safety.faultsim` and :mod:`pedalpath.robot.safety.faults` (DeJong,
Colgate & Peshkin 2011, sec. 3.9, 5.5, 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from pedalpath.robot.dynamics import model as dyn
from pedalpath.robot.dynamics.control import PathController, Theta4Reference
from pedalpath.robot.dynamics.user import UserForce
from pedalpath.robot.mechanism.device import Device
from pedalpath.robot.safety.supervisor_types import Layer, SafetyLimits


@dataclass(frozen=True)
class FaultBounds:
    """Pass criteria of the fault scenarios (SI).

    Parameters
    ----------
    path_error : float
        Largest pedal distance from the desired path while powered [m].
    unpowered_path_error : float
        Largest pedal distance from the desired path after power is cut [m] (the phase
        is then held by its brake, so the pedal follows a constant-phase loop).
    standstill_time : float
        Longest time from a stop trigger to standstill [s].
    standstill_speed : float
        |theta3'| below which the flywheel counts as stopped [rad/s].
    balance : float
        Largest relative residual of the energy books [-].
    """

    path_error: float = 0.010
    unpowered_path_error: float = 0.05
    standstill_time: float = 4.0
    standstill_speed: float = 0.05
    balance: float = 1e-6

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
    }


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
        Encoder dropout ``(start, length)`` [s].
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
