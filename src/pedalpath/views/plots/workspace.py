"""Figures of the cyclic robot's kinematics (DeJong 2011, Figs. 6-11).

Each function takes computed objects (a :class:`~pedalpath.robot.mechanism.device.Device`,
a :class:`~pedalpath.robot.mechanism.jointpath.JointPath`, a
:class:`~pedalpath.robot.mechanism.workspace.ValidityReport`, an
:class:`~pedalpath.robot.mechanism.inertia.ApparentInertia`) and returns a matplotlib
figure; nothing is computed here beyond sampling the device's own maps.
Axes are labelled in the unit of :func:`pedalpath.views.plots.length_unit` (default cm) and
degrees (the edge of the program).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pedalpath.robot.mechanism.device import Device
from pedalpath.robot.mechanism.inertia import ApparentInertia
from pedalpath.robot.mechanism.jointpath import JointPath, PathLike
from pedalpath.robot.mechanism.workspace import ValidityReport
from pedalpath.robot.mechanism.workspace_maps import (
    constant_phase_path,
    constant_phase_paths,
    height_limit_lines,
    pedal_at_contacts,
    singularity_boundaries,
)
from pedalpath.views.plots import per_metre as _k
from pedalpath.views.plots import unit as _u

__all__ = [
    "fig6_four_spaces",
    "fig7_constant_phase",
    "fig8_phases",
    "fig9_singularity_boundaries",
    "fig10_workspace",
    "fig11_apparent_inertia",
    "fig_path_problems",
]

_BCOL = ("tab:blue", "tab:cyan", "tab:red", "tab:orange")


def _plt() -> Any:
    import matplotlib.pyplot as plt

    return plt


def _draw_boundaries(ax: Any, device: Device, only_valid: bool = True) -> None:
    for b, col in zip(singularity_boundaries(device), _BCOL, strict=True):
        p = b.pedal.copy()
        if only_valid:
            p[~b.within_limits] = np.nan
        ax.plot(p[:, 0] * _k(), p[:, 1] * _k(), color=col, lw=1.2, label=b.name)
    zlo, zhi = height_limit_lines(device)
    for z in (zlo, zhi):
        ax.axhline(z * _k(), color="0.5", lw=0.8, ls="--")


def problem_label(code: str, place: Any) -> str:
    """A problem marker's text: the code and the crank angle theta3 where the cranks exist,
    else the path parameter u."""
    if math.isfinite(place.theta3):
        return f"{code} at theta3 = {math.degrees(place.theta3):.0f} deg"
    return f"{code} at u = {place.u:.3f}"


def _draw_problems(ax: Any, report: ValidityReport, xy: np.ndarray | None = None) -> None:
    """A cross at every place of every problem (``report.places``), labelled by
    :func:`problem_label`; each marker's ``gid`` is ``problem:<code>``.

    Each label sits outside the closed path ``xy`` (drawn in the figure's unit), along the
    path's outward normal at the nearest point, on a white ground with a leader to its
    cross; :func:`_separate_labels` then moves labels that cover one another or a cross.
    """
    items = [(code, p.x * _k(), p.z * _k(), problem_label(code, p))
             for code, places in zip(report.codes, report.places, strict=False)
             for p in places]
    if not items:
        return
    pts = np.array([[x, z] for _c, x, z, _t in items])
    ring = np.asarray(xy, dtype=float) if xy is not None and len(xy) > 2 else None
    if ring is not None:
        # outward is to the right of travel on a counter-clockwise loop
        area2 = float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1)
                             - np.roll(ring[:, 0], -1) * ring[:, 1]))
        turn = 1.0 if area2 >= 0 else -1.0
    labels = []
    for i, (code, x, z, text) in enumerate(items):
        if ring is not None:
            j = int(np.argmin(np.hypot(ring[:, 0] - x, ring[:, 1] - z)))
            t = ring[(j + 1) % len(ring)] - ring[j - 1]
            d = turn * np.array([t[1], -t[0]])
        else:
            d = np.array([x, z]) - pts.mean(axis=0)
        n = float(np.hypot(*d))
        d = d / n if n > 0 else np.array([0.7071, 0.7071])
        ax.plot([x], [z], ls="none", marker="X", ms=9, color="crimson", mec="k", mew=0.6,
                zorder=5, gid=f"problem:{code}", label="problems" if i == 0 else None)
        a = ax.annotate(text, (x, z), xytext=(14.0 * d[0], 14.0 * d[1]),
                        textcoords="offset points",
                        ha="left" if d[0] >= -0.3 else "right",
                        va="bottom" if d[1] >= -0.3 else "top", fontsize=7, color="crimson",
                        zorder=6, bbox={"boxstyle": "round,pad=0.15", "fc": "white",
                                        "ec": "none", "alpha": 0.85},
                        arrowprops={"arrowstyle": "-", "color": "crimson", "lw": 0.5,
                                    "shrinkA": 0, "shrinkB": 4})
        a.set_gid(f"problem-label:{code}")
        labels.append((a, d))
    ax._pedalpath_problem_labels = labels  # read by _separate_labels after the layout


def _separate_labels(fig: Any) -> None:
    """Put each problem label at the first of its candidate places (14, 26 and 38 points
    out, along its direction and turned by 35 and 70 degrees either way) where it covers no
    earlier label, no other text, the legend and no problem's cross and stays inside the
    axes (measured on the drawn figure, after its layout); a label with no such place keeps
    its first one."""
    from matplotlib.text import Text

    def text_box(t: Any) -> Any:  # the text and its ground, not the leader
        return Text.get_window_extent(t, renderer)

    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        labels = getattr(ax, "_pedalpath_problem_labels", None)
        if not labels:
            continue
        frame = ax.get_window_extent(renderer)
        crosses = [ax.transData.transform(a.xy) for a, _d in labels]
        # the axes' other texts (the reach lines' names) and the legend are in the way too
        fixed: list[Any] = [text_box(t) for t in ax.texts
                            if all(t is not a for a, _d in labels)]
        if ax.get_legend() is not None:
            fixed.append(ax.get_legend().get_window_extent(renderer))
        for a, d in labels:
            first = a.xyann
            for r in (14.0, 26.0, 38.0):
                for turn in (0.0, 35.0, -35.0, 70.0, -70.0):
                    c, s_ = math.cos(math.radians(turn)), math.sin(math.radians(turn))
                    e = (c * d[0] - s_ * d[1], s_ * d[0] + c * d[1])
                    a.xyann = (r * e[0], r * e[1])
                    a.set_ha("left" if e[0] >= -0.3 else "right")
                    a.set_va("bottom" if e[1] >= -0.3 else "top")
                    box = text_box(a).expanded(1.05, 1.2)
                    if (frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0
                            and box.y1 <= frame.y1
                            and not any(box.overlaps(b) for b in fixed)
                            and not any(box.x0 <= q[0] <= box.x1 and box.y0 <= q[1] <= box.y1
                                        for q in crosses)):
                        break
                else:
                    continue
                break
            else:
                a.xyann = first
                a.set_ha("left" if d[0] >= -0.3 else "right")
                a.set_va("bottom" if d[1] >= -0.3 else "top")
            fixed.append(text_box(a))


def _closed(a: np.ndarray) -> np.ndarray:
    return np.concatenate([a, a[:1]], axis=0)


def fig6_four_spaces(device: Device, joint_path: JointPath) -> Any:
    """The path in the four spaces x, d12, theta12, theta34 (DeJong 2011, Fig. 6)."""
    plt = _plt()
    jp = joint_path
    fig, ax = plt.subplots(2, 2, figsize=(9, 8))
    ax[0, 0].plot(_closed(jp.pedal)[:, 0] * _k(), _closed(jp.pedal)[:, 1] * _k(), "k")
    ax[0, 0].set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]", title="pedal x")
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 1].plot(_closed(jp.d1[:, None])[:, 0] * _k(), _closed(jp.d2[:, None])[:, 0] * _k(), "k")
    ax[0, 1].set(xlabel=f"d1 [{_u()}]", ylabel=f"d2 [{_u()}]", title="sliders d12")
    ax[1, 0].plot(np.degrees(jp.theta1), np.degrees(jp.theta2), "k")
    ax[1, 0].set(xlabel="theta1 [deg]", ylabel="theta2 [deg]", title="cranks theta12")
    ax[1, 1].plot(np.degrees(jp.theta3), np.degrees(jp.theta4), "k")
    ax[1, 1].set(xlabel="theta3 [deg]", ylabel="theta4 [deg]", title="differential theta34")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle("The path in the four spaces (DeJong et al. 2011, Fig. 6)")
    fig.tight_layout()
    return fig


def fig7_constant_phase(
    device: Device, phases: ArrayLike = (0.0, math.pi, math.pi / 6)
) -> Any:
    """Constant-phase paths: phase 0, pi and pi/6 (DeJong 2011, Fig. 7)."""
    plt = _plt()
    ph = np.asarray(phases, dtype=float).ravel()
    fig, ax = plt.subplots(1, ph.size, figsize=(4 * ph.size, 4), squeeze=False)
    for a, p in zip(ax[0], ph, strict=True):
        xy = constant_phase_path(device, float(p))
        a.plot(_closed(xy)[:, 0] * _k(), _closed(xy)[:, 1] * _k(), "k")
        a.set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]",
              title=f"phase = {math.degrees(p):.0f} deg")
        a.set_aspect("equal", adjustable="datalim")
        a.grid(alpha=0.3)
    fig.suptitle("Constant-phase paths (DeJong et al. 2011, Fig. 7)")
    fig.tight_layout()
    return fig


def fig8_phases(device: Device, joint_path: JointPath | None, path: PathLike | None = None) -> Any:
    """(a) constant-phase paths 0..pi with the boundary, (b) the phase along the path (Fig. 8)."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 5))
    fam = constant_phase_paths(device, np.linspace(0.0, math.pi, 13))
    for xy in fam:
        ax[0].plot(_closed(xy)[:, 0] * _k(), _closed(xy)[:, 1] * _k(), color="0.6", lw=0.7)
    _draw_boundaries(ax[0], device)
    ax[0].set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]",
              title="(a) constant-phase paths, 0 to 180 deg")
    ax[0].set_aspect("equal", adjustable="datalim")
    if joint_path is not None:
        jp = joint_path
        sc = ax[1].scatter(jp.pedal[:, 0] * _k(), jp.pedal[:, 1] * _k(),
                           c=np.degrees(jp.phase), s=6, cmap="viridis")
        fig.colorbar(sc, ax=ax[1], label="phase theta1 - theta2 [deg]")
    elif path is not None:
        xy = path.evaluate(np.linspace(0.0, 1.0, 400))
        ax[1].plot(xy[:, 0] * _k(), xy[:, 1] * _k(), "k")
    _draw_boundaries(ax[1], device)
    ax[1].set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]", title="(b) desired path and its phase")
    ax[1].set_aspect("equal", adjustable="datalim")
    fig.suptitle("Phases for paths (DeJong et al. 2011, Fig. 8)")
    fig.tight_layout()
    return fig


