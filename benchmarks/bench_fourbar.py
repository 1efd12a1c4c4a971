"""Coupler-curve throughput: pedalpath's numba kernel vs plain numpy vs pylinkage.

Run ``python benchmarks/bench_fourbar.py [--quick]``.  Every figure is measured in this run
on one core (the numba kernel is single-threaded; numpy here does no multithreading), and
each row prints points/s and the ratios against the two baselines.  ``pylinkage`` (the
``bench`` extra, never imported by the package) is timed through its fastest batch path,
``Ensemble.simulate`` (numba solver ``solver.simulation.simulate`` on a shared topology), and
``Linkage.step_fast`` for the single mechanism.  All three are checked to agree.

The mechanisms are Vilas & Ghosal's Example 1 (sec. 5.1) with the crank length l2 and the
coupler angle beta varied at random (seeded): a crank-length-adjustable family.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from pedalpath.fourbar import coupler_curves

N_ANGLES = 360
CM = 0.01
# Vilas & Ghosal sec. 5.1 [m, rad]
A0 = (15.271 * CM, -80.0 * CM)
L1, L3, L4, L5, BETA, DELTA = 19.980 * CM, 29.740 * CM, 24.750 * CM, 89.246 * CM, 0.3146, 2.3803


def family(m: int, rng: np.random.Generator) -> dict[str, NDArray[np.float64]]:
    """M crank-rocker variants of Example 1 (l2 in [4, 10] cm, beta +- 0.2 rad)."""
    return {"l2": rng.uniform(4.0, 10.0, m) * CM, "beta": BETA + rng.uniform(-0.2, 0.2, m)}


def numpy_curves(l2: NDArray[np.float64], beta: NDArray[np.float64],
                 phi: NDArray[np.float64], chunk: int = 4096) -> NDArray[np.float64]:
    """Plain-numpy baseline: the same circle-intersection form, vectorized over (M, N),
    in chunks of mechanisms to bound the temporaries (Vilas & Ghosal eqs. (26)-(29))."""
    m = l2.shape[0]
    out = np.empty((m, phi.shape[0], 2))
    dx, dy = A0[0] + L1 * math.cos(DELTA), A0[1] + L1 * math.sin(DELTA)
    ct, st = np.cos(DELTA + phi), np.sin(DELTA + phi)
    for i in range(0, m, chunk):
        r = l2[i:i + chunk, None]
        bx, by = A0[0] + r * ct, A0[1] + r * st
        vx, vy = dx - bx, dy - by
        inv = 1.0 / (vx * vx + vy * vy)
        a = 0.5 * ((L3 * L3 - L4 * L4) * inv + 1.0)
        h = np.sqrt(L3 * L3 * inv - a * a)
        wx, wy = a * vx + h * vy, a * vy - h * vx
        k = L5 / L3
        cb, sb = k * np.cos(beta[i:i + chunk, None]), k * np.sin(beta[i:i + chunk, None])
        out[i:i + chunk, :, 0] = bx + cb * wx - sb * wy
        out[i:i + chunk, :, 1] = by + sb * wx + cb * wy
    return out


def kernel_curves(l2: NDArray[np.float64], beta: NDArray[np.float64],
                  phi: NDArray[np.float64]) -> NDArray[np.float64]:
    return coupler_curves(A0, L1, l2, L3, L4, L5, beta, DELTA, 1, phi)


def _pylinkage_linkage(l2: float, beta: float):  # type: ignore[no-untyped-def]
    import pylinkage as pl

    d = (A0[0] + L1 * math.cos(DELTA), A0[1] + L1 * math.sin(DELTA))
    c0 = numpy_curves_c(np.array([l2]))[0]
    o1, o2 = pl.Ground(*A0, name="A"), pl.Ground(*d, name="D")
    crank = pl.Crank(anchor=o1, radius=l2, angular_velocity=2 * math.pi / N_ANGLES,
                     initial_angle=DELTA, name="B")
    c = pl.RRRDyad(crank.output, o2, L3, L4, x=float(c0[0]), y=float(c0[1]), name="C")
    p = pl.FixedDyad(crank.output, c, L5, beta, name="P")  # angle from B->C, CCW (eq. (29))
    return pl.Linkage([o1, o2, crank, c, p])


def numpy_curves_c(l2: NDArray[np.float64]) -> NDArray[np.float64]:
    """Pin C at phi = 0 (mode +1), to seed pylinkage's branch choice."""
    dx, dy = A0[0] + L1 * math.cos(DELTA), A0[1] + L1 * math.sin(DELTA)
    bx, by = A0[0] + l2 * math.cos(DELTA), A0[1] + l2 * math.sin(DELTA)
    vx, vy = dx - bx, dy - by
    inv = 1.0 / (vx * vx + vy * vy)
    a = 0.5 * ((L3 * L3 - L4 * L4) * inv + 1.0)
    h = np.sqrt(L3 * L3 * inv - a * a)
    return np.column_stack([bx + a * vx + h * vy, by + a * vy - h * vx])


