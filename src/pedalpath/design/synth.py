"""Schema of a four-bar synthesis design file (``pedalpath synth FILE``).

A synthesis design file (TOML) names the adjustment type, the desired coupler paths and,
optionally, the search settings of the three stages of Vilas & Ghosal's method (sec. 3:
Stage I driving dyad, Stage II circle fit of the locus of C, and our Stage III refinement on
the true path error), plus the paper's published numbers for the shipped examples.
:func:`load_synth_design` reads it strictly (unknown keys are errors) and returns a frozen
:class:`SynthDesign` whose lengths are all SI [m]; :func:`build_settings` turns it into the
settings object of :func:`pedalpath.fourbar.synthesis.synthesize` (the only glue to the
synthesis API).

Each ``[[paths]]`` table is read by :func:`pedalpath.design.common.parse_path`, the reader
the robot design files use, so ``points``, ``csv`` and the named shapes of
:data:`pedalpath.design.common.SHAPES` take the same keys and units everywhere (``tilt_deg``
in degrees, lengths in the file's unit); only ``resample`` and ``refine_by`` are
synthesis-only keys, read here.

Defaults where a key is absent (the paper gives settings only for its two examples, sec. 5):

* ``stage1.box``: the paths' joint bounding box centre +- 1.5 times its larger side
  (Example 1: [-105, 105] x [-98, 112] cm against the paper's [-100, 100]^2);
* ``stage1.cells = [20, 20]`` (Example 2's count); ``stage1.s_max = 0.01 cm^2``
  (sec. 3.2, footnote 4: "S_max <= 1e-2 was adequate"); no ``l5_max``/``l2_max`` limit;
* ``stage1.dyad = "both"`` (A outside the paths, l2 < l5, and inside, l2 > l5, sec. 2);
* ``stage2.l3_range``: 0.25 to 2 times the largest path diagonal (Example 1: [18, 143] cm
  against the paper's [20, 150]); ``stage2.l3_cells = 8``; ``stage2.beta_cells = 4``
  (both examples);
* ``stage2.min_transmission_angle_deg``: absent, i.e. no limit (the paper sets none).  A
  number in (0, 90) [deg] keeps the transmission angle mu (angle BCD, coupler to rocker)
  within [mu_min, 180 - mu_min] over the whole crank turn on every path: Stage II drops the
  candidates that leave it, Stage III keeps it as an inequality (designers commonly use
  30-40 deg; Alt 1932, Uicker, Pennock & Shigley).  Converted to radians here, the only
  angle in degrees besides ``tilt_deg``;
* ``stage3.refine = true``, ``stage3.objective = "lsq"``, ``stage3.seed = 0``;
* ``resample = 50`` per path (sec. 5.1), ``crank_direction = "either"`` (eq. (10)),
  ``select_by = "E_total"`` (sec. 4.2, used by ``adjustment = "auto"``).

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", sec. 2, 3, 5.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pedalpath.design.common import MAX_LENGTH_M, MAX_POINTS, SHAPES, Table, load_toml, parse_path
from pedalpath.exceptions import DesignError
from pedalpath.paths import Path
from pedalpath.units import LENGTH_UNITS, length_scale

__all__ = [
    "ADJUSTMENTS",
    "DRIVING_SIDE",
    "OBJECTIVES",
    "PaperRecord",
    "PathSpec",
    "Stage1Spec",
    "Stage2Spec",
    "Stage3Spec",
    "SynthDesign",
    "build_settings",
    "load_synth_design",
    "parse_synth_design",
]

#: Adjustment types, in the order of Vilas & Ghosal sec. 3.1 (Types I, II, driving side) and
#: sec. 3.3 (Types I-IV, driven side).  ``"auto"`` in a file tries them all (sec. 4.2).
ADJUSTMENTS: tuple[str, ...] = ("crank_length", "l5_length", "rocker_pivot", "rocker_length",
                                "coupler_length", "coupler_angle")
DRIVING_SIDE: frozenset[str] = frozenset({"crank_length", "l5_length"})
OBJECTIVES: tuple[str, ...] = ("lsq", "minimax")
DEFAULT_RESAMPLE = 50  # Vilas & Ghosal sec. 5.1: 20 given points refined to 50 by a spline
DEFAULT_S_MAX_M2 = 1e-6  # 0.01 cm^2, Vilas & Ghosal sec. 3.2 footnote 4
#: A path is "open" when the closing step (last point back to the first) is longer than this
#: many times the longest step between consecutive given points.
OPEN_GAP_RATIO = 3.0
MAX_CELLS = 100_000  # Stage I or II multistart cells in all (a guard against typos)
REFINE_BY = ("spline", "shape")  # how a path is refined to ``resample`` points
SELECT_BY = ("E_total", "f")  # sec. 4.2 criteria across adjustment types ("auto")
CRANK_DIRECTIONS = {"either": 0, "ccw": 1, "cw": -1}  # eq. (10): which sense may pass
DYAD_CASES = {"both": ("l2<l5", "l2>l5"), "outside": ("l2<l5",), "inside": ("l2>l5",)}


@dataclass(frozen=True, slots=True)
class PathSpec:
    """One desired coupler path.

    Attributes
    ----------
    name : str
        Label for tables and figures.
    given : ndarray, shape (N_r, 2)
        The given data points [m]; the errors of eqs. (30)-(31) are measured at these.
    points : ndarray, shape (N, 2)
        The points Stage I and II use [m]: ``given`` refined to ``resample`` points
        (Vilas & Ghosal sec. 2 and 5.1), or ``given`` when resample = 0.
    path : Path
        The closed spline through ``given`` [m].
    refine_by : str
        ``"spline"``: refine by the periodic spline through ``given`` (the paper's "spline
        interpolation"); ``"shape"``: evaluate the named shape itself at the refined count
        (exact; a spline through a D's 20 points rounds its corners and dips below the
        chord).
    exact : callable or None
        ``exact(n)`` -> (n, 2) points of the named shape [m] (``refine_by = "shape"``).
    """

    name: str
    given: NDArray[np.float64]
    points: NDArray[np.float64]
    path: Path
    refine_by: str = "spline"
    exact: Callable[[int], NDArray[np.float64]] | None = None

    def resample(self, n: int) -> NDArray[np.float64]:
        """``n`` refined points [m]: the shape itself or the spline (see ``refine_by``)."""
        if self.exact is not None:
            return self.exact(n)
        return np.asarray(self.path.resample(n), dtype=float)

    def dense(self, n: int = 400) -> NDArray[np.float64]:
        """``n`` points of the desired path for drawing [m]."""
        return self.resample(n)


@dataclass(frozen=True, slots=True)
class _Refinable:
    """Given points plus an exact refinement (the duck type ``synthesize`` accepts)."""

    points: NDArray[np.float64]
    sampler: Callable[[int], NDArray[np.float64]]

    def resample(self, n: int) -> NDArray[np.float64]:
        return self.sampler(n)


@dataclass(frozen=True, slots=True)
class Stage1Spec:
    """Stage I (driving dyad) search settings, SI.

    Attributes
    ----------
    x_range, y_range : (float, float)
        Search box of the crank pivot A, constraint (9) [m].
    cells : (int, int)
        Sub-intervals along x and y; one SQP start at the centre of each (sec. 3.1).
    s_max : float
        Keep candidates with S < s_max [m^2] (sec. 3.2).
    l5_max, l2_max : float or None
        Constraint (11) on l5 and the limit on every crank length l2^i [m]; None: no limit.
    dyad : str
        ``"outside"`` (A outside the paths, l2 < l5), ``"inside"`` (l2 > l5) or ``"both"``
        (sec. 2).
    """

    x_range: tuple[float, float]
    y_range: tuple[float, float]
    cells: tuple[int, int]
    s_max: float
    l5_max: float | None
    l2_max: float | None
    dyad: str = "both"


@dataclass(frozen=True, slots=True)
class Stage2Spec:
    """Stage II (circle fit of the locus of C) search settings, SI.

    Attributes
    ----------
    l3_range : (float, float)
        Coupler length search interval, constraint (15) upper bound l3_max [m].
    l3_cells, beta_cells : int
        Sub-intervals of l3 and of beta in [0, 2 pi) (constraint (16)).
    min_transmission_angle : float or None
        mu_min [rad] (the file's ``min_transmission_angle_deg`` converted): keep the
        transmission angle within [mu_min, pi - mu_min] over the crank turn; None: no limit.
    """

    l3_range: tuple[float, float]
    l3_cells: int
    beta_cells: int
    min_transmission_angle: float | None = None


@dataclass(frozen=True, slots=True)
class Stage3Spec:
    """Stage III (refinement on the true path error) settings.

    Attributes
    ----------
    refine : bool
        Run Stage III at all.
    objective : str
        ``"lsq"`` (sum of squared point errors) or ``"minimax"`` (largest point error).
    seed : int
        Seed of the random generator handed to the synthesis (reproducible runs).
    """

    refine: bool
    objective: str
    seed: int


@dataclass(frozen=True, slots=True)
class PaperRecord:
    """Published values for one adjustment type, in the *file's* length unit (display only).

    ``None`` where the paper prints nothing.  Per-path entries are tuples of length m, or of
    length 1 where the value is shared by all paths.  ``S`` and ``f`` are in unit^2, angles
    in rad, times in s.
    """

    adjustment: str
    source: str
    S: float | None = None
    f: float | None = None
    e_max: tuple[float, ...] | None = None
    e_path: tuple[float, ...] | None = None
    e_total: float | None = None
    stage1_seconds: float | None = None
    stage2_seconds: float | None = None
    candidates: int | None = None
    A: tuple[float, float] | None = None
    D: tuple[tuple[float, float], ...] | None = None
    l1: tuple[float, ...] | None = None
    l2: tuple[float, ...] | None = None
    l3: tuple[float, ...] | None = None
    l4: tuple[float, ...] | None = None
    l5: tuple[float, ...] | None = None
    beta: tuple[float, ...] | None = None
    delta: tuple[float, ...] | None = None


@dataclass(frozen=True, slots=True)
class SynthDesign:
    """A validated synthesis design, every length in metres.

    Attributes
    ----------
    source : str
        The design file it was read from ("" if built from a dict).
    title : str
        Free text from the file (``title``), for reports.
    length_unit : str
        The file's length unit (``"m"``, ``"cm"`` or ``"mm"``); results are printed in it.
    scale : float
        Metres per file unit.
    adjustment : str
        One of :data:`ADJUSTMENTS`, or ``"auto"``.
    paths : tuple of PathSpec
        The m >= 2 desired paths, all with the same point count.
    resample : int
        Points each path is refined to (0: used as given).
    select_by : str
        ``"E_total"`` or ``"f"``: how ``auto`` chooses among the types (sec. 4.2).
    crank_direction : str
        ``"either"``, ``"ccw"`` or ``"cw"``: the crank sense constraint (10) accepts.
    stage1, stage2, stage3 : Stage1Spec, Stage2Spec, Stage3Spec
    paper : tuple of PaperRecord
        Published values (empty unless the file has a ``[paper]`` table).
    """

    source: str
    title: str
    length_unit: str
    scale: float
    adjustment: str
    paths: tuple[PathSpec, ...]
    resample: int
    select_by: str
    crank_direction: str
    stage1: Stage1Spec
    stage2: Stage2Spec
    stage3: Stage3Spec
    paper: tuple[PaperRecord, ...] = ()

    def synthesis_paths(self) -> list[Any]:
        """The paths as :func:`~pedalpath.fourbar.synthesis.synthesize` takes them: objects
        with ``points`` (the given points, where errors are measured) and ``resample(n)``."""
        return [p.path if p.exact is None else _Refinable(p.given, p.exact) for p in self.paths]

    def paper_for(self, adjustment: str) -> PaperRecord | None:
        """The published record for ``adjustment``, if the file has one."""
        for rec in self.paper:
            if rec.adjustment == adjustment:
                return rec
        return None

    def with_overrides(self, *, refine: bool | None = None,
                       objective: str | None = None) -> SynthDesign:
        """A copy with Stage III settings replaced (the CLI's ``--no-refine``/``--objective``)."""
        s3 = self.stage3
        if refine is not None:
            s3 = dataclasses.replace(s3, refine=bool(refine))
        if objective is not None:
            if objective not in OBJECTIVES:
                raise DesignError(f"objective: {objective!r} is not allowed; expected one of "
                                  + ", ".join(repr(o) for o in OBJECTIVES), field="objective")
            s3 = dataclasses.replace(s3, objective=objective)
        return dataclasses.replace(self, stage3=s3)


# ------------------------------------------------------------------------------ reading


def load_synth_design(filename: str | os.PathLike[str]) -> SynthDesign:
    """Read and validate a synthesis design file.

    Raises
    ------
    DesignError
        Naming the key (``paths[1].points``, ``stage1.box``) for any bad, missing or unknown
        entry, or a path that is open, self-crossing or of a different point count.
    """
    data = load_toml(filename)
    return parse_synth_design(data, base_dir=FsPath(filename).resolve().parent,
                              source=os.fspath(filename))


def parse_synth_design(data: dict[str, Any], base_dir: str | os.PathLike[str] = ".",
                       source: str = "") -> SynthDesign:
    """Validate the already-parsed TOML ``data`` (see :func:`load_synth_design`).

    ``base_dir`` resolves relative ``csv`` file names.
    """
    top = Table(data, "")
    title = top.get_str("title", "")
    unit = top.get_str("length_unit", choices=LENGTH_UNITS)
    scale = length_scale(unit)
    adjustment = top.get_str("adjustment", choices=(*ADJUSTMENTS, "auto"))
    select_by = top.get_str("select_by", "E_total", choices=SELECT_BY)
    direction = top.get_str("crank_direction", "either", choices=tuple(CRANK_DIRECTIONS))
    paths, resample = _read_paths(top.get_tables("paths"), scale, FsPath(base_dir))
    s1 = top.get_table("stage1")
    s2 = top.get_table("stage2")
    s3 = top.get_table("stage3")
    paper = top.get_table("paper")
    top.finish()
    stage1 = _read_stage1(s1 or Table({}, "stage1"), scale, unit, paths)
    stage2 = _read_stage2(s2 or Table({}, "stage2"), scale, unit, paths)
    stage3 = _read_stage3(s3 or Table({}, "stage3"))
    records = _read_paper(paper, len(paths)) if paper is not None else ()
    return SynthDesign(source=source, title=title, length_unit=unit, scale=scale,
                       adjustment=adjustment, paths=paths, resample=resample,
                       select_by=select_by, crank_direction=direction, stage1=stage1,
                       stage2=stage2, stage3=stage3, paper=records)


def _read_paths(tables: list[Table], scale: float,
                base_dir: FsPath) -> tuple[tuple[PathSpec, ...], int]:
    if len(tables) < 2:
        raise DesignError(f"paths: {len(tables)} path; expected at least 2 [[paths]] tables "
                          "(an adjustable mechanism traces several paths)", field="paths")
    specs: list[PathSpec] = []
    for i, t in enumerate(tables):
        name = t.get_str("name", f"path {i + 1}")
        resample = t.get_int("resample", DEFAULT_RESAMPLE, min=0, max=MAX_POINTS)
        if 0 < resample < 8:
            raise DesignError(f"{t.key('resample')}: {resample} is out of range; expected 0 "
                              "(use the given points) or an integer >= 8", field=t.key("resample"))
        refine_by = t.get_str("refine_by", "spline", choices=REFINE_BY)
        if refine_by == "shape" and not t.has("shape"):
            raise DesignError(f"{t.key('refine_by')}: 'shape' for a path given by "
                              f"{'points' if t.has('points') else 'csv'}; expected 'spline' "
                              "(refine_by = 'shape' needs shape = ...)",
                              field=t.key("refine_by"))
        raw = dict(t.data)
        path, key = _read_one_path(t, scale, base_dir, name)
        given = np.array(path.points, dtype=float)
        _check_closed(given, key)
        exact = _shape_sampler(raw, t.where, scale, base_dir) if refine_by == "shape" else None
        spec = PathSpec(name=name, given=given, points=given, path=path, refine_by=refine_by,
                        exact=exact)
        if resample:
            spec = dataclasses.replace(spec, points=spec.resample(resample))
        specs.append(spec)
    first = tables[0].get_int("resample", DEFAULT_RESAMPLE)
    for t in tables[1:]:
        r = t.get_int("resample", DEFAULT_RESAMPLE)
        if r != first:
            raise DesignError(
                f"{t.key('resample')}: {r} but paths[0] has {first}; expected every path "
                "to be refined to the same number of points (the same resample)",
                field=t.key("resample"))
    counts = [s.points.shape[0] for s in specs]
    for i, n in enumerate(counts):
        if n != counts[0]:
            raise DesignError(
                f"paths[{i}]: {n} given points but paths[0] has {counts[0]}; expected every "
                "path to have the same number of points (or set resample > 0)",
                field=f"paths[{i}].points")
    return tuple(specs), first


def _read_one_path(t: Table, scale: float, base_dir: FsPath, name: str) -> tuple[Path, str]:
    """The path of one ``[[paths]]`` table (``points``, ``shape`` or ``csv``), in metres.

    Delegates to :func:`pedalpath.design.common.parse_path` (shared with the other design
    files, which also checks the table's keys); an unnamed path is called ``name``.
    """
    key = next((t.key(k) for k in ("points", "shape", "csv") if t.has(k)), t.where)
    path, _ = parse_path(t, scale, base_dir)
    if not t.has("name"):
        path = Path(path.points, name)
    return path, key


def _shape_sampler(raw: dict[str, Any], where: str, scale: float,
                   base_dir: FsPath) -> Callable[[int], NDArray[np.float64]]:
    """``n -> points`` of the named shape in ``raw`` evaluated with ``n`` points in all."""
    base = {k: v for k, v in raw.items()
            if k in ("shape", "name") or k in SHAPES.get(str(raw.get("shape")), {})}
    base.pop("n_arc", None)
    base.pop("n_chord", None)

    def sample(n: int) -> NDArray[np.float64]:
        path, _ = parse_path(Table({**base, "n": int(n)}, where), scale, base_dir)
        return np.array(path.points, dtype=float)

    return sample


def _check_closed(given: NDArray[np.float64], key: str) -> None:
    """Refuse an open path: one whose closing step dwarfs every other step."""
    steps = np.hypot(*np.diff(given, axis=0).T)
    gap = float(np.hypot(*(given[0] - given[-1])))
    longest = float(steps.max())
    if gap > OPEN_GAP_RATIO * longest:
        raise DesignError(
            f"{key}: open path: the step from the last point back to the first is "
            f"{gap / longest:.1f} times the longest step between consecutive points; expected "
            f"the points of a closed loop, all the way round (ratio <= {OPEN_GAP_RATIO:g})",
            field=key)


def _take(t: Table, name: str) -> Any:
    """The raw value of ``name`` (marked as read), for shapes ``Table`` has no getter for
    (``stage1.box``, ``stage1.cells``, the ``[paper]`` lists).

    The only use of the private ``Table._raw`` in this module: when the strict reader gets
    a public getter for raw values, this line is the one to change.
    """
    return t._raw(name, None)


def _bbox(paths: tuple[PathSpec, ...]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    allp = np.vstack([p.given for p in paths])
    return allp.min(axis=0), allp.max(axis=0)


def _range(t: Table, name: str, default: tuple[float, float], scale: float, unit: str,
           positive: bool = False) -> tuple[float, float]:
    if not t.has(name):
        return default
    lo, hi = t.get_pair(name, unit=unit)
    if not lo < hi:
        raise DesignError(f"{t.key(name)}: [{lo:g}, {hi:g}] {unit}; expected [low, high] with "
                          "low < high", field=t.key(name))
    if positive and lo <= 0:
        raise DesignError(f"{t.key(name)}: [{lo:g}, {hi:g}] {unit}; expected lengths > 0",
                          field=t.key(name))
    if max(abs(lo), abs(hi)) * scale > MAX_LENGTH_M:
        raise DesignError(f"{t.key(name)}: [{lo:g}, {hi:g}] {unit}; expected magnitudes at most "
                          f"{MAX_LENGTH_M / scale:g} {unit}", field=t.key(name))
    return lo * scale, hi * scale


def _read_stage1(t: Table, scale: float, unit: str, paths: tuple[PathSpec, ...]) -> Stage1Spec:
    lo, hi = _bbox(paths)
    centre = 0.5 * (lo + hi)
    half = 1.5 * float(np.max(hi - lo))
    box_default = ((float(centre[0] - half), float(centre[0] + half)),
                   (float(centre[1] - half), float(centre[1] + half)))
    if t.has("box"):
        raw = _take(t, "box")
        expect = "expected [[x_min, x_max], [y_min, y_max]] with min < max"
        if not (isinstance(raw, list) and len(raw) == 2):
            raise DesignError(f"{t.key('box')}: {raw!r}; {expect}", field=t.key("box"))
        box = Table({"x": raw[0], "y": raw[1]}, t.key("box"))
        try:
            xr = _range(box, "x", box_default[0], scale, unit)
            yr = _range(box, "y", box_default[1], scale, unit)
        except DesignError:
            raise DesignError(f"{t.key('box')}: {raw!r}; {expect}", field=t.key("box")) from None
    else:
        xr, yr = box_default
    cells = (20, 20)
    if t.has("cells"):
        raw = _take(t, "cells")
        if not (isinstance(raw, list) and len(raw) == 2
                and all(isinstance(c, int) and not isinstance(c, bool) and c >= 1
                        for c in raw)):
            raise DesignError(f"{t.key('cells')}: {raw!r}; expected two integers >= 1 "
                              "[n_x, n_y]", field=t.key("cells"))
        cells = (int(raw[0]), int(raw[1]))
        if cells[0] * cells[1] > MAX_CELLS:
            raise DesignError(f"{t.key('cells')}: {cells[0]} x {cells[1]} cells; expected at "
                              f"most {MAX_CELLS} in all", field=t.key("cells"))
    s_max = t.get_float("s_max", DEFAULT_S_MAX_M2 / scale**2, min=0, min_inclusive=False,
                        unit=f"{unit}^2") * scale**2
    l5_max = t.get_float("l5_max", None, min=0, min_inclusive=False, max=MAX_LENGTH_M / scale,
                         unit=unit)
    l2_max = t.get_float("l2_max", None, min=0, min_inclusive=False, max=MAX_LENGTH_M / scale,
                         unit=unit)
    dyad = t.get_str("dyad", "both", choices=tuple(DYAD_CASES))
    t.finish()
    return Stage1Spec(x_range=xr, y_range=yr, cells=cells, s_max=s_max,
                      l5_max=None if l5_max is None else l5_max * scale,
                      l2_max=None if l2_max is None else l2_max * scale, dyad=dyad)


def _read_stage2(t: Table, scale: float, unit: str, paths: tuple[PathSpec, ...]) -> Stage2Spec:
    diag = max(float(np.hypot(*np.ptp(p.given, axis=0))) for p in paths)
    l3_range = _range(t, "l3_range", (0.25 * diag, 2.0 * diag), scale, unit, positive=True)
    l3_cells = t.get_int("l3_cells", 8, min=1, max=10_000)
    beta_cells = t.get_int("beta_cells", 4, min=1, max=10_000)
    if l3_cells * beta_cells > MAX_CELLS:
        raise DesignError(f"{t.key('l3_cells')}: {l3_cells} x {beta_cells} beta cells; "
                          f"expected at most {MAX_CELLS} in all", field=t.key("l3_cells"))
    mu_deg = t.get_float("min_transmission_angle_deg", None, min=0, max=90,
                         min_inclusive=False, max_inclusive=False, unit="deg")
    t.finish()
    return Stage2Spec(l3_range=l3_range, l3_cells=l3_cells, beta_cells=beta_cells,
                      min_transmission_angle=None if mu_deg is None else math.radians(mu_deg))


def _read_stage3(t: Table) -> Stage3Spec:
    refine = t.get_bool("refine", True)
    objective = t.get_str("objective", "lsq", choices=OBJECTIVES)
    seed = t.get_int("seed", 0, min=0, max=2**63 - 1)
    t.finish()
    return Stage3Spec(refine=refine, objective=objective, seed=seed)


# ------------------------------------------------------------------------------ [paper]

_PER_PATH = ("e_max", "e_path", "l1", "l2", "l3", "l4", "l5", "beta", "delta")


def _floats(t: Table, name: str, m: int) -> tuple[float, ...] | None:
    if not t.has(name):
        return None
    v = _take(t, name)
    vals = v if isinstance(v, list) else [v]
    ok = vals and all(isinstance(x, int | float) and not isinstance(x, bool)
                      and math.isfinite(x) for x in vals)
    if not ok or len(vals) not in (1, m):
        raise DesignError(f"{t.key(name)}: {v!r}; expected a number or a list of {m} numbers "
                          "(one per path)", field=t.key(name))
    return tuple(float(x) for x in vals)


def _read_paper(t: Table, m: int) -> tuple[PaperRecord, ...]:
    source = t.get_str("source", "")
    records: list[PaperRecord] = []
    for adj in ADJUSTMENTS:
        sub = t.get_table(adj)
        if sub is None:
            continue
        kw: dict[str, Any] = {name: _floats(sub, name, m) for name in _PER_PATH}
        for name in ("S", "f", "e_total", "stage1_seconds", "stage2_seconds"):
            kw[name] = sub.get_float(name, None, min=0)
        kw["candidates"] = sub.get_int("candidates", None, min=0)
        kw["A"] = sub.get_pair("A", None)
        if sub.has("D"):
            raw = _take(sub, "D")
            pairs = raw if (isinstance(raw, list) and raw and isinstance(raw[0], list)) else [raw]
            probe = Table({"D": pairs}, sub.where)
            pts = probe.get_points("D")
            if len(pts) not in (1, m):
                raise DesignError(f"{sub.key('D')}: {len(pts)} points; expected 1 or {m}",
                                  field=sub.key("D"))
            kw["D"] = tuple((float(x), float(y)) for x, y in pts)
        sub.finish()
        records.append(PaperRecord(adjustment=adj, source=source, **kw))
    t.finish()
    return tuple(records)


# ------------------------------------------------------------------------------ glue


def build_settings(design: SynthDesign) -> Any:
    """The :class:`pedalpath.fourbar.synthesis.SynthesisSettings` of ``design`` (SI).

    The one place that knows the synthesis settings' field names.
    """
    from pedalpath.fourbar.synthesis import SynthesisSettings

    s1, s2 = design.stage1, design.stage2
    return SynthesisSettings(
        box=(*s1.x_range, *s1.y_range), cells=s1.cells, s_max=s1.s_max, l5_max=s1.l5_max,
        l2_max=s1.l2_max, l3_range=s2.l3_range, l3_cells=s2.l3_cells,
        beta_cells=s2.beta_cells, resample=design.resample or None,
        dyad_cases=DYAD_CASES[s1.dyad], crank_sense=CRANK_DIRECTIONS[design.crank_direction],
        select_by=design.select_by, min_transmission_angle=s2.min_transmission_angle,
    )