def fig9_singularity_boundaries(device: Device) -> Any:
    """Boundaries of crank 1 folded and extended, full loci (DeJong 2011, Fig. 9)."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.5))
    bs = singularity_boundaries(device)
    for a, b in zip(ax, bs[:2], strict=True):
        a.plot(b.pedal[:, 0] * _k(), b.pedal[:, 1] * _k(), color="0.7", lw=1, label="whole locus")
        p = b.pedal.copy()
        p[~b.within_limits] = np.nan
        a.plot(p[:, 0] * _k(), p[:, 1] * _k(), "tab:red", lw=2, label="within height limits")
        a.set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]",
              title=f"{b.name}: theta1 = {math.degrees(b.theta_fixed):.0f} deg")
        a.set_aspect("equal", adjustable="datalim")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    fig.suptitle("Path boundary due to the crank-1 singularities (DeJong et al. 2011, Fig. 9)")
    fig.tight_layout()
    return fig


def fig10_workspace(device: Device, path: PathLike, report: ValidityReport) -> Any:
    """The four boundaries, the height limits, the path and its contacts (Fig. 10)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5.5))
    _draw_boundaries(ax, device)
    xy = path.evaluate(np.linspace(0.0, 1.0, 600))
    ax.plot(xy[:, 0] * _k(), xy[:, 1] * _k(), "k", lw=2, label="desired path")
    if report.joint_path is not None:
        pc = pedal_at_contacts(device, report.joint_path)
        ax.plot(pc[:, 0] * _k(), pc[:, 1] * _k(), "ko", mfc="w", label="contacts")
    _draw_problems(ax, report, xy * _k())
    verdict = "valid" if report.valid else "INVALID: " + ", ".join(sorted(set(report.codes)))
    ax.set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]", title=f"Workspace and path ({verdict})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _separate_labels(fig)
    return fig


