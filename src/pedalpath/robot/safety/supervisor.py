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
  90 rpm holds ``I3 w^2 / 2 = 444 J``.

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
    3         SENSOR_STALE     an encoder reading frozen for stale_time
                               while the machine moves                     CUT_POWER
    4         PATH_DEVIATION   pedal off the path > max_path_error         LOCK
    5         OVERSPEED        pedal speed > max_pedal_speed or
                               cadence > max_cadence                       BRAKE
    6         REVERSE          theta3' against the direction > reverse_speed BRAKE
    7         USER_LEFT        |pedal force| < min_pedal_force for left_time BRAKE
    8         USER_STOPPED     user power over the last cycle of theta3
                               (EMA over power_window without theta3)
                               < min_user_power                            BRAKE
    9         OVERLOAD         actuator 4 saturated for > overload_time    LOCK
    10        ACTUATOR_LIMIT   command beyond the torque / power rating    SATURATE

SENSOR_STALE answers a fault the encoder interface does not flag: a reading that keeps
arriving with its last value (a frozen counter, a bus repeating its last frame).  The
controller would act on the stale angle; every stop layer that judges the measured path
error is blind to it.  The check is redundancy (beyond the paper): an encoder whose
reading has not changed for ``stale_time`` is stale when the motion predicted for it over
that time exceeds :data:`~pedalpath.robot.safety.supervisor_types.STALE_ANGLE`, the
prediction being the larger of its own last measured rate integrated (the flywheel's
momentum keeps theta3 turning: 444 J cannot vanish in milliseconds) and the other
encoder's motion since then mapped through the path coupling
``d theta1 / d theta2 = (1 + f') / (1 - f')`` (DeJong eq. (1) along ``theta4 = f(theta3)``).
A frozen reading at standstill predicts no motion and trips nothing until motion starts
(the other encoder moves).  The check rests once the holding brakes are in (modes HOLD and
UNPOWERED: no controller acts on the encoders).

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
   Exercise", 2011, doi:10.1115/1.4004648, sec. 3.9, 5.3.
.. [2] ISO 13850:2015, Safety of machinery - Emergency stop function.
.. [3] IEC 60204-1:2016, Safety of machinery - Electrical equipment, 9.2.2 stop categories.
.. [4] ISO 20957-1:2013, Stationary training equipment - General safety requirements.
"""

from __future__ import annotations

import math

from pedalpath.exceptions import DesignError
from pedalpath.robot.safety.supervisor_types import (
    _SPEC,
    STALE_ANGLE,
    STALE_COUPLING_MAX,
    Decision,
    Layer,
    Mode,
    Reading,
    Response,
    SafetyLimits,
    SupervisorState,
    evolve,
)

__all__ = ["initial_state", "reset", "saturate", "supervise"]


def initial_state() -> SupervisorState:
    """A fresh, running supervisor.

    The supervisor of DeJong sec. 3.9's 'several layers of safety checks' (beyond the paper).
    """
    return SupervisorState()


def saturate(limits: SafetyLimits, tau3: float, tau4: float, omega3: float,
             omega4: float) -> tuple[float, float, bool]:
    """Clip the actuator torques to their torque and power ratings.

    ``|tau_i| <= torque_rating_i`` and ``|tau_i omega_i| <= power_rating_i`` (the power
    limit of a drive, DeJong sec. 6.2 sizes the actuators by peak power, eq. (6)).

    Parameters
    ----------
    limits : SafetyLimits
        The actuator ratings.
    tau3, tau4 : float
        Commanded torques [N m].
    omega3, omega4 : float
        Shaft speeds [rad/s].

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
    if s.mode not in (Mode.HOLD, Mode.UNPOWERED) and _stale(limits, s, r):
        act.append(Layer.SENSOR_STALE)
    if r.sensor_ok:
        if r.path_error > limits.max_path_error:
            act.append(Layer.PATH_DEVIATION)
        if r.pedal_speed > limits.max_pedal_speed or abs(r.omega3) > limits.max_cadence:
            act.append(Layer.OVERSPEED)
        if limits.direction * r.omega3 < -limits.reverse_speed:
            act.append(Layer.REVERSE)
    if r.t - s.last_force_time > limits.left_time:
        act.append(Layer.USER_LEFT)
    if _user_stopped(limits, s, r):
        act.append(Layer.USER_STOPPED)
    if r.t - s.saturated_since > limits.overload_time:
        act.append(Layer.OVERLOAD)
    return act


