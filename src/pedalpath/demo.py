"""The main job: both papers reproduced on the shipped examples, as one HTML report.

:func:`run_demo` runs, on copies of the design files in ``examples/``:

1. Vilas & Ghosal Example 1 (sec. 5.1, crank-length adjustment) and Example 2 (sec. 5.2,
   Table 1: Type I rocker pivot and Type II rocker length) through
   :func:`pedalpath.cli.synth.run_design`;
2. the robot check of the default elliptical path (DeJong et al. 2011, sec. 5.4-5.5)
   through :func:`pedalpath.cli.robot_check.run_check`;
3. the section 6 simulation (300 W, I3 = 10 kg m^2, b = 3.5 N m s) and three variants
   (the user's force peak at 200 and 250 deg instead of 225 deg; the ``tau3_zero``
   projection) through :func:`pedalpath.cli.robot_simulate.run_simulation`;
4. the fault scenarios of the safety supervisor, if that module is available;
5. the scorecard of the default device against DeJong sec. 3 and Table 1
   (:mod:`pedalpath.scorecard`),

and writes ``OUT/index.html`` (one self-contained page: every figure of the two papers
that applies, tables of our numbers beside the published ones with each difference
explained, the two animated GIFs, versions, settings and run times), ``OUT/results.json``
(every number in the tables, and the full ``--json`` object of every run) and
``OUT/designs/*.toml`` (the exact files that were run, so that
``pedalpath synth OUT/designs/vilas_example1.toml --json`` reproduces the numbers).
Everything is staged (:class:`pedalpath._output.OutputDir`): a failed run leaves ``OUT``
as it was.

The numbers are those of the ``--json`` objects: the demo calls the same glue and the
same JSON builders as the commands.  ``quick=True`` runs a reduced setting (8 simulated
cycles instead of 16, 3 s fault scenarios, 8-frame GIFs) for tests.
"""

from __future__ import annotations

import json
import math
import platform
import re
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from pedalpath.exceptions import DesignError

__all__ = ["DESIGNS", "EXPECTED_FIGURES", "DemoResult", "StageTime", "design_text",
           "example1_printed_errors", "examples_dir", "run_demo", "summary"]

#: Design files the demo runs: name -> (example file, [(key, new value)], quick-only edits).
DESIGNS: dict[str, tuple[str, tuple[tuple[str, str], ...], tuple[tuple[str, str], ...]]] = {
    "vilas_example1": ("vilas_example1.toml", (), ()),
    "vilas_example2": ("vilas_example2.toml", (), ()),
    "vilas_example2_type2": ("vilas_example2.toml", (("adjustment", '"rocker_length"'),), ()),
    "dejong_default": ("dejong_default.toml", (), ()),
    "dejong_section6": ("dejong_section6.toml", (), (("cycles", "8"),)),
    "dejong_section6_peak200": ("dejong_section6.toml", (("peak_angle_deg", "200.0"),),
                                (("cycles", "8"),)),
    "dejong_section6_peak250": ("dejong_section6.toml", (("peak_angle_deg", "250.0"),),
                                (("cycles", "8"),)),
    "dejong_section6_tau3zero": ("dejong_section6.toml", (("projection", '"tau3_zero"'),),
                                 (("cycles", "8"),)),
    "dejong_faults": ("dejong_section6.toml", (), ()),
}
QUICK_FAULT_DURATION = 3.0  # [s] fault scenario length with quick=True (default 6 s)

#: Paper figures the report reproduces (each appears as "cf. <source>" in a caption).
EXPECTED_FIGURES: tuple[str, ...] = (
    "Vilas & Ghosal Fig. 3", "Vilas & Ghosal Fig. 4", "Vilas & Ghosal Fig. 5",
    "Vilas & Ghosal Fig. 6", *(f"DeJong et al. 2011 Fig. {k}" for k in range(6, 15)),
)

#: Vilas & Ghosal sec. 5.1, the printed Example 1 mechanism [cm, rad].
EXAMPLE1_PRINTED: dict[str, Any] = {
    "A": (15.271, -80.0), "l1": 19.980, "l3": 29.740, "l4": 24.750, "l5": 89.246,
    "beta": 0.3146, "delta": 2.3803, "l2": (5.2428, 6.991, 9.236),
}
#: The three D paths of sec. 5.1, (a, y0) [cm] with b = 2a/5, and the printed E_max [cm].
EXAMPLE1_PATHS = ((20.0, 4.0), (27.0, 2.25), (35.0, 0.0))
EXAMPLE1_EMAX = (2.8592, 3.0108, 1.5172)


@dataclass(frozen=True)
class StageTime:
    """Wall time of one stage of the demo [s]."""

    name: str
    seconds: float


@dataclass(frozen=True)
class DemoResult:
    """What :func:`run_demo` wrote.

    Attributes
    ----------
    out_dir : Path
    index : Path
        ``out_dir/index.html``.
    results_json : Path
        ``out_dir/results.json``.
    results : dict
        Its content.
    stages : tuple of StageTime
    seconds : float
        Total wall time [s].
    quick : bool
    """

    out_dir: Path
    index: Path
    results_json: Path
    results: dict[str, Any]
    stages: tuple[StageTime, ...]
    seconds: float
    quick: bool


# --------------------------------------------------------------------------- helpers


def examples_dir() -> Path:
    """The shipped ``examples/`` folder (next to ``src/`` in a checkout, else ``./examples``).

    Raises
    ------
    DesignError
        If neither exists.
    """
    for cand in (Path(__file__).resolve().parents[2] / "examples", Path.cwd() / "examples"):
        if (cand / "vilas_example1.toml").is_file():
            return cand
    raise DesignError("examples: no examples/ folder with vilas_example1.toml next to the "
                      "package or in the current folder; expected a pedalpath checkout",
                      field="examples")


def _edit(text: str, key: str, value: str, name: str) -> str:
    """``text`` with the one line ``key = ...`` set to ``value`` (comments kept)."""
    pat = re.compile(rf"(?m)^(\s*{re.escape(key)}\s*=\s*)([^#\n]*?)(\s*(#.*)?)$")
    new, n = pat.subn(lambda m: m.group(1) + value + m.group(3), text)
    if n != 1:
        raise DesignError(f"{name}: {n} lines set {key!r}; expected exactly one to edit",
                          field=key)
    return new


def design_text(name: str, quick: bool = False, examples: Path | None = None) -> str:
    """The text of design ``name`` of :data:`DESIGNS` (edits applied)."""
    src, edits, quick_edits = DESIGNS[name]
    text = ((examples or examples_dir()) / src).read_text(encoding="utf-8")
    for key, value in (*edits, *(quick_edits if quick else ())):
        text = _edit(text, key, value, name)
    if quick and name == "dejong_faults":
        text += f"\n[safety]\nduration_s = {QUICK_FAULT_DURATION}\n"
    if edits or (quick and quick_edits):
        what = ", ".join(f"{k} = {v}" for k, v in (*edits, *(quick_edits if quick else ())))
        text = f"# pedalpath demo: examples/{src} with {what}\n" + text
    return text


