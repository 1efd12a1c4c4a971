"""Types of the safety supervisor (:mod:`pedalpath.robot.safety.supervisor`): layers, responses,
modes, the limits, the readings, the supervisor's state and its decision (SI)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, TypeVar

from pedalpath.exceptions import DesignError

_T = TypeVar("_T")


class Layer(enum.IntEnum):
    """Safety layers; the integer is the priority (0 first)."""

    ESTOP = 0
    POWER_LOSS = 1
    SENSOR_FAULT = 2
    SENSOR_STALE = 3
    PATH_DEVIATION = 4
    OVERSPEED = 5
    REVERSE = 6
    USER_LEFT = 7
    USER_STOPPED = 8
    OVERLOAD = 9
    ACTUATOR_LIMIT = 10


class Response(enum.IntEnum):
    """What a layer does; larger is more severe (the most severe active one wins)."""

    NONE = 0
    SATURATE = 1
    BRAKE = 2
    LOCK = 3
    CUT_POWER = 4


class Mode(enum.Enum):
    """State of the machine as the supervisor drives it."""

    RUN = "run"  # normal operation (commands possibly saturated)
    BRAKING = "braking"  # category-1 stop: damper at b_max, controller on
    HOLD = "hold"  # holding brakes engaged, power removed (after a category-1 stop)
    UNPOWERED = "unpowered"  # category-0 stop: phase torque off, brakes engaging/engaged


@dataclass(frozen=True, slots=True)
class LayerSpec:
    """One row of the layer table: trigger, threshold (name of a SafetyLimits field), response."""

    layer: Layer
    trigger: str
    threshold: str
    response: Response
    latching: bool


#: The layer table in priority order (module docstring).
LAYER_TABLE: tuple[LayerSpec, ...] = (
    LayerSpec(Layer.ESTOP, "emergency-stop button pressed", "-", Response.CUT_POWER, True),
    LayerSpec(Layer.POWER_LOSS, "supply of the phase motor lost", "-", Response.CUT_POWER, True),
    LayerSpec(Layer.SENSOR_FAULT, "no valid encoder sample for longer than the timeout",
              "sensor_timeout", Response.CUT_POWER, True),
    LayerSpec(Layer.SENSOR_STALE, "an encoder reading unchanged for stale_time while the "
              "motion predicted for it exceeds STALE_ANGLE", "stale_time", Response.CUT_POWER,
              True),
    LayerSpec(Layer.PATH_DEVIATION, "estimated pedal distance from the path above the limit",
              "max_path_error", Response.LOCK, True),
    LayerSpec(Layer.OVERSPEED, "pedal speed or cadence above its limit",
              "max_pedal_speed, max_cadence", Response.BRAKE, True),
    LayerSpec(Layer.REVERSE, "theta3 turning against the set direction faster than the limit",
              "reverse_speed", Response.BRAKE, True),
    LayerSpec(Layer.USER_LEFT, "pedal force below the limit for longer than left_time",
              "min_pedal_force, left_time", Response.BRAKE, True),
    LayerSpec(Layer.USER_STOPPED, "mean user power (EMA over power_window) below the limit",
              "min_user_power, power_window", Response.BRAKE, True),
    LayerSpec(Layer.OVERLOAD, "actuator 4 saturated without a break for longer than the limit",
              "overload_time", Response.LOCK, True),
    LayerSpec(Layer.ACTUATOR_LIMIT, "commanded torque or power beyond the actuator rating",
              "torque_rating_3/4, power_rating_3/4", Response.SATURATE, False),
)
_SPEC = {s.layer: s for s in LAYER_TABLE}
#: SENSOR_STALE trips only where the motion predicted for a frozen encoder over its frozen
#: time exceeds this angle [rad]: 20 counts of a 17-bit encoder (far above 1-count noise or a
#: count held at low speed), a tenth of one 1 kHz sample's travel of a crank at 90 rpm.
STALE_ANGLE = 1.0e-3
#: Largest ratio of crank rates the path coupling may map from the live encoder to the
#: frozen one (``|d theta_i / d theta_j|``); near ``f' = +-1`` the ratio grows without
#: bound and a single count of the live encoder would predict a large motion.
STALE_COUPLING_MAX = 4.0


def _check(name: str, v: float, lo: float = 0.0, strict: bool = True) -> None:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ok = ok and (v > lo if strict else v >= lo)
    if not ok:
        op = ">" if strict else ">="
        raise DesignError(f"safety.{name}: {v!r}; expected a finite number {op} {lo:g}",
                          field=f"safety.{name}")


@dataclass(frozen=True, slots=True)
class SafetyLimits:
    """Ratings, thresholds and brake data of the supervisor (all SI).

    Parameters
    ----------
    torque_rating_4, power_rating_4 : float
        Phase actuator on 4: peak torque [N m] and power [W] (DeJong sec. 6.2: a 470 W motor).
    torque_rating_3, power_rating_3 : float
        The active (controller) part on 3 [N m], [W] (DeJong sec. 6.2: a 750 W actuator).
    damping_max : float
        ``b_max`` of the eddy-current damper on 3 [N m s]; time constant ``I3 / b_max``.
    hold_torque_3, hold_torque_4 : float
        Spring-applied holding brakes on 3 and 4 [N m].
    brake_delay : float
        Engagement time of the spring-applied brakes after their coils are released [s]
        (10 ms: a fast-engaging brake; 0 models a self-locking phase drive).
    hold_speed : float
        |theta3'| below which a powered stop engages the holding brakes [rad/s].
    max_path_error : float
        PATH_DEVIATION trip: estimated pedal distance from the commanded path [m].
    max_pedal_speed : float
        OVERSPEED trip on the pedal speed [m/s].
    max_cadence : float
        OVERSPEED trip on |theta3'| [rad/s].
    reverse_speed : float
        REVERSE trip: theta3' against the direction [rad/s].
    min_pedal_force, left_time : float
        USER_LEFT trip: |F| below [N] for longer than [s].
    min_user_power, power_window : float
        USER_STOPPED trip [W]: with theta3 in the readings, the user's mean power over the
        last complete turn of theta3 (armed after the first turn; a turn that lasts longer
        than ``max(power_window, 2 x the last one)`` is judged on its mean so far), which
        has no ripple for a user who repeats the same stride (DeJong sec. 6.1: "perfectly
        repetitive users"); without theta3, the power averaged with time constant
        ``power_window`` [s], armed once ``power_window`` has elapsed.
    sensor_timeout : float
        SENSOR_FAULT trip: longest tolerated absence of valid encoder samples [s] (a
        dropout the interface flags, ``Reading.sensor_ok`` false; an unflagged, frozen
        reading is SENSOR_STALE's).
    stale_time : float
        SENSOR_STALE trip: longest time an encoder reading may stay unchanged [s] while
        the motion predicted for it (its last measured rate integrated, or the other
        encoder's motion mapped by the path coupling) exceeds :data:`STALE_ANGLE`; 5 ms is
        five samples at 1 kHz and more than one at 250 Hz, so one repeated frame never trips.
    overload_time : float
        OVERLOAD trip: actuator 4 saturated without a break for longer than this [s]
        (the user overpowers the phase actuator; lock the phase before the pedal leaves
        the path).
    direction : int
        Normal sense of rotation of theta3 (+1 / -1).
    """

    torque_rating_4: float = 600.0
    power_rating_4: float = 470.0
    torque_rating_3: float = 150.0
    power_rating_3: float = 750.0
    damping_max: float = 25.0
    hold_torque_3: float = 400.0
    hold_torque_4: float = 900.0
    brake_delay: float = 0.01
    hold_speed: float = 0.5
    max_path_error: float = 0.006
    max_pedal_speed: float = 3.0
    max_cadence: float = 130.0 * math.pi / 30.0
    reverse_speed: float = 0.5
    min_pedal_force: float = 20.0
    left_time: float = 0.25
    min_user_power: float = 15.0
    power_window: float = 1.0
    sensor_timeout: float = 0.05
    overload_time: float = 0.01
    direction: int = 1
    stale_time: float = 0.005

    def __post_init__(self) -> None:
        for name in ("torque_rating_4", "power_rating_4", "torque_rating_3", "power_rating_3",
                     "damping_max", "hold_torque_3", "hold_torque_4", "hold_speed",
                     "max_path_error", "max_pedal_speed", "max_cadence", "reverse_speed",
                     "power_window", "sensor_timeout", "overload_time", "stale_time"):
            _check(name, getattr(self, name))
        for name in ("brake_delay", "min_pedal_force", "left_time", "min_user_power"):
            _check(name, getattr(self, name), strict=False)
        if self.direction not in (1, -1):
            raise DesignError(f"safety.direction: {self.direction!r}; expected +1 or -1",
                              field="safety.direction")

    def time_constant(self, flywheel_inertia: float) -> float:
        """``I3 / b_max`` [s]: the flywheel's braking time constant at maximum damping."""
        return flywheel_inertia / self.damping_max


@dataclass(frozen=True, slots=True)
class Reading:
    """What the supervisor sees at one sample (measured values, SI).

    Attributes
    ----------
    t : float
        Time [s].
    omega3 : float
        theta3 rate from the encoders [rad/s].
    path_error : float
        Estimated pedal distance from the commanded path [m].
    pedal_speed : float
        |pedal velocity| [m/s].
    pedal_force : float
        |pedal force| from the pedal load cell [N].
    user_power : float
        Pedal force . pedal velocity [W].
    sensor_ok : bool
        A valid encoder sample arrived.
    theta3 : float
        theta3 from the encoders [rad] (NaN: not given; USER_STOPPED then uses the EMA).
    power_ok : bool
        The phase motor's supply is present.
    estop : bool
        The emergency-stop button is pressed.
    encoders : (float, float)
        The theta1, theta2 encoder readings as they arrived [rad] (NaN: not given; no
        SENSOR_STALE check).
    coupling : float
        ``d theta1 / d theta2`` along the commanded path at the measured theta3,
        ``(1 + f') / (1 - f')`` (DeJong eq. (1)); NaN: not given.
    """

    t: float
    omega3: float
    path_error: float
    pedal_speed: float
    pedal_force: float
    user_power: float
    sensor_ok: bool = True
    power_ok: bool = True
    estop: bool = False
    theta3: float = math.nan
    encoders: tuple[float, float] = (math.nan, math.nan)
    coupling: float = math.nan


@dataclass(frozen=True, slots=True)
class SupervisorState:
    """Memory of the supervisor (immutable; :func:`supervise` returns the next one).

    Attributes
    ----------
    mode : Mode
    tripped : tuple of Layer
        Latched layers, in the order they tripped.
    trip_times : tuple of float
        When each latched layer tripped [s].
    stop_time : float
        When the current stop began [s] (NaN while running).
    cut_time : float
        When power was cut or the brake coils released [s] (NaN if not).
    power_ema : float
        Exponential moving average of the user power [W].
    t0 : float
        Time of the first sample [s].
    last_force_time : float
        Last time the pedal force was above ``min_pedal_force`` [s].
    last_sensor_time : float
        Time of the last valid encoder sample [s].
    saturations : int
        Samples at which ACTUATOR_LIMIT clipped a command.
    saturated_since : float
        Start of the current unbroken saturation of actuator 4 [s] (NaN: not saturated).
    cycle_power : float
        User's mean power over the last complete turn of theta3 [W] (NaN: none yet).
    encoder_memory : tuple of 8 float
        Per encoder (theta1, theta2): the last reading [rad], when it last changed [s],
        its mean rate between its last two changes [rad/s] and the other encoder's reading
        when it last changed [rad] (NaN: no reading yet).
    """

    mode: Mode = Mode.RUN
    tripped: tuple[Layer, ...] = ()
    trip_times: tuple[float, ...] = ()
    stop_time: float = math.nan
    cut_time: float = math.nan
    power_ema: float = math.nan
    t0: float = math.nan
    last_force_time: float = math.nan
    last_sensor_time: float = math.nan
    saturations: int = 0
    saturated_since: float = math.nan
    cycle_power: float = math.nan
    encoder_memory: tuple[float, ...] = (math.nan,) * 8
    _ema_t: float = field(default=math.nan, repr=False)
    _cyc: tuple[float, float, float, float, float] = field(
        default=(math.nan, math.nan, 0.0, math.nan, math.nan), repr=False)

    @property
    def response(self) -> Response:
        """The most severe latched response."""
        return max((_SPEC[lay].response for lay in self.tripped), default=Response.NONE)

    @property
    def first_trip(self) -> Layer | None:
        """The layer that tripped first (None while running)."""
        return self.tripped[0] if self.tripped else None


@dataclass(frozen=True, slots=True)
class Decision:
    """The supervisor's commands for the next sample period.

    Attributes
    ----------
    tau3, tau4 : float
        Controller torques allowed on 3 and 4 [N m] (saturated; 0 when unpowered or held).
    damping : float
        Damper coefficient on 3 [N m s] (nominal, or ``b_max`` in a stop).
    brake3, brake4 : bool
        Holding brakes on 3 and 4 engaged.
    mode : Mode
    active : tuple of Layer
        Layers whose trigger holds at this sample (latched or not).
    saturated : bool
        ACTUATOR_LIMIT clipped the command at this sample.
    """

    tau3: float
    tau4: float
    damping: float
    brake3: bool
    brake4: bool
    mode: Mode
    active: tuple[Layer, ...]
    saturated: bool


def evolve(obj: _T, **changes: Any) -> _T:
    """A copy of the frozen slots dataclass ``obj`` with ``changes`` applied.

    ``dataclasses.replace`` without its per-call field introspection and ``__init__``
    (the supervisor makes several per control sample: 500,000 calls, 7.5 of 18 s of a fault
    job, went to ``replace``).  Only for classes without ``__post_init__`` (:class:`Reading`,
    :class:`SupervisorState`); an unknown name raises ``TypeError`` as ``replace`` does.

    Parameters
    ----------
    obj : frozen slots dataclass
        The instance to copy.
    **changes
        New values of some of its fields.

    Returns
    -------
    same type as ``obj``
        The copy.
    """
    cls = type(obj)
    names = cls.__slots__  # type: ignore[attr-defined]
    for k in changes:
        if k not in names:
            raise TypeError(f"{cls.__name__} has no field {k!r}")
    new = object.__new__(cls)
    for name in names:
        object.__setattr__(new, name, changes[name] if name in changes else getattr(obj, name))
    return new
