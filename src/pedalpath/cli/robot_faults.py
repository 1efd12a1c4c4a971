"""``pedalpath robot faults FILE``: run every fault scenario with the safety supervisor.

Reads a simulation design file with an optional ``[safety]`` table
(:mod:`pedalpath.design.safety`), prepares the device, reference and user as
``robot simulate`` does, derives the supervisor's ratings and thresholds from a nominal
probe run (unless the file gives them), runs the scenarios of
:func:`pedalpath.robot.faults.standard_scenarios` and reports, per scenario: pass/fail
against its criteria, max path error, max pedal speed, peak actuator-4 torque and power,
time to standstill and the energy left in the flywheel over time.

``--json`` prints one JSON object (SI units named in the keys); ``--out DIR`` writes one
figure per scenario, a summary figure (PNG + SVG) and ``faults.json``, staged so that a
failed run writes nothing.  Exit status 0: every scenario passes; 1: some scenario fails
its criteria; 2: a user error (:class:`~pedalpath.exceptions.DesignError`).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from typing import Any, TextIO

from pedalpath._output import check_out_dir, dumps_json
from pedalpath.design.safety import FaultDesign, load_fault_design
from pedalpath.exceptions import DesignError
from pedalpath.robot.faults import (
    BOOKS,
    FaultCase,
    ScenarioResult,
    prepare_case,
    run_all,
    user_variants,
)
from pedalpath.robot.safety import LAYER_TABLE, SafetyLimits
from pedalpath.robot.user import UserForceShape

__all__ = ["FaultsOutcome", "add_parser", "run", "run_faults", "to_json"]


@dataclass(frozen=True)
class FaultsOutcome:
    """Everything ``robot faults`` reports (SI)."""

    design: FaultDesign
    case: FaultCase
    results: tuple[ScenarioResult, ...]
    seconds: float

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)


def run_faults(design: FaultDesign, progress: Any = None) -> FaultsOutcome:
    """The library glue: prepare the case, derive the limits, run every scenario."""
    from pedalpath.cli.robot_simulate import prepare

    t0 = time.perf_counter()
    sd = design.simulation
    if not sd.user.enabled:
        raise DesignError("user.enabled: false; expected a user (the fault scenarios switch "
                          "the user's force: stop, leave, push twice as hard, reverse)",
                          field="user.enabled")
    device, jp, ref, user = prepare(sd)
    shape = sd.user.model if isinstance(sd.user.model, UserForceShape) else None
    users = user_variants(user, shape=shape, joint_path=jp, center=sd.robot.path.centroid)
    sf = design.safety
    case, probe = prepare_case(device, ref, users, sd.controller, desired_path=sd.robot.path,
                               bounds=sf.bounds, limit_overrides=sf.limit_overrides,
                               direction=jp.direction,
                               initial_cadence=sd.simulation.initial_cadence, rate=sf.rate,
                               feedforward=sf.feedforward, theta3_start=float(jp.theta3[0]))
    results = run_all(case, probe, duration=sf.duration, progress=progress)
    return FaultsOutcome(design, case, results, time.perf_counter() - t0)


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def _limits_json(lim: SafetyLimits) -> dict[str, Any]:
    return {k: getattr(lim, k) for k in lim.__dataclass_fields__}


def _scenario_json(r: ScenarioResult) -> dict[str, Any]:
    run = r.run
    step = max(1, int(round(0.05 / float(run.t[1] - run.t[0]))))
    sl = slice(None, None, step)
    return {
        "name": r.scenario.name,
        "description": r.scenario.description,
        "passed": r.passed,
        "checks": [{"name": c.name, "value": _num(c.value), "bound": _num(c.bound),
                    "passed": c.passed} for c in r.checks],
        "max_path_error_mm": _num(r.max_path_error * 1e3),
        "max_unpowered_path_error_mm": _num(r.max_unpowered_path_error * 1e3),
        "max_pedal_speed_m_s": _num(r.max_pedal_speed),
        "peak_torque4_nm": _num(r.peak_torque4),
        "peak_power4_w": _num(r.peak_power4),
        "time_to_standstill_s": _num(r.time_to_standstill),
        "trips": [{"layer": lay.name, "t_s": t} for lay, t in run.trips],
        "saturated_samples": run.saturations,
        "energy_books_j": {k: float(v) for k, v in zip(BOOKS, run.books[-1], strict=True)},
        "stored_energy_change_j": float(run.energy[-1] - run.energy[0]),
        "balance_residual": run.balance_residual,
        "flywheel_energy_j": {"t_s": run.t[sl].tolist(),
                              "energy_j": run.flywheel_energy[sl].tolist()},
    }


def to_json(o: FaultsOutcome) -> dict[str, Any]:
    """The ``--json`` object."""
    lim = o.case.limits
    b = o.case.bounds
    return {
        "file": o.design.simulation.robot.source,
        "passed": o.passed,
        "limits": _limits_json(lim),
        "flywheel_time_constant_s": lim.time_constant(
            o.case.device.differential.flywheel_inertia),
        "bounds": {"path_error_m": b.path_error, "unpowered_path_error_m":
                   b.unpowered_path_error, "standstill_time_s": b.standstill_time,
                   "balance": b.balance},
        "layers": [{"priority": int(s.layer), "layer": s.layer.name, "trigger": s.trigger,
                    "threshold": s.threshold, "response": s.response.name,
                    "latching": s.latching} for s in LAYER_TABLE],
        "scenarios": [_scenario_json(r) for r in o.results],
        "seconds": o.seconds,
    }


def _f(x: float, scale: float = 1.0, fmt: str = "8.2f") -> str:
    return format(x * scale, fmt) if math.isfinite(x) else format("-", ">" + fmt[:-2].split(
        ".")[0])


def _print(o: FaultsOutcome, out: TextIO) -> None:
    w = out.write
    lim, b = o.case.limits, o.case.bounds
    I3 = o.case.device.differential.flywheel_inertia
    w(f"pedalpath robot faults: {o.design.simulation.robot.source or '(design)'}\n")
    w(f"supervisor: actuator 4 {lim.torque_rating_4:.0f} N m / {lim.power_rating_4:.0f} W; "
      f"b_max {lim.damping_max:.1f} N m s (I3/b_max = {lim.time_constant(I3):.2f} s); "
      f"holding brakes {lim.hold_torque_3:.0f} / {lim.hold_torque_4:.0f} N m after "
      f"{lim.brake_delay * 1e3:.0f} ms\n")
    w(f"bounds: path error {b.path_error * 1e3:.1f} mm while controlled, "
      f"{b.unpowered_path_error * 1e3:.0f} mm after lock / power cut; standstill within "
      f"{b.standstill_time:.1f} s; energy books to {b.balance:.0e}\n")
    w(f"{'scenario':15s} {'verdict':7s} {'err mm':>8s} {'err* mm':>8s} {'v m/s':>8s} "
      f"{'tau4 Nm':>8s} {'P4 W':>8s} {'stop s':>8s} {'E_end J':>8s}  trips\n")
    for r in o.results:
        trips = ", ".join(f"{lay.name}@{t:.2f}" for lay, t in r.run.trips) or "-"
        w(f"{r.scenario.name:15s} {'PASS' if r.passed else 'FAIL':7s} "
          f"{_f(r.max_path_error, 1e3)} {_f(r.max_unpowered_path_error, 1e3)} "
          f"{_f(r.max_pedal_speed)} {_f(r.peak_torque4, 1, '8.0f')} "
          f"{_f(r.peak_power4, 1, '8.0f')} {_f(r.time_to_standstill)} "
          f"{_f(float(r.run.flywheel_energy[-1]), 1, '8.1f')}  {trips}\n")
        for c in r.checks:
            if not c.passed:
                w(f"    failed: {c.name}: {c.value:.4g} (bound {c.bound:.4g})\n")
    w("err*: after the phase is locked or power cut (constant-phase loop); "
      f"{sum(r.passed for r in o.results)}/{len(o.results)} scenarios pass; "
      f"time {o.seconds:.1f} s\n")


def _write_outputs(o: FaultsOutcome, folder: str) -> list[str]:
    from pedalpath._output import OutputDir, atomic_open
    from pedalpath.plots import faults as FP
    from pedalpath.plots import save_figure

    with OutputDir(folder) as out:
        stage = out.path("faults.json").parent
        for r in o.results:
            save_figure(FP.fig_scenario(r, r.scenario.limits or o.case.limits), stage,
                        f"fault_{r.scenario.name}")
        save_figure(FP.fig_summary(o.results), stage, "faults_summary")
        with atomic_open(out.path("faults.json")) as fh:
            fh.write(dumps_json(to_json(o)))
    return [str(p) for p in out.written]


def run(args: argparse.Namespace) -> int:
    """Entry point of ``robot faults`` (exit 0 all pass, 1 some scenario fails)."""
    check_out_dir(args.out)
    design = load_fault_design(args.file)
    progress = None
    if sys.stderr.isatty() and not args.json:
        def progress(name: str) -> None:
            sys.stderr.write(f"  running {name} ...\r")
    o = run_faults(design, progress)
    if args.out is not None:
        _write_outputs(o, args.out)
    if args.json:
        sys.stdout.write(dumps_json(to_json(o)) + "\n")
    else:
        _print(o, sys.stdout)
        if args.out is not None:
            sys.stdout.write(f"figures written to {args.out}\n")
    return 0 if o.passed else 1


def add_parser(robot_subparsers: Any) -> argparse.ArgumentParser:
    """Register ``faults`` on the ``robot`` sub-command's subparsers."""
    p = robot_subparsers.add_parser(
        "faults",
        help="run the fault scenarios with the safety supervisor (DeJong sec. 3.9)",
        description=__doc__.splitlines()[0] if __doc__ else None,
    )
    p.add_argument("file", help="simulation design file (TOML) with an optional [safety]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", metavar="DIR", help="write figures (PNG + SVG) and faults.json")
    p.set_defaults(func=run)
    return p

