"""Mass properties of a four-bar's moving links: slender bars, or masses given per link.

The links of Vilas & Ghosal's Fig. 1 (crank AB, coupler BC with the coupler point P at l5,
beta from BC, eq. (29), rocker DC) carry no masses in the paper; here each is a slender bar
with its mass moment of inertia and the parallel-axis theorem (Uicker, Pennock & Shigley;
R. L. Norton, *Design of Machinery*, dynamics fundamentals), for the joint loads of
:mod:`pedalpath.fourbar.loads`.

References
----------
.. [1] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker
   type mechanisms for approximate multi-path generation", Fig. 1, eq. (29).
.. [2] J. J. Uicker, G. R. Pennock, J. E. Shigley, "Theory of Machines and Mechanisms",
   Oxford University Press (2005).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pedalpath.exceptions import DesignError
from pedalpath.fourbar.kinematics import FourBar

__all__ = ["LinkInertia", "LinkInertias", "slender_links"]


@dataclass(frozen=True, slots=True)
class LinkInertia:
    """Mass properties of one moving link.

    Attributes
    ----------
    mass : float
        [kg], >= 0.
    com : tuple of float
        Centre of mass in the link's frame [m]: origin at the link's first pivot (A for the
        crank, B for the coupler, D for the rocker), x towards its second (B, C, C).
    inertia : float
        Moment of inertia about the centre of mass [kg m^2].
    """

    mass: float
    com: tuple[float, float]
    inertia: float


@dataclass(frozen=True, slots=True)
class LinkInertias:
    """Mass properties of the crank AB, the coupler BCP and the rocker DC."""

    crank: LinkInertia
    coupler: LinkInertia
    rocker: LinkInertia


def _bar(length: float, per_length: float, mass: float | None,
         inertia: float | None) -> LinkInertia:
    m_model = per_length * length
    m = m_model if mass is None else float(mass)
    i = m * length**2 / 12.0 if inertia is None else float(inertia)  # slender bar m l^2 / 12
    return LinkInertia(m, (0.5 * length, 0.0), i)


def slender_links(fb: FourBar, mass_per_length: float = 0.0, *,
                  crank_mass: float | None = None, coupler_mass: float | None = None,
                  rocker_mass: float | None = None, crank_inertia: float | None = None,
                  coupler_inertia: float | None = None,
                  rocker_inertia: float | None = None) -> LinkInertias:
    """Mass properties of the links of ``fb`` as slender bars (Uicker, Pennock & Shigley).

    Beyond Vilas & Ghosal, whose Fig. 1 gives the lengths only.  The crank and the rocker are
    bars of length l2, l4 with their centre of mass at mid-link and inertia ``m l^2 / 12``;
    the coupler is the two bars BC (l3) and BP (l5) joined at B, centre of mass at their
    length-weighted mid-points and inertia the sum of ``m l^2 / 12`` and the parallel-axis
    terms.  A link's mass given alone keeps that geometry (the same radius of gyration); an
    inertia given replaces the model's.

    Parameters
    ----------
    fb : FourBar
        The mechanism.
    mass_per_length : float
        Mass of the links per length [kg/m], >= 0.
    crank_mass, coupler_mass, rocker_mass : float, optional
        A link's mass [kg], replacing ``mass_per_length`` times its length.
    crank_inertia, coupler_inertia, rocker_inertia : float, optional
        A link's inertia about its centre of mass [kg m^2].

    Returns
    -------
    LinkInertias
    """
    for name, v in (("mass_per_length", mass_per_length), ("crank_mass", crank_mass),
                    ("coupler_mass", coupler_mass), ("rocker_mass", rocker_mass),
                    ("crank_inertia", crank_inertia), ("coupler_inertia", coupler_inertia),
                    ("rocker_inertia", rocker_inertia)):
        if v is not None and not (math.isfinite(float(v)) and float(v) >= 0.0):
            raise DesignError(f"{name}: {v!r}; expected a finite number >= 0", field=name)
    crank = _bar(fb.l2, mass_per_length, crank_mass, crank_inertia)
    rocker = _bar(fb.l4, mass_per_length, rocker_mass, rocker_inertia)
    l3, l5 = fb.l3, fb.l5
    gbc = np.array([0.5 * l3, 0.0])  # mid-points of the bars BC and BP in the coupler frame
    gbp = 0.5 * l5 * np.array([math.cos(fb.beta), math.sin(fb.beta)])  # eq. (29): BP at beta
    g = (l3 * gbc + l5 * gbp) / (l3 + l5)
    unit_i = sum(li * (li**2 / 12.0 + float(np.sum((gi - g) ** 2)))  # per unit mass/length
                 for li, gi in ((l3, gbc), (l5, gbp)))
    m_model = mass_per_length * (l3 + l5)
    m3 = m_model if coupler_mass is None else float(coupler_mass)
    i3 = (m3 * unit_i / (l3 + l5) if coupler_inertia is None else float(coupler_inertia))
    coupler = LinkInertia(m3, (float(g[0]), float(g[1])), i3)
    return LinkInertias(crank, coupler, rocker)
