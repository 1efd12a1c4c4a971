"""``pedalpath robot simulate FILE``: the cyclic robot, controller and user (DeJong 2011 sec. 6).

Reads a simulation design file (:mod:`pedalpath.design.simulate`), dimensions the crank
arms if needed, checks the path, builds the theta34 reference (sec. 5.5) and the user
force (sec. 6.1), simulates (:func:`pedalpath.robot.simulate.simulate`), analyses the
last cycles (:func:`pedalpath.robot.analysis.analyze`, sec. 6.2-6.3) and prints a table
with the paper's section 6.2 figures beside pedalpath's.

``--json`` prints one JSON object (powers in W, torques in N m, speeds in rad/s, path
errors in mm, cadence in rpm); ``--out DIR`` writes Figs. 12-14 (PNG + SVG), an animated
GIF of one cycle and ``simulate.json``, staged so that a failed run writes nothing;
``--cycles N`` overrides ``simulation.cycles``; ``--export dxf,svg,csv`` writes the device
at the end of the run with the desired path (DXF/SVG) and the time series (CSV) into
``--out DIR`` or the current folder, named after the design file
(:mod:`pedalpath.cli._export`), staged with the figures.  Exit status 0: the section 6.2 targets
are met (max path error < 2 mm, P3 <= 0 throughout, actuators at 3-4 at least 1.5x
smaller than at 1-2 by peak power); 1: a target is missed; 2: a user error (DesignError
or SimulationError, printed by the dispatcher as one line).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path as FsPath
from typing import Any, TextIO

from pedalpath._output import OutputDir, check_out_dir, dumps_json
from pedalpath.cli._export import add_export_argument, export_names, formats_of
from pedalpath.design.simulate import SimulationDesign, load_simulation_design
from pedalpath.exceptions import DesignError
from pedalpath.robot.analysis import PAPER_SECTION_6_2, Analysis, analyze
from pedalpath.robot.control import Theta4Reference
from pedalpath.robot.device import CrankArm, Device
from pedalpath.robot.kinematics import JointPath
from pedalpath.robot.simulate import SimulationResult, simulate
from pedalpath.robot.user import UserForce, fit_user_force
from pedalpath.units import RPM

__all__ = ["SimulationOutcome", "add_parser", "prepare", "run", "run_simulation", "to_json"]

TARGET_PATH_ERROR = 2e-3  # [m] DeJong sec. 6.2: "less than 2 mm"
TARGET_SIZE_RATIO = 1.5  # 3-4 actuators at least 1.5x smaller than 1-2 (issue 5)


@dataclass(frozen=True)
class SimulationOutcome:
    """Everything ``robot simulate`` reports (SI)."""

    design: SimulationDesign
    device: Device
    joint_path: JointPath
    reference: Theta4Reference
    user: UserForce
    result: SimulationResult
    analysis: Analysis
    seconds: float

    @property
    def targets(self) -> dict[str, bool]:
        a = self.analysis
        return {"max_path_error_below_2mm": a.max_path_error < TARGET_PATH_ERROR,
                "p3_always_absorbing": a.p3_always_absorbing,
                "actuators_3_4_at_least_1.5x_smaller": a.size_ratio >= TARGET_SIZE_RATIO}


def _with_masses(device: Device, design: SimulationDesign) -> Device:
    m = design.masses
    if m is None:
        return device

    def one(c: CrankArm) -> CrankArm:
        ci = m.crank_inertia if m.crank_inertia is not None else m.crank_mass * c.radius**2 / 12
        ri = m.rod_inertia if m.rod_inertia is not None else m.rod_mass * c.rod_length**2 / 12
        return replace(c, crank_mass=m.crank_mass, rod_mass=m.rod_mass,
                       slider_mass=m.slider_mass, crank_inertia=ci, rod_inertia=ri)

    return replace(device, crank1=one(device.crank1), crank2=one(device.crank2)).validate()


def prepare(design: SimulationDesign) -> tuple[Device, JointPath, Theta4Reference, UserForce]:
    """Device (dimensioned if needed, with masses), joint path, reference and user force."""
    from pedalpath.robot.dimensioning import dimension_device
    from pedalpath.robot.fourier import choose_order, fit_theta4_fourier
    from pedalpath.robot.workspace import check_path

    rd = design.robot
    if rd.device is None:
        device = dimension_device(rd.path, rd.pantograph, rail_z=rd.rail_z, bounds=rd.bounds,
                                  differential=rd.differential, n=rd.check.samples).device
    else:
        device = rd.device
    device = _with_masses(device, design)
    c = rd.check
    rep = check_path(device, rd.path, c.samples, contact_tol=c.contact_tol,
                     min_separation=c.min_contact_separation, direction=c.direction)
    if rep.joint_path is None or not rep.valid:
        raise DesignError("path: not valid on this device (" + "; ".join(rep.problems)
                          + "); expected a valid path (see `pedalpath robot check`)",
                          field="path")
    jp = rep.joint_path
    if design.reference_order is None:
        model, _ = choose_order(device, rd.path, c.fourier_tol, max_order=c.fourier_max_order,
                                joint_path=jp)
    else:
        model = fit_theta4_fourier(device, jp, design.reference_order)
    ref = Theta4Reference.from_function(model.evaluate, model.order)
    us = design.user
    if not us.enabled:
        return device, jp, ref, UserForce.zero()
    b = device.differential.damping
    cadence = us.cadence
    if us.power is not None and cadence is None:
        if b <= 0:
            raise DesignError("user.cadence_rpm: missing and the damping is 0, so b w^2 = P "
                              "gives no cadence; expected user.cadence_rpm",
                              field="user.cadence_rpm")
        cadence = math.sqrt(us.power / b)  # b w^2 = P
    user = fit_user_force(us.model, jp.theta3, jp.pedal, rd.path.centroid, n_terms=us.n_terms,
                          power=us.power, cadence=cadence)
    return device, jp, ref, user


def run_simulation(design: SimulationDesign, progress: Any = None) -> SimulationOutcome:
    """The library glue: prepare, simulate, analyse."""
    t0 = time.perf_counter()
    device, jp, ref, user = prepare(design)
    s = design.simulation
    # load the compiled kernels first, so wall_seconds measures the integration alone
    simulate(device, ref, user, design.controller, duration=2.0 / s.rate, rate=s.rate,
             method=s.method,  # type: ignore[arg-type]
             initial_cadence=s.initial_cadence, theta3_start=jp.theta3[0],
             direction=jp.direction)
    res = simulate(device, ref, user, design.controller, cycles=s.cycles, rate=s.rate,
                   method=s.method,  # type: ignore[arg-type]
                   initial_cadence=s.initial_cadence, theta3_start=jp.theta3[0] + s.theta3_start,
                   direction=jp.direction, desired_path=design.robot.path, gravity=s.gravity,
                   steady_tol=s.steady_tol, progress=progress)
    an = analyze(res, s.analysis_cycles)
    return SimulationOutcome(design, device, jp, ref, user, res, an, time.perf_counter() - t0)


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def to_json(o: SimulationOutcome) -> dict[str, Any]:
    """The ``--json`` object (units in the module docstring)."""
    a, r = o.analysis, o.result
    ai = a.apparent_inertia_ratio
    acts = {k: {"peak_power_w": v.peak_power, "peak_torque_nm": v.peak_torque,
                "peak_speed_rad_s": v.peak_speed, "corner_power_w": v.corner_power,
                "mean_power_w": v.mean_power, "max_power_w": v.max_power,
                "min_power_w": v.min_power, "net_energy_per_cycle_j": v.net_energy_per_cycle,
                "storage_energy_j": v.storage_energy} for k, v in a.ratings.items()}
    dev = o.device
    return {
        "file": o.design.robot.source,
        "title": o.design.robot.title,
        "cadence_rpm": a.cadence / RPM,
        "cadence_bw2_rpm": (math.sqrt(a.user_power / dev.differential.damping) / RPM
                            if dev.differential.damping > 0 and a.user_power > 0 else None),
        "user_power_w": a.user_power,
        "damper_power_w": a.damper_power,
        "controller_power_w": a.controller_power,
        "max_path_error_mm": a.max_path_error * 1e3,
        "rms_path_error_mm": a.rms_path_error * 1e3,
        "max_commanded_path_error_mm": a.max_commanded_error * 1e3,
        "actuators": acts,
        "size_ratio_12_over_34": a.size_ratio,
        "p3_always_absorbing": a.p3_always_absorbing,
        "passive_3_4": a.passive_3_4,
        "passivity": a.passivity,
        "power_identity_max_error_w": a.power_identity_max_error,
        "apparent_inertia_ratio": {"min": float(ai.min()), "max": float(ai.max()),
                                   "mean": float(ai.mean()),
                                   "gear_ratio": math.sqrt(float(ai.mean())), "unit": "1/m^2"},
        "steady": r.steady,
        "steady_cycle": r.steady_cycle,
        "cycle_cadence_rpm": (r.cycle_cadence / RPM).tolist(),
        "user": {"scale": o.user.scale, "work_per_cycle_j": o.user.work_per_cycle,
                 "peak_force_n": o.user.peak_force,
                 "peak_force_bw": _num(o.user.peak_force / o.user.body_weight),
                 "n_terms": o.user.n_terms, "fit_error_mean": o.user.fit_error_mean,
                 "fit_error_max": o.user.fit_error_max},
        "controller": {"stiffness": o.design.controller.stiffness,
                       "damping": o.design.controller.damping,
                       "projection": o.design.controller.projection.value,
                       "sample_rate_hz": o.design.controller.sample_rate,
                       "encoder_counts": o.design.controller.encoder_counts,
                       "reference_order": o.reference.order},
        "method": r.method,
        "rate_hz": 1.0 / r.dt,
        "n_rhs": r.n_rhs,
        "simulated_seconds": r.simulated_seconds,
        "wall_seconds": r.wall_seconds,
        "total_seconds": o.seconds,
        "targets": o.targets,
        "paper": PAPER_SECTION_6_2,
    }


def _print(o: SimulationOutcome, out: TextIO) -> None:
    a, r, d = o.analysis, o.result, o.design
    w = out.write
    w(f"pedalpath robot simulate: {d.robot.source or '(design)'}"
      + (f"  {d.robot.title}" if d.robot.title else "") + "\n")
    dev = o.device
    df = dev.differential
    w(f"device: cranks r = {dev.crank1.radius * 100:.1f} / {dev.crank2.radius * 100:.1f} cm, "
      f"rods {dev.crank1.rod_length * 100:.1f} / {dev.crank2.rod_length * 100:.1f} cm, A-frame "
      f"{dev.pantograph.link_length * 100:.0f} cm; I3 = {df.flywheel_inertia:g} kg m^2, "
      f"b = {df.damping:g} N m s, I4 = {df.rotor_inertia:g} kg m^2\n")
    u = o.user
    if u.work_per_cycle:
        bw = (f", peak {u.peak_force:.0f} N = {u.peak_force / u.body_weight:.2f} body weights"
              if math.isfinite(u.body_weight) else f", peak {u.peak_force:.0f} N")
        w(f"user: x{u.scale:.3f} to {d.user.power or 0:g} W, {u.work_per_cycle:.1f} J per cycle"
          f"{bw}; {u.n_terms}-term Fourier fit in theta3, mean error "
          f"{100 * u.fit_error_mean:.2f} % (DeJong: < 2 %)\n")
    c = d.controller
    w(f"controller: K = {c.stiffness:g} N m/rad, B = {c.damping:g} N m s/rad, projection "
      f"{c.projection.value}, reference {o.reference.order} harmonics"
      + (f", sampled at {c.sample_rate:g} Hz" if c.sample_rate else "") + "\n")
    rt = r.simulated_seconds / max(r.wall_seconds, 1e-12)
    w(f"simulated {r.simulated_seconds:.2f} s ({r.cycle_cadence.size} cycles) in "
      f"{r.wall_seconds * 1e3:.1f} ms ({r.method} at {1 / r.dt:g} Hz, {rt:.0f}x real time); "
      + (f"steady from cycle {r.steady_cycle}" if r.steady else "NOT steady (run more cycles)")
      + f"; analysed the last {a.cycles} cycles\n\n")
    P = PAPER_SECTION_6_2
    rows: list[tuple[str, str, str]] = [
        ("cadence [rpm]", f"{a.cadence / RPM:.1f}", f"{P['cadence_rpm']:g}"),
        ("user power [W]", f"{a.user_power:.1f}", f"{P['user_power_w']:g}"),
        ("damper power b w^2 [W]", f"{a.damper_power:.1f}", "311 at 90 rpm"),
        ("max path error [mm]", f"{a.max_path_error * 1e3:.2f}", "< 2"),
        ("rms path error [mm]", f"{a.rms_path_error * 1e3:.2f}", "-"),
        ("P3 <= 0 throughout", "yes" if a.p3_always_absorbing else "NO", "yes"),
    ]
    pp = P["peak_power_w"]
    for k in ("1", "2", "3", "4"):
        rk = a.ratings[k]
        rows.append((f"peak power at {k} [W]", f"{rk.peak_power:.0f}", f"{pp[k]:g}"))
    for k in ("1", "2", "3", "4"):
        rk = a.ratings[k]
        rows.append((f"  {k}: peak torque [N m] / speed [rad/s]",
                     f"{rk.peak_torque:.0f} / {rk.peak_speed:.2f}", "-"))
    rows += [
        ("size ratio 1-2 : 3-4 (peak power)", f"{a.size_ratio:.2f}",
         f"{max(pp['1'], pp['2']) / max(pp['3'], pp['4']):.2f}"),
        ("P1 + P2 - P3 - P4, max [W]", f"{a.power_identity_max_error:.1e}", "0 (identity)"),
        ("net energy per cycle 1-2 / 3-4 [J]",
         f"{a.ratings['1'].net_energy_per_cycle + a.ratings['2'].net_energy_per_cycle:.1f} / "
         f"{a.ratings['3'].net_energy_per_cycle + a.ratings['4'].net_energy_per_cycle:.1f}",
         "equal, negative"),
    ]
    ai = a.apparent_inertia_ratio
    rows.append(("apparent inertia m_app/I3 [1/m^2]",
                 f"{ai.min():.1f}..{ai.max():.1f}, mean {ai.mean():.1f}", "8..136, mean 32"))
    wid = max(len(x[0]) for x in rows) + 2
    w(f"{'':{wid}}{'pedalpath':>26}  DeJong 2011 sec. 6.2\n")
    for name, ours, theirs in rows:
        w(f"{name:{wid}}{ours:>26}  {theirs}\n")
    w("\n" + a.passivity + "\n")
    tg = o.targets
    w("targets: " + ", ".join(f"{k} {'met' if v else 'MISSED'}" for k, v in tg.items()) + "\n")


def _write_outputs(o: SimulationOutcome, folder: str | None, export: Sequence[str] = (),
                   stem: str = "design") -> list[str]:
    """Figures, ``cycle.gif`` and ``simulate.json`` into ``folder`` (when given) and the
    ``--export`` files (:func:`pedalpath.cli._export.export_simulation`) into ``folder`` or
    the current folder, all staged in one OutputDir: a failure writes nothing."""
    from pedalpath.cli._export import ExportStage, export_simulation

    with ExportStage(folder if folder is not None else ".") as out:
        if folder is not None:
            _write_figures(o, out)
        if export:
            export_simulation(o, export, out, stem)
    return [str(p) for p in out.written]


def _write_figures(o: SimulationOutcome, out: OutputDir) -> None:
    from pedalpath._output import atomic_open
    from pedalpath.animate import animate_cycle
    from pedalpath.plots import dynamics as D
    from pedalpath.plots import save_figure

    stage = out.path("simulate.json").parent
    save_figure(D.fig12_torques(o.result, o.device, o.reference, o.design.robot.path),
                stage, "fig12_torques")
    save_figure(D.fig13_power(o.result, o.analysis), stage, "fig13_power")
    save_figure(D.fig14_speed_torque(o.analysis), stage, "fig14_speed_torque")
    save_figure(D.fig_cadence(o.result), stage, "cadence")
    animate_cycle(o.result, o.device, o.design.robot.path, out.path("cycle.gif"))
    with atomic_open(out.path("simulate.json")) as fh:
        fh.write(dumps_json(to_json(o)))


def run(args: argparse.Namespace) -> int:
    """Entry point of ``robot simulate`` (exit 0: targets met, 1: a target missed)."""
    check_out_dir(args.out)
    export = formats_of(getattr(args, "export", None))
    design = load_simulation_design(args.file)
    if args.cycles is not None:
        if not (math.isfinite(args.cycles) and 0 < args.cycles <= 10_000):
            raise DesignError(f"--cycles: {args.cycles!r}; expected a number in (0, 10000]",
                              field="--cycles")
        design = replace(design, simulation=replace(design.simulation, cycles=args.cycles))
    from tqdm import tqdm

    with tqdm(total=100, file=sys.stderr, disable=not sys.stderr.isatty(), desc="simulate",
              unit="%") as bar:
        def progress(f: float) -> None:
            bar.update(round(100 * f) - bar.n)

        o = run_simulation(design, progress)
    stem = FsPath(args.file).stem
    if args.out is not None or export:
        _write_outputs(o, args.out, export, stem)
    if args.json:
        sys.stdout.write(dumps_json(to_json(o)) + "\n")
    else:
        _print(o, sys.stdout)
        if args.out is not None:
            sys.stdout.write(f"figures written to {args.out}\n")
        if export:
            sys.stdout.write(f"exported to {args.out or '.'}: "
                             + ", ".join(export_names("simulate", export, stem)) + "\n")
    return 0 if all(o.targets.values()) else 1


def add_parser(robot_subparsers: Any) -> argparse.ArgumentParser:
    """Register ``simulate`` on the ``robot`` sub-command's subparsers."""
    p = robot_subparsers.add_parser(
        "simulate",
        help="simulate the cyclic robot with its path controller and a user (DeJong sec. 6)",
        description=__doc__.splitlines()[0] if __doc__ else None,
    )
    p.add_argument("file", help="simulation design file (TOML)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", metavar="DIR",
                   help="write Figs. 12-14 (PNG + SVG), cycle.gif and simulate.json")
    p.add_argument("--cycles", type=float, metavar="N", help="override simulation.cycles")
    add_export_argument(p, "the device at the end of the run with the desired path, and "
                           "the time series")
    p.set_defaults(func=run)
    return p
