"""Adjustable four-bar multi-path synthesis (Vilas & Ghosal), orchestrated in three stages.

``synthesize(paths, adjustment, settings)`` designs one crank-rocker whose coupler point
traces every given path after adjusting one parameter (the :class:`Adjustment`):

* Stage I (:mod:`pedalpath.fourbar.stage1`): crank pivot A and driving dyad l2, l5 from the
  workspace annulus, eqs. (1)-(13), (20);
* Stage II (:mod:`pedalpath.fourbar.stage2`): l3, beta by circle fitting the loci of C,
  eqs. (14)-(25); D, l1, l4, delta from eqs. (19), (22), (24);
* selection: best S + f per type (sec. 3.1), across types by E_total or f (sec. 4.2);
* Stage III (:mod:`pedalpath.fourbar.stage3`, beyond the paper): joint refinement of all
  parameters on the true distance of the points to the traced coupler curves.

Transmission angle (beyond the paper, which sets no limit on it): every result reports, per
path and stage, the least transmission angle over the crank turn, min(mu, pi - mu) with mu the
angle BCD (:func:`pedalpath.fourbar.stage2.min_transmission_angle`, closed form at the crank
angles 0 and pi from the ground line).  ``SynthesisSettings.min_transmission_angle = mu_min``
makes it a constraint: Stage II drops candidates with mu outside [mu_min, pi - mu_min]
anywhere on any path (named in the drop report), Stage III keeps it as a smooth inequality.
Designers commonly ask for mu_min = 30-40 deg (Alt 1932; Uicker, Pennock & Shigley).

Errors are eqs. (30)-(32): "printed" with the paper's 100 crank positions, "exact" as the
distance to the continuous curve; both are measured on the paths as given (before resampling,
the paper's N_r points).

References
----------
C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker type
mechanisms for approximate multi-path generation", Indian Institute of Science, Bangalore.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from pedalpath.exceptions import DesignError
from pedalpath.fourbar import stage1 as s1
from pedalpath.fourbar import stage2 as s2
from pedalpath.fourbar import stage3 as s3

if TYPE_CHECKING:
    from pedalpath.fourbar.kinematics import FourBar

FloatArray = NDArray[np.float64]
Progress = Callable[[str, int, int], None]


class Adjustment(Enum):
    """The parameter that changes between paths (secs. 3.1 and 3.3)."""

    CRANK_LENGTH = "crank_length"  # driving side Type I, eqs. (7)-(8), (14)
    L5_LENGTH = "l5_length"  # driving side Type II, eqs. (12)-(13), (14)
    ROCKER_PIVOT = "rocker_pivot"  # driven side Type I, eqs. (20)-(22)
    ROCKER_LENGTH = "rocker_length"  # driven side Type II, eqs. (20), (23)-(24)
    COUPLER_LENGTH = "coupler_length"  # driven side Type III, eqs. (20), (25)
    COUPLER_ANGLE = "coupler_angle"  # driven side Type IV, eq. (20)

    @property
    def stage1_kind(self) -> str:
        """Stage I formulation."""
        return {
            Adjustment.CRANK_LENGTH: s1.KIND_CRANK,
            Adjustment.L5_LENGTH: s1.KIND_L5,
        }.get(self, s1.KIND_DRIVEN)

    @property
    def structure(self) -> s2.Structure:
        """Stage II circle-fit structure."""
        return {
            Adjustment.ROCKER_PIVOT: s2.Structure(s2.FIT_COMMON_RADIUS),
            Adjustment.ROCKER_LENGTH: s2.Structure(s2.FIT_COMMON_CENTER),
            Adjustment.COUPLER_LENGTH: s2.Structure(s2.FIT_SINGLE, l3_per_path=True),
            Adjustment.COUPLER_ANGLE: s2.Structure(s2.FIT_SINGLE, beta_per_path=True),
        }.get(self, s2.Structure(s2.FIT_SINGLE))

    @property
    def per_path(self) -> str:
        """Name of the parameter group that differs between paths."""
        return {
            Adjustment.CRANK_LENGTH: "l2",
            Adjustment.L5_LENGTH: "l5",
            Adjustment.ROCKER_PIVOT: "D",
            Adjustment.ROCKER_LENGTH: "l4",
            Adjustment.COUPLER_LENGTH: "l3",
            Adjustment.COUPLER_ANGLE: "beta",
        }[self]


def _pair(value: Any, name: str, n: int) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in value)
    except TypeError as exc:
        raise DesignError(f"{name}: {value!r} is not a sequence; expected {n} numbers") from exc
    if len(out) != n or not all(np.isfinite(out)):
        raise DesignError(f"{name}: {value!r}; expected {n} finite numbers", field=name)
    return out


@dataclass(frozen=True)
class SynthesisSettings:
    """Search settings, SI units (the paper's examples are in cm: see the constructors).

    Attributes
    ----------
    box : (xmin, xmax, ymin, ymax)
        Stage I search box for the crank pivot A, eq. (9) [m].
    cells : (nx, ny)
        Stage I sub-intervals per axis (one multistart start per cell).
    s_max : float
        Largest Stage I cost passed to Stage II [m^2].
    l5_max : float or None
        Upper limit on l5, eq. (11) [m].
    l2_max : float or None
        Upper limit on the crank length (sec. 5.1) [m].
    l3_range : (l3_min, l3_max)
        Stage II search interval of l3; l3_max is the bound of eq. (15) [m].
    l3_cells, beta_cells : int
        Stage II sub-intervals of l3 and of beta in [0, 2 pi).
    resample : int or None
        Points per path used for synthesis (the paper refines 20 to 50 points by spline
        interpolation); None uses the paths as given (they must then have equal counts).
    error_samples : int
        Crank positions of the traced curve in the "printed" error, eq. (30) [-].
    dyad_cases : tuple of str
        ``"l2<l5"`` (A outside the paths) and/or ``"l2>l5"`` (A inside).
    crank_sense : int
        +1 counter-clockwise, -1 clockwise, 0 either (eq. 10).
    stage1_subgrid, stage1_polish_factor : int, float
        Sub-grid points per cell and axis of the vectorized Stage I scan; cells whose best
        sub-grid S is below ``stage1_polish_factor * s_max`` are polished.
    stage1_keep : int
        Most Stage I pivots passed to Stage II (the best half by S, the rest spread over the
        others); matters for m = 1, where S = 0 at every pivot.
    stage2_subgrid : (int, int)
        Sub-grid points per Stage II cell in l3 and beta.
    stage2_polish : int
        Number of best feasible Stage II cells polished by least squares.
    stage3_starts : int
        Stage III is run from the selected Stage II mechanism and from the next best Stage II
        optima at other pivots, up to this many; the best refined result is kept.
    select_by : {"E_total", "f"}
        Criterion across adjustment types for ``adjustment="auto"`` (sec. 4.2).
    min_transmission_angle : float or None
        mu_min in (0, pi/2) [rad]: keep the transmission angle (angle BCD) within
        [mu_min, pi - mu_min] over the whole crank turn on every path, in Stage II (a
        dropping constraint) and Stage III (an inequality).  None (default): the paper's
        method, no such constraint.
    """

    box: tuple[float, float, float, float] = (-1.0, 1.0, -1.0, 1.0)
    cells: tuple[int, int] = (40, 40)
    s_max: float = 1e-6
    l5_max: float | None = None
    l2_max: float | None = None
    l3_range: tuple[float, float] = (0.2, 1.5)
    l3_cells: int = 15
    beta_cells: int = 4
    resample: int | None = 50
    error_samples: int = 100
    dyad_cases: tuple[str, ...] = (s1.CASE_LT, s1.CASE_GT)
    crank_sense: int = 0
    stage1_subgrid: int = 4
    stage1_polish_factor: float = 3.0
    stage1_keep: int = 48
    stage2_subgrid: tuple[int, int] = (2, 6)
    stage2_polish: int = 6
    stage3_starts: int = 3
    select_by: str = "E_total"
    min_transmission_angle: float | None = None

    def __post_init__(self) -> None:
        box = _pair(self.box, "box", 4)
        if not (box[0] < box[1] and box[2] < box[3]):
            raise DesignError(f"box: {self.box!r}; expected xmin < xmax and ymin < ymax")
        lo, hi = _pair(self.l3_range, "l3_range", 2)
        if not 0 < lo < hi:
            raise DesignError(f"l3_range: {self.l3_range!r}; expected 0 < l3_min < l3_max")
        for name in ("l3_cells", "beta_cells", "stage1_subgrid", "stage2_polish", "stage1_keep",
                     "stage3_starts"):
            v = getattr(self, name)
            if not isinstance(v, int | np.integer) or v < 1:
                raise DesignError(f"{name}: {v!r}; expected a positive integer", field=name)
        for name, val in (("cells", self.cells), ("stage2_subgrid", self.stage2_subgrid)):
            if len(tuple(val)) != 2 or any(int(c) < 1 for c in val):
                raise DesignError(f"{name}: {val!r}; expected two positive integers", field=name)
        if not (np.isfinite(self.s_max) and self.s_max > 0):
            raise DesignError(f"s_max: {self.s_max!r}; expected a positive number [m^2]")
        for name in ("l5_max", "l2_max"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise DesignError(f"{name}: {v!r}; expected a positive length [m] or None")
        if self.resample is not None and (int(self.resample) < 8):
            raise DesignError(f"resample: {self.resample!r}; expected >= 8 points or None")
        if self.error_samples < 3:
            raise DesignError(f"error_samples: {self.error_samples!r}; expected >= 3")
        bad = set(self.dyad_cases) - {s1.CASE_LT, s1.CASE_GT}
        if bad or not self.dyad_cases:
            raise DesignError(f"dyad_cases: {self.dyad_cases!r}; expected 'l2<l5' and/or 'l2>l5'")
        if self.crank_sense not in (-1, 0, 1):
            raise DesignError(f"crank_sense: {self.crank_sense!r}; expected -1, 0 or +1")
        if self.select_by not in ("E_total", "f"):
            raise DesignError(f"select_by: {self.select_by!r}; expected 'E_total' or 'f'")
        mu = self.min_transmission_angle
        if mu is not None and not (
            isinstance(mu, int | float | np.floating) and not isinstance(mu, bool)
            and np.isfinite(mu) and 0 < mu < np.pi / 2
        ):
            raise DesignError(
                f"min_transmission_angle: {mu!r}; expected None or an angle in (0, pi/2) [rad]",
                field="min_transmission_angle",
            )

    @classmethod
    def vilas_example1(cls, **changes: Any) -> SynthesisSettings:
        """Sec. 5.1 (Example 1), converted from cm: box [-100, 100]^2 cm in 40 x 40 cells,
        S_max 0.01 cm^2, l5 < 90 cm, l2 < 20 cm, l3 in [20, 150] cm x 15, beta x 4."""
        base: dict[str, Any] = dict(
            box=(-1.0, 1.0, -1.0, 1.0), cells=(40, 40), s_max=0.01e-4, l5_max=0.90,
            l2_max=0.20, l3_range=(0.20, 1.50), l3_cells=15, beta_cells=4,
        )
        base.update(changes)
        return cls(**base)

    @classmethod
    def vilas_example2(cls, **changes: Any) -> SynthesisSettings:
        """Sec. 5.2 (Example 2), converted from cm: box [-20, 20]^2 cm in 20 x 20 cells,
        S_max 0.003 cm^2, l3 in [3, 20] cm x 4, beta x 4."""
        base: dict[str, Any] = dict(
            box=(-0.20, 0.20, -0.20, 0.20), cells=(20, 20), s_max=0.003e-4,
            l3_range=(0.03, 0.20), l3_cells=4, beta_cells=4,
        )
        base.update(changes)
        return cls(**base)


@dataclass(frozen=True)
class Mechanism:
    """An adjustable four-bar: one row per path (shared parameters repeat).

    Attributes
    ----------
    adjustment : Adjustment
        Which parameter changes between paths.
    A : ndarray, shape (2,)
        Crank pivot [m].
    l1, l2, l3, l4, l5 : ndarray, shape (m,)
        Ground, crank, coupler B-C, rocker, coupler B-P lengths [m] (fig. 1).
    beta : ndarray, shape (m,)
        Coupler angle from BC to BP in [0, 2 pi) [rad] (eq. 29).
    delta : ndarray, shape (m,)
        Ground link angle of AD in [0, 2 pi) [rad] (eq. 19).
    D : ndarray, shape (m, 2)
        Rocker pivot [m].
    mode : ndarray, shape (m,)
        Assembly mode (+1: C on the counter-clockwise side of the ray D->B, the convention
        of :mod:`pedalpath.fourbar.kinematics`).
    """

    adjustment: Adjustment
    A: FloatArray
    l1: FloatArray
    l2: FloatArray
    l3: FloatArray
    l4: FloatArray
    l5: FloatArray
    beta: FloatArray
    delta: FloatArray
    D: FloatArray
    mode: FloatArray

    @classmethod
    def from_arrays(cls, adjustment: Adjustment, a: s3.MechanismArrays) -> Mechanism:
        """From the internal per-path arrays (l1, delta by eq. (19))."""
        d = a.D - a.A
        return cls(
            adjustment, a.A.copy(), np.hypot(d[:, 0], d[:, 1]), a.l2.copy(), a.l3.copy(),
            a.l4.copy(), a.l5.copy(), np.mod(a.beta, 2 * np.pi),
            np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * np.pi), a.D.copy(), a.mode.copy(),
        )

    def arrays(self) -> s3.MechanismArrays:
        """Internal per-path arrays."""
        return s3.MechanismArrays(
            self.A, self.l2, self.l3, self.l4, self.l5, self.beta, self.D, self.mode
        )

    def fourbars(self) -> list[FourBar]:
        """One :class:`pedalpath.fourbar.kinematics.FourBar` per path."""
        from pedalpath.fourbar.kinematics import FourBar

        return [
            FourBar(
                A=tuple(self.A), l1=float(self.l1[i]), l2=float(self.l2[i]),
                l3=float(self.l3[i]), l4=float(self.l4[i]), l5=float(self.l5[i]),
                beta=float(self.beta[i]), delta=float(self.delta[i]), mode=int(self.mode[i]),
            )
            for i in range(self.l2.size)
        ]

    def min_transmission_angle(self) -> FloatArray:
        """Least transmission angle over the crank turn per path, min(mu, pi - mu) [rad].

        Closed form at the crank angles 0 and pi from the ground line
        (:func:`pedalpath.fourbar.stage2.min_transmission_angle`); shape (m,).
        """
        return s2.min_transmission_angle(self.l1, self.l2, self.l3, self.l4)


@dataclass(frozen=True)
class StageErrors:
    """Path errors of one stage's mechanism on the given points, eqs. (30)-(32) [m].

    ``*_printed`` use the paper's 100 crank positions (eq. 30); ``*_exact`` the distance to
    the continuous coupler curve.
    """

    e_max_exact: FloatArray
    e_path_exact: FloatArray
    e_max_printed: FloatArray
    e_path_printed: FloatArray

    @property
    def e_total_exact(self) -> float:
        """E_total, eq. (32), exact [m]."""
        return float(self.e_path_exact.sum())

    @property
    def e_total_printed(self) -> float:
        """E_total, eq. (32), with 100 crank positions [m]."""
        return float(self.e_path_printed.sum())


@dataclass(frozen=True)
class ConstraintReport:
    """Starts and dropped candidates per constraint, per stage."""

    stage1_starts: int
    stage1_dropped: dict[str, int]
    stage1_passed: int
    stage2_starts: int
    stage2_dropped: dict[str, int]
    stage2_passed: int

    def describe(self) -> str:
        """One line per stage: starts, then drops per constraint."""

        def line(stage: str, starts: int, dropped: dict[str, int], passed: int) -> str:
            parts = ", ".join(f"{v} by {k}" for k, v in dropped.items())
            return f"{stage}: {starts} starts, {passed} passed; dropped {parts}"

        return (
            line("Stage I", self.stage1_starts, self.stage1_dropped, self.stage1_passed)
            + "; "
            + line("Stage II", self.stage2_starts, self.stage2_dropped, self.stage2_passed)
        )


@dataclass(frozen=True)
class TypeSummary:
    """Outcome of one adjustment type (all six are tried for ``adjustment="auto"``)."""

    adjustment: Adjustment
    passed: bool
    S: float
    f: float
    e_total_exact: float
    constraints: ConstraintReport
    message: str


@dataclass(frozen=True)
class SynthesisResult:
    """Result of :func:`synthesize`.

    Attributes
    ----------
    adjustment : Adjustment
        The chosen type.
    mechanism : Mechanism
        Final mechanism (Stage III if accepted, else Stage II).
    stage2_mechanism, stage3_mechanism : Mechanism, Mechanism or None
        Mechanism after each stage (None where Stage III was not run or not accepted).
    S, f : float
        Stage I and Stage II costs of the chosen candidate [m^2].
    errors : dict
        ``"stage2"`` / ``"stage3"`` -> :class:`StageErrors` on the given points.
    e_total : float
        Exact E_total of the final mechanism, eq. (32) [m].
    constraints : ConstraintReport
        Dropped candidates of the chosen type.
    types : tuple of TypeSummary
        Every type tried.
    seconds : dict
        Wall time per stage (``"stage1"``, ``"stage2"``, ``"errors"``, ``"stage3"``) [s].
    stage3_message : str
        Why Stage III was (not) accepted.
    raw : dict
        Raw optimizer results (``"stage1"``: SLSQP of the chosen pivot, ``"stage2"``: the
        least-squares polish, ``"stage3"``: tuple of solver results).
    transmission_angle_min : dict
        ``"stage2"`` / ``"stage3"`` (the keys of ``errors``) -> ndarray, shape (m,): least
        transmission angle over the crank turn per path, min(mu, pi - mu) [rad], of that
        stage's mechanism (``"stage3"``: the final one, as for ``errors``).
    """

    adjustment: Adjustment
    mechanism: Mechanism
    stage2_mechanism: Mechanism
    stage3_mechanism: Mechanism | None
    S: float
    f: float
    errors: dict[str, StageErrors]
    e_total: float
    constraints: ConstraintReport
    types: tuple[TypeSummary, ...]
    seconds: dict[str, float]
    stage3_message: str
    raw: dict[str, Any] = field(default_factory=dict)
    transmission_angle_min: dict[str, FloatArray] = field(default_factory=dict)

    def fourbars(self) -> list[FourBar]:
        """One FourBar per path of the final mechanism."""
        return self.mechanism.fourbars()


def _points_of(path: Any, k: int) -> FloatArray:
    pts = getattr(path, "points", path)
    try:
        arr = np.asarray(pts, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DesignError(f"paths[{k}]: not an array of points; expected shape (N, 2)") from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 5:
        raise DesignError(f"paths[{k}]: shape {arr.shape}; expected (N, 2) with N >= 5")
    if not np.all(np.isfinite(arr)):
        raise DesignError(f"paths[{k}]: non-finite coordinates; expected finite numbers [m]")
    return arr


def resample_closed(points: FloatArray, n: int) -> FloatArray:
    """Closed periodic cubic spline through the points, n points at equal parameter steps.

    The spline parameter is the cumulative chord length; the first point is kept.  Used
    where a path is given as bare points (a :class:`pedalpath.paths.Path` resamples itself).
    """
    Q = np.vstack([points, points[:1]])
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(Q, axis=0).T))]
    cs = CubicSpline(s, Q, bc_type="periodic")
    return np.asarray(cs(np.linspace(0.0, s[-1], n, endpoint=False)))


def _synthesis_points(paths: Sequence[Any], n: int | None) -> tuple[list[FloatArray], FloatArray]:
    given = [_points_of(p, k) for k, p in enumerate(paths)]
    if n is None:
        if len({g.shape[0] for g in given}) != 1:
            raise DesignError(
                "paths: point counts differ ("
                + ", ".join(str(g.shape[0]) for g in given)
                + "); expected equal counts or settings.resample set"
            )
        return given, np.stack(given)
    out = []
    for p, g in zip(paths, given, strict=True):
        if hasattr(p, "resample"):
            out.append(_points_of(p.resample(n), 0))
        else:
            out.append(resample_closed(g, n))
    return given, np.stack(out)


def stage_errors(mech: Mechanism, given: Sequence[FloatArray], samples: int) -> StageErrors:
    """Eqs. (30)-(31) on the given points, printed (``samples`` positions) and exact."""
    emx, eps, emxp, epsp = [], [], [], []
    arr = mech.arrays()
    for i, g in enumerate(given):
        one = s3.MechanismArrays(
            arr.A, arr.l2[i : i + 1], arr.l3[i : i + 1], arr.l4[i : i + 1], arr.l5[i : i + 1],
            arr.beta[i : i + 1], arr.D[i : i + 1], arr.mode[i : i + 1],
        )
        ex = s3.point_errors(one, g[None], exact=True)[0]
        pr = s3.point_errors(one, g[None], n_samples=samples)[0]
        emx.append(ex.max())  # Vilas & Ghosal eq. (31), E_max
        eps.append(ex.sum())  # Vilas & Ghosal eq. (31), E_path
        emxp.append(pr.max())
        epsp.append(pr.sum())
    return StageErrors(np.array(emx), np.array(eps), np.array(emxp), np.array(epsp))


def synthesize(
    paths: Sequence[Any],
    adjustment: Adjustment | Literal["auto"],
    settings: SynthesisSettings,
    *,
    refine: bool = True,
    objective: Literal["lsq", "minimax"] = "lsq",
    progress: Progress | None = None,
    rng: np.random.Generator | int | None = None,
) -> SynthesisResult:
    """Synthesize an adjustable crank-rocker tracing every path (Vilas & Ghosal, Stages I-II,
    plus the Stage III refinement).

    Parameters
    ----------
    paths : sequence of pedalpath.paths.Path or (N, 2) arrays
        The m >= 1 paths, points in traversal order [m].  m = 1 is plain path synthesis.
    adjustment : Adjustment or "auto"
        The adjustable parameter; "auto" tries all six and selects by
        ``settings.select_by`` (sec. 4.2).
    settings : SynthesisSettings
    refine : bool
        Run Stage III.
    objective : {"lsq", "minimax"}
        Stage III objective.
    progress : callable, optional
        ``progress(stage, done, total)`` with stage in ``"stage1"``, ``"stage2"``,
        ``"stage3"``.
    rng : numpy Generator, int or None
        Accepted for API uniformity; the search is a deterministic grid multistart.

    Returns
    -------
    SynthesisResult

    Raises
    ------
    DesignError
        Bad input, or no candidate passing the constraints (the message counts every drop).
    """
    del rng  # deterministic multistart
    if not isinstance(settings, SynthesisSettings):
        raise DesignError(f"settings: {type(settings).__name__}; expected SynthesisSettings")
    if objective not in ("lsq", "minimax"):
        raise DesignError(f"objective: {objective!r}; expected 'lsq' or 'minimax'")
    if isinstance(adjustment, str) and adjustment != "auto":
        try:
            adjustment = Adjustment(adjustment)
        except ValueError as exc:
            raise DesignError(
                f"adjustment: {adjustment!r}; expected 'auto' or one of "
                + ", ".join(a.value for a in Adjustment)
            ) from exc
    if len(paths) < 1:
        raise DesignError("paths: empty; expected at least one path")
    given, pts = _synthesis_points(paths, settings.resample)
    types = list(Adjustment) if adjustment == "auto" else [adjustment]
    senses = (1, -1) if settings.crank_sense == 0 else (settings.crank_sense,)
    seconds = {"stage1": 0.0, "stage2": 0.0, "errors": 0.0, "stage3": 0.0}
    stage1_cache: dict[str, s1.Stage1Result] = {}
    outcomes: list[tuple[TypeSummary, s2.DrivenSolution | None, Mechanism | None, Any]] = []
    solutions: dict[Adjustment, tuple[s2.DrivenSolution, ...]] = {}
    for adj in types:
        assert isinstance(adj, Adjustment)
        t0 = time.perf_counter()
        if adj.stage1_kind not in stage1_cache:
            stage1_cache[adj.stage1_kind] = s1.run_stage1(
                pts, adj.stage1_kind, box=settings.box, cells=settings.cells,
                s_max=settings.s_max, l5_max=settings.l5_max, l2_max=settings.l2_max,
                cases=settings.dyad_cases, senses=senses, subgrid=settings.stage1_subgrid,
                polish_factor=settings.stage1_polish_factor, keep=settings.stage1_keep,
                progress=progress,
            )
        r1 = stage1_cache[adj.stage1_kind]
        t1 = time.perf_counter()
        seconds["stage1"] += t1 - t0
        if r1.candidates:
            r2 = s2.run_stage2(
                pts, r1.candidates, adj.structure, l3_range=settings.l3_range,
                l3_cells=settings.l3_cells, beta_cells=settings.beta_cells,
                subgrid=settings.stage2_subgrid, n_polish=settings.stage2_polish,
                progress=progress, min_transmission_angle=settings.min_transmission_angle,
            )
        else:
            r2 = s2.Stage2Result(
                None, (), 0,
                dict.fromkeys(s2.active_constraints(settings.min_transmission_angle), 0),
            )
        t2 = time.perf_counter()
        seconds["stage2"] += t2 - t1
        solutions[adj] = r2.solutions
        report = ConstraintReport(
            r1.starts, dict(r1.dropped), len(r1.candidates), r2.starts, dict(r2.dropped),
            len(r2.solutions),
        )
        best = r2.best
        if best is None:
            outcomes.append(
                (TypeSummary(adj, False, np.inf, np.inf, np.inf, report,
                             "no candidate passed: " + report.describe()), None, None, None)
            )
            continue
        arrays = s3.MechanismArrays(
            best.dyad.A, best.dyad.l2, best.l3, best.l4, best.dyad.l5, best.beta, best.D,
            best.mode,
        )
        mech = Mechanism.from_arrays(adj, arrays)
        errs = stage_errors(mech, given, settings.error_samples)
        seconds["errors"] += time.perf_counter() - t2
        outcomes.append(
            (TypeSummary(adj, True, best.dyad.S, best.f, errs.e_total_exact, report, "passed"),
             best, mech, errs)
        )
    passed = [o for o in outcomes if o[0].passed]
    if not passed:
        mu = settings.min_transmission_angle
        raise DesignError(
            "no candidate passed: "
            + " | ".join(
                f"{o[0].adjustment.value}: {o[0].constraints.describe()}" for o in outcomes
            )
            + ("" if mu is None else
               f" (min_transmission_angle = {mu:.6g} rad = {np.degrees(mu):.4g} deg; expected "
               "a limit some candidate can meet, or None)"),
            field="min_transmission_angle" if mu is not None else None,
        )
    key = (lambda o: o[0].e_total_exact) if settings.select_by == "E_total" else (
        lambda o: o[0].f
    )
    summary, best, mech2, errs2 = min(passed, key=key)
    assert best is not None and mech2 is not None
    errors = {"stage2": errs2}
    final = mech2
    mech3: Mechanism | None = None
    msg = "not run"
    raw: dict[str, Any] = {"stage1": best.dyad.result, "stage2": best.result}
    if refine:
        t3 = time.perf_counter()
        if progress is not None:
            progress("stage3", 0, 1)
        starts = [best]
        for sol in solutions[summary.adjustment]:  # further Stage II optima, distinct pivots
            if len(starts) >= settings.stage3_starts:
                break
            if all(np.hypot(*(sol.dyad.A - o.dyad.A)) > 1e-9 for o in starts):
                starts.append(sol)
        kw: dict[str, Any] = dict(
            box=settings.box, l5_max=settings.l5_max, l2_max=settings.l2_max,
            l3_max=settings.l3_range[1], min_transmission_angle=settings.min_transmission_angle,
        )
        arrs = [
            s3.MechanismArrays(
                sol.dyad.A, sol.dyad.l2, sol.l3, sol.l4, sol.dyad.l5, sol.beta, sol.D, sol.mode
            )
            for sol in starts
        ]
        # every start refined by least squares; minimax then continues from the best one only
        results = [
            s3.refine(a, pts, summary.adjustment.per_path, objective="lsq", **kw) for a in arrs
        ]
        ok = [r for r in results if r.improved]
        rr = min(ok, key=lambda r: r.objective_end) if ok else results[0]
        if ok and rr.objective_end >= results[0].objective_start:
            rr = results[0]  # a refined other start must beat the selected Stage II result
        if objective == "minimax":
            k = next(i for i, r in enumerate(results) if r is rr)  # identity: arrays inside
            rr = s3.refine(arrs[k], pts, summary.adjustment.per_path, objective="minimax", **kw)
        raw["stage3"] = rr.raw
        msg = rr.message + f" (best of {len(starts)} Stage III starts)"
        if rr.improved:
            mech3 = Mechanism.from_arrays(summary.adjustment, rr.mechanism)
            final = mech3
        seconds["stage3"] = time.perf_counter() - t3
        errors["stage3"] = stage_errors(final, given, settings.error_samples)
        if progress is not None:
            progress("stage3", 1, 1)
    mu_report = {"stage2": mech2.min_transmission_angle()}
    if "stage3" in errors:
        mu_report["stage3"] = final.min_transmission_angle()
    return SynthesisResult(
        adjustment=summary.adjustment,
        mechanism=final,
        stage2_mechanism=mech2,
        stage3_mechanism=mech3,
        S=summary.S,
        f=summary.f,
        errors=errors,
        e_total=errors["stage3" if refine else "stage2"].e_total_exact,
        constraints=summary.constraints,
        types=tuple(o[0] for o in outcomes),
        seconds=seconds,
        stage3_message=msg,
        raw=raw,
        transmission_angle_min=mu_report,
    )
