r"""Least-squares circle fits (single circle, common radius, common centre).

Stage II of Vilas & Ghosal fits circles through the loci of the rocker pin C:

* one circle through all points (eq. (14)); the fixed pivot and rocker follow
  from eq. (19): :math:`D = (a, b)`, :math:`l_4 = r`;
* ``m`` circles with their own centres and one radius (eq. (21), adjustable
  rocker pivot);
* ``m`` circles with one centre and their own radii (eq. (23), adjustable rocker
  length).

Each objective is the sum of squared *geometric* distances

.. math:: f = \sum_i \sum_j \left(\lVert C^i_j - (a_i, b_i) \rVert - r_i\right)^2

minimised by Gauss-Newton with Levenberg-Marquardt damping (Gander, Golub &
Strebel 1994, sec. 3) from an algebraic start (Gander et al. sec. 2). For fixed
centres the optimal radii are mean distances, so the radii are eliminated
(variable projection, Golub & Pereyra 1973) and the iteration runs on the centres
only: same minimiser, much faster convergence on noisy short arcs.

Conventions
-----------
* Residuals are signed: positive outside the circle, negative inside.
* Points are rejected (``DesignError``) when fewer than 3, not finite, or
  collinear: the smallest singular value of the centred point cloud is at most
  ``COLLINEAR_TOL`` (1e-9) times the largest one. Points evenly spread on an
  arc of opening angle :math:`\phi` have a ratio of about :math:`\phi/\sqrt{60}`
  for small :math:`\phi`, so only arcs flatter than about 1e-8 rad are rejected.


The single-circle fits live in :mod:`pedalpath.geometry.circle`, the fits of m circles in
:mod:`pedalpath.geometry.multi` and the dyad annulus in :mod:`pedalpath.geometry.dyad`;
all are re-exported here.

References
----------
.. [1] W. Gander, G. H. Golub, R. Strebel, "Least-squares fitting of circles
   and ellipses", BIT 34 (1994) 558-578, doi:10.1007/BF01934268.
.. [2] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar
   crank-rocker type mechanisms for approximate multi-path generation".
.. [3] I. Kasa, "A circle fitting procedure and its error analysis", IEEE Trans.
   Instrum. Meas. 25 (1976) 8-14, doi:10.1109/TIM.1976.6312298.
.. [4] G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and
   nonlinear least squares problems whose variables separate", SIAM J. Numer.
   Anal. 10 (1973) 413-432, doi:10.1137/0710036.
"""

from __future__ import annotations

from pedalpath.geometry._core import COLLINEAR_TOL as COLLINEAR_TOL
from pedalpath.geometry.circle import Circle as Circle
from pedalpath.geometry.circle import CircleFit as CircleFit
from pedalpath.geometry.circle import fit_circle_algebraic as fit_circle_algebraic
from pedalpath.geometry.circle import fit_circle_algebraic_batch as fit_circle_algebraic_batch
from pedalpath.geometry.circle import fit_circle_geometric as fit_circle_geometric
from pedalpath.geometry.circle import fit_circle_geometric_batch as fit_circle_geometric_batch
from pedalpath.geometry.dyad import dyad_annulus as dyad_annulus
from pedalpath.geometry.dyad import dyad_lengths as dyad_lengths
from pedalpath.geometry.multi import MultiCircleFit as MultiCircleFit
from pedalpath.geometry.multi import fit_circles_common_center as fit_circles_common_center
from pedalpath.geometry.multi import fit_circles_common_radius as fit_circles_common_radius

__all__ = [
    "COLLINEAR_TOL",
    "Circle",
    "CircleFit",
    "MultiCircleFit",
    "dyad_annulus",
    "dyad_lengths",
    "fit_circle_algebraic",
    "fit_circle_algebraic_batch",
    "fit_circle_geometric",
    "fit_circle_geometric_batch",
    "fit_circles_common_center",
    "fit_circles_common_radius",
]
