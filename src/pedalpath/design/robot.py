"""Schema of a cyclic-robot design file (``pedalpath robot check FILE``).

A robot design file (TOML) gives the desired pedal path and, optionally, the
device (DeJong, Colgate & Peshkin 2011, sec. 5.1; geometry of
:mod:`pedalpath.robot.device`).  Without a full ``[device]`` the crank arms are
dimensioned for the path (:mod:`pedalpath.robot.dimensioning`).  Every length
is in the file's ``length_unit``; masses are in kg, inertias in kg m^2,
damping in N m s, angles in degrees.  Unknown keys are errors.

Layout::

    title = "..."                      # optional
    length_unit = "cm"                 # "m" | "cm" | "mm"
    [path]                             # exactly one of points / shape / csv
    shape = "ellipse"                  # + center, axes, tilt_deg, n
    # ... or, in place of [path], a workout programme (issue 4):
    [[programme]]                      # one table per path, the keys of [path]
    [[programme]]
    [device]                           # optional
    rail_z = 0.0
    [device.pantograph]                # link_length, ratio, min_separation,
                                       # max_separation, link_mass, link_inertia, pedal_mass
    [device.crank1]                    # radius, rod_length, pivot = [x, z], side,
    [device.crank2]                    # crank_mass, rod_mass, slider_mass, crank_inertia,
                                       # rod_inertia   (both cranks, or neither: dimensioned)
    [device.differential]              # flywheel_inertia, damping, rotor_inertia, wheel_inertia
    [dimensioning]                     # only without cranks: rod_ratio_min, rod_ratio_max,
                                       # common_axis, sides = [1, 1], max_length,
                                       # pantograph_link_length, pantograph_ratio, rail_z,
                                       # allow_shift (programmes only, default true)
    [check]                            # samples, contact_tol, min_contact_separation_deg,
                                       # direction, fourier_tol, fourier_max_order

A *programme* (``[[programme]]``, exactly one of it and ``[path]``) is a set
of paths for one device (DeJong 2011 sec. 5.4.1: paths a device cannot follow
"can be achieved by offline actuating the lengths of three of the four Crank
Arm links").  Its ``[device]`` gives only the fixed part (``rail_z``,
pantograph, differential); the crank arms are always dimensioned, per path, by
:func:`pedalpath.robot.dimensioning.dimension_programme` (common crank axis;
``allow_shift = true``: crank axis and rod 1 fixed, r1, r2, L2 adjusted and each
path placed fore-aft; ``false``: all four lengths adjusted, paths kept put).

Defaults: without ``[device.pantograph]`` an A-frame of 0.70 m links, ratio 1,
rail at z = 0 (DESIGN.md feasibility figures); ``contact_tol`` 0.1 mm,
``min_contact_separation_deg`` 10, ``fourier_tol`` 0.33 mm (DeJong sec. 5.5).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

from pedalpath.design.common import MAX_LENGTH_M, Table, load_toml, parse_path
from pedalpath.exceptions import DesignError
from pedalpath.paths import Path
from pedalpath.robot.device import CrankArm, Device, Differential, Pantograph
from pedalpath.robot.dimensioning import DimensioningBounds
from pedalpath.units import LENGTH_UNITS, length_scale

__all__ = [
    "CheckSettings",
    "RobotDesign",
    "RobotProgramme",
    "is_programme",
    "load_robot_design",
    "load_robot_programme",
    "parse_robot_design",
    "parse_robot_programme",
    "path_bounds",
]

DEFAULT_LINK_LENGTH = 0.70  # [m] DESIGN.md feasibility study: A-frame with 0.70 m links


@dataclass(frozen=True)
class CheckSettings:
    """Settings of the validity check and the Fourier model (SI).

    Attributes
    ----------
    samples : int
        Samples per cycle.
    contact_tol : float
        [m], see :func:`pedalpath.robot.workspace.check_path`.
    min_contact_separation : float
        [rad].
    direction : int
        Crank rotation sense (+1 counter-clockwise).
    fourier_tol : float
        Pedal tolerance of the theta34 Fourier model [m].
    fourier_max_order : int
    """

    samples: int = 720
    contact_tol: float = 1e-4
    min_contact_separation: float = math.radians(10.0)
    direction: int = 1
    fourier_tol: float = 0.33e-3
    fourier_max_order: int = 12


@dataclass(frozen=True)
class RobotDesign:
    """A validated robot design file, all SI.

    Attributes
    ----------
    title : str
    length_unit : str
        The file's unit (for printing).
    scale : float
        Metres per file unit.
    path : Path
        Desired pedal path [m].
    device : Device or None
        The given device; None: dimension the crank arms.
    pantograph : Pantograph
    rail_z : float
        [m].
    differential : Differential
    bounds : DimensioningBounds
    check : CheckSettings
    source : str
        File name.
    """

    title: str
    length_unit: str
    scale: float
    path: Path
    device: Device | None
    pantograph: Pantograph
    rail_z: float
    differential: Differential
    bounds: DimensioningBounds
    check: CheckSettings
    source: str = ""


def _lmax(scale: float) -> float:
    """The largest length a file may give, in its unit (MAX_LENGTH_M, a typo guard)."""
    return MAX_LENGTH_M / scale


def _unit(scale: float) -> str:
    return next((u for u, f in LENGTH_UNITS.items() if f == scale), "")


def path_bounds(path: Path) -> tuple[float, float, float, float]:
    """(xmin, xmax, zmin, zmax) of a path [m] (``Path.bounds``, property or method)."""
    b = path.bounds
    return tuple(b() if callable(b) else b)  # type: ignore[return-value]


def load_robot_design(filename: str | os.PathLike[str]) -> RobotDesign:
    """Read and validate a robot design file (raises DesignError naming the key)."""
    data = load_toml(filename)
    return parse_robot_design(data, base_dir=FsPath(filename).resolve().parent,
                              source=os.fspath(filename))


def _pantograph(t: Table | None, scale: float, dim: Table | None) -> Pantograph:
    if t is None:
        a = DEFAULT_LINK_LENGTH
        ratio = 1.0
        if dim is not None:
            a = dim.get_float("pantograph_link_length", a / scale, min=0.0, min_inclusive=False,
                              max=_lmax(scale), unit=_unit(scale)) * scale
            ratio = dim.get_float("pantograph_ratio", 1.0, min=0.0, min_inclusive=False)
        return Pantograph(a, ratio)
    a = t.get_float("link_length", min=0.0, min_inclusive=False, max=_lmax(scale),
                    unit=_unit(scale)) * scale
    smax = t.get_float("max_separation", None, min=0.0, min_inclusive=False, max=_lmax(scale),
                       unit=_unit(scale))
    pg = Pantograph(
        link_length=a,
        ratio=t.get_float("ratio", 1.0, min=0.0, min_inclusive=False),
        min_separation=t.get_float("min_separation", 0.0, min=0.0, max=_lmax(scale),
                                   unit=_unit(scale)) * scale,
        max_separation=None if smax is None else smax * scale,
        link_mass=t.get_float("link_mass", 0.0, min=0.0, unit="kg"),
        link_inertia=t.get_float("link_inertia", 0.0, min=0.0, unit="kg m^2"),
        pedal_mass=t.get_float("pedal_mass", 0.0, min=0.0, unit="kg"),
    )
    t.finish()
    pg.validate(t.where)
    return pg


def _crank(t: Table, scale: float) -> CrankArm:
    px, pz = t.get_pair("pivot")
    if max(abs(px), abs(pz)) > _lmax(scale):
        raise DesignError(f"{t.key('pivot')}: [{px:g}, {pz:g}] {_unit(scale)} is out of range; "
                          f"expected coordinates of magnitude at most {_lmax(scale):g} "
                          f"{_unit(scale)}", field=t.key("pivot"))
    side = t.get_int("side", 1)
    if side not in (1, -1):
        raise DesignError(f"{t.key('side')}: {side}; expected 1 or -1", field=t.key("side"))
    c = CrankArm(
        radius=t.get_float("radius", min=0.0, min_inclusive=False, max=_lmax(scale),
                           unit=_unit(scale)) * scale,
        rod_length=t.get_float("rod_length", min=0.0, min_inclusive=False, max=_lmax(scale),
                               unit=_unit(scale)) * scale,
        pivot=(px * scale, pz * scale),
        side=side,
        crank_mass=t.get_float("crank_mass", 0.0, min=0.0, unit="kg"),
        rod_mass=t.get_float("rod_mass", 0.0, min=0.0, unit="kg"),
        slider_mass=t.get_float("slider_mass", 0.0, min=0.0, unit="kg"),
        crank_inertia=t.get_float("crank_inertia", 0.0, min=0.0, unit="kg m^2"),
        rod_inertia=t.get_float("rod_inertia", 0.0, min=0.0, unit="kg m^2"),
    )
    t.finish()
    return c


def _differential(t: Table | None) -> Differential:
    if t is None:
        return Differential()
    d = Differential(
        flywheel_inertia=t.get_float("flywheel_inertia", 10.0, min=0.0, unit="kg m^2"),
        damping=t.get_float("damping", 3.5, min=0.0, unit="N m s"),
        rotor_inertia=t.get_float("rotor_inertia", 0.0, min=0.0, unit="kg m^2"),
        wheel_inertia=t.get_float("wheel_inertia", 0.0, min=0.0, unit="kg m^2"),
    )
    t.finish()
    return d


def _bounds(t: Table | None, scale: float) -> DimensioningBounds:
    b = DimensioningBounds()
    if t is None:
        return b
    sides_raw = t.get_pair("sides", (1.0, 1.0))
    if any(s not in (1.0, -1.0) for s in sides_raw):
        raise DesignError(f"{t.key('sides')}: {list(sides_raw)!r}; expected [s1, s2] with each "
                          "1 or -1", field=t.key("sides"))
    lo = t.get_float("rod_ratio_min", b.rod_ratio_min, min=1.0, min_inclusive=False)
    hi = t.get_float("rod_ratio_max", max(b.rod_ratio_max, lo), min=lo)
    out = DimensioningBounds(
        rod_ratio_min=lo,
        rod_ratio_max=hi,
        common_axis=t.get_bool("common_axis", b.common_axis),
        sides=(int(sides_raw[0]), int(sides_raw[1])),
        max_length=t.get_float("max_length", b.max_length / scale, min=0.0,
                               min_inclusive=False, max=_lmax(scale),
                               unit=_unit(scale)) * scale,
    )
    return out


def _check(t: Table | None, scale: float) -> CheckSettings:
    c = CheckSettings()
    if t is None:
        return c
    direction = t.get_int("direction", 1)
    if direction not in (1, -1):
        raise DesignError(f"{t.key('direction')}: {direction}; expected 1 or -1",
                          field=t.key("direction"))
    out = CheckSettings(
        samples=t.get_int("samples", c.samples, min=64, max=100_000),
        contact_tol=t.get_float("contact_tol", c.contact_tol / scale, min=0.0,
                                min_inclusive=False, max=_lmax(scale),
                                unit=_unit(scale)) * scale,
        min_contact_separation=math.radians(t.get_float(
            "min_contact_separation_deg", math.degrees(c.min_contact_separation), min=0.0,
            max=90.0, min_inclusive=False)),
        direction=direction,
        fourier_tol=t.get_float("fourier_tol", c.fourier_tol / scale, min=0.0,
                                min_inclusive=False, max=_lmax(scale),
                                unit=_unit(scale)) * scale,
        fourier_max_order=t.get_int("fourier_max_order", c.fourier_max_order, min=0, max=60),
    )
    t.finish()
    return out


def _fixed_part(dev_t: Table | None, dim_t: Table | None, scale: float, *,
                programme: bool) -> tuple[Device | None, Pantograph, Differential, float,
                                          DimensioningBounds, bool]:
    """Read ``[device]`` and ``[dimensioning]``: (device or None, pantograph, differential,
    rail_z, bounds, allow_shift).  For a programme the crank arms are never given."""
    device: Device | None = None
    if dev_t is not None:
        rail_z = dev_t.get_float("rail_z", 0.0, min=-_lmax(scale), max=_lmax(scale),
                                 unit=_unit(scale)) * scale
        pg = _pantograph(dev_t.get_table("pantograph"), scale, None)
        c1t, c2t = dev_t.get_table("crank1"), dev_t.get_table("crank2")
        diff = _differential(dev_t.get_table("differential"))
        dev_t.finish()
        if programme and (c1t is not None or c2t is not None):
            key = "device.crank1" if c1t is not None else "device.crank2"
            raise DesignError(f"{key}: given with [[programme]]; expected no crank arms in a "
                              "programme's [device] (they are dimensioned per path, DeJong "
                              "sec. 5.4.1), only rail_z, [device.pantograph] and "
                              "[device.differential]", field=key)
        if (c1t is None) != (c2t is None):
            missing = "device.crank2" if c2t is None else "device.crank1"
            raise DesignError(f"{missing}: missing; expected both crank arms, or neither "
                              "(then they are dimensioned)", field=missing)
        if c1t is not None and c2t is not None:
            if dim_t is not None:
                raise DesignError("dimensioning: given with both crank arms in [device]; expected "
                                  "[dimensioning] only when the crank arms are to be dimensioned",
                                  field="dimensioning")
            device = Device(_crank(c1t, scale), _crank(c2t, scale), pg, diff, rail_z).validate()
    else:
        rail_z = 0.0
        if dim_t is not None:
            rail_z = dim_t.get_float("rail_z", 0.0, min=-_lmax(scale), max=_lmax(scale),
                                     unit=_unit(scale)) * scale
        pg = _pantograph(None, scale, dim_t)
        pg.validate("dimensioning.pantograph")
        diff = Differential()
    bounds = _bounds(dim_t, scale)
    allow_shift = True
    if dim_t is not None:
        if programme:
            allow_shift = dim_t.get_bool("allow_shift", True)
            if not bounds.common_axis:
                raise DesignError("dimensioning.common_axis: false; expected true (or no key): "
                                  "a programme's crank arms always share the differential's "
                                  "crank axis (DeJong Fig. 5)", field="dimensioning.common_axis")
        if dev_t is not None:
            for k in ("pantograph_link_length", "pantograph_ratio", "rail_z"):
                if dim_t.has(k):
                    raise DesignError(f"dimensioning.{k}: given with [device]; expected it in "
                                      "[device] / [device.pantograph]", field=f"dimensioning.{k}")
        dim_t.finish()
    bounds.validate()
    return device, pg, diff, rail_z, bounds, allow_shift


def _check_reach(path: Path, pg: Pantograph, rail_z: float, scale: float, unit: str,
                 where: str) -> None:
    """The pantograph must reach the whole path (a user error, not an invalid path)."""
    bx = path_bounds(path)
    zlo, zhi = bx[2], bx[3]
    top_z = rail_z + pg.ratio * pg.link_length
    if zlo <= rail_z or zhi > top_z:
        raise DesignError(
            f"{where}: pedal heights [{zlo / scale:g}, {zhi / scale:g}] {unit} are out of the "
            f"pantograph's reach; expected heights in ({rail_z / scale:g}, {top_z / scale:g}] "
            f"{unit} (rail_z to rail_z + ratio * link_length)",
            field=where,
        )


def is_programme(data: dict[str, Any]) -> bool:
    """Whether parsed TOML ``data`` is a workout programme (has ``[[programme]]``)."""
    return "programme" in data


def _one_of_path_or_programme(data: dict[str, Any]) -> None:
    if "path" in data and "programme" in data:
        raise DesignError("path: given with [[programme]]; expected exactly one of [path] (one "
                          "path) or [[programme]] (a workout programme of several paths)",
                          field="path")


def parse_robot_design(data: dict[str, Any], base_dir: str | os.PathLike[str] = ".",
                       source: str = "") -> RobotDesign:
    """Validate already-parsed TOML ``data`` (see :func:`load_robot_design`).

    Raises
    ------
    DesignError
        Naming the key; also for a programme file (``[[programme]]``: read it with
        :func:`parse_robot_programme`).
    """
    _one_of_path_or_programme(data)
    if is_programme(data):
        raise DesignError("programme: a workout programme ([[programme]]); expected one [path] "
                          "here (robot simulate / faults take one path; robot check and "
                          "validate read programmes)", field="programme")
    top = Table(data, "")
    title = top.get_str("title", "")
    unit = top.get_str("length_unit", choices=LENGTH_UNITS)
    scale = length_scale(unit)
    pt = top.get_table("path", required=True)
    assert pt is not None
    path, _ = parse_path(pt, scale, base_dir)
    dev_t = top.get_table("device")
    dim_t = top.get_table("dimensioning")
    chk_t = top.get_table("check")
    top.finish()
    device, pg, diff, rail_z, bounds, _ = _fixed_part(dev_t, dim_t, scale, programme=False)
    check = _check(chk_t, scale)
    _check_reach(path, pg, rail_z, scale, unit, "path")
    return RobotDesign(title, unit, scale, path, device, pg, rail_z, diff, bounds, check, source)


@dataclass(frozen=True)
class RobotProgramme:
    """A validated robot programme file (``[[programme]]``), all SI.

    Attributes
    ----------
    title : str
    length_unit : str
    scale : float
        Metres per file unit.
    paths : tuple of Path
        The programme's pedal paths [m], in file order.
    pantograph : Pantograph
        Fixed for the whole programme.
    rail_z : float
        [m].
    differential : Differential
    bounds : DimensioningBounds
        Rod-ratio bounds, sides and ``max_length`` for every path (common axis).
    allow_shift : bool
        :func:`pedalpath.robot.dimensioning.dimension_programme` ``allow_shift``.
    check : CheckSettings
    source : str
    """

    title: str
    length_unit: str
    scale: float
    paths: tuple[Path, ...]
    pantograph: Pantograph
    rail_z: float
    differential: Differential
    bounds: DimensioningBounds
    allow_shift: bool
    check: CheckSettings
    source: str = ""

    def path_name(self, k: int) -> str:
        """The name of path ``k`` (``programme[k]`` when the file gives none)."""
        return self.paths[k].name or f"programme[{k}]"

    def design_for(self, k: int, device: Device, shift_x: float = 0.0) -> RobotDesign:
        """The single-path design of path ``k`` on ``device`` (its adjusted device), the path
        placed fore-aft by ``shift_x`` [m] (``PathSetting.shift_x``)."""
        path = self.paths[k]
        if shift_x != 0.0:
            path = path.translated(shift_x, 0.0)
        return RobotDesign(self.title, self.length_unit, self.scale, path, device,
                           self.pantograph, self.rail_z, self.differential, self.bounds,
                           self.check, self.source)


def load_robot_programme(filename: str | os.PathLike[str]) -> RobotProgramme:
    """Read and validate a robot programme file (raises DesignError naming the key)."""
    data = load_toml(filename)
    return parse_robot_programme(data, base_dir=FsPath(filename).resolve().parent,
                                 source=os.fspath(filename))


def parse_robot_programme(data: dict[str, Any], base_dir: str | os.PathLike[str] = ".",
                          source: str = "") -> RobotProgramme:
    """Validate already-parsed TOML ``data`` of a programme file (``[[programme]]``).

    Raises
    ------
    DesignError
        Naming the key (``programme[i].axes``, ``programme[i]`` for a path the pantograph
        cannot reach, ``path`` when ``[path]`` is given too).
    """
    _one_of_path_or_programme(data)
    top = Table(data, "")
    title = top.get_str("title", "")
    unit = top.get_str("length_unit", choices=LENGTH_UNITS)
    scale = length_scale(unit)
    tables = top.get_tables("programme", required=True)
    paths = tuple(parse_path(t, scale, base_dir)[0] for t in tables)
    dev_t = top.get_table("device")
    dim_t = top.get_table("dimensioning")
    chk_t = top.get_table("check")
    top.finish()
    _, pg, diff, rail_z, bounds, allow_shift = _fixed_part(dev_t, dim_t, scale,
                                                           programme=True)
    check = _check(chk_t, scale)
    for k, path in enumerate(paths):
        _check_reach(path, pg, rail_z, scale, unit, f"programme[{k}]")
    return RobotProgramme(title, unit, scale, paths, pg, rail_z, diff, bounds, allow_shift,
                          check, source)
