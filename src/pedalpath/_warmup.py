"""Compile every numba kernel into its on-disk cache by running each job once, briefly.

``python -m pedalpath._warmup`` runs the shipped example designs through :mod:`pedalpath.jobs`
with tiny durations (a few hundredths of a second simulated, a coarse synthesis grid), so that
the kernels (``cache=True``) are compiled once and later processes (the test suite's parallel
workers, the first ``pedalpath demo``) load them from the cache instead of compiling them each.
It is a convenience: a design that fails here is reported on one line and skipped (exit 0); the
test suite is what checks the results.
"""

from __future__ import annotations

import copy
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _doc(name: str) -> dict[str, Any]:
    from pedalpath.design.common import load_toml

    return load_toml(EXAMPLES / name)


def _short_simulation(doc: dict[str, Any], cycles: float = 1.0) -> dict[str, Any]:
    d = copy.deepcopy(doc)
    d.setdefault("simulation", {})["cycles"] = cycles
    d["simulation"]["analysis_cycles"] = 1
    return d


def _cases() -> list[tuple[str, str, Callable[[], dict[str, Any]]]]:
    def synth() -> dict[str, Any]:
        d = _doc("vilas_example1.toml")
        d.setdefault("stage1", {})["cells"] = [4, 4]
        d.setdefault("stage2", {})["l3_cells"] = 2
        return d

    def faults() -> dict[str, Any]:
        d = _short_simulation(_doc("dejong_section6.toml"))
        d["safety"] = {"duration_s": 2.0}
        return d

    def supervised() -> dict[str, Any]:
        d = _short_simulation(_doc("dejong_section6.toml"), 0.3)
        d["safety"] = {}
        return d

    def two_legs() -> dict[str, Any]:
        d = _short_simulation(_doc("hemiparetic.toml"), 0.3)
        d["safety"] = {}
        return d

    def two_leg_faults() -> dict[str, Any]:
        d = _short_simulation(_doc("hemiparetic.toml"), 0.3)
        d["safety"] = {"duration_s": 2.0}
        return d

    def workout() -> dict[str, Any]:
        d = _short_simulation(_doc("intervals.toml"))
        segs = d["workout"]["segment"]
        for s in segs:
            s["duration_s"] = 0.5
        return d

    def energy() -> dict[str, Any]:
        return _short_simulation(_doc("dejong_energy.toml"), 2.0)

    return [
        ("synth", "synth", synth),
        ("robot_check", "check", lambda: _doc("dejong_default.toml")),
        ("robot_simulate", "simulate", lambda: _short_simulation(_doc("dejong_section6.toml"))),
        ("robot_simulate", "supervised", supervised),
        ("robot_faults", "faults", faults),
        ("robot_simulate", "two legs", two_legs),
        ("robot_faults", "two-leg faults", two_leg_faults),
        ("robot_simulate", "workout", workout),
        ("robot_simulate", "energy bus", energy),
    ]


def main() -> int:
    """Run every case; one line per case on stderr; always exit 0."""
    import warnings

    from pedalpath import jobs

    warnings.simplefilter("ignore")  # the tiny runs average over almost nothing
    t_all = time.perf_counter()
    for kind, name, make in _cases():
        t0 = time.perf_counter()
        try:
            jobs.run(kind, jobs.load_design(make(), kind, base_dir=EXAMPLES)).to_dict()
            note = "ok"
        except Exception as exc:  # a warm-up never fails the build; the tests check results
            note = f"skipped ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"
        sys.stderr.write(f"warm-up {name:15s} {time.perf_counter() - t0:6.1f} s  {note}\n")
    sys.stderr.write(f"warm-up total {time.perf_counter() - t_all:.1f} s\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