def _strict(v: Any) -> Any:
    """``v`` with non-finite floats as None and tuples as lists (strict JSON)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {str(k): _strict(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_strict(x) for x in v]
    if hasattr(v, "item") and callable(v.item):  # numpy scalar
        return _strict(v.item())
    return v


def _versions() -> dict[str, str]:
    import matplotlib
    import numba
    import numpy
    import scipy

    from pedalpath import __version__

    return {"pedalpath": __version__, "python": platform.python_version(),
            "numpy": numpy.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "matplotlib": matplotlib.__version__,
            "platform": platform.platform()}


class _Progress:
    """One tqdm bar per stage on stderr (silent when stderr is not a terminal)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and bool(getattr(sys.stderr, "isatty", lambda: False)())
        self.bar: Any = None

    @contextmanager
    def stage(self, name: str) -> Iterator[Callable[[float], None]]:
        if self.enabled:
            import shutil

            from tqdm import tqdm

            width = min(100, shutil.get_terminal_size((80, 24)).columns)  # 0 on some ptys
            self.bar = tqdm(total=100, desc=f"{name:<22}", file=sys.stderr, unit="%",
                            leave=True, ncols=width,
                            bar_format="{desc} {percentage:3.0f}%|{bar}| {elapsed}")

        def update(f: float) -> None:
            if self.bar is not None:
                self.bar.update(max(0, min(100, round(100 * f)) - self.bar.n))

        try:
            yield update
            update(1.0)
        finally:
            if self.bar is not None:
                self.bar.close()
                self.bar = None


class _Context:
    """State of one demo run: the staging folder, the report, the collected results."""

    def __init__(self, stage_dir: Path, quick: bool) -> None:
        from pedalpath.report import Report

        self.dir = stage_dir
        self.quick = quick
        self.report = Report(
            "pedalpath demo: Vilas & Ghosal and DeJong et al. (2011) reproduced",
            subtitle="pedalpath demo" + (" --quick (reduced setting)" if quick else ""))
        self.runs: dict[str, Any] = {}
        self.tables: list[dict[str, Any]] = []
        self.extra: dict[str, Any] = {}
        self.summary: dict[str, str] = {}
        self.objects: dict[str, Any] = {}

    def design(self, name: str) -> Path:
        return self.dir / "designs" / f"{name}.toml"

    def source(self, name: str) -> str:
        return f"designs/{name}.toml"

    def figure(self, stem: str, fig: Any, caption: str, source: str | None = None) -> None:
        """Render ``fig`` to ``figures/<stem>.png`` and embed it in the report."""
        import io

        import matplotlib.pyplot as plt

        from pedalpath.report import FIGURE_DPI

        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=FIGURE_DPI, bbox_inches="tight")
        plt.close(fig)
        data = buf.getvalue()
        png = self.dir / "figures" / f"{stem}.png"
        png.parent.mkdir(parents=True, exist_ok=True)
        png.write_bytes(data)
        self.report.figure(data, caption, source=source)

    def table(self, key: str, header: Sequence[str], rows: Sequence[Sequence[Any]],
              caption: str, source: str | None = None) -> None:
        """A report table whose raw cells also go to ``results.json`` (``tables``)."""
        clean = [[_strict(c) if not isinstance(c, str) else c for c in r] for r in rows]
        self.report.table(header, [[math.nan if c is None else c for c in r] for r in clean],
                          caption, source=source)
        self.tables.append({"key": key, "caption": caption, "source": source,
                            "header": list(header), "rows": clean})


def _diff(ours: Any, paper: Any) -> float | None:
    """``100 (ours / paper - 1)`` [%] where both are numbers and the paper's is not 0."""
    num = (int, float)
    if (isinstance(ours, num) and isinstance(paper, num) and not isinstance(ours, bool)
            and not isinstance(paper, bool) and paper != 0 and math.isfinite(ours)):
        return 100.0 * (float(ours) / float(paper) - 1.0)
    return None


def _with_diff(rows: list[list[Any]], compare: dict[str, Any] | None = None
               ) -> list[list[Any]]:
    """Rows ``[label, ours, paper, note]`` -> ``[label, ours, paper, diff %, note]``.

    ``compare`` maps a label to the value compared with the paper's instead of ours (a
    mirrored angle).
    """
    cmp = compare or {}
    return [[r[0], r[1], r[2], _diff(cmp.get(r[0], r[1]), r[2]), *r[3:]] for r in rows]


def _pp(vals: Any, i: int) -> Any:
    """Element ``i`` of a per-path paper value (a single value applies to every path)."""
    if vals is None:
        return None
    if isinstance(vals, list | tuple):
        return vals[i] if len(vals) > 1 else vals[0]
    return vals


def _synth_progress(upd: Callable[[float], None]) -> Callable[[str, int, int], None]:
    seen: list[str] = []

    def cb(stage: str, done: int, total: int) -> None:
        if stage not in seen:
            seen.append(stage)
        k = seen.index(stage)
        upd(min(0.99, (k + (done / total if total else 1.0)) / 3.0))

    return cb


def _run_synth(ctx: _Context, name: str, upd: Callable[[float], None] | None) -> Any:
    from pedalpath.cli.synth import outcome_json, run_design
    from pedalpath.design.synth import load_synth_design

    design = replace(load_synth_design(ctx.design(name)), source=ctx.source(name))
    out = run_design(design, _synth_progress(upd) if upd is not None else None)
    ctx.runs[name] = outcome_json(design, out)
    return design, out


def _synth_figures(ctx: _Context, tag: str, design: Any, out: Any, example: str) -> None:
    from pedalpath.cli.synth import DRIVING_SIDE
    from pedalpath.fourbar.kinematics import coupler_curve
    from pedalpath.plots import fourbar as pf

    s, u = design.scale, design.length_unit
    names = [p.name for p in design.paths]
    given = [p.given for p in design.paths]
    gen = [coupler_curve(fb, n=720) for fb in out.final]
    dense = [p.dense(400) for p in design.paths]
    which = "after Stage III" if out.refined else "after Stage II"
    if out.adjustment in DRIVING_SIDE:
        ctx.figure(f"{tag}_fig3_adjustments", pf.plot_adjustment_atlas(out.final[0], scale=s,
                                                                       unit=u),
                   f"{example}: coupler curves of the final mechanism (path 1) as each "
                   "parameter is adjusted, (a) crank length to (h) coupler angle.",
                   "Vilas & Ghosal Fig. 3")
        ctx.figure(f"{tag}_fig4_paths",
                   pf.plot_paths(given, gen, names, desired_curves=dense, scale=s, unit=u,
                                 title=f"{example}: generated ({which}) and desired paths"),
                   f"{example}: generated coupler curves ({which}) over the desired D paths "
                   "(markers: the 20 given points; dashed: the path itself).",
                   "Vilas & Ghosal Fig. 4")
        ctx.figure(f"{tag}_fig5_locus_of_c",
                   pf.plot_locus_of_c(out.loci, out.circles, names, scale=s, unit=u,
                                      title=f"{example}: locus of C at the Stage II optimum"),
                   f"{example}: the points C of eq. (6) for every path at the Stage II optimum "
                   "and the least-squares circle (D, l4) of eq. (19).", "Vilas & Ghosal Fig. 5")
    else:
        ctx.figure(f"{tag}_fig6_driven",
                   pf.plot_driven_example(given, gen, out.loci, out.circles, names, scale=s,
                                          unit=u, title=f"{example}: {out.adjustment}"),
                   f"{example}: (a) generated ({which}) and desired paths; (b) loci of C and "
                   "the circle fitted for each path (one pivot D per path).",
                   "Vilas & Ghosal Fig. 6")
    ctx.figure(f"{tag}_coupler_curves",
               pf.plot_coupler_curves(out.final, names, desired=given, scale=s, unit=u),
               f"{example}: the final mechanism drawn in each setting with its coupler curve.")