def _stale(limits: SafetyLimits, s: SupervisorState, r: Reading) -> bool:
    """An encoder frozen for ``stale_time`` while the motion predicted for it exceeds
    :data:`STALE_ANGLE` (module docstring)."""
    mem = s.encoder_memory
    for i in (0, 1):
        _v, tc, rate, other = mem[4 * i: 4 * i + 4]
        frozen = r.t - tc
        if not frozen >= limits.stale_time - 1e-9:  # NaN (no readings) never trips
            continue
        pred = abs(rate) * frozen  # its last measured rate integrated
        c = abs(r.coupling) if i == 0 else 1.0 / max(abs(r.coupling), 1e-12)
        if math.isfinite(c):  # the other encoder's motion through the path coupling
            pred = max(pred, min(c, STALE_COUPLING_MAX) * abs(r.encoders[1 - i] - other))
        if pred > STALE_ANGLE:
            return True
    return False


def _encoder_memory(s: SupervisorState, r: Reading) -> tuple[float, ...]:
    """Per encoder: last reading, when it changed, its mean rate between its last two
    changes (a quantized encoder's counts per interval) and the other's reading then."""
    m1, m2 = r.encoders
    if not (math.isfinite(m1) and math.isfinite(m2)):
        return s.encoder_memory
    mem = s.encoder_memory
    if math.isnan(mem[0]):
        return (m1, r.t, 0.0, m2, m2, r.t, 0.0, m1)
    out: list[float] = []
    for i, (m, o) in enumerate(((m1, m2), (m2, m1))):
        v, tc, rate, other = mem[4 * i: 4 * i + 4]
        if m != v:
            dt = r.t - tc
            v, rate, other = m, (m - v) / dt if dt > 0 else rate, o
            tc = r.t
        out += [v, tc, rate, other]
    return tuple(out)


def _user_stopped(limits: SafetyLimits, s: SupervisorState, r: Reading) -> bool:
    if math.isnan(r.theta3):
        return r.t - s.t0 >= limits.power_window and s.power_ema < limits.min_user_power
    th0, t0, work, period, _p = s._cyc
    if not math.isnan(s.cycle_power) and s.cycle_power < limits.min_user_power:
        return True
    elapsed = r.t - t0
    late = max(limits.power_window, 2.0 * period)
    return elapsed > late and work / elapsed < limits.min_user_power


def _cycle_books(limits: SafetyLimits, s: SupervisorState, r: Reading,
                 ) -> tuple[float, tuple[float, float, float, float, float]]:
    """Accumulate the user's work over the current turn of theta3; close it at 2 pi.

    Returns the new ``(cycle_power, _cyc)`` of the state."""
    if math.isnan(r.theta3):
        return s.cycle_power, s._cyc
    th0, t0, work, period, p_prev = s._cyc
    if math.isnan(th0):
        first = 2.0 * math.pi / max(abs(r.omega3), 1e-3)  # expected length of the first turn
        return s.cycle_power, (r.theta3, r.t, 0.0, first, r.user_power)
    work += 0.5 * (p_prev + r.user_power) * (r.t - s._ema_t)  # trapezoid over the sample
    if limits.direction * (r.theta3 - th0) >= 2.0 * math.pi:
        span = r.t - t0
        return (work / span if span > 0 else math.nan,
                (th0 + limits.direction * 2.0 * math.pi, r.t, 0.0, span, r.user_power))
    return s.cycle_power, (th0, t0, work, period, r.user_power)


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
    s = _remember(limits, state, r, tau3, tau4, omega4)
    active = _triggers(limits, s, r)
    # latch every stop trigger (nothing restarts by itself; ISO 13850)
    new = [lay for lay in active if _SPEC[lay].latching and lay not in s.tripped]
    if new:
        s = evolve(s, tripped=s.tripped + tuple(new), trip_times=s.trip_times
                    + tuple(r.t for _ in new))
    return _respond(limits, s, r, active, tau3, tau4, omega4, nominal_damping)


