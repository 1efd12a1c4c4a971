"""``pedalpath synth FILE``: adjustable four-bar synthesis (Vilas & Ghosal) from a design file.

Reads a synthesis design file (:mod:`pedalpath.design.synth`), runs
:func:`pedalpath.fourbar.synthesis.synthesize` (Stage I driving dyad, Stage II circle fit of
the locus of C, Stage III refinement on the true path error), and prints a table like the
paper's Table 1 with the paper's published values beside ours where the file has them.

``--json`` prints one JSON object instead (lengths in the file's length unit, angles in rad,
S and f in unit^2, times in s; the one exception, named by its ``_deg`` suffix, is
``transmission_angle_min_deg`` in every ``paths[]`` entry: the least transmission angle over
the crank turn, min(mu, 180 - mu) with mu the angle BCD, in degrees, and the setting
``stage2.min_transmission_angle_deg``); ``--out DIR`` writes the paper's figures (PNG + SVG) and
``result.json``, staged so that a failed run writes nothing.  ``--export dxf,svg,csv``
writes the final mechanism as DXF/SVG (one layer per path) and its coupler curves and point
errors as CSV into ``--out DIR`` or the current folder, named after the design file
(:mod:`pedalpath.cli._export`), staged with the figures.  User errors (a bad design file,
an impossible path, a constraint that leaves no candidate) raise
:class:`~pedalpath.exceptions.DesignError`, which the dispatcher prints as one line, exit 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any, TextIO

import numpy as np
from numpy.typing import NDArray

from pedalpath._output import OutputDir, check_out_dir, dumps_json
from pedalpath.cli._export import add_export_argument, export_names, formats_of
from pedalpath.design.synth import (
    DRIVING_SIDE,
    OBJECTIVES,
    PaperRecord,
    SynthDesign,
    load_synth_design,
)
from pedalpath.exceptions import DesignError
from pedalpath.fourbar.kinematics import FourBar

__all__ = ["Outcome", "StageErrors", "add_parser", "outcome_json", "outcome_table", "run",
           "run_design", "write_outputs"]

#: What each adjustment type changes between paths (the printed "adjusted" parameters).
ADJUSTED: dict[str, tuple[str, ...]] = {
    "crank_length": ("l2",),
    "l5_length": ("l5",),
    "rocker_pivot": ("l1", "delta"),
    "rocker_length": ("l4",),
    "coupler_length": ("l3",),
    "coupler_angle": ("beta",),
}
PAPER_TYPE = {  # the paper's names (sec. 3.1 driving side, sec. 3.3 driven side)
    "crank_length": "driving side Type I, adjustable crank length",
    "l5_length": "driving side Type II, adjustable l5 length",
    "rocker_pivot": "driven side Type I, adjustable rocker pivot",
    "rocker_length": "driven side Type II, adjustable rocker length",
    "coupler_length": "driven side Type III, adjustable coupler length",
    "coupler_angle": "driven side Type IV, adjustable coupler angle",
}


# ------------------------------------------------------------------------------ outcome


@dataclass(frozen=True, slots=True)
class StageErrors:
    """Path errors of one path at one stage (Vilas & Ghosal eqs. (30)-(31)), in metres.

    ``e_max``/``e_path`` use the exact distance to the coupler curve; ``*_printed`` the
    paper's minimum over 100 generated points.
    """

    e_max: float
    e_path: float
    e_max_printed: float
    e_path_printed: float


@dataclass(frozen=True, slots=True)
class Outcome:
    """One synthesis run, reduced to what the CLI prints, in SI (the glue's product).

    Attributes
    ----------
    adjustment : str
    S, f : float
        Stage I and II costs of the chosen mechanism [m^2] (eqs. (8)/(13)/(20), (14)/(21)/
        (23)/(25)).
    seconds : (float, float, float or None)
        Wall time of Stages I, II, III [s] (None: Stage III not run).
    candidates : int
        Stage I candidates passed to Stage II.
    stage2, final : tuple of FourBar
        The mechanism per path after Stage II and at the end (after Stage III if run).
    stage2_errors, final_errors : tuple of StageErrors
    loci : tuple of ndarray, shape (N, 2)
        Locus of C per path at the Stage II optimum, eq. (6) [m] (the paper's Figs. 5, 6(b)).
    circles : tuple of ((a, b), r)
        The circle(s) fitted to the loci at the Stage II optimum, (D, l4) of eq. (19) [m].
    dropped : tuple of dict
        ``{"stage": str, "constraint": str, "count": int}`` for every constraint that
        dropped candidates.
    types : tuple of dict
        Every adjustment type tried (one unless ``auto``): ``adjustment``, ``passed``,
        ``S``, ``f`` [m^2], ``e_total`` [m] (Stage II), ``message``.
    refined : bool
        Whether Stage III ran.
    stage3_message : str
        Why Stage III was (not) accepted.
    raw : object
        The library's own result object.
    stage2_mu, final_mu : tuple of float
        Least transmission angle over the crank turn per path, min(mu, pi - mu) [rad], of
        the Stage II and of the final mechanism.
    min_transmission_angle : float or None
        The constraint mu_min applied [rad] (None: none, the paper's method).
    """

    adjustment: str
    S: float
    f: float
    seconds: tuple[float, float, float | None]
    candidates: int
    stage2: tuple[FourBar, ...]
    final: tuple[FourBar, ...]
    stage2_errors: tuple[StageErrors, ...]
    final_errors: tuple[StageErrors, ...]
    loci: tuple[NDArray[np.float64], ...]
    circles: tuple[tuple[tuple[float, float], float], ...]
    dropped: tuple[dict[str, Any], ...]
    types: tuple[dict[str, Any], ...]
    refined: bool
    stage3_message: str
    raw: Any
    stage2_mu: tuple[float, ...] = ()
    final_mu: tuple[float, ...] = ()
    min_transmission_angle: float | None = None

    @property
    def e_total(self) -> float:
        """E_Total of the final mechanism [m] (eq. (32))."""
        return float(sum(e.e_path for e in self.final_errors))


# ------------------------------------------------------------------------------ glue

ProgressFn = Callable[[str, int, int], None]


def run_design(design: SynthDesign, progress: ProgressFn | None = None) -> Outcome:
    """Synthesize ``design`` with :func:`pedalpath.fourbar.synthesis.synthesize`.

    For ``adjustment = "auto"`` the library tries every type and keeps the one with the
    least E_Total (or f, the file's ``select_by``; sec. 4.2).

    Raises
    ------
    DesignError
        If no candidate passes the constraints (the message counts every drop).
    """
    from pedalpath.design.synth import build_settings
    from pedalpath.fourbar import synthesis

    settings = build_settings(design)
    adjustment: Any = ("auto" if design.adjustment == "auto"
                       else synthesis.Adjustment(design.adjustment))
    res = synthesis.synthesize(
        design.synthesis_paths(), adjustment, settings, refine=design.stage3.refine,
        objective="minimax" if design.stage3.objective == "minimax" else "lsq",
        progress=progress,
        rng=np.random.default_rng(design.stage3.seed))
    return _outcome(design, res)


def _stage_errors(e: Any) -> tuple[StageErrors, ...]:
    return tuple(StageErrors(float(a), float(b), float(c), float(d)) for a, b, c, d in
                 zip(e.e_max_exact, e.e_path_exact, e.e_max_printed, e.e_path_printed,
                     strict=True))


def _outcome(design: SynthDesign, res: Any) -> Outcome:
    """Reduce a :class:`~pedalpath.fourbar.synthesis.SynthesisResult` to an Outcome."""
    refined = "stage3" in res.errors
    final = tuple(res.mechanism.fourbars())
    c = res.constraints
    dropped = tuple(
        {"stage": stage, "constraint": k, "count": int(v)}
        for stage, drops in (("stage1", c.stage1_dropped), ("stage2", c.stage2_dropped))
        for k, v in drops.items() if v)
    types = tuple({"adjustment": t.adjustment.value, "passed": bool(t.passed),
                   "S": float(t.S), "f": float(t.f), "e_total": float(t.e_total_exact),
                   "message": t.message} for t in res.types)
    stage2 = tuple(res.stage2_mechanism.fourbars())
    loci, circles = _loci_of_c(design, stage2)
    sec = res.seconds
    mu = res.transmission_angle_min
    return Outcome(
        adjustment=res.adjustment.value, S=float(res.S), f=float(res.f),
        seconds=(float(sec["stage1"]), float(sec["stage2"]),
                 float(sec["stage3"]) if refined else None),
        candidates=int(c.stage1_passed), stage2=stage2,
        final=final, stage2_errors=_stage_errors(res.errors["stage2"]),
        final_errors=_stage_errors(res.errors["stage3" if refined else "stage2"]),
        loci=loci, circles=circles, dropped=dropped, types=types, refined=refined,
        stage3_message=str(res.stage3_message), raw=res,
        stage2_mu=tuple(float(v) for v in mu["stage2"]),
        final_mu=tuple(float(v) for v in mu["stage3" if refined else "stage2"]),
        min_transmission_angle=design.stage2.min_transmission_angle)


def _loci_of_c(design: SynthDesign, fbs: Sequence[FourBar]
               ) -> tuple[tuple[NDArray[np.float64], ...],
                          tuple[tuple[tuple[float, float], float], ...]]:
    """Locus of C of every path (eqs. (3)-(6)) and the rocker circle(s) (D, l4), eq. (19).

    theta_j from eq. (3) on the branch whose crank turns monotonically (eq. (10)), B_j from
    eq. (5), C_j = B_j + (l3/l5) R(-beta) (P_j - B_j) from eq. (6), at the points the stages
    used (the refined paths).
    """
    from pedalpath.fourbar.stage1 import crank_angles

    loci = []
    for spec, fb in zip(design.paths, fbs, strict=True):
        A = np.asarray(fb.A, dtype=float)
        D = np.asarray(fb.D, dtype=float)
        best: NDArray[np.float64] | None = None
        best_res = math.inf
        for sense in (1, -1):  # the two mirror-image dyads; keep the one of this mechanism
            theta, _ = crank_angles(spec.points, A, fb.l2, fb.l5, sense)  # eqs. (3)-(4), (10)
            B = A + fb.l2 * np.column_stack([np.cos(theta), np.sin(theta)])  # eq. (5)
            d = spec.points - B
            cb, sb = math.cos(fb.beta), math.sin(fb.beta)
            k = fb.l3 / fb.l5
            C = B + k * np.column_stack([d[:, 0] * cb + d[:, 1] * sb,  # Vilas & Ghosal eq. (6)
                                         d[:, 1] * cb - d[:, 0] * sb])
            res = float(np.sum((np.hypot(*(C - D).T) - fb.l4) ** 2))  # eq. (14) residual
            if res < best_res:
                best, best_res = C, res
        assert best is not None
        loci.append(best)
    circles = [((float(fb.D[0]), float(fb.D[1])), float(fb.l4)) for fb in fbs]
    unique: list[tuple[tuple[float, float], float]] = []
    for circ in circles:
        if not any(np.allclose([*circ[0], circ[1]], [*u[0], u[1]], rtol=0, atol=1e-12)
                   for u in unique):
            unique.append(circ)
    return tuple(loci), tuple(unique)


# ------------------------------------------------------------------------------ progress


class _Bars:
    """tqdm bars on stderr, one per stage, fed by the synthesis ``progress`` callback."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.enabled = bool(getattr(stream, "isatty", lambda: False)())
        self.bars: dict[str, Any] = {}

    def __call__(self, stage: str, done: int, total: int) -> None:
        if not self.enabled:
            return
        from tqdm import tqdm

        bar = self.bars.get(stage)
        if bar is None:
            bar = tqdm(total=total, desc=stage, file=self.stream, leave=False,
                       dynamic_ncols=True)
            self.bars[stage] = bar
        if bar.total != total:
            bar.total = total
        bar.update(max(0, done - bar.n))
        if done >= total:
            bar.close()
            del self.bars[stage]

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()
        self.bars.clear()


@contextmanager
def _progress(stream: TextIO) -> Iterator[_Bars]:
    bars = _Bars(stream)
    try:
        yield bars
    finally:
        bars.close()


# ------------------------------------------------------------------------------ output


def _len(v: float, scale: float) -> float:
    return float(v) / scale


def _mechanism_json(fbs: Sequence[FourBar], adjustment: str, scale: float,
                    unit: str) -> dict[str, Any]:
    return {
        "length_unit": unit,
        "angle_unit": "rad",
        "adjusted": list(ADJUSTED[adjustment]),
        "A": [_len(fbs[0].A[0], scale), _len(fbs[0].A[1], scale)],
        "paths": [{
            "l1": _len(fb.l1, scale), "l2": _len(fb.l2, scale), "l3": _len(fb.l3, scale),
            "l4": _len(fb.l4, scale), "l5": _len(fb.l5, scale), "beta": float(fb.beta),
            "delta": float(fb.delta), "D": [_len(fb.D[0], scale), _len(fb.D[1], scale)],
            "mode": int(fb.mode), "crank_rocker": bool(fb.is_crank_rocker),
        } for fb in fbs],
    }


def _errors_json(design: SynthDesign, errs: Sequence[StageErrors],
                 mu: Sequence[float] = ()) -> list[dict[str, Any]]:
    """Per-path errors (file unit) and least transmission angle [deg] (null if unknown)."""
    s = design.scale
    mus: list[float | None] = [_finite(math.degrees(v)) for v in mu] or [None] * len(errs)
    return [{"name": p.name, "e_max": e.e_max / s, "e_path": e.e_path / s,
             "e_max_printed": e.e_max_printed / s, "e_path_printed": e.e_path_printed / s,
             "transmission_angle_min_deg": a}
            for p, e, a in zip(design.paths, errs, mus, strict=True)]


def outcome_json(design: SynthDesign, out: Outcome) -> dict[str, Any]:
    """The ``--json`` object: lengths in the file's unit, S and f in unit^2, angles in rad."""
    s, s2 = design.scale, design.scale**2
    t1, t2, t3 = out.seconds
    doc: dict[str, Any] = {
        "source": design.source,
        "adjustment": out.adjustment,
        "length_unit": design.length_unit,
        "units": {"length": design.length_unit, "S": f"{design.length_unit}^2",
                  "f": f"{design.length_unit}^2", "angle": "rad", "time": "s"},
        "paths": _errors_json(design, out.final_errors, out.final_mu),
        "e_total": out.e_total / s,
        "stage1": {"S": out.S / s2, "seconds": t1, "candidates": out.candidates},
        "stage2": {"f": out.f / s2, "seconds": t2,
                   "min_transmission_angle_deg": (
                       None if out.min_transmission_angle is None
                       else math.degrees(out.min_transmission_angle)),
                   "paths": _errors_json(design, out.stage2_errors, out.stage2_mu),
                   "e_total": sum(e.e_path for e in out.stage2_errors) / s},
        "stage3": ({"seconds": t3, "objective": design.stage3.objective,
                    "paths": _errors_json(design, out.final_errors, out.final_mu),
                    "e_total": out.e_total / s} if out.refined else None),
        "mechanism": _mechanism_json(out.final, out.adjustment, s, design.length_unit),
        "stage2_mechanism": _mechanism_json(out.stage2, out.adjustment, s,
                                            design.length_unit),
        "dropped": [dict(d) for d in out.dropped],
        "stage3_message": out.stage3_message if out.refined else None,
        "types": [{**t, "S": _finite(t["S"] / s2), "f": _finite(t["f"] / s2),
                   "e_total": _finite(t["e_total"] / s)} for t in out.types],
    }
    rec = design.paper_for(out.adjustment)
    doc["paper"] = _paper_json(rec) if rec is not None else None
    return doc


def _finite(v: float) -> float | None:
    """JSON has no inf/NaN: a disqualified type's costs become null."""
    return float(v) if math.isfinite(v) else None


def _paper_json(rec: PaperRecord) -> dict[str, Any]:
    d: dict[str, Any] = {}
    for k in ("source", "S", "f", "e_max", "e_path", "e_total", "stage1_seconds",
              "stage2_seconds", "candidates", "A", "D", "l1", "l2", "l3", "l4", "l5", "beta",
              "delta"):
        v = getattr(rec, k)
        d[k] = list(v) if isinstance(v, tuple) else v
    return d


def _fmt(v: float | None, nd: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{nd}f}" if abs(v) < 1e5 else f"{v:.4g}"


def _pp(vals: tuple[float, ...] | None, i: int) -> float | None:
    if vals is None:
        return None
    return vals[i] if len(vals) > 1 else vals[0]


def outcome_table(design: SynthDesign, out: Outcome) -> str:
    """A table like the paper's Table 1: ours and, where known, the paper's value."""
    s, u = design.scale, design.length_unit
    rec = design.paper_for(out.adjustment)
    m = len(design.paths)
    lines: list[str] = []
    if design.title:
        lines.append(design.title)
    lines.append(f"adjustment: {out.adjustment} ({PAPER_TYPE[out.adjustment]}); lengths in "
                 f"{u}, angles in rad, S and f in {u}^2, times in s; mechanism rows are "
                 "Stage II's (the paper's), '... final' rows Stage III's")
    if rec is not None and rec.source:
        lines.append(f"paper: {rec.source}")
    head = ["parameter"]
    for p in design.paths:
        head += [f"{p.name}", "paper" if rec is not None else ""]
    rows: list[list[str]] = []

    def row(name: str, ours: Sequence[str], paper: Sequence[str]) -> None:
        r = [name]
        for i in range(m):
            r += [ours[i] if i < len(ours) else "", paper[i] if i < len(paper) else ""]
        rows.append(r)

    def pt(x: float, y: float) -> str:
        return f"({x:.3f}, {y:.3f})"

    def mechanism_rows(fbs: Sequence[FourBar], tag: str, paper: PaperRecord | None) -> None:
        row(f"pivot A{tag}", [pt(fbs[0].A[0] / s, fbs[0].A[1] / s)],
            [pt(*paper.A)] if paper is not None and paper.A is not None else [])
        for name in ("l1", "l2", "l3", "l4", "l5", "beta", "delta"):
            div = 1.0 if name in ("beta", "delta") else s
            vals = getattr(paper, name) if paper is not None else None
            row(f"{name}{tag}", [_fmt(getattr(fb, name) / div) for fb in fbs],
                [_fmt(_pp(vals, i)) for i in range(m)] if vals is not None else [])
        pd = paper.D if paper is not None else None
        row(f"pivot D{tag}", [pt(fb.D[0] / s, fb.D[1] / s) for fb in fbs],
            [pt(*pd[i if len(pd) > 1 else 0]) for i in range(m)] if pd is not None else [])

    mechanism_rows(out.stage2, "", rec)  # the paper's tables are Stage II mechanisms
    row("S (stage I)", [_fmt(out.S / s**2, 6)],
        [_fmt(rec.S, 6)] if rec is not None and rec.S is not None else [])
    row("f (stage II)", [_fmt(out.f / s**2)],
        [_fmt(rec.f)] if rec is not None and rec.f is not None else [])
    e2 = out.stage2_errors
    ef = out.final_errors
    row("E_max stage II", [_fmt(e.e_max / s) for e in e2],
        [_fmt(_pp(rec.e_max, i)) for i in range(m)] if rec is not None and rec.e_max else [])
    row("E_max stage II (100 pts)", [_fmt(e.e_max_printed / s) for e in e2], [])
    row("E_path stage II", [_fmt(e.e_path / s) for e in e2],
        [_fmt(_pp(rec.e_path, i)) for i in range(m)] if rec is not None and rec.e_path
        else [])
    row("E_total stage II", [_fmt(sum(e.e_path for e in e2) / s)],
        [_fmt(rec.e_total)] if rec is not None and rec.e_total is not None else [])
    row("min transmission angle stage II [deg]",
        [_fmt(math.degrees(v), 2) for v in out.stage2_mu], [])
    if out.refined:
        mechanism_rows(out.final, " final", None)
        row("E_max final", [_fmt(e.e_max / s) for e in ef], [])
        row("E_path final", [_fmt(e.e_path / s) for e in ef], [])
        row("E_total final", [_fmt(out.e_total / s)], [])
        row("min transmission angle final [deg]",
            [_fmt(math.degrees(v), 2) for v in out.final_mu], [])
    row("stage I candidates", [str(out.candidates)],
        [str(rec.candidates)] if rec is not None and rec.candidates is not None else [])
    t1, t2, t3 = out.seconds
    row("time stage I [s]", [_fmt(t1, 2)],
        [_fmt(rec.stage1_seconds, 0)] if rec is not None and rec.stage1_seconds else [])
    row("time stage II [s]", [_fmt(t2, 2)],
        [_fmt(rec.stage2_seconds, 0)] if rec is not None and rec.stage2_seconds else [])
    if t3 is not None:
        row("time stage III [s]", [_fmt(t3, 2)], [])
    widths = [max(len(r[c]) for r in [head, *rows]) for c in range(len(head))]
    fmt_row = "  ".join(f"{{:<{w}}}" if c == 0 else f"{{:>{w}}}"
                        for c, w in enumerate(widths))
    lines.append(fmt_row.format(*head).rstrip())
    lines.append("-" * (sum(widths) + 2 * (len(widths) - 1)))
    lines += [fmt_row.format(*r).rstrip() for r in rows]
    if out.dropped:
        lines.append("dropped: " + "; ".join(f"{d['stage']}: {d['count']} x {d['constraint']}"
                                             for d in out.dropped))
    if out.min_transmission_angle is not None:
        lo = math.degrees(out.min_transmission_angle)
        lines.append(f"transmission angle kept within [{lo:.4g}, {180.0 - lo:.4g}] deg "
                     "(stages II and III)")
    if out.refined:
        lines.append(f"stage III: {out.stage3_message}")
    if len(out.types) > 1:
        for t in out.types:
            mark = "*" if t["adjustment"] == out.adjustment else " "
            if t["passed"]:
                lines.append(f"{mark} {t['adjustment']}: S = {_fmt(t['S'] / s**2, 6)} {u}^2, "
                             f"f = {_fmt(t['f'] / s**2)} {u}^2, E_total (stage II) = "
                             f"{_fmt(t['e_total'] / s)} {u}")
            else:
                lines.append(f"{mark} {t['adjustment']}: disqualified ({t['message']})")
    return "\n".join(lines)


def write_outputs(design: SynthDesign, out: Outcome, doc: dict[str, Any], folder: str | None,
                  gif: bool = False, export: Sequence[str] = (), stem: str = "design"
                  ) -> list[str]:
    """Figures (PNG + SVG), ``result.json``, ``animation.gif`` and the ``--export`` files.

    With ``folder`` the figures and ``result.json`` (and, with ``gif``, ``animation.gif``)
    go into it; the ``export`` formats (:mod:`pedalpath.cli._export`: ``STEM.dxf``,
    ``STEM.svg``, ``STEM_curves.csv``, ``STEM_points.csv``) go into ``folder``, or the current
    folder when it is None.  Everything is staged in one :class:`~pedalpath._output.OutputDir`;
    nothing is written unless all of it was.  Returns the paths written.
    """
    from pedalpath.cli._export import ExportStage, export_synth

    with ExportStage(folder if folder is not None else ".") as od:
        if folder is not None:
            _write_figures(design, out, doc, od, gif)
        if export:
            export_synth(design, out, export, od, stem)
    return [str(p) for p in od.written]


def _write_figures(design: SynthDesign, out: Outcome, doc: dict[str, Any], od: OutputDir,
                   gif: bool) -> None:
    """The figures, ``result.json`` and optionally ``animation.gif``, into the stage ``od``."""
    from pedalpath.fourbar.kinematics import coupler_curve
    from pedalpath.plots import fourbar as pf
    from pedalpath.plots import save_figure

    s, u = design.scale, design.length_unit
    names = [p.name for p in design.paths]
    given = [p.given for p in design.paths]
    gen = [coupler_curve(fb, n=720) for fb in out.final]
    dense = [p.dense(400) for p in design.paths]
    stage = od.path(".")
    which = "after stage III" if out.refined else "after stage II"
    save_figure(pf.plot_paths(given, gen, names, desired_curves=dense, scale=s, unit=u,
                              title=f"Fig. 4: generated ({which}) and desired paths"),
                stage, "fig4_paths")
    save_figure(pf.plot_locus_of_c(out.loci, out.circles, names, scale=s, unit=u,
                                   title="Fig. 5: locus of C at the stage II optimum"),
                stage, "fig5_locus_of_c")
    if out.adjustment not in DRIVING_SIDE:
        save_figure(pf.plot_driven_example(given, gen, out.loci, out.circles, names,
                                           scale=s, unit=u,
                                           title=f"Fig. 6: {out.adjustment}"),
                    stage, "fig6_driven")
    save_figure(pf.plot_coupler_curves(out.final, names, desired=given, scale=s, unit=u),
                stage, "coupler_curves")
    save_figure(pf.plot_adjustment_atlas(out.final[0], scale=s, unit=u), stage,
                "fig3_adjustments")
    with open(od.path("result.json"), "w", encoding="utf-8") as fh:
        fh.write(dumps_json(doc) + "\n")
    if gif:
        from pedalpath.animate_fourbar import animate_fourbar

        animate_fourbar(out.final, od.path("animation.gif"), desired=given, names=names,
                        scale=s, unit=u)


# ------------------------------------------------------------------------------ command


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``pedalpath synth``."""
    p = sub.add_parser(
        "synth", help="synthesize an adjustable four-bar for several paths (Vilas & Ghosal)",
        description="Adjustable four-bar synthesis (Vilas & Ghosal): Stage I driving dyad, "
                    "Stage II circle fit, Stage III refinement, from a TOML design file.")
    p.add_argument("file", metavar="FILE", help="synthesis design file (TOML)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object on stdout instead of the table")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the figures (PNG + SVG) and result.json into DIR")
    p.add_argument("--gif", action="store_true",
                   help="with --out: also write animation.gif of the mechanism")
    p.add_argument("--no-refine", action="store_true",
                   help="skip Stage III (report the Stage II mechanism)")
    p.add_argument("--objective", choices=OBJECTIVES, default=None,
                   help="Stage III objective (default: the file's, else lsq)")
    add_export_argument(p, "the final mechanism (one layer per path) and its coupler "
                           "curves and point errors")
    p.set_defaults(func=run)


def run(args: argparse.Namespace, stdout: TextIO | None = None,
        stderr: TextIO | None = None) -> int:
    """Run ``pedalpath synth``; returns the exit status (DesignError for user errors)."""
    stdout = stdout if stdout is not None else sys.stdout
    stderr = stderr if stderr is not None else sys.stderr
    if args.gif and args.out is None:
        raise DesignError("--gif: given without --out; expected --out DIR to write the GIF "
                          "into", field="--gif")
    check_out_dir(args.out)
    export = formats_of(getattr(args, "export", None))
    design = load_synth_design(args.file)
    design = design.with_overrides(refine=False if args.no_refine else None,
                                   objective=args.objective)
    with _progress(stderr) as bars:
        out = run_design(design, bars)
    doc = outcome_json(design, out)
    stem = FsPath(args.file).stem
    if args.out is not None or export:
        write_outputs(design, out, doc, args.out, gif=args.gif, export=export,
                      stem=stem)
    if args.json:
        stdout.write(dumps_json(doc, indent=None) + "\n")
    else:
        stdout.write(outcome_table(design, out) + "\n")
        if export:
            stdout.write(f"exported to {args.out or '.'}: "
                         + ", ".join(export_names("synth", export, stem)) + "\n")
    return 0
