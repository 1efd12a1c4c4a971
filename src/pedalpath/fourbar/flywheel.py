"""Flywheel sizing for a crank torque over one turn (beyond both papers).

The flywheel on the crank that keeps its speed within ``omega (1 +- C_s / 2)`` is
``I = dE_max / (C_s omega^2)``, dE_max the largest swing of the integral of the torque about
its mean (R. L. Norton, *Design of Machinery*, ch. 11.11; Uicker, Pennock & Shigley,
flywheels), used by :mod:`pedalpath.fourbar.loads`.

References
----------
.. [1] R. L. Norton, "Design of Machinery", McGraw-Hill, ch. 11.11 (flywheels).
.. [2] J. J. Uicker, G. R. Pennock, J. E. Shigley, "Theory of Machines and Mechanisms",
   Oxford University Press (2005): flywheels.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from pedalpath.exceptions import DesignError

__all__ = ["energy_fluctuation", "flywheel_inertia"]


def energy_fluctuation(torque: ArrayLike) -> float:
    """Largest swing dE_max of ``E(phi) = int (T - mean T) dphi`` over one turn [J].

    The energy a flywheel must store and give back (Norton ch. 11.11;
    Uicker, Pennock & Shigley, flywheels): the integral is taken term by term of the torque's
    Fourier series (exact for samples of a band-limited torque) and its extremes are sought
    on a grid 16 times finer.

    Parameters
    ----------
    torque : array_like, shape (N,)
        Torque on the crank at N equally spaced crank angles over one turn [N m], N >= 4.
    """
    t = np.asarray(torque, dtype=float).ravel()
    if t.size < 4 or not np.all(np.isfinite(t)):
        raise DesignError(f"torque: {t.size} samples; expected at least 4 finite torques "
                          "[N m] over one turn", field="torque")
    c = np.fft.rfft(t - t.mean())
    k = np.arange(c.size)
    e = np.zeros_like(c)
    e[1:] = c[1:] / (1j * k[1:])
    if t.size % 2 == 0:
        e[-1] = 0.0  # the Nyquist term carries no resolvable swing
    m = 16 * t.size
    E = np.fft.irfft(e, n=m) * (m / t.size)
    return float(E.max() - E.min())


def flywheel_inertia(torque: ArrayLike, omega: float, speed_fluctuation: float) -> float:
    """Crank flywheel inertia ``I = dE_max / (C_s omega^2)`` [kg m^2].

    Norton ch. 11.11 (Uicker, Pennock & Shigley, flywheels): with the crank's mean speed
    omega and the coefficient of speed fluctuation ``C_s = (omega_max - omega_min) /
    omega``; dE_max from :func:`energy_fluctuation`.

    Parameters
    ----------
    torque : array_like, shape (N,)
        Torque on the crank at N equally spaced crank angles over one turn [N m].
    omega : float
        Mean crank speed [rad/s] (its sign is ignored), nonzero.
    speed_fluctuation : float
        C_s, in (0, 1) [-].
    """
    if not (math.isfinite(omega) and omega != 0.0):
        raise DesignError(f"omega: {omega!r}; expected a finite nonzero crank speed [rad/s]",
                          field="omega")
    if not 0.0 < speed_fluctuation < 1.0:
        raise DesignError(f"speed_fluctuation: {speed_fluctuation!r}; expected a coefficient "
                          "in (0, 1)", field="speed_fluctuation")
    return energy_fluctuation(torque) / (speed_fluctuation * float(omega) ** 2)