def stage_example1(ctx: _Context, upd: Callable[[float], None]) -> None:
    """Vilas & Ghosal Example 1 (sec. 5.1): figures 3-5, the four-bar GIF, the table."""
    from pedalpath.animate_fourbar import animate_fourbar

    design, out = _run_synth(ctx, "vilas_example1", upd)
    doc = ctx.runs["vilas_example1"]
    ctx.report.section("Vilas & Ghosal Example 1: one crank-length adjustable four-bar, "
                       "three D strides (sec. 5.1)")
    ctx.report.paragraph(
        "Three D-shaped human strides of 40, 54 and 70 cm (height = stride / 5) traced by one "
        "four-bar whose crank length l2 is adjusted between paths (driving side Type I). "
        "Stage I places the crank pivot A on a 40 x 40 grid and fits the dyad (eqs. (1)-(13)); "
        "Stage II fits the rocker circle to the loci of C over l3 and beta (eqs. (14)-(19)); "
        "pedalpath's Stage III then refines all parameters on the true path error. File: "
        f"{ctx.source('vilas_example1')} (command: pedalpath synth "
        f"{ctx.source('vilas_example1')} --json).")
    _synth_figures(ctx, "example1", design, out, "Example 1")
    s, u = design.scale, design.length_unit
    names = [p.name for p in design.paths]
    gif = ctx.dir / "fourbar.gif"
    animate_fourbar(out.final, gif, desired=[p.given for p in design.paths], names=names,
                    scale=s, unit=u, frames_per_stride=8 if ctx.quick else 48,
                    transition_frames=2 if ctx.quick else 12)
    ctx.report.gif(gif, "The adjustable four-bar of Example 1 (final mechanism) through its "
                   "three strides: one crank turn per crank-length setting, blended between "
                   "settings.")
    _table_example1(ctx, doc)
    _table_example1_printed(ctx, doc)
    e = doc["paths"]
    ctx.summary["synthesis: Example 1"] = (
        "E_max " + ", ".join(f"{p['e_max']:.2f}" for p in e) + f" {u} (Stage III)")


def _table_example1(ctx: _Context, doc: dict[str, Any]) -> None:
    m2 = doc["stage2_mechanism"]
    pap = doc["paper"] or {}
    u = doc["length_unit"]
    rows: list[list[Any]] = []
    mirror = (m2["A"][0] * (pap.get("A") or [1.0])[0]) < 0
    rows.append(["S, Stage I [" + u + "^2]", doc["stage1"]["S"], pap.get("S"),
                 "the paper does not give its 20 points per path; ours lie equally spaced in "
                 "t on the arc and on the chord (design file); refined on the exact D"])
    rows.append(["Stage I candidate pivots", doc["stage1"]["candidates"], pap.get("candidates"),
                 "the same grid and limits; the count depends on the point placement"])
    note_a = ("mirror image: the D paths are symmetric about x = 0, so the mechanism mirrored "
              "in x (beta -> 2 pi - beta, delta -> pi - delta) is an equal optimum"
              if mirror else "")
    rows.append(["pivot A, x [" + u + "]", m2["A"][0], (pap.get("A") or [None, None])[0],
                 note_a])
    rows.append(["pivot A, y [" + u + "]", m2["A"][1], (pap.get("A") or [None, None])[1],
                 "on the edge of the search box (y_A = -100 .. 100), as in the paper"])
    for i, p in enumerate(m2["paths"]):
        rows.append([f"l2, path {i + 1} [{u}]", p["l2"], _pp(pap.get("l2"), i),
                     "Stage I dyad on our D points" if i == 0 else ""])
    p0 = m2["paths"][0]
    rows.append([f"l5 [{u}]", p0["l5"], _pp(pap.get("l5"), 0), "l5 < 90 (sec. 5.1)"])
    rows.append([f"f, Stage II [{u}^2]", doc["stage2"]["f"], pap.get("f"),
                 "eq. (14) cost at the Stage II optimum"])
    for k in ("l1", "l3", "l4"):
        rows.append([f"{k} [{u}]", p0[k], _pp(pap.get(k), 0),
                     "Stage II: the rocker circle fitted to our loci of C" if k == "l1" else ""])
    beta, delta = p0["beta"], p0["delta"]
    rows.append(["beta [rad]", beta, _pp(pap.get("beta"), 0),
                 f"mirrored: 2 pi - beta = {2 * math.pi - beta:.4f}" if mirror else ""])
    rows.append(["delta [rad]", delta, _pp(pap.get("delta"), 0),
                 f"mirrored: pi - delta = {math.pi - delta:.4f}" if mirror else ""])
    for i, p in enumerate(doc["stage2"]["paths"]):
        rows.append([f"E_max Stage II, path {i + 1} [{u}]", p["e_max"],
                     _pp(pap.get("e_max"), i),
                     "exact distance of each given point to the coupler curve (eq. (30))"])
        rows.append([f"E_max Stage II, 100 points, path {i + 1} [{u}]", p["e_max_printed"],
                     _pp(pap.get("e_max"), i),
                     "the paper's measure: nearest of 100 generated points"])
    for i, p in enumerate(doc["paths"]):
        rows.append([f"E_max after Stage III, path {i + 1} [{u}]", p["e_max"], None,
                     "pedalpath's Stage III: all parameters refined on the true error"])
    rows.append([f"E_total Stage II [{u}]", doc["stage2"]["e_total"], pap.get("e_total"),
                 "eq. (32), the sum of E_path"])
    rows.append([f"E_total after Stage III [{u}]", doc["e_total"], None, ""])
    rows.append(["time, Stage I [s]", doc["stage1"]["seconds"], pap.get("stage1_seconds"),
                 "the paper: MATLAB fmincon on a Core-2-Quad 2.4 GHz"])
    rows.append(["time, Stage II [s]", doc["stage2"]["seconds"], pap.get("stage2_seconds"), ""])
    compare = ({"pivot A, x [" + u + "]": -m2["A"][0], "beta [rad]": 2 * math.pi - beta,
                "delta [rad]": math.pi - delta} if mirror else {})
    ctx.table("example1", ["quantity", "pedalpath", "paper", "vs paper [%]",
                           "difference explained"], _with_diff(rows, compare),
              "Example 1: pedalpath's Stage I/II mechanism and errors beside the published "
              "ones (lengths in cm).", "Vilas & Ghosal sec. 5.1")


def example1_printed_errors() -> list[dict[str, float]]:
    """E_max of the paper's printed Example 1 mechanism, exact and on 100 points [cm].

    The printed parameters (sec. 5.1, 4-5 digits) are traced on the three D paths
    (20 points each) with the exact point-to-curve distance and with the paper's
    nearest-of-100-generated-points measure (Vilas & Ghosal eq. (30)).
    """
    from pedalpath.fourbar import FourBar, coupler_curve, path_errors_exact, path_errors_printed
    from pedalpath.paths import d_stride

    e = EXAMPLE1_PRINTED
    out = []
    for (a, y0), l2, emax in zip(EXAMPLE1_PATHS, e["l2"], EXAMPLE1_EMAX, strict=True):
        fb = FourBar(A=e["A"], l1=e["l1"], l2=l2, l3=e["l3"], l4=e["l4"], l5=e["l5"],
                     beta=e["beta"], delta=e["delta"])
        path = d_stride(a, 2 * a / 5, y0)
        exact = path_errors_exact(path.points, fb)  # Vilas & Ghosal eq. (30), exact distance
        printed = path_errors_printed(path.points, coupler_curve(fb, n=100))  # eq. (30)
        out.append({"stride_cm": 2 * a, "l2_cm": l2, "e_max_exact_cm": float(exact.e_max),
                    "e_max_100_points_cm": float(printed.e_max), "e_max_paper_cm": emax})
    return out


