"""The joint-load figure of a synthesized four-bar: forces at every pivot over the crank turn.

Compute, then draw: :func:`plot_joint_loads` takes the
:class:`~pedalpath.fourbar.loads.FourBarLoads` of each setting (kinetostatics beyond Vilas &
Ghosal; Uicker, Pennock & Shigley) and only draws: the force magnitude at A, B, C, D, the
crank torque and the user's power against the crank angle from AD, one line per setting.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

import pedalpath.views.plots  # noqa: F401  (selects the Agg backend)

if TYPE_CHECKING:
    from pedalpath.fourbar.loads import FourBarLoads

__all__ = ["plot_joint_loads"]

_PANELS = (("A", "ground-crank"), ("B", "crank-coupler"), ("C", "coupler-rocker"),
           ("D", "rocker-ground"))


def plot_joint_loads(loads: Sequence[FourBarLoads], names: Sequence[str] | None = None,
                     title: str = "Joint loads over one crank turn") -> Figure:
    """Force magnitude at every pivot, crank torque and user power vs crank angle.

    Parameters
    ----------
    loads : sequence of FourBarLoads
        One per setting (:func:`pedalpath.fourbar.loads.fourbar_loads`).
    names : sequence of str, optional
        Setting labels.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = list(names) if names is not None else [f"path {i + 1}" for i in range(len(loads))]
    fig = Figure(figsize=(9.0, 9.0))
    axes = fig.subplots(3, 2, sharex=True)
    for i, (r, name) in enumerate(zip(loads, names, strict=True)):
        deg = np.degrees(r.phi)
        color = f"C{i % 10}"
        label = f"{name} (crank {'ccw' if r.omega > 0 else 'cw'})"
        mag = np.hypot(r.joint_forces[..., 0], r.joint_forces[..., 1])
        for j, (pivot, links) in enumerate(_PANELS):
            ax = axes.flat[j]
            ax.plot(deg, mag[j], color=color, lw=1.2, label=label)
            ax.set_title(f"{pivot} ({links})", fontsize="medium")
            ax.set_ylabel("|F| [N]")
        axes[2, 0].plot(deg, r.crank_torque, color=color, lw=1.2)
        axes[2, 1].plot(deg, r.user_power, color=color, lw=1.2)
    axes[2, 0].set_title("crank torque (drive on crank, ccw +)", fontsize="medium")
    axes[2, 0].set_ylabel("T [N m]")
    axes[2, 1].set_title("user's power", fontsize="medium")
    axes[2, 1].set_ylabel("P [W]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0.0, 360.0)
        ax.set_xticks(np.arange(0.0, 361.0, 90.0))
    for ax in axes[2]:
        ax.set_xlabel("crank angle from AD [deg]")
    axes[0, 0].legend(fontsize="small", loc="best")
    if loads:
        r0 = loads[0]
        title = f"{title} at {abs(r0.omega) * 30.0 / math.pi:.4g} rpm"
    fig.suptitle(title)
    fig.tight_layout()
    return fig
