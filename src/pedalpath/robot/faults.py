r"""Fault scenarios of the cyclic robot, simulated with the safety supervisor in the loop.

A :class:`FaultCase` (device, commanded path, pedal forces, controller, ratings and
thresholds) and a :class:`Scenario` (events, sensing, expected trips) go into the
supervised simulation :func:`~pedalpath.robot.faultsim.simulate_faulted` (in
:mod:`pedalpath.robot.faultsim`: the plant of :mod:`pedalpath.robot.dynamics`, the path
controller of DeJong eq. (5) sampled from encoder readings, the supervisor of
:mod:`pedalpath.robot.safety` and the energy books); :func:`evaluate` checks the
:class:`~pedalpath.robot.faultsim.FaultRun` against :class:`FaultBounds` and the
scenario's criteria.  This module builds the case (:func:`prepare_case`,
:func:`user_variants`, :func:`default_limits`), the scenarios of issue 7
(:func:`standard_scenarios`, :func:`worst_power_loss_moment`) and runs them all
(:func:`run_all`).  :func:`simulate_faulted`, :class:`FaultRun`, :data:`BOOKS`,
:data:`MODE_CODE` and :data:`BRAKE_STIFFNESS` are re-exported from
:mod:`pedalpath.robot.faultsim`.

References
----------
.. [1] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A Cyclic Robot for Lower Limb
   Exercise", J. Mech. Des. 133(8), 081004 (2011), doi:10.1115/1.4004648, sec. 3.9, 5.5, 6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pedalpath.robot import dynamics as dyn
from pedalpath.robot.control import PathController, Theta4Reference
from pedalpath.robot.device import Device
from pedalpath.robot.faultsim import BOOKS as BOOKS
from pedalpath.robot.faultsim import BRAKE_STIFFNESS as BRAKE_STIFFNESS
from pedalpath.robot.faultsim import MODE_CODE as MODE_CODE
from pedalpath.robot.faultsim import FaultRun as FaultRun
from pedalpath.robot.faultsim import _check_books as _check_books
from pedalpath.robot.faultsim import _energy as _energy
from pedalpath.robot.faultsim import simulate_faulted as simulate_faulted
from pedalpath.robot.safety import Layer, SafetyLimits
from pedalpath.robot.user import UserForce

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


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
        Control rate [Hz] the gains K, B are tuned for; at a lower rate ``r`` they are
        scaled by ``(r/gain_rate)^2`` and ``r/gain_rate`` (same ``omega_n T_s``).
    theta3_start : float
        Initial theta3 [rad] (e.g. ``JointPath.theta3[0]``).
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


@dataclass(frozen=True)
class Check:
    """One criterion: ``value`` against ``bound`` (``passed``)."""

    name: str
    value: float
    bound: float
    passed: bool


@dataclass(frozen=True)
class ScenarioResult:
    """A scenario, its run and its verdict.

    Attributes
    ----------
    scenario : Scenario
    run : FaultRun
    checks : tuple of Check
    passed : bool
    max_path_error, max_unpowered_path_error : float
        [m], while powered / after power was cut (NaN if never).
    max_pedal_speed : float
        [m/s].
    peak_torque4, peak_power4 : float
        Actuator 4 [N m], [W].
    time_to_standstill : float
        [s] (NaN: no stop; inf: did not stop).
    """

    scenario: Scenario
    run: FaultRun
    checks: tuple[Check, ...]
    passed: bool
    max_path_error: float
    max_unpowered_path_error: float
    max_pedal_speed: float
    peak_torque4: float
    peak_power4: float
    time_to_standstill: float


def evaluate(case: FaultCase, scenario: Scenario, run: FaultRun) -> ScenarioResult:
    """Check ``run`` against the scenario's criteria and :class:`FaultBounds`."""
    b = case.bounds
    lim = scenario.limits or case.limits
    pw = run.powered
    err_p = float(np.max(run.path_error[pw])) if pw.any() else math.nan
    err_u = float(np.max(run.path_error[~pw])) if (~pw).any() else math.nan
    peak_t4 = float(np.max(np.abs(run.tau34[:, 1])))
    peak_p4 = float(np.max(np.abs(run.power34[:, 1])))
    tts = run.time_to_standstill(b.standstill_speed)
    checks = [
        Check("max path error while powered [m]", err_p, b.path_error,
              bool(math.isnan(err_p) or err_p <= b.path_error)),
        Check("peak actuator-4 torque [N m]", peak_t4, lim.torque_rating_4,
              peak_t4 <= lim.torque_rating_4 * (1 + 1e-9)),
        Check("peak actuator-4 power [W]", peak_p4, lim.power_rating_4,
              peak_p4 <= lim.power_rating_4 * (1 + 1e-6)),
        Check("energy-book residual [-]", run.balance_residual, b.balance,
              run.balance_residual <= b.balance),
    ]
    if not math.isnan(err_u):
        checks.append(Check("max path error after power cut [m]", err_u,
                            b.unpowered_path_error, err_u <= b.unpowered_path_error))
    tripped = {lay for lay, _t in run.trips}
    if scenario.expect_trip:
        ok = bool(tripped & set(scenario.expect_trip))
        checks.append(Check("expected layer tripped (" + "/".join(
            lay.name for lay in scenario.expect_trip) + ")", float(ok), 1.0, ok))
    else:
        checks.append(Check("stop layers tripped (none expected)", float(len(tripped)), 0.0,
                            not tripped))
    if scenario.must_stop:
        checks.append(Check("time to standstill [s]", tts, b.standstill_time,
                            bool(tts <= b.standstill_time)))
        ef = float(run.flywheel_energy[-1])
        checks.append(Check("flywheel energy at the end [J]", ef, 1.0, ef <= 1.0))
    passed = all(c.passed for c in checks)
    return ScenarioResult(scenario, run, tuple(checks), passed, err_p, err_u,
                          float(np.max(run.pedal_speed)), peak_t4, peak_p4, tts)


