"""Design-space sweeps on Dask ``distributed``: sweep files, sampling, runs, results, summary.

``load_sweep(FILE)`` validates a sweep file (:mod:`pedalpath.sweep.spec`),
``run_sweep(spec, DIR)`` runs its samples on a LocalCluster or a running scheduler
(:mod:`pedalpath.sweep.engine`) and writes ``DIR/results.parquet/`` (Parquet parts, one
dataset: :func:`read_results`) and ``DIR/summary.html``.
"""

from __future__ import annotations

from pedalpath.sweep.engine import SweepRun, run_sweep
from pedalpath.sweep.probe import load_sweep
from pedalpath.sweep.sampling import sample_id, samples
from pedalpath.sweep.spec import DEFAULT_OUTPUTS, MAX_SAMPLES, Axis, SweepSpec
from pedalpath.sweep.store import read_results

__all__ = ["DEFAULT_OUTPUTS", "MAX_SAMPLES", "Axis", "SweepRun", "SweepSpec", "load_sweep",
           "read_results", "run_sweep", "sample_id", "samples"]