def _table_example1_printed(ctx: _Context, doc: dict[str, Any]) -> None:
    rows_d = example1_printed_errors()
    ctx.extra["example1_printed_mechanism"] = rows_d
    rows = [[f"path {i + 1} ({r['stride_cm']:g} cm stride)", r["e_max_exact_cm"],
             r["e_max_100_points_cm"], r["e_max_paper_cm"],
             100 * (r["e_max_exact_cm"] / r["e_max_paper_cm"] - 1)]
            for i, r in enumerate(rows_d)]
    ctx.table("example1_printed", ["path", "E_max exact [cm]", "E_max, 100 points [cm]",
                                   "E_max printed [cm]", "exact vs printed [%]"], rows,
              "The paper's own Example 1 mechanism, as printed, traced by pedalpath: E_max "
              "exact vs as printed.", "Vilas & Ghosal sec. 5.1")
    ctx.report.paragraph(
        "Why they differ: the printed mechanism has 4-5 significant digits and the paper does "
        "not print its 20 points per path; with our points, the exact E_max of the printed "
        "mechanism is within "
        f"{max(abs(r['e_max_exact_cm'] / r['e_max_paper_cm'] - 1) for r in rows_d) * 100:.1f} "
        "% of the printed values.  The paper measures the "
        "error against 100 generated points of the coupler curve (sec. 4.2), which "
        "overestimates it where those points are sparse (path 3).  " + _example1_verdict(doc))


def _example1_verdict(doc: dict[str, Any]) -> str:
    """How pedalpath's Example 1 optimum compares with the paper's (from the --json)."""
    pap = doc["paper"] or {}
    ours = [p["e_max"] for p in doc["stage2"]["paths"]]
    theirs = pap.get("e_max") or []
    lower = [i + 1 for i, (a, b) in enumerate(zip(ours, theirs, strict=False)) if a < b]
    sa, sp = doc["stage1"]["S"], pap.get("S")
    fa, fp = doc["stage2"]["f"], pap.get("f")
    parts = []
    if doc["stage2_mechanism"]["A"][0] * ((pap.get("A") or [0.0])[0]) < 0:
        parts.append("pedalpath's Stage II optimum (first table) is a mirror image of the "
                     "paper's")
    else:
        parts.append("pedalpath's Stage II optimum (first table)")
    if sp is not None:
        parts.append(f"its Stage I cost S is {sa:.4g} cm^2 (paper {sp:g})")
    if lower:
        parts.append("its exact E_max is lower than the printed one on path"
                     + ("s " if len(lower) > 1 else " ") + ", ".join(map(str, lower)))
    if fp is not None and fa > fp:
        parts.append(f"its Stage II cost f is higher ({fa:.4g} vs {fp:g} cm^2): f measures "
                     "how well one circle fits the loci of C (eq. (14)), not the path error "
                     "itself, which is why Stage III refines on the latter")
    return "; ".join(parts) + "."


def stage_example2(ctx: _Context, upd: Callable[[float], None]) -> None:
    """Vilas & Ghosal Example 2 (sec. 5.2, Table 1): Types I and II, Fig. 6."""
    design, out = _run_synth(ctx, "vilas_example2", upd)
    upd(0.6)
    t2_error = None
    try:
        _run_synth(ctx, "vilas_example2_type2", None)
    except DesignError as exc:  # Type II disqualified: reported, not fatal
        t2_error = str(exc)
        ctx.runs["vilas_example2_type2"] = {"error": t2_error}
    ctx.report.section("Vilas & Ghosal Example 2: driven-side adjustment, Table 1 (sec. 5.2)")
    ctx.report.paragraph(
        "Two paths with the same driving-dyad workspace (Peng & Sodhi 2010).  The paper "
        "compares the driven-side adjustments and chooses Type I, the adjustable rocker pivot "
        "D.  The paper does not print the 20 points per path, so the shipped file "
        "reconstructs them from the paper's own Type I mechanism (RECONSTRUCTED DATA, see "
        f"{ctx.source('vilas_example2')}); Type II is the same file with adjustment = "
        f"\"rocker_length\" ({ctx.source('vilas_example2_type2')}).")
    _synth_figures(ctx, "example2", design, out, "Example 2 (Type I)")
    _table_example2(ctx)
    d1 = ctx.runs["vilas_example2"]
    ctx.summary["synthesis: Example 2"] = (
        f"Type I E_total {d1['stage2']['e_total']:.3g} cm (Stage II)"
        + ("" if t2_error else
           f"; Type II {ctx.runs['vilas_example2_type2']['stage2']['e_total']:.3g} cm"))


def _getter(keys: tuple[Any, ...]) -> Callable[[dict[str, Any]], Any]:
    """``m -> m[k0][k1]...`` (a JSON path)."""
    def get(m: dict[str, Any]) -> Any:
        v: Any = m
        for k in keys:
            v = v[k]
        return v
    return get


def _table_example2(ctx: _Context) -> None:
    d1 = ctx.runs["vilas_example2"]
    d2 = ctx.runs["vilas_example2_type2"]
    p1 = d1["paper"] or {}
    p2 = (d2.get("paper") or {}) if "error" not in d2 else {}
    m1 = d1["stage2_mechanism"]
    m2 = d2.get("stage2_mechanism")
    rows: list[list[Any]] = []

    def add(label: str, f1: Callable[[dict[str, Any]], Any], k: str | None, i: int = 0,
            sub: int | None = None) -> None:
        def paper(p: dict[str, Any]) -> Any:
            v = p.get(k) if k else None
            if sub is not None and isinstance(v, list | tuple) and v \
                    and not isinstance(v[0], list | tuple):
                return v[sub]  # one point for every path (a single pivot)
            v = _pp(v, i)
            if sub is not None and isinstance(v, list | tuple):
                return v[sub]
            return v
        rows.append([label, f1(m1) if m1 else None, paper(p1),
                     f1(m2) if m2 else None, paper(p2)])

    add("pivot A, x [cm]", _getter(("A", 0)), "A", sub=0)
    add("pivot A, y [cm]", _getter(("A", 1)), "A", sub=1)
    for k in ("l1", "l2", "l3", "l4", "l5", "beta", "delta"):
        unit = "rad" if k in ("beta", "delta") else "cm"
        for i in range(2):
            add(f"{k}, path {i + 1} [{unit}]", _getter(("paths", i, k)), k, i)
    for i in range(2):
        for j, ax in enumerate("xy"):
            add(f"pivot D, path {i + 1}, {ax} [cm]", _getter(("paths", i, "D", j)), "D", i,
                sub=j)
    rows.append(["S, Stage I [cm^2]", d1["stage1"]["S"], p1.get("S"),
                 d2.get("stage1", {}).get("S"), p2.get("S")])
    rows.append(["f, Stage II [cm^2]", d1["stage2"]["f"], p1.get("f"),
                 d2.get("stage2", {}).get("f"), p2.get("f")])
    for i in range(2):
        rows.append([f"E_path Stage II, path {i + 1} [cm]", d1["stage2"]["paths"][i]["e_path"],
                     _pp(p1.get("e_path"), i),
                     d2["stage2"]["paths"][i]["e_path"] if "stage2" in d2 else None,
                     _pp(p2.get("e_path"), i)])
    rows.append(["E_total Stage II [cm]", d1["stage2"]["e_total"], p1.get("e_total"),
                 d2.get("stage2", {}).get("e_total"), p2.get("e_total")])
    rows.append(["E_total after Stage III [cm]", d1["e_total"], None, d2.get("e_total"), None])
    rows.append(["Stage I candidate pivots", d1["stage1"]["candidates"], p1.get("candidates"),
                 d2.get("stage1", {}).get("candidates"), p2.get("candidates")])
    rows.append(["time, Stage I + II [s]", d1["stage1"]["seconds"] + d1["stage2"]["seconds"],
                 (p1.get("stage1_seconds") or 0) + (p1.get("stage2_seconds") or 0) or None,
                 (d2["stage1"]["seconds"] + d2["stage2"]["seconds"]) if "stage1" in d2
                 else None, None])
    ctx.table("example2", ["quantity", "Type I, pedalpath", "Type I, paper",
                           "Type II, pedalpath", "Type II, paper"], rows,
              "Example 2: Table 1 of the paper beside pedalpath's Stage II mechanisms (a single "
              "paper value applies to both paths).", "Vilas & Ghosal Table 1")
    t2 = d2.get("error")
    e1, e2 = d1["stage2"]["e_total"], d2.get("stage2", {}).get("e_total")
    ctx.report.paragraph(
        "Why they differ: the paths are reconstructed from the paper's Type I mechanism, so "
        f"pedalpath's Type I recovers it and traces them almost exactly (E_total {e1:.3g} cm "
        "against the paper's 3.800 cm on the original, unpublished data); the paper's errors "
        "are shown for reference, not as a target.  "
        + (f"Type II was disqualified here: {t2}.  " if t2 else
           f"Type II (adjustable rocker length) does worse, E_total {e2:.3g} cm (paper 28.205 "
           "cm), so the choice of Type I (least f and E_total, sec. 5.2) is reproduced.  ")
        + "Each type keeps the Stage I candidate pivot A that gives it the least f, so the "
        "two types may sit on different pivots (the paper's: (0, -18) and (0, -18.551)).  "
        "Types III and IV (coupler length and angle) are disqualified in the paper by "
        "Stage II constraints.")