def run_scenario(case: FaultCase, scenario: Scenario,
                 rng: np.random.Generator | None = None) -> ScenarioResult:
    """Simulate and evaluate one scenario."""
    return evaluate(case, scenario, simulate_faulted(case, scenario, rng=rng))


def with_limits(scenario: Scenario, limits: SafetyLimits) -> Scenario:
    """A copy of ``scenario`` with other limits."""
    return replace(scenario, limits=limits)


# ------------------------------------------------------------------ building a case


@dataclass(frozen=True)
class _Mirrored:
    """A force shape for pedalling backwards: the forward pattern mirrored fore-aft."""

    base: Any

    def force(self, alpha: Any) -> FloatArray:
        a = np.asarray(alpha, dtype=float)
        F = np.asarray(self.base.force(math.pi - a), dtype=float)  # x -> -x mirror
        return np.stack([-F[..., 0], F[..., 1]], axis=-1)


def user_variants(user: UserForce, *, shape: Any = None, joint_path: Any = None,
                  center: Any = None) -> dict[str, UserForce]:
    """The pedal forces of the scenarios, from the nominal one.

    ``double`` is twice the nominal force; ``static`` a user standing still, half the body
    weight straight down (no net work per cycle); ``none`` no force (left the pedal);
    ``reverse`` the nominal shape mirrored fore-aft (``alpha -> pi - alpha``,
    ``Fx -> -Fx``), i.e. the same gait pattern driving the pedal backwards (fitted in
    theta3 like the nominal one, :func:`pedalpath.robot.user.fit_user_force`), or, without
    a shape, the nominal force reversed in sign.
    """
    from pedalpath.robot.user import fit_user_force

    C = np.asarray(user.coefficients, dtype=float)
    w = user.body_weight
    if not math.isfinite(w):
        w = 2.0 * float(abs(C[2, 0]))
    static = np.zeros((4, 1))
    static[2, 0] = -0.5 * w  # half the body weight on this pedal
    if shape is not None and joint_path is not None:
        c = np.mean(joint_path.pedal, axis=0) if center is None else center
        rev = fit_user_force(_Mirrored(shape), joint_path.theta3, joint_path.pedal, c,
                             n_terms=user.n_terms)
        rev = replace(rev, coefficients=rev.coefficients * user.scale)
    else:
        rev = replace(user, coefficients=-C)
    return {"nominal": user, "double": replace(user, coefficients=2.0 * C),
            "static": UserForce(static), "none": UserForce.zero(), "reverse": rev}


