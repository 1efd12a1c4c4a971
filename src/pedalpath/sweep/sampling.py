"""Sample generation: grids, seeded random draws and quasi-Monte Carlo (scipy.stats.qmc).

Every non-grid mode draws points ``u`` in the unit cube [0, 1)^d (``numpy`` random,
``qmc.Sobol`` scrambled, or ``qmc.LatinHypercube``, all seeded) and maps each coordinate
through its axis's inverse distribution function, so a seed fixes the samples exactly.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pedalpath.sweep.spec import Axis, SweepSpec, canonical_hash


def grid_values(axis: Axis) -> list[Any]:
    """The grid points of one axis: its values, or ``n`` points spanning its range."""
    if axis.values:
        return list(axis.values)
    assert axis.range is not None and axis.n is not None
    lo, hi = axis.range
    if axis.n == 1:
        return [lo]
    return [float(v) for v in np.linspace(lo, hi, axis.n)]


def _dist(axis: Axis) -> Any:
    from scipy import stats

    p = axis.params
    if axis.distribution == "uniform":
        return stats.uniform(loc=p["low"], scale=p["high"] - p["low"])
    if axis.distribution == "normal":
        return stats.norm(loc=p["mean"], scale=p["std"])
    return stats.lognorm(s=p["sigma"], scale=p["median"])  # ln x ~ N(ln median, sigma^2)


def from_unit(axis: Axis, u: NDArray[np.float64]) -> list[Any]:
    """Map unit-cube coordinates ``u`` in [0, 1) to the axis's values (inverse CDF).

    A ``values`` axis picks ``values[floor(u n)]``, a ``range`` is uniform over it, a
    distribution is sampled by its quantile function, truncated to ``clip`` when given
    (``F^-1(F(lo) + u (F(hi) - F(lo)))``).
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, np.nextafter(1.0, 0.0))
    if axis.values:
        idx = np.minimum((u * len(axis.values)).astype(int), len(axis.values) - 1)
        return [axis.values[i] for i in idx]
    if axis.range is not None:
        lo, hi = axis.range
        return [float(v) for v in lo + u * (hi - lo)]
    d = _dist(axis)
    if axis.clip is not None:
        flo, fhi = d.cdf(axis.clip[0]), d.cdf(axis.clip[1])
        u = flo + u * (fhi - flo)
        x = np.clip(d.ppf(u), axis.clip[0], axis.clip[1])
    else:
        x = d.ppf(u)
    return [float(v) for v in x]


def unit_points(mode: str, n: int, d: int, seed: int | None) -> NDArray[np.float64]:
    """``n`` points of the unit cube [0, 1)^d for ``mode`` (seeded; same seed, same points)."""
    from scipy.stats import qmc

    rng = np.random.default_rng(seed)
    if mode == "random":
        return rng.random((n, d))
    if mode == "sobol":
        with warnings.catch_warnings():  # balance properties need n = 2^m; any n is allowed
            warnings.simplefilter("ignore", UserWarning)
            return np.asarray(qmc.Sobol(d, scramble=True, rng=rng).random(n))
    if mode == "latin_hypercube":
        return np.asarray(qmc.LatinHypercube(d, rng=rng).random(n))
    raise ValueError(f"mode: {mode!r}; expected random, sobol or latin_hypercube")


def samples(spec: SweepSpec) -> list[tuple[Any, ...]]:
    """Every sample of the sweep, as a tuple of axis values in axis order.

    A grid enumerates the product of its axes (the first axis varies slowest); the other
    modes draw ``spec.samples`` points (:func:`unit_points`, :func:`from_unit`).
    """
    if spec.mode == "grid":
        return list(itertools.product(*(grid_values(a) for a in spec.axes)))
    u = unit_points(spec.mode, spec.samples, len(spec.axes), spec.seed)
    cols = [from_unit(a, u[:, j]) for j, a in enumerate(spec.axes)]
    return list(zip(*cols, strict=True))


def sample_id(base_hash: str, job: str, keys: Sequence[str], values: Sequence[Any]) -> str:
    """A stable id of one sample: sha256 of the canonical JSON of its inputs (16 hex digits).

    The inputs are the job, the base design's hash and the axis values by key; the same
    sample gets the same id in every run, on every machine.
    """
    return canonical_hash({"base": base_hash, "job": job,
                           "axes": dict(zip(keys, values, strict=True))})[:16]


def iter_ids(spec: SweepSpec, rows: Sequence[tuple[Any, ...]]) -> Iterator[str]:
    """:func:`sample_id` of each sample of ``spec``."""
    keys = [a.key for a in spec.axes]
    bh = spec.base_hash
    for r in rows:
        yield sample_id(bh, spec.job, keys, r)
