"""The synthesis job (Vilas & Ghosal): a design -> the adjustable four-bar and its errors.

:func:`run` synthesizes a :class:`~pedalpath.design.synth.SynthDesign` with
:func:`pedalpath.fourbar.synthesis.synthesize` (Stage I driving dyad, Stage II circle fit of
the locus of C, Stage III refinement on the true path error) and returns a
:class:`SynthOutcome` whose :meth:`~SynthOutcome.to_dict` is ``pedalpath synth --json``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pedalpath.design.synth import SynthDesign
from pedalpath.fourbar.kinematics import FourBar
from pedalpath.jobs import CancelFn, ProgressFn, check_cancel
from pedalpath.jobs.synth_json import ADJUSTED, PAPER_TYPE, outcome_json

__all__ = ["ADJUSTED", "PAPER_TYPE", "StageErrors", "SynthOutcome", "run", "run_design"]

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
@dataclass(frozen=True, slots=True)
class SynthOutcome:
    """One synthesis run, reduced to what the commands report, in SI.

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

    design: SynthDesign | None = None

    @property
    def e_total(self) -> float:
        """E_Total of the final mechanism [m] (eq. (32))."""
        return float(sum(e.e_path for e in self.final_errors))

    def to_dict(self) -> dict[str, Any]:
        """The ``pedalpath synth --json`` object (:func:`pedalpath.jobs.synth_json.outcome_json`)."""
        assert self.design is not None
        return outcome_json(self.design, self)


#: ``progress(stage, done, total)`` of :func:`pedalpath.fourbar.synthesis.synthesize`.
StageProgress = Callable[[str, int, int], None]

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