def default_limits(case_device: Device, nominal: FaultRun, users: dict[str, UserForce],
                   reference: Theta4Reference, **overrides: float) -> SafetyLimits:
    """Ratings and thresholds derived from the design and its nominal run.

    Actuator 4 is sized for a user pushing twice as hard: torque rating the larger of
    1.25 x the nominal peak and 1.1 x the largest static torque of the double-force user on
    4 along the path, power rating the larger of DeJong's 470 W (sec. 6.2) and 2.5 x the
    nominal peak; actuator 3 (controller part): 1.25 x the
    nominal peak torque and 750 W (sec. 6.2).  Eddy-current damper ``b_max`` = 8 x the
    nominal damping (``I3/b_max`` = 0.36 s for DeJong's 10 kg m^2 and 3.5 N m s).
    Holding brakes: 2 x (on 3) and 1.5 x (on 4) the largest torque the double-force user
    exerts on that shaft along the path (the brake on 3 also makes the category-0 stop:
    a shorter stop keeps the pedal nearer the path once the phase is locked).
    Path-deviation trip at 3 x the nominal path error (at least 4 mm);
    cadence trip at 130 rpm; pedal speed trip at 1.5 x the nominal peak.
    """
    p = dyn.pack_device(case_device)
    th3 = np.linspace(0.0, TWO_PI, 721)
    f = reference.evaluate(th3)
    q = np.stack([th3 + f, th3 - f], axis=-1)
    J = dyn.pedal_jacobian(p, q)
    F = users["double"].evaluate(th3)
    Q = np.einsum("nki,nk->ni", J, F)  # J^T F on theta1, theta2
    t3u, t4u = np.abs(Q[:, 0] + Q[:, 1]), np.abs(Q[:, 0] - Q[:, 1])  # DeJong eq. (2)
    pk4 = float(np.max(np.abs(nominal.tau34[:, 1])))
    pp4 = float(np.max(np.abs(nominal.power34[:, 1])))
    pk3 = float(np.max(np.abs(nominal.tau34[:, 0])))
    kw: dict[str, float] = {
        "torque_rating_4": max(1.25 * pk4, 1.1 * float(np.max(t4u))),
        "power_rating_4": max(470.0, 2.5 * pp4),
        "torque_rating_3": max(1.25 * pk3, 1.0),
        "power_rating_3": 750.0,
        "damping_max": 8.0 * max(case_device.differential.damping, 0.5),
        "hold_torque_3": 2.0 * float(np.max(t3u)),
        "hold_torque_4": 1.5 * float(np.max(t4u)),
        "max_path_error": max(3.0 * float(np.max(nominal.path_error)), 0.004),
        "max_pedal_speed": 1.5 * float(np.max(nominal.pedal_speed)),
    }
    kw.update(overrides)
    return SafetyLimits(**kw)  # type: ignore[arg-type]


def standard_scenarios(case: FaultCase, *, worst_time: float, nominal_peak_torque4: float,
                       event_time: float = 1.0,
                       duration: float = 6.0) -> tuple[Scenario, ...]:
    """The fault scenarios of issue 7, in order (times [s]).

    ``worst_time`` is the moment to cut the phase motor's power
    (:func:`worst_power_loss_moment`: the instant, found by a scan over one cycle, at
    which the pedal then moves farthest from the path); the 20 ms encoder dropout starts
    there too.
    ``nominal_peak_torque4`` [N m] sets the undersized rating (0.6 x) of ``saturate4``.
    """
    te, d = event_time, duration
    lim = case.limits
    # a stopping scenario always runs long enough to show the standstill
    ds = max(d, te + case.bounds.standstill_time + 0.5)
    dw = max(d, worst_time + case.bounds.standstill_time + 0.5)
    low = replace(lim, torque_rating_4=0.6 * nominal_peak_torque4)
    stop = (Layer.USER_STOPPED, Layer.USER_LEFT, Layer.REVERSE, Layer.OVERSPEED,
            Layer.PATH_DEVIATION)
    return (
        Scenario("nominal", "nominal run (DeJong sec. 6.2 user)", d),
        Scenario("user_stops", "user stops pushing mid-stride (stands still)", ds + 2,
                 user_events=((te, "static"),), expect_trip=(Layer.USER_STOPPED,),
                 must_stop=True),
        Scenario("user_leaves", "user steps off the pedal", ds,
                 user_events=((te, "none"),), expect_trip=(Layer.USER_LEFT,), must_stop=True),
        Scenario("push_double", "user pushes twice as hard", ds + 2,
                 user_events=((te, "double"),), expect_trip=stop, must_stop=True),
        Scenario("reverse", "user reverses suddenly", ds + 2, user_events=((te, "reverse"),),
                 expect_trip=(Layer.REVERSE, Layer.USER_STOPPED), must_stop=True),
        Scenario("saturate4", "actuator 4 saturates at a rating of 0.6 x the nominal peak",
                 ds, limits=low, expect_trip=(Layer.OVERLOAD, Layer.PATH_DEVIATION),
                 must_stop=True),
        Scenario("encoder_noise", "17-bit encoders with 1-count noise", d,
                 encoder_counts=2**17, encoder_noise=TWO_PI / 2**17),
        Scenario("rate_250", "control loop at 250 Hz", d, control_rate=250.0),
        Scenario("rate_500", "control loop at 500 Hz", d, control_rate=500.0),
        Scenario("rate_1000", "control loop at 1000 Hz", d, control_rate=1000.0),
        Scenario("dropout_20ms", "encoder dropout of 20 ms at the peak torque", d,
                 dropout=(worst_time, 0.020)),
        Scenario("power_loss", "phase-motor power lost at the worst moment", dw,
                 power_loss_time=worst_time, expect_trip=(Layer.POWER_LOSS,), must_stop=True),
        Scenario("estop", "emergency stop at full speed", ds, estop_time=te,
                 expect_trip=(Layer.ESTOP,), must_stop=True),
    )


