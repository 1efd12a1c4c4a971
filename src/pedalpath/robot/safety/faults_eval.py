"""Verdicts of the one-leg fault scenarios: the checks, the result, one scenario run."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from pedalpath.robot.safety.faultcase import FaultBounds, FaultCase, Scenario
from pedalpath.robot.safety.faultsim import FaultRun, simulate_faulted
from pedalpath.robot.safety.supervisor_types import SafetyLimits

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Check:
    """One criterion: ``value`` against ``bound`` (``passed``), with its ``reason``.

    ``margin`` is the relative room ``(bound - value) / bound`` of an upper bound (negative:
    violated; NaN for a value that was not measured or a yes/no check).
    """

    name: str
    value: float
    bound: float
    passed: bool
    reason: str = ""
    upper: bool = True

    @property
    def margin(self) -> float:
        """Relative margin to the bound [-] (NaN for yes/no checks)."""
        if not self.upper or not math.isfinite(self.value) or self.bound == 0.0:
            return math.nan
        return (self.bound - self.value) / self.bound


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
    """Check ``run`` against the scenario's criteria and :class:`FaultBounds`.

    The pass criteria of the safety layers of DeJong sec. 3.9 (beyond the paper).

    Parameters
    ----------
    case : FaultCase
        The case.
    scenario : Scenario
        The scenario run.
    run : FaultRun
        Its run.
    """
    b = case.bounds
    lim = scenario.limits or case.limits
    pw = run.powered
    err_p = float(np.max(run.path_error[pw])) if pw.any() else math.nan
    err_u = float(np.max(run.path_error[~pw])) if (~pw).any() else math.nan
    peak_t4 = float(np.max(np.abs(run.tau34[:, 1])))
    peak_p4 = float(np.max(np.abs(run.power34[:, 1])))
    tts = run.time_to_standstill(b.standstill_speed)
    why = FaultBounds.REASONS
    rating = "the actuator's rating (default_limits)"
    checks = [
        Check("max path error while powered [m]", err_p, b.path_error,
              bool(math.isnan(err_p) or err_p <= b.path_error), why["path_error"]),
        Check("peak actuator-4 torque [N m]", peak_t4, lim.torque_rating_4,
              peak_t4 <= lim.torque_rating_4 * (1 + 1e-9), rating),
        Check("peak actuator-4 power [W]", peak_p4, lim.power_rating_4,
              peak_p4 <= lim.power_rating_4 * (1 + 1e-6), rating),
        Check("energy-book residual [-]", run.balance_residual, b.balance,
              run.balance_residual <= b.balance, why["balance"]),
    ]
    if not math.isnan(err_u):
        checks.append(Check("max path error after power cut [m]", err_u,
                            b.unpowered_path_error, err_u <= b.unpowered_path_error,
                            b.sources()["unpowered_path_error"]))
    if scenario.dropout is not None:
        travel = stale_travel(run, scenario.dropout)
        checks.append(Check("pedal travel before the stale encoders are caught [m]", travel,
                            b.stale_travel, travel <= b.stale_travel, b.sources()["stale_travel"]))
    tripped = {lay for lay, _t in run.trips}
    if scenario.expect_trip:
        ok = bool(tripped & set(scenario.expect_trip))
        checks.append(Check("expected layer tripped (" + "/".join(
            lay.name for lay in scenario.expect_trip) + ")", float(ok), 1.0, ok,
            "the scenario's fault must be caught", upper=False))
    else:
        checks.append(Check("stop layers tripped (none expected)", float(len(tripped)), 0.0,
                            not tripped, "a nominal user must trip nothing", upper=False))
    if scenario.must_stop:
        checks.append(Check("time to standstill [s]", tts, b.standstill_time,
                            bool(tts <= b.standstill_time), why["standstill_time"]))
        ef = float(run.flywheel_energy[-1])
        checks.append(Check("flywheel energy at the end [J]", ef, 1.0, ef <= 1.0,
                            "design rule: under 1 J left (a flywheel at standstill)"))
    passed = all(c.passed for c in checks)
    return ScenarioResult(scenario, run, tuple(checks), passed, err_p, err_u,
                          float(np.max(run.pedal_speed)), peak_t4, peak_p4, tts)


def stale_travel(run: FaultRun, dropout: tuple[float, float]) -> float:
    """Pedal travel [m] from the start of a stale-encoder fault to the first trip at or
    after it, or to the end of the fault if nothing trips during it: ``int |v| dt`` by the
    trapezoid rule over the run's samples.

    The distance the pedal moves while the controller of DeJong eq. (5) acts on a stale
    angle (beyond the paper: the SENSOR_STALE layer of sec. 3.9's checks).

    Parameters
    ----------
    run : FaultRun
        The run.
    dropout : (float, float)
        Start and length of the fault [s].
    """
    t0, length = dropout
    t1 = min((t for _l, t in run.trips if t >= t0 - 1e-12), default=t0 + length)
    t1 = min(t1, t0 + length)
    sel = (run.t >= t0 - 1e-12) & (run.t <= t1 + 1e-12)
    if np.count_nonzero(sel) < 2:
        return 0.0
    return float(np.trapezoid(run.pedal_speed[sel], run.t[sel]))


def run_scenario(case: FaultCase, scenario: Scenario,
                 rng: np.random.Generator | None = None) -> ScenarioResult:
    """Simulate and evaluate one scenario.

    One fault scenario of DeJong sec. 3.9's safety layers (beyond the paper).

    Parameters
    ----------
    case : FaultCase
        The case.
    scenario : Scenario
        The scenario.
    rng : numpy.random.Generator, optional
        For the scenario's noise; None: a fixed seed.

    Returns
    -------
    ScenarioResult
        The evaluated run.
    """
    return evaluate(case, scenario, simulate_faulted(case, scenario, rng=rng))


def with_limits(scenario: Scenario, limits: SafetyLimits) -> Scenario:
    """A copy of ``scenario`` with other limits.

    The safety limits of DeJong sec. 3.9's layers changed for a scenario (beyond the paper).

    Parameters
    ----------
    scenario : Scenario
        A scenario.
    limits : SafetyLimits
        The limits of the copy.

    Returns
    -------
    Scenario
        The copy.
    """
    return replace(scenario, limits=limits)