def _remember(limits: SafetyLimits, s: SupervisorState, r: Reading, tau3: float, tau4: float,
              omega4: float) -> SupervisorState:
    """The supervisor's memories updated to ``r``: start time, cycle books, the user-power
    EMA (time constant ``power_window``), last force and sensor times, saturation start
    (one new state per sample)."""
    if math.isnan(s.t0):
        s = evolve(s, t0=r.t, last_force_time=r.t, last_sensor_time=r.t,
                   power_ema=r.user_power, _ema_t=r.t)
    cycle_power, cyc = _cycle_books(limits, s, r)
    dt = r.t - s._ema_t
    a = 1.0 - math.exp(-dt / limits.power_window) if dt > 0 else 0.0
    ema = s.power_ema + a * (r.user_power - s.power_ema)
    since = s.saturated_since
    if s.mode is Mode.RUN:
        _u3, _u4, _clip = saturate(limits, tau3, tau4, r.omega3, omega4)
        four = abs(_u4 - tau4) > 0.0
        since = (since if not math.isnan(since) else r.t) if four else math.nan
    return evolve(s, power_ema=ema, _ema_t=r.t, cycle_power=cycle_power, _cyc=cyc,
                  last_force_time=r.t if r.pedal_force >= limits.min_pedal_force
                  else s.last_force_time,
                  last_sensor_time=r.t if r.sensor_ok else s.last_sensor_time,
                  saturated_since=since, encoder_memory=_encoder_memory(s, r))


def _respond(limits: SafetyLimits, s: SupervisorState, r: Reading, active: list[Layer],
             tau3: float, tau4: float, omega4: float,
             nominal_damping: float) -> tuple[Decision, SupervisorState]:
    """The actuator commands of the latched response (cut power, lock, brake or run)."""
    resp = s.response
    if resp >= Response.BRAKE and math.isnan(s.stop_time):
        s = evolve(s, stop_time=r.t)
    if resp == Response.CUT_POWER:
        if math.isnan(s.cut_time):
            s = evolve(s, cut_time=r.t)
        engaged = r.t - s.cut_time >= limits.brake_delay - 1e-9  # spring-applied brakes
        dec = Decision(0.0, 0.0, limits.damping_max, engaged, engaged, Mode.UNPOWERED,
                       tuple(active), False)
        return dec, evolve(s, mode=Mode.UNPOWERED)
    if resp == Response.LOCK:
        if math.isnan(s.cut_time):
            s = evolve(s, cut_time=r.t)  # brake coils released now
        if r.t - s.cut_time >= limits.brake_delay - 1e-9:
            dec = Decision(0.0, 0.0, limits.damping_max, True, True, Mode.HOLD, tuple(active),
                           False)
            return dec, evolve(s, mode=Mode.HOLD)
        return _braking(limits, s, r, active, tau3, tau4, omega4)
    if resp == Response.BRAKE:
        if s.mode is Mode.HOLD or abs(r.omega3) < limits.hold_speed:
            dec = Decision(0.0, 0.0, limits.damping_max, True, True, Mode.HOLD, tuple(active),
                           False)
            return dec, evolve(s, mode=Mode.HOLD)
        return _braking(limits, s, r, active, tau3, tau4, omega4)
    t3, t4, clip = saturate(limits, tau3, tau4, r.omega3, omega4)
    if clip and Layer.ACTUATOR_LIMIT not in active:
        active.append(Layer.ACTUATOR_LIMIT)
    dec = Decision(t3, t4, nominal_damping, False, False, Mode.RUN, tuple(active), clip)
    return dec, evolve(s, mode=Mode.RUN, saturations=s.saturations + int(clip))


def _braking(limits: SafetyLimits, s: SupervisorState, r: Reading, active: list[Layer],
             tau3: float, tau4: float, omega4: float) -> tuple[Decision, SupervisorState]:
    """A category-1 stop in progress: damper at ``b_max``, the controller's torques
    (saturated) still on, brakes open."""
    t3, t4, clip = saturate(limits, tau3, tau4, r.omega3, omega4)
    dec = Decision(t3, t4, limits.damping_max, False, False, Mode.BRAKING, tuple(active),
                   clip)
    return dec, evolve(s, mode=Mode.BRAKING, saturations=s.saturations + int(clip))


def reset(state: SupervisorState, reading: Reading, limits: SafetyLimits) -> SupervisorState:
    """Clear the latched stops: only at standstill, with power, sensors and no e-stop.

    A reset is a deliberate act of the operator (ISO 13850 4.1.4: resetting the stop
    command must not by itself restart the machine): the returned state is RUN with
    its memories re-armed at ``reading.t``.

    Parameters
    ----------
    state : SupervisorState
        The latched state.
    reading : Reading
        The current sensor reading.
    limits : SafetyLimits
        The limits (``hold_speed`` [rad/s]).

    Returns
    -------
    SupervisorState
        The re-armed state.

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