def prepare_case(device: Device, reference: Theta4Reference, users: dict[str, UserForce],
                 controller: PathController, *, desired_path: Any = None,
                 bounds: FaultBounds | None = None, limits: SafetyLimits | None = None,
                 limit_overrides: dict[str, float] | None = None, direction: int = 1,
                 initial_cadence: float = 9.42, rate: float = 2000.0,
                 feedforward: bool = True, theta3_start: float = 0.0,
                 probe_duration: float = 3.0) -> tuple[FaultCase, FaultRun]:
    """A :class:`FaultCase` with limits derived from a nominal probe run (unless given).

    The probe runs the nominal user with unlimited ratings for ``probe_duration`` [s];
    :func:`default_limits` derives the ratings and thresholds from it, then
    ``limit_overrides`` (SafetyLimits field -> value, SI) replace single values.

    Returns
    -------
    (FaultCase, FaultRun)
        The case and the probe run.
    """
    big = SafetyLimits(torque_rating_4=1e9, power_rating_4=1e12, torque_rating_3=1e9,
                       power_rating_3=1e12, max_path_error=1.0, max_pedal_speed=1e3,
                       max_cadence=1e3, direction=direction)
    case = FaultCase(device, reference, users, controller, big, bounds or FaultBounds(),
                     desired_path, direction, initial_cadence, rate, feedforward=feedforward,
                     theta3_start=theta3_start)
    probe = simulate_faulted(case, Scenario("probe", "nominal probe", probe_duration))
    if limits is None:
        limits = default_limits(device, probe, users, reference, direction=direction,
                                **(limit_overrides or {}))
    elif limit_overrides:
        limits = replace(limits, **limit_overrides)  # type: ignore[arg-type]
    return replace(case, limits=limits), probe


def worst_moment(run: FaultRun, after: float = 1.0) -> float:
    """Time [s] of the largest |actuator-4 torque| in the cycle that follows ``after``."""
    w = max(abs(float(np.mean(run.omega34[:, 0]))), 1e-6)
    sel = (run.t >= after) & (run.t < after + TWO_PI / w)
    if not sel.any():
        sel = run.t >= 0.0
    i = np.flatnonzero(sel)
    return float(run.t[i[np.argmax(np.abs(run.tau34[i, 1]))]])


def worst_power_loss_moment(case: FaultCase, probe: FaultRun, *, after: float = 1.0,
                            n: int = 24, settle: float = 0.6) -> tuple[float, FloatArray]:
    """The instant at which losing the phase motor's power moves the pedal farthest.

    Scans ``n`` instants over the cycle that follows ``after`` (plus the instant of the
    largest actuator-4 torque, :func:`worst_moment`) with a short power-loss run each
    (``settle`` [s] after the cut) and returns the worst.

    Returns
    -------
    (t_worst, table)
        Time [s] and a ``(n + 1, 2)`` table of (cut time [s], largest pedal distance from
        the path after the cut [m]).
    """
    w = max(abs(float(np.mean(probe.omega34[:, 0]))), 1e-6)
    times = list(after + TWO_PI / w * np.arange(n) / n) + [worst_moment(probe, after)]
    rows = []
    for tc in times:
        tc = round(tc * case.gain_rate) / case.gain_rate  # on a control sample
        run = simulate_faulted(case, Scenario("scan", "", tc + settle, power_loss_time=tc))
        rows.append((tc, float(np.max(run.path_error[run.t >= tc]))))
    table = np.asarray(rows)
    return float(table[np.argmax(table[:, 1]), 0]), table


def run_all(case: FaultCase, probe: FaultRun, *, duration: float = 6.0,
            rng: np.random.Generator | None = None,
            progress: Any = None) -> tuple[ScenarioResult, ...]:
    """Run :func:`standard_scenarios` on ``case`` (``progress(name)`` is called before each)."""
    rng = np.random.default_rng(0) if rng is None else rng
    out = []
    pk4 = float(np.max(np.abs(probe.tau34[:, 1])))
    t_worst, _table = worst_power_loss_moment(case, probe)
    for sc in standard_scenarios(case, worst_time=t_worst, nominal_peak_torque4=pk4,
                                 duration=duration):
        if progress is not None:
            progress(sc.name)
        out.append(run_scenario(case, sc, rng))
    return tuple(out)
