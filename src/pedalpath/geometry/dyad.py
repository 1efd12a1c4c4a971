"""The annulus a driving dyad reaches about its pivot, and its link lengths (Vilas & Ghosal)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError

__all__ = ["dyad_annulus", "dyad_lengths"]

FloatArray = NDArray[np.float64]


def dyad_annulus(points: ArrayLike, pivots: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Radii of the annulus about each pivot A that just contains the points.

    :math:`l_{max} = \max_i \lVert A - P_i \rVert`, :math:`l_{min} = \min_i
    \lVert A - P_i \rVert` (Vilas & Ghosal eq. (1)); the driving dyad A-B-P reaches
    exactly this annulus when :math:`l_2 + l_5 = l_{max}` and
    :math:`|l_5 - l_2| = l_{min}` (eq. (2)), see :func:`dyad_lengths`.
    Vectorized over any number of candidate pivots.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Path points [length].
    pivots : array_like, shape (..., 2)
        Candidate crank pivots A [length].

    Returns
    -------
    l_min, l_max : ndarray, shape (...)
        Annulus radii [length].
    """
    p = np.asarray(points, dtype=float)
    a = np.asarray(pivots, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or a.shape[-1:] != (2,):
        raise DesignError(f"points/pivots: shapes {p.shape}, {a.shape}; expected (N, 2), (..., 2)")
    d = np.hypot(a[..., None, 0] - p[:, 0], a[..., None, 1] - p[:, 1])  # Vilas & Ghosal eq. (1)
    return d.min(axis=-1), d.max(axis=-1)


def dyad_lengths(l_min: ArrayLike, l_max: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Crank l_2 and coupler-side l_5 with l_2 < l_5 from the annulus radii.

    :math:`l_2 = (l_{max} - l_{min})/2`, :math:`l_5 = (l_{max} + l_{min})/2`
    (Vilas & Ghosal eq. (2) solved for l_2 < l_5, as in eq. (7) and sec. 3.3).

    Parameters
    ----------
    l_min, l_max : array_like
        Inner and outer annulus radii [length].

    Returns
    -------
    l2, l5 : ndarray [length]
    """
    lo, hi = np.asarray(l_min, dtype=float), np.asarray(l_max, dtype=float)
    return 0.5 * (hi - lo), 0.5 * (hi + lo)  # Vilas & Ghosal eq. (7)