# --------------------------------------------------------------------------- DeJong


def stage_check(ctx: _Context, upd: Callable[[float], None]) -> None:
    """DeJong sec. 5.4-5.5: robot check of the default path, Figs. 6-11, the table."""
    from pedalpath.cli.robot_check import run_check, to_json
    from pedalpath.design.robot import load_robot_design
    from pedalpath.plots import workspace as W

    name = "dejong_default"
    design = replace(load_robot_design(ctx.design(name)), source=ctx.source(name))
    o = run_check(design)
    doc = to_json(o)
    ctx.runs[name] = doc
    upd(0.3)
    ctx.report.section("DeJong et al. (2011): the default pedal path on the cyclic robot "
                       "(sec. 5.2-5.5)")
    ctx.report.paragraph(
        "A 50 x 22 cm elliptical-trainer path, tilted 6 deg, on the cyclic robot: an A-frame "
        "pantograph (70 cm links) on two slider-crank arms joined by a differential.  The "
        "crank arms are dimensioned so that the path touches all four singularity boundaries "
        f"(sec. 5.4.1).  File: {ctx.source(name)} (command: pedalpath robot check "
        f"{ctx.source(name)} --json).")
    r = o.report
    if r.joint_path is not None:
        ctx.figure("check_fig6", W.fig6_four_spaces(o.device, r.joint_path),
                   "The default path in the four spaces: pedal x, sliders d12, cranks theta12, "
                   "differential theta34.", "DeJong et al. 2011 Fig. 6")
    ctx.figure("check_fig7", W.fig7_constant_phase(o.device),
               "Pedal paths at constant phase theta1 - theta2 = 0, pi and pi/6.",
               "DeJong et al. 2011 Fig. 7")
    upd(0.5)
    ctx.figure("check_fig8", W.fig8_phases(o.device, r.joint_path, design.path),
               "(a) The set of constant-phase paths and its boundary; (b) the desired path "
               "with the phase it needs.", "DeJong et al. 2011 Fig. 8")
    ctx.figure("check_fig9", W.fig9_singularity_boundaries(o.device),
               "The four singularity boundaries (each crank folded or extended) and the "
               "pantograph's height limits.", "DeJong et al. 2011 Fig. 9")
    upd(0.75)
    ctx.figure("check_fig10", W.fig10_workspace(o.device, design.path, r),
               "The workspace: the desired path touches all four boundaries (a valid path).",
               "DeJong et al. 2011 Fig. 10")
    if o.inertia is not None:
        ctx.figure("check_fig11", W.fig11_apparent_inertia(o.inertia),
                   "Apparent inertia at the pedal as a ratio of the flywheel inertia, eq. (4).",
                   "DeJong et al. 2011 Fig. 11")
    _table_check(ctx, doc)
    ctx.summary["robot check"] = (
        f"{'valid' if doc['valid'] else 'INVALID'}; Fourier order {doc['fourier']['order']} "
        f"({doc['fourier']['max_pedal_error_mm']:.3f} mm)")
    ctx.objects["check"] = o


def _table_check(ctx: _Context, doc: dict[str, Any]) -> None:
    dims = doc["dimensions"]
    f = doc["fourier"]
    t3 = f["three_term"]
    ai = doc["apparent_inertia_ratio"]
    P = _paper_62()
    rows: list[list[Any]] = [
        ["valid path (touches the four boundaries)", "yes" if doc["valid"] else "no", "yes",
         "; ".join(doc["problems"]) or "every condition of sec. 5.4.1 holds"],
        ["crank 1 radius [cm]", dims["crank1"]["radius"], None,
         "dimensioned for the path; the paper gives no dimensions"],
        ["crank 2 radius [cm]", dims["crank2"]["radius"], None, ""],
        ["closest two boundary contacts [deg of theta3]", doc["min_contact_separation_deg"],
         None, "contacts must not coincide (a double singularity)"],
        ["phase theta1 - theta2 range [deg]", doc["phase_range_deg"], None,
         "'the change in phase is relatively small throughout the cycle' (sec. 5.2)"],
        ["crank torus where the A-frame cannot close [%]",
         100 * doc["torus_unreachable_fraction"], None, ""],
        ["theta34 Fourier, 3 coefficients (order 1) [mm]",
         t3["three_coefficients_order_1_mm"], "< 0.33",
         "'three-term Fourier series, max error under a third of a millimeter' (sec. 5.5): "
         "read as 3 coefficients (a0, a1, b1) it "
         + _meets(t3["three_coefficients_order_1_mm"], 0.33)],
        ["theta34 Fourier, three harmonics (order 3) [mm]",
         t3["three_harmonics_order_3_mm"], "< 0.33",
         "read as three harmonics (7 coefficients) it "
         + _meets(t3["three_harmonics_order_3_mm"], 0.33) + ": pedalpath's reading"],
        ["chosen Fourier order", f["order"], 3, "least order within the 0.33 mm tolerance"],
        ["apparent inertia m_app/I3, min [1/m^2]", ai["min"], P["min"],
         "eq. (4); our link lengths and path differ from the paper's (not published)"],
        ["apparent inertia m_app/I3, max [1/m^2]", ai["max"], P["max"], ""],
        ["apparent inertia m_app/I3, mean [1/m^2]", ai["mean"], P["mean"], ""],
        ["equivalent gear ratio sqrt(mean)", ai["gear_ratio"], math.sqrt(P["mean"]),
         "the paper: 'a 5.7 gear ratio'"],
    ]
    ctx.table("check", ["quantity", "pedalpath", "paper", "vs paper [%]",
                        "difference explained"], _with_diff(rows),
              "Robot check of the default path beside DeJong's figures (lengths in cm).",
              "DeJong et al. 2011 sec. 5.4-5.5")


