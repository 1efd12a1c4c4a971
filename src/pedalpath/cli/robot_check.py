"""``pedalpath robot check FILE``: is a pedal path valid on the cyclic robot?

Reads a robot design file (:mod:`pedalpath.design.robot`), dimensions the crank
arms when the file gives no device (:func:`pedalpath.robot.dimensioning.
dimension_device`), checks the path (:func:`pedalpath.robot.workspace.check_path`,
DeJong et al. 2011 sec. 5.4.1), fits the theta34 Fourier model (sec. 5.5) and
the apparent inertia (eq. (4)), and prints them.

``--json`` prints one JSON object (lengths in the file's length unit, angles in
degrees, pedal errors in mm); ``--out DIR`` writes Figs. 6-11 (PNG + SVG) and
``check.json``, staged so that a failed run writes nothing.  Exit status 0:
valid; 1: invalid (a report, not an error); 2: a user error
(:class:`~pedalpath.exceptions.DesignError`, printed by the dispatcher).

A *programme* file (``[[programme]]``, issue 4: one device, crank arms dimensioned
per path, DeJong sec. 5.4.1) is dispatched to
:func:`pedalpath.cli.robot_programme.run_programme`, whose names are re-exported here.
Exit 0 only if every path is valid.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any, TextIO

from pedalpath._output import check_out_dir, dumps_json
from pedalpath.cli._export import (
    add_export_argument,
    export_check,
    export_check_to,
    export_names,
    formats_of,
)
from pedalpath.design.common import load_toml
from pedalpath.design.robot import (
    RobotDesign,
    is_programme,
    load_robot_design,
    load_robot_programme,
    path_bounds,
)
from pedalpath.robot.device import Device
from pedalpath.robot.dimensioning import DeviceDimensions, dimension_device
from pedalpath.robot.fourier import FourierOrderError, Theta4Fourier, choose_order
from pedalpath.robot.inertia import ApparentInertia, apparent_inertia
from pedalpath.robot.workspace import (
    TorusReach,
    ValidityReport,
    check_path,
    contact_labels,
    torus_reach,
)

__all__ = ["CheckOutcome", "ProgrammeOutcome", "add_parser", "check_out_dir", "dumps",
           "path_folders", "programme_to_json", "run", "run_check", "run_programme", "to_json"]


@dataclass(frozen=True)
class CheckOutcome:
    """Everything ``robot check`` reports, in SI.

    Attributes
    ----------
    design : RobotDesign
    device : Device
        The given or dimensioned device.
    dimensions : DeviceDimensions or None
        Set when the crank arms were dimensioned.
    report : ValidityReport
    fourier : Theta4Fourier or None
        The chosen model (None for an invalid path).
    fourier_table : tuple of FourierOrderError
    inertia : ApparentInertia or None
    torus : TorusReach
    seconds : float
        Wall time of the computation [s].
    """

    design: RobotDesign
    device: Device
    dimensions: DeviceDimensions | None
    report: ValidityReport
    fourier: Theta4Fourier | None
    fourier_table: tuple[FourierOrderError, ...]
    inertia: ApparentInertia | None
    torus: TorusReach
    seconds: float


def run_check(design: RobotDesign) -> CheckOutcome:
    """Dimension (if needed), check, model and measure one design (the library glue)."""
    t0 = time.perf_counter()
    dims = None
    if design.device is None:
        dims = dimension_device(design.path, design.pantograph, rail_z=design.rail_z,
                                bounds=design.bounds, differential=design.differential,
                                n=design.check.samples)
        device = dims.device
    else:
        device = design.device
    c = design.check
    rep = check_path(device, design.path, c.samples, contact_tol=c.contact_tol,
                     min_separation=c.min_contact_separation, direction=c.direction)
    model: Theta4Fourier | None = None
    table: tuple[FourierOrderError, ...] = ()
    inertia: ApparentInertia | None = None
    if rep.joint_path is not None:
        model, table = choose_order(device, design.path, c.fourier_tol,
                                    max_order=c.fourier_max_order, joint_path=rep.joint_path)
        inertia = apparent_inertia(rep.joint_path, device.differential.flywheel_inertia)
    torus = torus_reach(device)
    return CheckOutcome(design, device, dims, rep, model, table, inertia, torus,
                        time.perf_counter() - t0)


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def _dimensions(o: CheckOutcome) -> dict[str, Any]:
    s = 1.0 / o.design.scale
    dev = o.device
    out: dict[str, Any] = {"length_unit": o.design.length_unit,
                           "dimensioned": o.dimensions is not None, "rail_z": dev.rail_z * s}
    for name, c in (("crank1", dev.crank1), ("crank2", dev.crank2)):
        lo, hi = c.stroke(dev.rail_z)
        out[name] = {"radius": c.radius * s, "rod_length": c.rod_length * s,
                     "pivot": [c.pivot[0] * s, c.pivot[1] * s], "side": c.side,
                     "rod_ratio": c.rod_length / c.radius, "stroke": [lo * s, hi * s]}
    pg = dev.pantograph
    zlo, zhi = pg.height_limits()
    out["pantograph"] = {"link_length": pg.link_length * s, "ratio": pg.ratio,
                         "separation_limits": [v * s for v in pg.separation_limits()],
                         "height_limits": [(dev.rail_z + zlo) * s, (dev.rail_z + zhi) * s]}
    return out


def to_json(o: CheckOutcome) -> dict[str, Any]:
    """The ``--json`` object (see the module docstring for units)."""
    r = o.report
    table = [{"order": t.order, "n_coefficients": t.n_coefficients,
              "max_pedal_error_mm": _num(t.max_path_error * 1e3),
              "max_pointwise_error_mm": _num(t.max_pointwise_error * 1e3)} for t in o.fourier_table]
    by = {t.order: t for t in o.fourier_table}
    three = {"three_coefficients_order_1_mm": _num(by[1].max_path_error * 1e3) if 1 in by else None,
             "three_harmonics_order_3_mm": _num(by[3].max_path_error * 1e3) if 3 in by else None}
    fourier = {
        "order": o.fourier.order if o.fourier else None,
        "n_coefficients": o.fourier.n_coefficients if o.fourier else None,
        "max_pedal_error_mm": _num(o.fourier.max_path_error * 1e3) if o.fourier else None,
        "tolerance_mm": o.design.check.fourier_tol * 1e3,
        "meets_tolerance": bool(
            o.fourier and o.fourier.max_path_error <= o.design.check.fourier_tol),
        "coefficients_rad": o.fourier.coefficients.tolist() if o.fourier else None,
        "three_term": three,
        "by_order": table,
    }
    ai = o.inertia
    return {
        "file": o.design.source,
        "title": o.design.title,
        "valid": bool(r.valid),
        "problems": list(r.problems),
        "codes": list(r.codes),
        "boundary_contacts": list(contact_labels(o.device)),
        "boundary_contacts_theta3_deg": [_num(math.degrees(v)) for v in r.boundary_contacts_theta3],
        "min_contact_separation_deg": _num(math.degrees(r.min_contact_separation)),
        "phase_range_deg": _num(math.degrees(r.phase_range)),
        "stroke_gaps_mm": (r.stroke_gaps * 1e3).tolist(),
        "dimensions": _dimensions(o),
        "torus_unreachable_fraction": o.torus.outside_limits,
        "fourier": fourier,
        "apparent_inertia_ratio": (
            {"min": ai.minimum, "max": ai.maximum, "mean": ai.mean, "gear_ratio": ai.gear_ratio,
             "unit": "1/m^2"} if ai else {"min": None, "max": None, "mean": None,
                                          "gear_ratio": None, "unit": "1/m^2"}),
        "seconds": o.seconds,
    }


def _print(o: CheckOutcome, out: TextIO) -> None:
    d = o.design
    u, s = d.length_unit, 1.0 / d.scale
    dev = o.device
    w = out.write
    head = f"pedalpath robot check: {d.source or '(design)'}"
    w(head + (f"  {d.title}" if d.title else "") + "\n")
    xlo, xhi, zlo, zhi = path_bounds(d.path)
    w(f"path {d.path.name!r}: {(xhi - xlo) * s:.1f} x {(zhi - zlo) * s:.1f} {u} "
      f"(x {xlo * s:.1f}..{xhi * s:.1f}, z {zlo * s:.1f}..{zhi * s:.1f} {u})\n")
    how = ("dimensioned for the path (DeJong sec. 5.4.1: strokes = slider ranges)"
           if o.dimensions else "as given")
    w(f"device, {how}:\n")
    pg = dev.pantograph
    hz = pg.height_limits()
    w(f"  pantograph: A-frame links {pg.link_length * s:.2f} {u}, ratio {pg.ratio:g}, pedal height"
      f" limits {(dev.rail_z + hz[0]) * s:.2f}..{(dev.rail_z + hz[1]) * s:.2f} {u}\n")
    for i, c in enumerate((dev.crank1, dev.crank2), start=1):
        lo, hi = c.stroke(dev.rail_z)
        w(f"  crank {i}: radius {c.radius * s:.2f} {u}, rod {c.rod_length * s:.2f} {u} "
          f"(L/r {c.rod_length / c.radius:.2f}), pivot ({c.pivot[0] * s:.2f}, {c.pivot[1] * s:.2f})"
          f" {u}, side {c.side:+d}, stroke {lo * s:.2f}..{hi * s:.2f} {u}\n")
    _print_report(o, out)


def _print_report(o: CheckOutcome, out: TextIO) -> None:
    """Validity, contacts, Fourier model, apparent inertia and time of one path."""
    d = o.design
    dev = o.device
    w = out.write
    r = o.report
    w(f"validity: {'VALID' if r.valid else 'INVALID'}\n")
    for p in r.problems:
        w(f"  - {p}\n")
    if r.joint_path is not None:
        for name, t3 in zip(contact_labels(dev), r.boundary_contacts_theta3, strict=True):
            w(f"  contact {name}: theta3 = {math.degrees(t3):.1f} deg\n")
        i, j = r.closest_contacts
        names = contact_labels(dev)
        w(f"  closest contacts: {math.degrees(r.min_contact_separation):.1f} deg of theta3 apart "
          f"({names[i]} / {names[j]})\n")
        w(f"  phase theta1 - theta2 varies over {math.degrees(r.phase_range):.1f} deg\n")
    w(f"  (theta1, theta2) torus where the A-frame cannot assemble: "
      f"{100 * o.torus.outside_limits:.1f} %\n")
    if o.fourier is not None:
        w(f"Fourier model theta4 = f(theta3) (DeJong sec. 5.5), tolerance "
          f"{d.check.fourier_tol * 1e3:.2f} mm:\n")
        w("  order  coefs  max path error [mm]  max pointwise error [mm]\n")
        for t in o.fourier_table:
            w(f"  {t.order:5d}  {t.n_coefficients:5d}  {t.max_path_error * 1e3:19.4f}  "
              f"{t.max_pointwise_error * 1e3:24.4f}\n")
        ok = o.fourier.max_path_error <= d.check.fourier_tol
        w(f"  chosen: order {o.fourier.order} ({o.fourier.n_coefficients} coefficients), "
          f"{o.fourier.max_path_error * 1e3:.4f} mm"
          + ("" if ok else " (tolerance NOT met)") + "\n")
        by = {t.order: t for t in o.fourier_table}
        if 1 in by and 3 in by:
            w(f"  DeJong's 'three-term' series: 3 coefficients (order 1) "
              f"{by[1].max_path_error * 1e3:.3f} mm; 3 harmonics (order 3) "
              f"{by[3].max_path_error * 1e3:.3f} mm\n")
    if o.inertia is not None:
        a = o.inertia
        w(f"apparent inertia m_app/I3 (DeJong eq. (4)): min {a.minimum:.1f}, max {a.maximum:.1f}, "
          f"mean {a.mean:.1f} 1/m^2; equivalent gear ratio {a.gear_ratio:.2f}\n")
    w(f"time: {o.seconds * 1e3:.1f} ms\n")


def _stage_figures(o: CheckOutcome, out: Any, sub: str = "") -> None:
    """Draw Figs. 6-11 of one path into the staging folder ``out`` (under ``sub/``)."""
    from pedalpath.plots import save_figure
    from pedalpath.plots import workspace as W

    r = o.report
    stage = out.path(f"{sub}/check.json" if sub else "check.json").parent
    figs: list[tuple[str, Callable[[], Any]]] = []
    if r.joint_path is not None:
        jp = r.joint_path
        figs.append(("fig6_four_spaces", lambda: W.fig6_four_spaces(o.device, jp)))
    figs.append(("fig7_constant_phase", lambda: W.fig7_constant_phase(o.device)))
    figs.append(("fig8_phases", lambda: W.fig8_phases(o.device, r.joint_path, o.design.path)))
    figs.append(("fig9_singularity_boundaries", lambda: W.fig9_singularity_boundaries(o.device)))
    figs.append(("fig10_workspace", lambda: W.fig10_workspace(o.device, o.design.path, r)))
    if o.inertia is not None:
        ai = o.inertia
        figs.append(("fig11_apparent_inertia", lambda: W.fig11_apparent_inertia(ai)))
    for stem, draw in figs:  # one figure open at a time (save_figure closes it)
        save_figure(draw(), stage, stem)


def _write_figures(o: CheckOutcome, folder: str, text: str, export: tuple[str, ...] = (),
                   export_stem: str = "design") -> list[str]:
    from pedalpath._output import OutputDir, atomic_open

    with OutputDir(folder) as out:
        _stage_figures(o, out)
        with atomic_open(out.path("check.json")) as fh:
            fh.write(text + "\n")
        if export:  # --export files, staged with the figures
            export_check(o, export, out, export_stem)
    return [str(p) for p in out.written]


def dumps(doc: dict[str, Any]) -> str:
    """``doc`` as strict JSON (non-finite numbers as null)."""
    return dumps_json(doc)



def run(args: argparse.Namespace) -> int:
    """Entry point of ``robot check`` (exit 0 valid, 1 invalid)."""
    check_out_dir(args.out)
    export = formats_of(getattr(args, "export", None))
    stem = FsPath(args.file).stem
    if is_programme(load_toml(args.file)):
        return _run_programme(args, load_robot_programme(args.file), export, stem)
    design = load_robot_design(args.file)
    o = run_check(design)
    doc = to_json(o)
    text = dumps(doc)  # before any output: a failure here prints nothing
    if args.out is not None:
        _write_figures(o, args.out, text, export, stem)
    elif export:
        export_check_to(o, export, None, stem)
    if args.json:
        sys.stdout.write(text + "\n")
    else:
        _print(o, sys.stdout)
        if args.out is not None:
            sys.stdout.write(f"figures written to {args.out}\n")
        if export:
            sys.stdout.write(f"exported to {args.out or '.'}: "
                             + ", ".join(export_names("check", export, stem)) + "\n")
    return 0 if o.report.valid else 1


def add_parser(robot_subparsers: Any) -> argparse.ArgumentParser:
    """Register ``check`` on the ``robot`` sub-command's subparsers."""
    p = robot_subparsers.add_parser(
        "check",
        help="check a pedal path, or a workout programme of paths, on the cyclic robot "
             "(validity, dimensions, Fourier model)",
        description=__doc__.splitlines()[0] if __doc__ else None,
    )
    p.add_argument("file", help="robot design file (TOML; [path] or [[programme]])")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", metavar="DIR", help="write Figs. 6-11 (PNG + SVG) and check.json "
                                                 "(a programme: one folder per path)")
    add_export_argument(p, "the device at the path's start with the pedal path, and the "
                           "joint path")
    p.set_defaults(func=run)
    return p


# ------------------------------------------------------------------ workout programmes
# The programme part lives in pedalpath.cli.robot_programme, which uses the single-path
# functions above: importing it at the very end (after they exist) avoids a cycle.
from pedalpath.cli.robot_programme import ProgrammeOutcome as ProgrammeOutcome  # noqa: E402
from pedalpath.cli.robot_programme import _run_programme as _run_programme  # noqa: E402
from pedalpath.cli.robot_programme import path_folders as path_folders  # noqa: E402
from pedalpath.cli.robot_programme import programme_to_json as programme_to_json  # noqa: E402
from pedalpath.cli.robot_programme import run_programme as run_programme  # noqa: E402
