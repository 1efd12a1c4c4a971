"""Verdicts of the two-leg fault scenarios, and the dependent machine of a ``[legs]`` design."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pedalpath.exceptions import DesignError
from pedalpath.robot.safety.faultcase import FaultBounds
from pedalpath.robot.safety.faults_eval import Check
from pedalpath.robot.twoleg.dependent import LegModel
from pedalpath.robot.twoleg.faultcase import (
    BOOKS2,
    SIDES,
    FloatArray,
    TwoLegCase,
    TwoLegRun,
    TwoLegScenario,
)


@dataclass(frozen=True)
class TwoLegScenarioResult:
    """A two-leg scenario, its run and its verdict (as
    :class:`pedalpath.robot.safety.faults_eval.ScenarioResult`; maxima over both legs, SI)."""

    scenario: TwoLegScenario
    run: TwoLegRun
    checks: tuple[Check, ...]
    passed: bool
    max_path_error: float
    max_unpowered_path_error: float
    max_pedal_speed: float
    peak_torque4: float
    peak_power4: float
    time_to_standstill: float
    flywheel_energy: FloatArray
    leg_bounds: tuple[tuple[float, str], ...] = ()  # each leg's unpowered bound [m], source

    def to_json(self) -> dict[str, Any]:
        """The scenario's object in ``robot faults --json`` ``scenarios`` (the keys of the
        one-leg scenarios, plus ``legs``, ``faulted_leg``, ``leg`` in each trip, each
        check's ``margin`` and ``reason``, and the books per leg)."""
        r = self.run
        step = max(1, int(round(0.05 / float(r.t[1] - r.t[0]))))
        B = r.books[-1]
        one = {"user": B[0] + B[1], "damper": B[2], "actuator3": B[3] + B[4],
               "actuator4": B[5] + B[6], "brake3": B[7], "brake4": B[8] + B[9]}
        return {
            "name": self.scenario.name, "description": self.scenario.description,
            "legs": "dependent", "faulted_leg": SIDES[self.scenario.leg],
            "passed": self.passed,
            "checks": [{"name": c.name, "value": _num(c.value), "bound": _num(c.bound),
                        "passed": c.passed, "margin": _num(c.margin), "reason": c.reason}
                       for c in self.checks],
            "max_path_error_mm": _num(self.max_path_error * 1e3),
            "max_unpowered_path_error_mm": _num(self.max_unpowered_path_error * 1e3),
            "max_pedal_speed_m_s": _num(self.max_pedal_speed),
            "peak_torque4_nm": _num(self.peak_torque4),
            "peak_power4_w": _num(self.peak_power4),
            "time_to_standstill_s": _num(self.time_to_standstill),
            "trips": [{"layer": lay.name, "t_s": t, "leg": SIDES[i]} for i, lay, t in r.trips],
            "saturated_samples": r.saturations,
            "energy_books_j": {k: float(v) for k, v in one.items()},
            "energy_books_legs_j": {k: float(v) for k, v in zip(BOOKS2, B, strict=True)},
            "stored_energy_change_j": float(r.energy[-1] - r.energy[0]),
            "balance_residual": r.balance_residual,
            "flywheel_energy_j": {"t_s": r.t[::step].tolist(),
                                  "energy_j": self.flywheel_energy[::step].tolist()},
        }


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def evaluate_two_legs(case: TwoLegCase, sc: TwoLegScenario, run: TwoLegRun
                      ) -> TwoLegScenarioResult:
    """Check ``run`` against :class:`~pedalpath.robot.safety.faultcase.FaultBounds` (each with its
    reason; DeJong 2011 sec. 3.9, 6.2), each leg's actuator-4 ratings (eq. (6)) and the
    scenario's expected trip.  A leg's drift after a power cut or a phase lock is judged
    against that leg's own bound (:func:`leg_bounds`; sec. 5.3, Figs. 7-8), the reason
    naming where it came from.

    Parameters
    ----------
    case : TwoLegCase
        The case.
    sc : TwoLegScenario
        The scenario run.
    run : TwoLegRun
        Its run.
    """
    b, why = case.bounds, FaultBounds.REASONS
    checks = []
    errs, errs_u = [], []
    for i, lc in enumerate(case.legs):
        lim, side, pw = lc.limits, SIDES[i], run.powered[:, i]
        e = float(np.max(run.path_error[pw, i])) if pw.any() else math.nan
        eu = float(np.max(run.path_error[~pw, i])) if (~pw).any() else math.nan
        errs.append(e)
        errs_u.append(eu)
        t4 = float(np.max(np.abs(run.tau[:, 2 * i + 1])))
        p4 = float(np.max(np.abs(run.power4[:, i])))
        checks += [
            Check(f"{side}: max path error while powered [m]", e, b.path_error,
                  bool(math.isnan(e) or e <= b.path_error), why["path_error"]),
            Check(f"{side}: peak actuator-4 torque [N m]", t4, lim.torque_rating_4,
                  t4 <= lim.torque_rating_4 * (1 + 1e-9), "that leg's actuator rating"),
            Check(f"{side}: peak actuator-4 power [W]", p4, lim.power_rating_4,
                  p4 <= lim.power_rating_4 * (1 + 1e-6), "that leg's actuator rating"),
        ]
        if not math.isnan(eu):  # against that leg's own loops (leg_bounds)
            bu, src = leg_bounds(case)[i]
            checks.append(Check(f"{side}: max path error after power cut or lock [m]", eu,
                                bu, eu <= bu, src))
    checks.append(Check("energy-book residual [-]", run.balance_residual, b.balance,
                        run.balance_residual <= b.balance, why["balance"]))
    on_leg = {lay for i, lay, _t in run.trips if i == sc.leg}
    if sc.expect_trip:
        ok = bool(on_leg & set(sc.expect_trip))
        checks.append(Check(f"expected layer tripped on the {SIDES[sc.leg]} leg ("
                            + "/".join(lay.name for lay in sc.expect_trip) + ")", float(ok),
                            1.0, ok, "the scenario's fault must be caught", upper=False))
    else:
        checks.append(Check("stop layers tripped (none expected)", float(len(run.trips)), 0.0,
                            not run.trips, "a nominal user must trip nothing", upper=False))
    tts = run.time_to_standstill(b.standstill_speed)
    fe = 0.5 * case.flywheel_inertia * run.zd[:, 0] ** 2
    if sc.must_stop:
        checks.append(Check("time to standstill [s]", tts, b.standstill_time,
                            bool(tts <= b.standstill_time), why["standstill_time"]))
        checks.append(Check("flywheel energy at the end [J]", float(fe[-1]), 1.0,
                            float(fe[-1]) <= 1.0, "design rule: under 1 J left (standstill)"))
    mx = [x for x in errs if not math.isnan(x)]
    mu = [x for x in errs_u if not math.isnan(x)]
    return TwoLegScenarioResult(sc, run, tuple(checks), all(c.passed for c in checks),
                                max(mx) if mx else math.nan, max(mu) if mu else math.nan,
                                float(np.max(run.pedal_speed)),
                                float(np.max(np.abs(run.tau[:, [1, 3]]))),
                                float(np.max(np.abs(run.power4))), tts, fe,
                                leg_bounds(case))