def _meets(value: float | None, bound: float) -> str:
    if value is None:
        return "was not computed"
    return "meets it" if value < bound else f"misses it ({value / bound:.1f}x the bound)"


def _paper_62() -> dict[str, float]:
    from pedalpath.robot.analysis import PAPER_SECTION_6_2

    return dict(PAPER_SECTION_6_2["apparent_inertia_ratio"])


SIM_VARIANTS = (
    ("dejong_section6_peak200", "force peak at 200 deg"),
    ("dejong_section6", "force peak at 225 deg (default)"),
    ("dejong_section6_peak250", "force peak at 250 deg"),
    ("dejong_section6_tau3zero", "peak 225 deg, projection tau3 = 0 (eq. (3))"),
)


def _run_sim(ctx: _Context, name: str, upd: Callable[[float], None] | None) -> Any:
    from pedalpath.cli.robot_simulate import run_simulation, to_json
    from pedalpath.design.simulate import load_simulation_design

    d = load_simulation_design(ctx.design(name))
    d = replace(d, robot=replace(d.robot, source=ctx.source(name)))
    o = run_simulation(d, upd)
    ctx.runs[name] = to_json(o)
    return o


def stage_simulate(ctx: _Context, upd: Callable[[float], None]) -> None:
    """DeJong sec. 6: the 300 W simulation, Figs. 12-14, the robot GIF, variants."""
    from pedalpath.animate import animate_cycle
    from pedalpath.plots import dynamics as D

    name = "dejong_section6"
    o = _run_sim(ctx, name, lambda f: upd(0.4 * f))
    for k, (vname, _) in enumerate(SIM_VARIANTS):
        if vname != name:
            _run_sim(ctx, vname, None)
        upd(0.4 + 0.1 * (k + 1))
    ctx.objects["sim"] = o
    path = o.design.robot.path
    ctx.report.section("DeJong et al. (2011) section 6: simulation with a 300 W user")
    ctx.report.paragraph(
        "The cyclic robot with link masses, a 10 kg m^2 flywheel and a 3.5 N m s damper on 3, "
        "the phase actuator on 4 under the theta34 PD path controller (eq. (5), K = 2e5 N "
        "m/rad, B = 400 N m s/rad, projected on the path normal), and a user model shaped "
        "like DeJong's Fig. 3 (104 kg, vertical peak 1.6 body weights in the lower front) "
        "fitted by an 11-term Fourier series in theta3 and scaled to 300 W.  File: "
        f"{ctx.source(name)} (command: pedalpath robot simulate {ctx.source(name)} --json).")
    ctx.figure("sim_fig12", D.fig12_torques(o.result, o.device, o.reference, path),
               "Torques on the device at the time step of the largest user torque.",
               "DeJong et al. 2011 Fig. 12")
    ctx.figure("sim_fig13", D.fig13_power(o.result, o.analysis),
               "Power of the actuators at 1-2 or at 3-4 over the last two cycles (positive: "
               "from the actuator into the device and user).", "DeJong et al. 2011 Fig. 13")
    ctx.figure("sim_fig14", D.fig14_speed_torque(o.analysis),
               "Speed-torque curves of the actuators at 1-2 and at 3-4.",
               "DeJong et al. 2011 Fig. 14")
    ctx.figure("sim_cadence", D.fig_cadence(o.result),
               "Cadence per cycle from the 90 rpm start: it settles where b w^2 equals the "
               "user's power.")
    upd(0.9)
    gif = ctx.dir / "robot_cycle.gif"
    animate_cycle(o.result, o.device, path, gif, frames=8 if ctx.quick else 48)
    ctx.report.gif(gif, "The cyclic robot through one simulated cycle: cranks, sliders, "
                   "A-frame and pedal on the desired path, with the user's force.")
    _table_simulate(ctx, ctx.runs[name])
    _table_variants(ctx)
    doc = ctx.runs[name]
    ctx.summary["robot simulate"] = (
        f"{doc['cadence_rpm']:.1f} rpm, {doc['user_power_w']:.0f} W, path error "
        f"{doc['max_path_error_mm']:.2f} mm")


def _table_simulate(ctx: _Context, doc: dict[str, Any]) -> None:
    P = doc["paper"]
    a = doc["actuators"]
    pp = P["peak_power_w"]
    b = ctx.objects["sim"].device.differential.damping
    rows: list[list[Any]] = [
        ["cadence [rpm]", doc["cadence_rpm"], P["cadence_rpm"],
         f"b w^2 = P: {b:g} x (90 rpm = 9.42 rad/s)^2 = {b * (90 * 2 * math.pi / 60) ** 2:.0f} W, "
         f"so a 300 W user settles at sqrt(300 / {b:g}) rad/s = "
         f"{math.sqrt(300 / b) * 60 / (2 * math.pi):.1f} rpm, not 90"],
        ["user power [W]", doc["user_power_w"], P["user_power_w"],
         "the user model is scaled to 300 W at the b w^2 cadence"],
        ["damper power b w^2 [W]", doc["damper_power_w"], None,
         "311 W at exactly 90 rpm; equals the user's power at steady state"],
        ["max path error [mm]", doc["max_path_error_mm"], P["max_path_error_mm"],
         "the paper: 'less than 2 mm'; ours ~ (normal user torque) / K"],
        ["P3 <= 0 throughout", "yes" if doc["p3_always_absorbing"] else "no", "yes",
         "a damper alone suffices on 3"],
    ]
    for k in ("1", "2", "3", "4"):
        rows.append([f"peak power at {k} [W]", a[k]["peak_power_w"], pp[k],
                     "depends on where the user's force peak falls along the path (next "
                     "table); DeJong publish only Fig. 3 of their user" if k == "1" else ""])
    for k in ("1", "2", "3", "4"):
        rows.append([f"peak torque at {k} [N m]", a[k]["peak_torque_nm"], None, ""])
    rows += [
        ["size ratio 1-2 : 3-4 (peak power)", doc["size_ratio_12_over_34"],
         max(pp["1"], pp["2"]) / max(pp["3"], pp["4"]),
         "actuators at 3-4 are much smaller, as in the paper"],
        ["net energy per cycle at 3-4 [J]",
         a["3"]["net_energy_per_cycle_j"] + a["4"]["net_energy_per_cycle_j"], None,
         "equal to that at 1-2 and negative: the device receives energy (sec. 6.3)"],
        ["max |P1 + P2 - P3 - P4| [W]", doc["power_identity_max_error_w"], 0.0,
         "identity of eq. (6) through the differential"],
        ["apparent inertia mean [1/m^2]", doc["apparent_inertia_ratio"]["mean"],
         P["apparent_inertia_ratio"]["mean"], "as in the robot check (eq. (4))"],
    ]
    ctx.table("simulate", ["quantity", "pedalpath", "paper", "vs paper [%]",
                           "difference explained"], _with_diff(rows),
              "Section 6 simulation: pedalpath beside DeJong's section 6.2 figures.",
              "DeJong et al. 2011 sec. 6.2")
    ctx.report.paragraph(o_passivity(doc))