def fig_path_problems(path: PathLike, report: ValidityReport,
                      reach: tuple[float, float] | None = None) -> Any:
    """The desired path and where its problems happen, for a path no crank arms fit (no
    device to draw the boundaries of; DeJong 2011 sec. 5.4.1); ``reach``: the A-frame's
    ``(rail_z, rail_z + ratio * link_length)`` [m], drawn as two lines."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5.5))
    xy = path.evaluate(np.linspace(0.0, 1.0, 600))
    ax.plot(xy[:, 0] * _k(), xy[:, 1] * _k(), "k", lw=2, label="desired path")
    if reach is not None:
        for z, name in zip(reach, ("rail", "top of the A-frame's reach"), strict=True):
            ax.axhline(z * _k(), color="0.5", lw=0.8, ls="--")
            ax.annotate(name, (0.01, z * _k()), xycoords=("axes fraction", "data"),
                        fontsize=7, color="0.4", va="bottom")
    _draw_problems(ax, report, xy * _k())
    ax.set(xlabel=f"x [{_u()}]", ylabel=f"z [{_u()}]",
           title="No crank arms fit the path: " + ", ".join(sorted(set(report.codes))))
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _separate_labels(fig)
    return fig


def fig11_apparent_inertia(inertia: ApparentInertia) -> Any:
    """``m_app / I3`` along the path versus theta3 (DeJong 2011, eq. (4), Fig. 11)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    t3 = np.degrees(inertia.theta3 - inertia.theta3[0])
    ax.plot(t3, inertia.ratio, "k")
    ax.axhline(inertia.mean, color="tab:blue", ls="--",
               label=f"mean {inertia.mean:.1f} (gear ratio {inertia.gear_ratio:.2f})")
    ax.set(xlabel="theta3 from the path start [deg]", ylabel="m_app / I3 [1/m^2]",
           title="Apparent inertia along the path (DeJong et al. 2011, Fig. 11)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