def leg_bounds(case: TwoLegCase) -> tuple[tuple[float, str], tuple[float, str]]:
    """Each leg's bound on the pedal's drift after a power cut or a phase lock [m], and its
    source (:meth:`~pedalpath.robot.safety.faultcase.FaultBounds.sources`).

    A leg's bound is its own, ``legs[i].bounds``: stated in ``[safety]``, or
    :func:`~pedalpath.robot.safety.faultcase.derive_unpowered_bound` of that leg's device,
    reference and desired path (the farthest point of its constant-phase loops; DeJong
    sec. 5.3, Figs. 7-8).  Not the larger of the two: with its phase held, each pedal can
    only move along its own unit's loops, so a drift past them is a fault of that leg (a
    slipping brake, a phase that was not held) that the other leg's longer loops must not
    hide.  Beyond the paper.

    Parameters
    ----------
    case : TwoLegCase
        The two-leg fault case (each leg's :class:`~pedalpath.robot.safety.faultcase.FaultCase`).
    """
    def one(i: int) -> tuple[float, str]:
        b = case.legs[i].bounds
        return b.unpowered_path_error, b.sources()["unpowered_path_error"]

    return one(0), one(1)


def two_leg_bound_sources(results: Any) -> dict[str, str]:
    """Where each leg's drift bound came from, for the safety layers of DeJong et al. (2011,
    sec. 3.9; the bound is beyond the paper): the ``robot faults --json`` ``bound_sources``
    entries ``two_legs.<side>.unpowered_path_error`` (:func:`leg_bounds`).

    Parameters
    ----------
    results : sequence of TwoLegScenarioResult
        The two-leg scenarios of one case; empty when none ran (then no entries).
    """
    if not results:
        return {}
    return {f"two_legs.{side}.unpowered_path_error": src
            for side, (_v, src) in zip(SIDES, results[0].leg_bounds, strict=True)}


def design_legs(sim_design: Any, legs: Any) -> tuple[LegModel, LegModel, Any, dict[str, Any]]:
    """``(left, right, shaft, case options)`` of a dependent ``[legs]`` design, built as
    :func:`pedalpath.robot.twoleg.run.run_two_legs` builds them (each leg's path, crank
    arms, reference, user and controller; the shaft's flywheel and damper).

    The two legs of DeJong sec. 5, each with its path, crank arms (sec. 5.4.1), reference (sec. 5.5)
    and user (sec. 6.1).

    Parameters
    ----------
    sim_design : Any
        A ``robot simulate`` design.
    legs : Any
        Its ``[legs]`` table (:class:`pedalpath.robot.twoleg.legs.LegsSpec`).
    """
    from pedalpath.robot.mechanism.device import Differential
    from pedalpath.robot.twoleg.legs import leg_users, prepare_leg
    from pedalpath.robot.twoleg.run import _controller

    if legs.mode != "dependent":
        raise DesignError(f"legs.mode: {legs.mode!r}; expected 'dependent' for the two-leg "
                          "fault scenarios (one shaft)", field="legs.mode")
    specs = (legs.left, legs.right)
    prepared = [prepare_leg(sim_design, specs[i], s) for i, s in enumerate(SIDES)]
    users = leg_users(sim_design, legs, prepared)
    models = [LegModel(dev, ref, users[i], _controller(sim_design.controller, specs[i]), path)
              for i, (dev, _jp, ref, path) in enumerate(prepared)]
    base = prepared[0][0].differential
    shaft = Differential(legs.flywheel_inertia if legs.flywheel_inertia is not None
                         else base.flywheel_inertia,
                         legs.damping if legs.damping is not None else base.damping)
    s, jp0 = sim_design.simulation, prepared[0][1]
    opts = {"initial_cadence": s.initial_cadence, "direction": jp0.direction,
            "theta3_start": float(jp0.theta3[0] + s.theta3_start), "gravity": s.gravity}
    return models[0], models[1], shaft, opts