def o_passivity(doc: dict[str, Any]) -> str:
    """The passivity statement of the analysis (DeJong sec. 6.3)."""
    return str(doc.get("passivity", ""))


def _table_variants(ctx: _Context) -> None:
    rows: list[list[Any]] = []
    for vname, label in SIM_VARIANTS:
        d = ctx.runs[vname]
        a = d["actuators"]
        rows.append([label, d["cadence_rpm"], a["1"]["peak_power_w"], a["2"]["peak_power_w"],
                     a["3"]["peak_power_w"], a["4"]["peak_power_w"], d["max_path_error_mm"]])
    P = ctx.runs["dejong_section6"]["paper"]["peak_power_w"]
    rows.append(["DeJong et al. 2011 sec. 6.2", 90.0, P["1"], P["2"], P["3"], P["4"], 2.0])
    def misfit(r: list[Any]) -> float:
        return sum(abs(math.log(r[2 + j] / P[k])) for j, k in enumerate("1234"))

    best = min(rows[:3], key=misfit)[0]
    ctx.table("simulate_variants", ["user force / controller", "cadence [rpm]", "P1 peak [W]",
                                    "P2 peak [W]", "P3 peak [W]", "P4 peak [W]",
                                    "max path error [mm]"], rows,
              "Where the user's force peak falls changes the 1-2 ratings several-fold; the "
              "tau3 = 0 projection lets actuator 4 feed the flywheel and raises the cadence.",
              "DeJong et al. 2011 sec. 6.2, Fig. 14")
    ctx.report.paragraph(
        "The paper's user is 'a rough model ... based on the forces measured on an existing "
        "elliptical' (sec. 6.1) and only its Fig. 3 is published.  Of the force-peak "
        f"positions tried, '{best}' gives the ratings closest to the paper's "
        "1400 / 1650 / 750 / 470 W; the default design file puts the peak at 225 deg, the "
        "lower front of the stride of Fig. 3(b).  The paper's 'projected onto the path's current "
        "normal' is read as the Euclidean normal in theta34 space (the controller does no "
        "work on the path); the tau3 = 0 reading of eq. (3) is shown for comparison.  The "
        "last row gives the paper's path-error bound (< 2 mm).")


def stage_faults(ctx: _Context, upd: Callable[[float], None]) -> None:
    """The safety layers and fault scenarios (DeJong sec. 3.9), when available."""
    name = "dejong_faults"
    ctx.report.section("Safety layers and fault scenarios (DeJong sec. 3.9)")
    try:
        from pedalpath.cli.robot_faults import run_faults, to_json
        from pedalpath.design.safety import load_fault_design
        from pedalpath.plots import faults as FP
        from pedalpath.robot.safety import LAYER_TABLE
    except ImportError as exc:
        ctx.runs[name] = None
        ctx.extra["faults_error"] = f"not available: {exc}"
        ctx.report.paragraph(f"Not evaluated: the safety modules are not available ({exc}).")
        ctx.summary["safety faults"] = "not evaluated"
        return
    d = load_fault_design(ctx.design(name))
    sd = d.simulation
    d = replace(d, simulation=replace(sd, robot=replace(sd.robot, source=ctx.source(name))))
    count = [0]

    def progress(_name: str) -> None:
        count[0] += 1
        upd(min(0.95, count[0] / 14.0))

    o = run_faults(d, progress)
    doc = to_json(o)
    ctx.runs[name] = doc
    ctx.objects["faults"] = o
    ctx.report.paragraph(
        "'Exercise robots should be as passive as possible, with several layers of safety "
        "checks implemented' (sec. 3.9).  pedalpath's supervisor (pedalpath.robot.safety) "
        "checks these layers every control step, highest priority first; the scenarios of "
        "pedalpath.robot.faults inject each fault into the section 6 simulation.  File: "
        f"{ctx.source(name)} (command: pedalpath robot faults {ctx.source(name)} --json).")
    ctx.table("safety_layers", ["priority", "layer", "trigger", "threshold", "response"],
              [[int(s.layer), s.layer.name, s.trigger, s.threshold, s.response.name]
               for s in LAYER_TABLE], "The supervisor's safety layers.")
    rows = [[s["name"], "pass" if s["passed"] else "FAIL", s["max_path_error_mm"],
             s["max_unpowered_path_error_mm"], s["peak_torque4_nm"],
             s["time_to_standstill_s"], ", ".join(t["layer"] for t in s["trips"]) or "-"]
            for s in doc["scenarios"]]
    ctx.table("faults", ["scenario", "verdict", "path error [mm]",
                         "after lock / power cut [mm]", "peak tau4 [N m]", "standstill [s]",
                         "layers tripped"], rows,
              "Fault scenarios: each against its pass criteria (path error while controlled, "
              "after the phase is locked or power cut, stop time, actuator ratings).")
    ctx.figure("faults_summary", FP.fig_summary(o.results),
               "Fault scenarios: path error per scenario against its bounds, and the "
               "flywheel's energy in every scenario that stops.")
    n = len(doc["scenarios"])
    ctx.summary["safety faults"] = f"{sum(s['passed'] for s in doc['scenarios'])}/{n} pass"


def stage_scorecard(ctx: _Context, upd: Callable[[float], None]) -> None:
    """The default device against DeJong sec. 3 and Table 1 (:mod:`pedalpath.scorecard`)."""
    import matplotlib.pyplot as plt

    from pedalpath import scorecard as SC

    o = ctx.objects["sim"]
    a = o.analysis
    fo = ctx.objects.get("faults")
    safety = None
    alt = None
    if fo is not None:
        from pedalpath.robot.safety import LAYER_TABLE

        safety = SC.SafetySummary(tuple(s.layer.name for s in LAYER_TABLE),
                                  tuple((r.scenario.name, bool(r.passed)) for r in fo.results))
        alt = ("the safety supervisor's actuator-4 rating", float(fo.case.limits.torque_rating_4))
    card = SC.score_device(
        device=o.device, joint_path=o.joint_path, path_points=o.design.robot.path.points,
        torque_rating=a.ratings["4"].peak_torque, body_weight=o.user.body_weight,
        cadence=a.cadence, user_power=a.user_power, max_path_error=a.max_path_error,
        net_energy_3=a.ratings["3"].net_energy_per_cycle,
        net_energy_4=a.ratings["4"].net_energy_per_cycle,
        p3_always_absorbing=a.p3_always_absorbing, safety=safety,
        torque_rating_source="actuator 4 sized to the section 6 run's peak |tau4|, as DeJong "
                             "size it from Fig. 14",
        alt_torque_rating=alt)
    upd(0.5)
    ctx.extra["scorecard"] = [
        {"key": r.key, "attribute": r.attribute, "section": r.section, "table1": r.table1,
         "requirement": r.requirement, "value": r.value, "unit": r.unit, "shown": r.shown,
         "verdict": r.verdict, "note": r.note} for r in card.rows]
    fc = card.force
    ctx.extra["force_capacity"] = {
        "torque_rating_nm": fc.torque_rating, "minimum_n": fc.minimum,
        "minimum_bw": fc.minimum / card.body_weight, "body_weight_n": card.body_weight,
        "at_pedal_m": fc.pedal.tolist(),
        "alt_torque_rating_nm": card.force_alt.torque_rating if card.force_alt else None,
        "alt_minimum_n": card.force_alt.minimum if card.force_alt else None}
    ctx.extra["workspace_m"] = {"x": list(card.workspace.x_range),
                                "z": list(card.workspace.z_range)}
    ctx.report.section("The default device scored against DeJong section 3 and Table 1")
    ctx.report.paragraph(
        "DeJong et al. grade lower-limb exercise robots on nine attributes (Table 1, sec. "
        "3.1-3.9).  Each row measures the default device (the section 6 design) against the "
        "number the paper gives; 'not evaluated' is said where nothing was measured.")
    ctx.table("scorecard", ["Table 1 attribute", "section", "Table 1 grade",
                            "DeJong's figure", "default device", "verdict", "how"],
              [[r.attribute, r.section, r.table1, r.requirement, r.shown, r.verdict, r.note]
               for r in card.rows],
              "Scorecard of the default device.", "DeJong et al. 2011 sec. 3, Table 1")
    fig, ax = plt.subplots(figsize=(7, 3.6))
    u = o.joint_path.u
    bw = card.body_weight
    ax.semilogy(u, fc.force / bw, label=f"tau4 = {fc.torque_rating:.0f} N m (Fig. 14 sizing)")
    if card.force_alt is not None:
        ax.semilogy(u, card.force_alt.force / bw,
                    label=f"tau4 = {card.force_alt.torque_rating:.0f} N m (supervisor rating)")
    ax.axhline(1.6, color="k", ls="--", lw=1, label="1.6 body weights (sec. 3.4)")
    ax.set_ylim(0.5, 50)
    ax.set_xlabel("path parameter u [-]")
    ax.set_ylabel("normal force resisted [body weights]")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ctx.figure("score_force_capacity", fig,
               "Pedal force normal to the path that the phase actuator's rated torque resists, "
               "tau4_max / |dx/dtheta4 . n|, along the path (DeJong sec. 3.4; it grows "
               "without bound at the four crank singularities, where a normal pedal force "
               "puts no torque on 4).")
    ctx.summary["scorecard"] = ", ".join(f"{r.key} {r.verdict}" for r in card.rows
                                         if r.verdict != "meets") or "all met"