def pylinkage_curves(l2: NDArray[np.float64], beta: NDArray[np.float64],
                     chunk: int = 10_000) -> NDArray[np.float64]:
    """pylinkage coupler curves, angles (k + 1) * 2 pi / N (its solver steps first)."""
    import pylinkage as pl

    m = l2.shape[0]
    if m == 1:
        return _pylinkage_linkage(float(l2[0]), float(beta[0])).step_fast(N_ANGLES)[None, :, 4]
    template = _pylinkage_linkage(float(l2[0]), float(beta[0]))
    base = np.array(template.get_constraints(), dtype=float)  # [l2, l3, l4, l5, beta]
    out = np.empty((m, N_ANGLES, 2))
    for i in range(0, m, chunk):
        sl = slice(i, min(i + chunk, m))
        dims = np.tile(base, (sl.stop - sl.start, 1))
        dims[:, 0], dims[:, 4] = l2[sl], beta[sl]
        pos = np.tile(np.array([[c.x, c.y] for c in template.components], float),
                      (sl.stop - sl.start, 1, 1))
        pos[:, 2, 0] = A0[0] + l2[sl] * math.cos(DELTA)
        pos[:, 2, 1] = A0[1] + l2[sl] * math.sin(DELTA)
        pos[:, 3] = numpy_curves_c(l2[sl])
        ens = pl.Ensemble(template, dims, pos)
        out[sl] = ens.simulate(N_ANGLES, store=False)[:, :, 4]
    return out


def best_time(fn: Callable[[], object], repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--quick", action="store_true", help="skip the 100,000-mechanism case")
    args = ap.parse_args()
    try:
        import pylinkage

        have_pl = True
        pl_version = getattr(pylinkage, "__version__", "?")
    except ImportError:
        have_pl, pl_version = False, "not installed"
    rng = np.random.default_rng(20261213)
    phi = np.arange(N_ANGLES) * 2 * math.pi / N_ANGLES
    phi_pl = phi + 2 * math.pi / N_ANGLES  # pylinkage reports after its first step
    sizes = [1, 1_000] if args.quick else [1, 1_000, 100_000]
    print(f"coupler curves, {N_ANGLES} crank angles, one core; pylinkage {pl_version}")
    hdr = (f"{'mechanisms':>10} {'kernel Mpt/s':>13} {'numpy Mpt/s':>12} {'pylink Mpt/s':>13} "
           f"{'k/numpy':>8} {'k/pylink':>9} {'max|diff| m':>12}")
    print(hdr)
    kernel_curves(np.array([0.05]), np.array([BETA]), phi)  # compile / load cache
    if have_pl:
        pylinkage_curves(np.array([0.05, 0.06]), np.array([BETA, BETA]))
        pylinkage_curves(np.array([0.05]), np.array([BETA]))
    for m in sizes:
        fam = family(m, rng)
        l2, beta = fam["l2"], fam["beta"]
        rep = 20 if m == 1 else (5 if m <= 1000 else 2)
        tk = best_time(lambda: kernel_curves(l2, beta, phi), rep)  # noqa: B023
        tn = best_time(lambda: numpy_curves(l2, beta, phi), rep)  # noqa: B023
        ref = kernel_curves(l2, beta, phi_pl)
        diff = float(np.nanmax(np.abs(numpy_curves(l2, beta, phi_pl) - ref)))
        if have_pl:
            tp = best_time(lambda: pylinkage_curves(l2, beta), 1 if m > 1000 else rep)  # noqa: B023
            diff = max(diff, float(np.nanmax(np.abs(pylinkage_curves(l2, beta) - ref))))
            rate_p, ratio_p = m * N_ANGLES / tp / 1e6, f"{tp / tk:9.1f}"
        else:
            rate_p, ratio_p = math.nan, f"{'-':>9}"
        pts = m * N_ANGLES
        print(f"{m:>10,} {pts / tk / 1e6:13.1f} {pts / tn / 1e6:12.1f} {rate_p:13.2f} "
              f"{tn / tk:8.1f} {ratio_p} {diff:12.1e}")


if __name__ == "__main__":
    main()
