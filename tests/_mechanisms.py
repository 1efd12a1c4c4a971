"""Random adjustable crank-rockers of a given type, for the synthesis round-trip tests."""

from __future__ import annotations

import numpy as np

from pedalpath.fourbar.synthesis import Adjustment, Mechanism


def crank_rocker_ok(l1: float, l2: float, l3: float, l4: float, margin: float) -> bool:
    """Grashof crank-rocker with crank l2, every inequality kept by ``margin`` [m]."""
    links = [l1, l3, l4]
    return l2 < min(links) - margin and l2 + max(links) < sum(links) - max(links) - margin


def random_adjustable(rng: np.random.Generator, adj: Adjustment, m: int, *,
                      l1: tuple[float, float], l3: tuple[float, float],
                      l4: tuple[float, float], l5: tuple[float, float],
                      beta: tuple[float, float], A: np.ndarray | None = None) -> Mechanism:
    """A random Grashof crank-rocker of type ``adj`` over ``m`` paths (crank l2 = 0.1 m, the
    adjusted parameter stepped by 12 % a path), links drawn from the given ranges [m, rad],
    crank pivot ``A`` (default the origin)."""
    A = np.zeros(2) if A is None else np.asarray(A, float)
    while True:
        L1v, L3v, L4v = rng.uniform(*l1), rng.uniform(*l3), rng.uniform(*l4)
        l2, L5v = 0.1, rng.uniform(*l5)
        b, delta = rng.uniform(*beta), rng.uniform(-0.4, 0.4)
        scale = np.linspace(1.0, 1.0 + 0.12 * (m - 1), m)
        L1, L2, L3, L4, L5 = (np.full(m, v) for v in (L1v, l2, L3v, L4v, L5v))
        BETA, DELTA = np.full(m, b), np.full(m, delta)
        if adj is Adjustment.CRANK_LENGTH:
            L2 = l2 * scale
        elif adj is Adjustment.L5_LENGTH:
            L5 = L5v * scale
        elif adj is Adjustment.ROCKER_PIVOT:
            L1, DELTA = L1v * scale, delta + 0.6 * (scale - 1)
        elif adj is Adjustment.ROCKER_LENGTH:
            L4 = L4v * scale
        elif adj is Adjustment.COUPLER_LENGTH:
            L3 = L3v * scale
        else:
            BETA = b + 2.0 * (scale - 1)
        if all(crank_rocker_ok(L1[i], L2[i], L3[i], L4[i], 0.04) for i in range(m)):
            break
    D = A + np.c_[L1 * np.cos(DELTA), L1 * np.sin(DELTA)]
    return Mechanism(adj, A.copy(), L1, L2, L3, L4, L5, BETA, np.mod(DELTA, 2 * np.pi), D,
                     np.ones(m))