def _finish(ctx: _Context, versions: dict[str, str], stages: Sequence[StageTime],
            quick: bool) -> dict[str, Any]:
    """The closing sections (versions, settings, run times) and the results.json object."""
    rep = ctx.report
    rep.section("Versions, settings and run times")
    ctx.table("versions", ["package", "version"], [[k, v] for k, v in versions.items()],
              "Versions.")
    rows = []
    for name, (src, edits, quick_edits) in DESIGNS.items():
        ed = [f"{k} = {v}" for k, v in (*edits, *(quick_edits if quick else ()))]
        if quick and name == "dejong_faults":
            ed.append(f"[safety] duration_s = {QUICK_FAULT_DURATION}")
        rows.append([ctx.source(name), f"examples/{src}", "; ".join(ed) or "as shipped"])
    ctx.table("settings", ["design file run", "from", "edits"], rows,
              "Settings: the design files run (written to designs/ beside this page)"
              + (" -- quick (reduced) setting" if quick else "") + ".")
    ctx.table("times", ["stage", "wall time [s]"],
              [[s.name, s.seconds] for s in stages], "Run time per stage (the report itself "
              "is written after this table).")
    rep.paragraph("Reproduce any table with the command named in its section, run in the "
                  "folder of this page; every number shown is in results.json.")
    return {
        "pedalpath_demo": 1,
        "quick": quick,
        "versions": versions,
        "stages": [{"name": s.name, "seconds": s.seconds} for s in stages],
        "runs": ctx.runs,
        **ctx.extra,
        "tables": ctx.tables,
        "summary": ctx.summary,
    }


# --------------------------------------------------------------------------- the job

_STAGES: tuple[tuple[str, Callable[[_Context, Callable[[float], None]], None]], ...] = (
    ("synthesis: Example 1", stage_example1),
    ("synthesis: Example 2", stage_example2),
    ("robot check", stage_check),
    ("robot simulate", stage_simulate),
    ("safety faults", stage_faults),
    ("scorecard", stage_scorecard),
)


def _overview(ctx: _Context) -> None:
    rep = ctx.report
    rep.section("What this page shows")
    rep.paragraph(
        "pedalpath reproduces two papers on the shipped example designs: C. P. Vilas and A. "
        "Ghosal, optimal synthesis of adjustable planar four-bar crank-rocker mechanisms for "
        "approximate multi-path generation (Examples 1 and 2, Figs. 3-6, Table 1), and B. P. "
        "DeJong, J. E. Colgate, M. A. Peshkin, A Cyclic Robot for Lower Limb Exercise, J. Mech. "
        "Des. 133 (2011), doi:10.1115/1.4004648 (sec. 3, 5 and 6, Figs. 6-14).  Each figure's "
        "caption names the paper figure it corresponds to; each table sets our numbers beside "
        "the published ones and explains every difference.  The numbers are the --json "
        "results of the commands named in each section, on the design files in designs/.")


def run_demo(out_dir: str | Path, *, quick: bool = False, progress: bool = True) -> DemoResult:
    """Run both papers' examples and write ``out_dir/index.html`` and ``results.json``.

    Parameters
    ----------
    out_dir : str or Path
        Output folder (created; the files written replace any of the same name, others are
        left alone).
    quick : bool
        Reduced setting for tests: 8 simulated cycles instead of 16, 3 s fault scenarios,
        8-frame GIFs.
    progress : bool
        Show a progress bar per stage on stderr (only when it is a terminal).

    Returns
    -------
    DemoResult

    Raises
    ------
    DesignError
        A design file or ``out_dir`` is unusable.  On any error nothing is written.
    """
    from pedalpath._output import OutputDir, check_out_dir

    check_out_dir(str(out_dir), "--out")
    t_all = time.perf_counter()
    bars = _Progress(progress)
    stages: list[StageTime] = []
    ex = examples_dir()
    target = Path(out_dir)
    with OutputDir(target) as od:
        ctx = _Context(od.path("."), quick)
        for name in DESIGNS:
            od.path(f"designs/{name}.toml").write_text(design_text(name, quick, ex),
                                                       encoding="utf-8")
        _overview(ctx)
        for label, fn in _STAGES:
            t0 = time.perf_counter()
            with bars.stage(label) as upd:
                fn(ctx, upd)
            stages.append(StageTime(label, time.perf_counter() - t0))
        t0 = time.perf_counter()
        with bars.stage("report") as upd:
            results = _finish(ctx, _versions(), stages, quick)
            upd(0.3)
            text = json.dumps(_strict(results), indent=2, allow_nan=False)
            od.path("results.json").write_text(text + "\n", encoding="utf-8")
            ctx.report.write(od.path("index.html"))
        stages.append(StageTime("report", time.perf_counter() - t0))
    total = time.perf_counter() - t_all
    return DemoResult(target, target / "index.html", target / "results.json",
                      json.loads(text), tuple(stages), total, quick)


def summary(result: DemoResult) -> str:
    """The terminal summary: one line per stage, the total and the report's path."""
    notes = result.results.get("summary", {})
    lines = [f"{'stage':<22} {'time [s]':>8}  result"]
    for st in result.stages:
        lines.append(f"{st.name:<22} {st.seconds:8.2f}  {notes.get(st.name, '')}".rstrip())
    lines.append(f"{'total':<22} {result.seconds:8.2f}")
    lines.append(f"report: {result.index}")
    return "\n".join(lines)
