r"""Safety supervisor of the cyclic robot: layered checks, responses, priority and latching.

DeJong, Colgate & Peshkin (2011), sec. 3.9: "the most important attribute of haptic
lower-limb exercise robots is that of user safety ... exercise robots should be as passive
as possible, with several layers of safety checks implemented."  The paper leaves the
layers unspecified; pedalpath designs them after the practice of ISO 20957 (stationary
training equipment), IEC 80601-2-78 (rehabilitation robots), ISO 13850 (emergency stop)
and IEC 60204-1 (stop categories):

* an emergency stop overrides every other function and cuts motor power (stop
  category 0), nothing restarts by itself (every stop *latches* until :func:`reset`);
* a machine that keeps moving after power loss needs a brake: a 10 kg m^2 flywheel at
  90 rpm holds ``I3 w^2 / 2 = 444 J`` (DESIGN.md).

The braking hardware assumed (all fail-safe, :class:`SafetyLimits`):

* on shaft 3 the damper of DeJong sec. 5.3 is an eddy-current brake whose permanent
  magnets can be moved to their maximum, ``b_max`` (the flywheel time constant
  ``I3 / b_max``), plus a spring-applied holding brake of torque ``hold_torque_3``;
* on shaft 4 the phase motor carries a spring-applied holding brake of torque
  ``hold_torque_4`` (released while powered, as on every servo axis);
* the holding brakes engage ``brake_delay`` after power is cut (spring engagement time),
  or, in a powered stop, once ``|theta3'| < hold_speed``.

The layers (:class:`Layer`, ordered by priority; :data:`LAYER_TABLE` gives trigger,
threshold and response of each)::

    priority  layer            trigger                                     response
    0         ESTOP            stop button pressed                         CUT_POWER
    1         POWER_LOSS       supply to the phase motor lost              CUT_POWER
    2         SENSOR_FAULT     encoder data missing > sensor_timeout       CUT_POWER
    3         PATH_DEVIATION   pedal off the path > max_path_error         LOCK
    4         OVERSPEED        pedal speed > max_pedal_speed or
                               cadence > max_cadence                       BRAKE
    5         REVERSE          theta3' against the direction > reverse_speed BRAKE
    6         USER_LEFT        |pedal force| < min_pedal_force for left_time BRAKE
    7         USER_STOPPED     user power (EMA, power_window) < min_user_power BRAKE
    8         OVERLOAD         actuator 4 saturated for > overload_time    LOCK
    9         ACTUATOR_LIMIT   command beyond the torque / power rating    SATURATE

Responses (:class:`Response`, by severity): ``SATURATE`` clips the actuator commands to
their ratings (every sample, not latched); ``BRAKE`` is a category-1 stop: the damper goes
to ``b_max`` while the path controller keeps the pedal on its path, then the holding
brakes engage below ``hold_speed`` (``HOLD``) and power is removed; ``LOCK`` releases
the holding brakes' coils at once (they engage ``brake_delay`` later and lock the phase:
the mechanism becomes a one-degree-of-freedom constant-phase linkage, which assembles for
every phase the path uses on the shipped designs; the scenarios check it) while the
saturated controller and the damper at ``b_max`` act until then; ``CUT_POWER`` is a
category-0 stop: the phase torque is zero at once, the damper at ``b_max`` (the magnets
need no power) and both holding brakes engage after ``brake_delay``.  The most severe
active response wins; ``ACTUATOR_LIMIT`` saturation applies under every response.

Everything is SI: torques [N m], powers [W], speeds [rad/s] or [m/s], times [s].

References
----------
.. [1] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A Cyclic Robot for Lower Limb
   Exercise", J. Mech. Des. 133(8), 081004 (2011), doi:10.1115/1.4004648, sec. 3.9, 5.3.
.. [2] ISO 13850:2015, Safety of machinery - Emergency stop function.
.. [3] IEC 60204-1:2016, Safety of machinery - Electrical equipment, 9.2.2 stop categories.
.. [4] ISO 20957-1:2013, Stationary training equipment - General safety requirements.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

from pedalpath.exceptions import DesignError

__all__ = [
    "LAYER_TABLE",
    "Decision",
    "Layer",
    "LayerSpec",
    "Mode",
    "Reading",
    "Response",
    "SafetyLimits",
    "SupervisorState",
    "initial_state",
    "reset",
    "saturate",
    "supervise",
]


class Layer(enum.IntEnum):
    """Safety layers; the integer is the priority (0 first)."""

    ESTOP = 0
    POWER_LOSS = 1
    SENSOR_FAULT = 2
    PATH_DEVIATION = 3
    OVERSPEED = 4
    REVERSE = 5
    USER_LEFT = 6
    USER_STOPPED = 7
    OVERLOAD = 8
    ACTUATOR_LIMIT = 9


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
        USER_STOPPED trip: user power, averaged with time constant ``power_window`` [s],
        below [W]; armed once ``power_window`` has elapsed.
    sensor_timeout : float
        SENSOR_FAULT trip: longest tolerated encoder dropout [s] (the controller
        extrapolates through shorter dropouts).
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

    def __post_init__(self) -> None:
        for name in ("torque_rating_4", "power_rating_4", "torque_rating_3", "power_rating_3",
                     "damping_max", "hold_torque_3", "hold_torque_4", "hold_speed",
                     "max_path_error", "max_pedal_speed", "max_cadence", "reverse_speed",
                     "power_window", "sensor_timeout", "overload_time"):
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
    power_ok : bool
        The phase motor's supply is present.
    estop : bool
        The emergency-stop button is pressed.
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
    _ema_t: float = field(default=math.nan, repr=False)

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


def initial_state() -> SupervisorState:
    """A fresh, running supervisor."""
    return SupervisorState()


def saturate(limits: SafetyLimits, tau3: float, tau4: float, omega3: float,
             omega4: float) -> tuple[float, float, bool]:
    """Clip the actuator torques to their torque and power ratings.

    ``|tau_i| <= torque_rating_i`` and ``|tau_i omega_i| <= power_rating_i`` (the power
    limit of a drive, DeJong sec. 6.2 sizes the actuators by peak power, eq. (6)).

    Returns
    -------
    (tau3, tau4, clipped)
        Torques [N m] and whether any was clipped.
    """
    out = []
    clipped = False
    for tau, om, tr, pr in ((tau3, omega3, limits.torque_rating_3, limits.power_rating_3),
                            (tau4, omega4, limits.torque_rating_4, limits.power_rating_4)):
        lim = tr
        if abs(om) > 0.0:
            lim = min(lim, pr / abs(om))  # |P| = |tau omega| <= rating, DeJong eq. (6)
        if abs(tau) > lim:
            clipped = True
            tau = math.copysign(lim, tau)
        out.append(tau)
    return out[0], out[1], clipped


def _triggers(limits: SafetyLimits, s: SupervisorState, r: Reading) -> list[Layer]:
    act: list[Layer] = []
    if r.estop:
        act.append(Layer.ESTOP)
    if not r.power_ok:
        act.append(Layer.POWER_LOSS)
    if r.t - s.last_sensor_time > limits.sensor_timeout:
        act.append(Layer.SENSOR_FAULT)
    if r.sensor_ok:
        if r.path_error > limits.max_path_error:
            act.append(Layer.PATH_DEVIATION)
        if r.pedal_speed > limits.max_pedal_speed or abs(r.omega3) > limits.max_cadence:
            act.append(Layer.OVERSPEED)
        if limits.direction * r.omega3 < -limits.reverse_speed:
            act.append(Layer.REVERSE)
    if r.t - s.last_force_time > limits.left_time:
        act.append(Layer.USER_LEFT)
    if r.t - s.t0 >= limits.power_window and s.power_ema < limits.min_user_power:
        act.append(Layer.USER_STOPPED)
    if r.t - s.saturated_since > limits.overload_time:
        act.append(Layer.OVERLOAD)
    return act


def supervise(limits: SafetyLimits, state: SupervisorState, reading: Reading,
              tau3: float, tau4: float, omega4: float,
              nominal_damping: float) -> tuple[Decision, SupervisorState]:
    """One supervisor sample: check every layer, latch stops, command the actuators.

    Parameters
    ----------
    limits : SafetyLimits
    state : SupervisorState
        From the previous sample (:func:`initial_state` at the start).
    reading : Reading
        Measurements at this sample.
    tau3, tau4 : float
        Torques the path controller asks for (DeJong eq. (5), projected) [N m].
    omega4 : float
        theta4 rate from the encoders [rad/s] (for the power limit).
    nominal_damping : float
        The damper setting in normal operation [N m s] (DeJong sec. 6.2: 3.5).

    Returns
    -------
    (Decision, SupervisorState)
    """
    r = reading
    s = state
    if math.isnan(s.t0):
        s = replace(s, t0=r.t, last_force_time=r.t, last_sensor_time=r.t,
                    power_ema=r.user_power, _ema_t=r.t)
    # memories (the EMA integrates the user power with time constant power_window)
    dt = r.t - s._ema_t
    a = 1.0 - math.exp(-dt / limits.power_window) if dt > 0 else 0.0
    ema = s.power_ema + a * (r.user_power - s.power_ema)
    s = replace(s, power_ema=ema, _ema_t=r.t,
                last_force_time=r.t if r.pedal_force >= limits.min_pedal_force
                else s.last_force_time,
                last_sensor_time=r.t if r.sensor_ok else s.last_sensor_time)
    _u3, _u4, _clip = saturate(limits, tau3, tau4, r.omega3, omega4)
    four = abs(_u4 - tau4) > 0.0
    if s.mode is Mode.RUN:
        since = (s.saturated_since if not math.isnan(s.saturated_since) else r.t) if four \
            else math.nan
        s = replace(s, saturated_since=since)
    active = _triggers(limits, s, r)
    # latch every stop trigger (nothing restarts by itself; ISO 13850)
    new = [lay for lay in active if _SPEC[lay].latching and lay not in s.tripped]
    if new:
        s = replace(s, tripped=s.tripped + tuple(new), trip_times=s.trip_times
                    + tuple(r.t for _ in new))
    resp = s.response
    if resp >= Response.BRAKE and math.isnan(s.stop_time):
        s = replace(s, stop_time=r.t)
    if resp == Response.CUT_POWER:
        if math.isnan(s.cut_time):
            s = replace(s, cut_time=r.t)
        engaged = r.t - s.cut_time >= limits.brake_delay - 1e-9  # spring-applied brakes
        dec = Decision(0.0, 0.0, limits.damping_max, engaged, engaged, Mode.UNPOWERED,
                       tuple(active), False)
        return dec, replace(s, mode=Mode.UNPOWERED)
    if resp == Response.LOCK:
        if math.isnan(s.cut_time):
            s = replace(s, cut_time=r.t)  # brake coils released now
        if r.t - s.cut_time >= limits.brake_delay - 1e-9:
            dec = Decision(0.0, 0.0, limits.damping_max, True, True, Mode.HOLD, tuple(active),
                           False)
            return dec, replace(s, mode=Mode.HOLD)
        t3, t4, clip = saturate(limits, tau3, tau4, r.omega3, omega4)
        dec = Decision(t3, t4, limits.damping_max, False, False, Mode.BRAKING, tuple(active),
                       clip)
        return dec, replace(s, mode=Mode.BRAKING, saturations=s.saturations + int(clip))
    if resp == Response.BRAKE:
        if s.mode is Mode.HOLD or abs(r.omega3) < limits.hold_speed:
            dec = Decision(0.0, 0.0, limits.damping_max, True, True, Mode.HOLD, tuple(active),
                           False)
            return dec, replace(s, mode=Mode.HOLD)
        t3, t4, clip = saturate(limits, tau3, tau4, r.omega3, omega4)
        dec = Decision(t3, t4, limits.damping_max, False, False, Mode.BRAKING, tuple(active),
                       clip)
        return dec, replace(s, mode=Mode.BRAKING, saturations=s.saturations + int(clip))
    t3, t4, clip = saturate(limits, tau3, tau4, r.omega3, omega4)
    if clip and Layer.ACTUATOR_LIMIT not in active:
        active.append(Layer.ACTUATOR_LIMIT)
    dec = Decision(t3, t4, nominal_damping, False, False, Mode.RUN, tuple(active), clip)
    return dec, replace(s, mode=Mode.RUN, saturations=s.saturations + int(clip))


def reset(state: SupervisorState, reading: Reading, limits: SafetyLimits) -> SupervisorState:
    """Clear the latched stops: only at standstill, with power, sensors and no e-stop.

    A reset is a deliberate act of the operator (ISO 13850 4.1.4: resetting the stop
    command must not by itself restart the machine): the returned state is RUN with
    its memories re-armed at ``reading.t``.

    Raises
    ------
    DesignError
        If the machine is not at standstill (``|theta3'| >= hold_speed``), power or the
        sensors are missing, or the emergency-stop button is still pressed.
    """
    if reading.estop or not reading.power_ok or not reading.sensor_ok:
        raise DesignError("reset: the emergency stop is pressed, power is off or the encoders "
                          "are silent; expected all clear before a reset", field="reset")
    if abs(reading.omega3) >= limits.hold_speed:
        raise DesignError(f"reset: theta3 turns at {reading.omega3:.3g} rad/s; expected "
                          f"standstill (< {limits.hold_speed:g} rad/s)", field="reset")
    return SupervisorState(t0=reading.t, last_force_time=reading.t,
                           last_sensor_time=reading.t, power_ema=reading.user_power,
                           _ema_t=reading.t)
