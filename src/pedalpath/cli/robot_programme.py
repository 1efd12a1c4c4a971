"""``pedalpath robot check FILE`` for a workout programme (``[[programme]]``, issue 4).

The programme is dimensioned as a whole
(:func:`pedalpath.robot.dimensioning.dimension_programme`, DeJong et al. 2011 sec. 5.4.1:
"offline actuating the lengths of three of the four Crank Arm links"), then every path
gets the full single-path check (:func:`pedalpath.cli.robot_check.run_check`) on its
adjusted device, the path placed fore-aft by its ``shift_x`` (:func:`run_programme`).
``--json``: ``{"programme": true, "device": {shared part}, "paths": [{single-path object,
"setting": {...}}, ...], "valid": all valid, "seconds"}``; ``--out DIR``: the figures and
``check.json`` of path ``k`` in ``DIR/<slug of its name>/`` (:func:`path_folders`) and the
programme's ``check.json`` in ``DIR``; ``--export``: ``STEM_<slug>.*`` per path (in
``DIR/<slug>/`` with ``--out``). Exit 0 only if every path is valid.

:mod:`pedalpath.cli.robot_check` re-exports the public names and dispatches a programme
file here.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from dataclasses import dataclass, replace
from typing import Any, TextIO

import numpy as np

from pedalpath.cli._export import ExportStage, export_check, export_names
from pedalpath.design.robot import RobotProgramme, path_bounds
from pedalpath.exceptions import DesignError
from pedalpath.robot.dimensioning import (
    DeviceDimensions,
    ProgrammeDimensions,
    device_size,
    dimension_programme,
)

__all__ = ["ProgrammeOutcome", "path_folders", "programme_to_json", "run_programme"]


@dataclass(frozen=True)
class ProgrammeOutcome:
    """What ``robot check`` reports for a programme file (``[[programme]]``), in SI.

    Attributes
    ----------
    programme : RobotProgramme
    dimensions : ProgrammeDimensions
        The shared device and the per-path settings
        (:func:`pedalpath.robot.dimensioning.dimension_programme`).
    paths : tuple of CheckOutcome
        The full single-path check of each path on its adjusted device, the path placed
        fore-aft by its ``shift_x``; ``paths[k].design.path`` is that placed path.
    seconds : float
        Wall time of the whole computation [s].
    """

    programme: RobotProgramme
    dimensions: ProgrammeDimensions
    paths: tuple[CheckOutcome, ...]
    seconds: float

    @property
    def valid(self) -> bool:
        """Every path valid on its adjusted device."""
        return all(o.report.valid for o in self.paths)


def _renamed(exc: DesignError) -> DesignError:
    """``dimension_programme`` names path ``k`` ``paths[k]``; the file calls it
    ``programme[k]``."""
    f, msg = exc.field or "", str(exc)
    if not f.startswith("paths["):
        return exc
    new = "programme" + f[len("paths"):]
    return DesignError(msg.replace(f, new, 1), field=new)


def run_programme(prog: RobotProgramme) -> ProgrammeOutcome:
    """Dimension a programme (DeJong 2011 sec. 5.4.1, offline link adjustment), then run
    :func:`pedalpath.cli.robot_check.run_check` on every path with its adjusted device.

    Raises
    ------
    DesignError
        A path the pantograph cannot reach or a slider that reverses (naming
        ``programme[k]``), or bounds no single device meets (naming the
        ``dimensioning`` key).
    """
    t0 = time.perf_counter()
    try:
        dims = dimension_programme(prog.paths, prog.pantograph, rail_z=prog.rail_z,
                                   bounds=prog.bounds, allow_shift=prog.allow_shift,
                                   differential=prog.differential, n=prog.check.samples)
    except DesignError as exc:
        raise _renamed(exc) from None
    outs = []
    for st in dims.settings:
        dev = st.device
        o = _rc.run_check(prog.design_for(st.index, dev, st.shift_x))
        ranges = np.array([c.stroke(dev.rail_z) for c in (dev.crank1, dev.crank2)])
        ratios = np.array([c.rod_length / c.radius for c in (dev.crank1, dev.crank2)])
        outs.append(replace(o, dimensions=DeviceDimensions(dev, ranges, ratios,
                                                           device_size(dev))))
    return ProgrammeOutcome(prog, dims, tuple(outs), time.perf_counter() - t0)


def _fixed_values(po: ProgrammeOutcome) -> dict[str, Any]:
    s = 1.0 / po.programme.scale
    d0 = po.dimensions.settings[0].device
    vals: dict[str, Any] = {"crank_axis": [po.dimensions.pivot[0] * s,
                                           po.dimensions.pivot[1] * s]}
    for name in po.dimensions.fixed:
        if "." in name:  # "crank1.rod_length"; "crank axis" is the pivot above
            arm, attr = name.split(".")
            vals[name] = getattr(getattr(d0, arm), attr) * s
    return vals


def _setting(po: ProgrammeOutcome, k: int) -> dict[str, Any]:
    s = 1.0 / po.programme.scale
    st = po.dimensions.settings[k]
    dev = st.device
    return {"index": k, "name": po.programme.path_name(k),
            "crank1_radius": st.crank1_radius * s, "crank1_rod_length": st.crank1_rod * s,
            "crank2_radius": st.crank2_radius * s, "crank2_rod_length": st.crank2_rod * s,
            "shift_x": st.shift_x * s,
            "rod_ratios": [dev.crank1.rod_length / dev.crank1.radius,
                           dev.crank2.rod_length / dev.crank2.radius],
            "size": device_size(dev) * s}


def programme_to_json(po: ProgrammeOutcome) -> dict[str, Any]:
    """The ``--json`` object of a programme: the shared device, one single-path object
    (:func:`pedalpath.cli.robot_check.to_json`) per path with its ``setting``, ``valid``
    (all paths) and ``seconds``."""
    p = po.programme
    s = 1.0 / p.scale
    pg, diff = p.pantograph, p.differential
    zlo, zhi = pg.height_limits()
    device = {
        "length_unit": p.length_unit, "rail_z": p.rail_z * s,
        "crank_axis": [po.dimensions.pivot[0] * s, po.dimensions.pivot[1] * s],
        "sides": list(p.bounds.sides), "allow_shift": p.allow_shift,
        "fixed": _fixed_values(po), "adjusted": list(po.dimensions.adjusted),
        "pantograph": {"link_length": pg.link_length * s, "ratio": pg.ratio,
                       "separation_limits": [v * s for v in pg.separation_limits()],
                       "height_limits": [(p.rail_z + zlo) * s, (p.rail_z + zhi) * s]},
        "differential": {"flywheel_inertia": diff.flywheel_inertia, "damping": diff.damping},
    }
    paths = [{**_rc.to_json(o), "setting": _setting(po, k)} for k, o in enumerate(po.paths)]
    return {"programme": True, "file": p.source, "title": p.title, "device": device,
            "paths": paths, "valid": po.valid, "seconds": po.seconds}


def _print_programme(po: ProgrammeOutcome, out: TextIO) -> None:
    p = po.programme
    u, s = p.length_unit, 1.0 / p.scale
    w = out.write
    w(f"pedalpath robot check: {p.source or '(design)'}" + (f"  {p.title}" if p.title else "")
      + "\n")
    n = len(p.paths)
    w(f"workout programme: {n} path{'s' * (n != 1)}; one device, crank arms dimensioned per "
      "path (DeJong sec. 5.4.1: offline adjustment of crank-arm links)\n")
    pg = p.pantograph
    hz = pg.height_limits()
    w("shared device:\n")
    w(f"  pantograph: A-frame links {pg.link_length * s:.2f} {u}, ratio {pg.ratio:g}, pedal height"
      f" limits {(p.rail_z + hz[0]) * s:.2f}..{(p.rail_z + hz[1]) * s:.2f} {u}\n")
    px, pz = po.dimensions.pivot
    w(f"  crank axis ({px * s:.2f}, {pz * s:.2f}) {u}, sides {p.bounds.sides[0]:+d} / "
      f"{p.bounds.sides[1]:+d}, flywheel {p.differential.flywheel_inertia:g} kg m^2, damping "
      f"{p.differential.damping:g} N m s\n")
    fixed = {k: v for k, v in _fixed_values(po).items() if k != "crank_axis"}
    w("  fixed: crank axis" + "".join(f", {k} {v:.2f} {u}" for k, v in fixed.items()) + "\n")
    w("  adjusted per path: " + ", ".join(po.dimensions.adjusted)
      + (" (and the path placed fore-aft)" if p.allow_shift else "") + "\n")
    for k, o in enumerate(po.paths):
        st = _setting(po, k)
        xlo, xhi, zlo, zhi = path_bounds(o.design.path)
        w(f"\npath {k + 1}/{n} {st['name']!r}: {(xhi - xlo) * s:.1f} x {(zhi - zlo) * s:.1f} {u}"
          f" (placed at x {xlo * s:.1f}..{xhi * s:.1f}, z {zlo * s:.1f}..{zhi * s:.1f} {u})\n")
        w(f"  setting: r1 {st['crank1_radius']:.2f}, L1 {st['crank1_rod_length']:.2f}, "
          f"r2 {st['crank2_radius']:.2f}, L2 {st['crank2_rod_length']:.2f} {u} "
          f"(L/r {st['rod_ratios'][0]:.2f}, {st['rod_ratios'][1]:.2f}); shift "
          f"{st['shift_x']:+.2f} {u}; crank arms {st['size']:.1f} {u} fore-aft\n")
        _rc._print_report(o, out)
    ok = sum(o.report.valid for o in po.paths)
    w(f"\nprogramme: {'VALID' if po.valid else 'INVALID'} ({ok}/{n} paths valid), "
      f"{po.seconds * 1e3:.1f} ms\n")


def path_folders(prog: RobotProgramme) -> list[str]:
    """One folder name per path: the slug of its name (``[a-z0-9-]``), made unique with a
    ``-K`` suffix (K = path number, from 1); ``path-K`` for a nameless path."""
    out: list[str] = []
    for k, path in enumerate(prog.paths):
        slug = re.sub(r"[^a-z0-9]+", "-", path.name.lower()).strip("-") or f"path-{k + 1}"
        if slug in out:
            slug = f"{slug}-{k + 1}"
        while slug in out:
            slug += "-"
        out.append(slug)
    return out


def _export_one(o: CheckOutcome, export: tuple[str, ...], od: Any, name: str,
                prog: RobotProgramme, k: int) -> None:
    """:func:`export_check` of path ``k``, its refusal naming the path."""
    try:
        export_check(o, export, od, name)
    except DesignError as exc:
        raise DesignError(f"{exc} (path programme[{k}] {prog.path_name(k)!r})",
                          field=exc.field) from None


def _write_programme(po: ProgrammeOutcome, folder: str, text: str,
                     export: tuple[str, ...], stem: str) -> list[str]:
    from pedalpath._output import OutputDir, atomic_open

    subs = path_folders(po.programme)
    with OutputDir(folder) as out:
        for k, (o, sub, obj) in enumerate(zip(po.paths, subs, json.loads(text)["paths"],
                                              strict=True)):
            _rc._stage_figures(o, out, sub)
            with atomic_open(out.path(f"{sub}/check.json")) as fh:
                fh.write(_rc.dumps(obj) + "\n")
            if export:
                _export_one(o, export, out, f"{sub}/{stem}_{sub}", po.programme, k)
        with atomic_open(out.path("check.json")) as fh:
            fh.write(text + "\n")
    return [str(p) for p in out.written]


def _export_programme(po: ProgrammeOutcome, export: tuple[str, ...], stem: str) -> list[str]:
    with ExportStage(".") as od:
        for k, (o, sub) in enumerate(zip(po.paths, path_folders(po.programme), strict=True)):
            _export_one(o, export, od, f"{stem}_{sub}", po.programme, k)
    return [str(p) for p in od.written]


def _run_programme(args: argparse.Namespace, prog: RobotProgramme,
                   export: tuple[str, ...], stem: str) -> int:
    po = run_programme(prog)
    text = _rc.dumps(programme_to_json(po))  # before any output: a failure here prints nothing
    if args.out is not None:
        _write_programme(po, args.out, text, export, stem)
    elif export:
        _export_programme(po, export, stem)
    if args.json:
        sys.stdout.write(text + "\n")
    else:
        _print_programme(po, sys.stdout)
        if args.out is not None:
            sys.stdout.write(f"figures written to {args.out}/<path>/ "
                             f"({', '.join(path_folders(prog))}), check.json\n")
        if export:
            names = [n for sub in path_folders(prog)
                     for n in export_names("check", export, f"{stem}_{sub}")]
            sys.stdout.write(f"exported to {args.out or '.'}: " + ", ".join(names) + "\n")
    return 0 if po.valid else 1


# robot_check re-exports this module's names at its end, so it is imported here after every
# definition: either module may be imported first. The single-path functions are looked up on
# the module at call time, as they were before the split (a patched robot_check.run_check is
# the one a programme uses).
from pedalpath.cli import robot_check as _rc  # noqa: E402
from pedalpath.cli.robot_check import CheckOutcome  # noqa: E402
