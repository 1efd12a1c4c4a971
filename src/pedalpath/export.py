"""Geometry and data exports for CAD and spreadsheets: DXF, SVG and CSV.

The linkage drawings are built once as a neutral *scene* (layers of lines, polylines,
circles and text, all in metres) and then written by one of two back ends:

* DXF (R2010, via the ``ezdxf`` library): one DXF layer per scene layer, ``$INSUNITS`` set
  from the length unit, coordinates in that unit;
* SVG (written by hand with :mod:`xml.etree.ElementTree`): one ``<g>`` per layer (an
  Inkscape layer), ``viewBox`` in the length unit, ``width``/``height`` in physical units so
  the drawing prints at the chosen scale.  SVG's y axis points down: y is negated on output
  so the drawing is the right way up.

What is drawn:

* :func:`export_fourbar_dxf` / :func:`export_fourbar_svg`: for each adjustable four-bar
  setting (one per path; Vilas & Ghosal Fig. 1 notation) a complete layer: fixed pivots A
  and D, links AB, BC, CD and the ground AD (dashed), the coupler triangle B-C-P as a closed
  polyline, a circle at each joint, the coupler curve of eqs. (26)-(29) as a polyline,
  optionally the desired path, and text labels.  Each layer is a full drawing of the
  mechanism for that path, so switching layers shows each adjustment.
* :func:`export_device_dxf` / :func:`export_device_svg`: the cyclic robot of DeJong,
  Colgate & Peshkin (2011, Fig. 5; the geometry of :mod:`pedalpath.robot.device`) at a pose
  (theta1, theta2): rail, crank pivots, cranks, rods, sliders, A-frame links, apex and pedal,
  and the pedal path (the given one, or else the constant-phase loop through the pose,
  DeJong sec. 5.2, Fig. 8a).

:func:`write_csv` writes named columns with their units in the header (``t [s]``).

Every writer writes atomically (a temporary name in the target folder, renamed on success;
:func:`pedalpath._output.atomic_open`), so a failure never leaves a partial file.

References
----------
.. [1] C. P. Vilas, A. Ghosal, "Optimal synthesis of adjustable planar four-bar crank-rocker
   type mechanisms for approximate multi-path generation", Fig. 1, eqs. (26)-(29).
.. [2] J. C. DeJong, J. E. Colgate, M. A. Peshkin, "Lower-limb exercise robots: a class of
   haptic devices", J. Mech. Robot. (2011), doi:10.1115/1.4004648, Fig. 5, sec. 5.1-5.2.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import chain
from typing import Any, TextIO, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath._output import atomic_open
from pedalpath.exceptions import DesignError

__all__ = [
    "DXF_INSUNITS",
    "Layer",
    "Scene",
    "device_scene",
    "export_device_dxf",
    "export_device_svg",
    "export_fourbar_dxf",
    "export_fourbar_svg",
    "fourbar_scene",
    "simulation_columns",
    "write_csv",
    "write_dxf",
    "write_simulation_csv",
    "write_svg",
]

FloatArray = NDArray[np.float64]

#: Drawing units: (file units per metre, DXF ``$INSUNITS`` code: 4 mm, 5 cm, 6 m).
DXF_INSUNITS: dict[str, tuple[float, int]] = {"mm": (1000.0, 4), "cm": (100.0, 5), "m": (1.0, 6)}

#: Layer colours: AutoCAD colour index and the matching SVG colour.
_PALETTE: tuple[tuple[int, str], ...] = (
    (5, "#0000ff"), (1, "#ff0000"), (3, "#00a000"), (6, "#c000c0"), (4, "#008c8c"),
    (30, "#ff7f00"), (8, "#606060"),
)
_BAD_LAYER_CHARS = re.compile(r'[<>/\\":;?*|=`,\x00-\x1f]')
_SVG_NS = "http://www.w3.org/2000/svg"
_INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"


# ------------------------------------------------------------------------------ the scene
@dataclass(frozen=True, slots=True)
class Line:
    """A segment from ``p`` to ``q`` [m]; ``dashed`` for construction lines (ground, rail)."""

    p: tuple[float, float]
    q: tuple[float, float]
    dashed: bool = False


@dataclass(frozen=True, slots=True)
class Polyline:
    """A polyline through ``points`` (shape (N, 2)) [m], closed or open."""

    points: FloatArray
    closed: bool
    dashed: bool = False


@dataclass(frozen=True, slots=True)
class Circle:
    """A circle of radius ``r`` about ``c`` [m] (a joint)."""

    c: tuple[float, float]
    r: float


@dataclass(frozen=True, slots=True)
class Text:
    """A label ``text`` centred at ``at`` with cap height ``height`` [m]."""

    text: str
    at: tuple[float, float]
    height: float


Item = Line | Polyline | Circle | Text


@dataclass(frozen=True)
class Layer:
    """One named layer of a drawing, with its colour (index into the palette)."""

    name: str
    color: int
    items: list[Item] = field(default_factory=list)

    def count(self, kind: type) -> int:
        """Number of items of type ``kind`` (``Line``, ``Polyline``, ``Circle``, ``Text``)."""
        return sum(isinstance(it, kind) for it in self.items)


@dataclass(frozen=True)
class Scene:
    """A drawing: layers of primitives, every coordinate in metres."""

    layers: tuple[Layer, ...]
    title: str = ""

    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of every item [m] (circles with their radius)."""
        pts: list[FloatArray] = []
        for layer in self.layers:
            for it in layer.items:
                if isinstance(it, Line):
                    pts.append(np.array([it.p, it.q]))
                elif isinstance(it, Polyline):
                    pts.append(it.points)
                elif isinstance(it, Circle):
                    c = np.asarray(it.c)
                    pts.append(np.array([c - it.r, c + it.r]))
                else:
                    c = np.asarray(it.at)
                    half = np.array([0.35 * it.height * max(len(it.text), 1), 0.6 * it.height])
                    pts.append(np.array([c - half, c + half]))
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def _pt(v: ArrayLike) -> tuple[float, float]:
    a = np.asarray(v, dtype=float).reshape(2)
    return float(a[0]), float(a[1])


def _layer_names(names: Sequence[str]) -> list[str]:
    """Valid, unique DXF layer names (forbidden characters replaced by ``_``)."""
    out: list[str] = []
    for raw in names:
        base = _BAD_LAYER_CHARS.sub("_", str(raw)).strip() or "layer"
        name, k = base, 2
        while name.casefold() in {n.casefold() for n in out} or name == "0":
            name, k = f"{base}_{k}", k + 1
        out.append(name)
    return out


def _finite_runs(points: FloatArray) -> list[FloatArray]:
    """Split a sampled closed curve at NaN samples into runs of finite points.

    Returns one closed run (the whole curve) when every sample is finite.
    """
    ok = np.all(np.isfinite(points), axis=1)
    if ok.all():
        return [points]
    runs: list[FloatArray] = []
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return runs
    # rotate so that the curve starts just after a gap: runs do not wrap round the end
    start = int(np.flatnonzero(~ok)[0])
    order = np.roll(np.arange(points.shape[0]), -start)
    p, good = points[order], ok[order]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], good.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if b - a >= 2:
            runs.append(p[a:b])
    return runs


def _curve_items(points: FloatArray, dashed: bool = False) -> list[Item]:
    runs = _finite_runs(points)
    if len(runs) == 1 and runs[0] is points:
        return [Polyline(points, closed=True, dashed=dashed)]
    return [Polyline(r, closed=False, dashed=dashed) for r in runs]


def _as_points(curve: Any, n: int, name: str) -> FloatArray:
    """(N, 2) points from an array or a path object (sampled with ``evaluate`` if it has one)."""
    if hasattr(curve, "evaluate") and hasattr(curve, "points"):
        arr = np.asarray(curve.evaluate(np.arange(n) / n), dtype=float)
    else:
        arr = np.asarray(getattr(curve, "points", curve), dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
        raise DesignError(f"{name}: shape {arr.shape}; expected (N, 2) points with N >= 2 [m]",
                          field=name)
    if not np.all(np.isfinite(arr)):
        raise DesignError(f"{name}: contains non-finite coordinates; expected finite points "
                          "[m]", field=name)
    return arr


def _angles(value: float | Sequence[float], m: int, name: str) -> list[float]:
    vals = np.broadcast_to(np.asarray(value, dtype=float), (m,)) if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if vals.shape != (m,):
        raise DesignError(f"{name}: {m} mechanisms but {vals.size} angles; expected one angle "
                          f"or {m} [rad]", field=name)
    if not np.all(np.isfinite(vals)):
        raise DesignError(f"{name}: {value!r} is not finite; expected angles [rad]", field=name)
    return [float(v) for v in vals]


# ------------------------------------------------------------------------------ four-bar
def _fourbars(mechanisms: Any) -> list[Any]:
    """Accept a sequence of FourBar, or anything with ``.fourbars()`` (SynthesisResult,
    Mechanism)."""
    if hasattr(mechanisms, "fourbars"):
        mechanisms = mechanisms.fourbars()
    fbs = list(mechanisms)
    if not fbs:
        raise DesignError("mechanisms: empty; expected at least one FourBar", field="mechanisms")
    return fbs


def fourbar_scene(
    mechanisms: Any,
    *,
    names: Sequence[str] | None = None,
    phi: float | Sequence[float] = 0.0,
    n_curve: int = 360,
    desired: Sequence[Any] | None = None,
    joint_radius: float | None = None,
    text_height: float | None = None,
) -> Scene:
    """The drawing of adjustable four-bar settings, one layer per path [m].

    Parameters
    ----------
    mechanisms : sequence of FourBar, or an object with ``.fourbars()``
        One :class:`pedalpath.fourbar.kinematics.FourBar` per path (a ``SynthesisResult`` or
        ``Mechanism`` is accepted too).
    names : sequence of str, optional
        Layer names (the path names); default ``"path 1"``, ``"path 2"``...  Characters DXF
        forbids in layer names are replaced by ``_`` and duplicates get a suffix.
    phi : float or sequence of float
        Crank angle of the drawn pose, relative to AD [rad] (Vilas & Ghosal Fig. 1), one for
        all or one per mechanism.
    n_curve : int
        Samples of each coupler curve over one crank turn.
    desired : sequence of (N, 2) arrays or Path, optional
        Desired paths [m] to draw dashed on each layer.
    joint_radius, text_height : float, optional
        Joint circle radius and label height [m]; default 1 % and 3 % of the drawing's size.

    Returns
    -------
    Scene
        Per layer: 4 lines (AB, BC, CD, ground AD dashed), the closed coupler triangle B-C-P
        and the coupler curve (polylines; the curve is split where the loop cannot close),
        the desired path if given, 5 joint circles (A, B, C, D, P) and 6 texts (the five
        joint labels and the layer name).
    """
    from pedalpath.fourbar.kinematics import coupler_curve, positions

    fbs = _fourbars(mechanisms)
    m = len(fbs)
    if names is None:
        names = [f"path {i + 1}" for i in range(m)]
    if len(names) != m:
        raise DesignError(f"names: {len(names)} names for {m} mechanisms; expected {m}",
                          field="names")
    if desired is not None and len(desired) != m:
        raise DesignError(f"desired: {len(desired)} paths for {m} mechanisms; expected {m}",
                          field="desired")
    if isinstance(n_curve, bool) or not isinstance(n_curve, int) or n_curve < 8:
        raise DesignError(f"n_curve: {n_curve!r}; expected an integer >= 8", field="n_curve")
    phis = _angles(phi, m, "phi")
    layer_names = _layer_names(names)

    poses, curves = [], []
    for i, fb in enumerate(fbs):
        pos = positions(fb, np.array([phis[i]]))  # Vilas & Ghosal eqs. (26)-(29)
        if not bool(pos.valid[0]):
            raise DesignError(f"phi: the loop of mechanism {i} ({names[i]!r}) cannot close at "
                              f"phi = {phis[i]:g} rad; expected a crank angle where it "
                              "assembles", field="phi")
        poses.append({"A": _pt(fb.A), "B": _pt(pos.B[0]), "C": _pt(pos.C[0]),
                      "D": _pt(fb.D), "P": _pt(pos.P[0])})
        curves.append(coupler_curve(fb, n=n_curve))  # Vilas & Ghosal eq. (29)
    targets = [None] * m if desired is None else [
        _as_points(d, 360, f"desired[{i}]") for i, d in enumerate(desired)]

    allp = np.vstack([np.array(list(p.values())) for p in poses]
                     + [c[np.all(np.isfinite(c), axis=1)] for c in curves]
                     + [t for t in targets if t is not None])
    size = float(np.max(np.ptp(allp, axis=0))) or 1.0
    jr = 0.01 * size if joint_radius is None else float(joint_radius)
    th = 0.03 * size if text_height is None else float(text_height)
    _check_positive("joint_radius", jr)
    _check_positive("text_height", th)

    layers = []
    for i, (pose, curve) in enumerate(zip(poses, curves, strict=True)):
        A, B, C, D, P = (pose[k] for k in "ABCDP")
        items: list[Item] = [Line(A, B), Line(B, C), Line(D, C), Line(A, D, dashed=True),
                             Polyline(np.array([B, C, P]), closed=True)]
        items += _curve_items(curve)
        if targets[i] is not None:
            items.append(Polyline(targets[i], closed=True, dashed=True))  # type: ignore[arg-type]
        items += [Circle(pose[k], jr) for k in "ABCDP"]
        off = 1.8 * jr + 0.5 * th
        items += [Text(k, (pose[k][0] + off, pose[k][1] + off), th) for k in "ABCDP"]
        top = float(np.nanmax(curve[:, 1])) if np.isfinite(curve).any() else P[1]
        cx = float(np.nanmean(curve[:, 0])) if np.isfinite(curve).any() else P[0]
        items.append(Text(str(names[i]), (cx, top + 2.0 * th), th))
        layers.append(Layer(layer_names[i], i % len(_PALETTE), items))
    return Scene(tuple(layers), title="four-bar (Vilas & Ghosal Fig. 1)")


def _check_positive(name: str, v: float) -> None:
    if not (math.isfinite(v) and v > 0):
        raise DesignError(f"{name}: {v!r}; expected a positive length [m]", field=name)


# ------------------------------------------------------------------------------ cyclic robot
def device_scene(
    device: Any,
    theta1: float,
    theta2: float,
    *,
    pedal_path: Any = None,
    n_path: int = 360,
    joint_radius: float | None = None,
    text_height: float | None = None,
) -> Scene:
    """The drawing of the cyclic robot at the pose (theta1, theta2) [m].

    Geometry of :mod:`pedalpath.robot.device` (DeJong et al. 2011, Fig. 5): crank pin
    ``B_i = O_i + r_i (cos theta_i, sin theta_i)``, slider pin ``S_i = (d_i, rail_z)``, A-frame
    apex ``((d1 + d2)/2, rail_z + h)``, pedal at ``rail_z + ratio * h``.

    Parameters
    ----------
    device : pedalpath.robot.device.Device
    theta1, theta2 : float
        Crank angles [rad] from +x, counter-clockwise.
    pedal_path : (N, 2) array or Path, optional
        The pedal path to draw [m]; default the constant-phase loop through the pose
        (theta3 swept with theta4 = (theta1 - theta2)/2 fixed; DeJong sec. 5.2, Fig. 8a),
        split where the A-frame cannot close.
    n_path : int
        Samples of the drawn path.
    joint_radius, text_height : float, optional
        [m]; default 1.2 % and 3 % of the drawing's size.

    Returns
    -------
    Scene
        Layers ``rail`` (1 dashed line, 1 text), ``crank1`` / ``crank2`` (crank and rod lines,
        the slider as a closed rectangle, circles at pivot O_i, crank pin B_i, slider pin S_i,
        labels O_i and S_i), ``pantograph`` (the two A-frame links, apex circle, and a dashed
        apex-pedal line when ratio != 1), ``pedal`` (pedal circle, label), ``path`` (the pedal
        path polyline(s) and a label).

    Raises
    ------
    DesignError
        If the A-frame cannot close at the pose.
    """
    from pedalpath.robot.device import pedal_position

    t1, t2 = float(theta1), float(theta2)
    if not (math.isfinite(t1) and math.isfinite(t2)):
        raise DesignError(f"theta1, theta2: ({theta1!r}, {theta2!r}); expected finite angles "
                          "[rad]", field="theta1")
    rz = float(device.rail_z)
    pg = device.pantograph
    cranks = (device.crank1, device.crank2)
    O = [_pt(c.pivot) for c in cranks]
    th = (t1, t2)
    B = [(O[i][0] + c.radius * math.cos(th[i]),  # crank pin, DeJong Fig. 5 (robot.device)
          O[i][1] + c.radius * math.sin(th[i])) for i, c in enumerate(cranks)]
    d = [float(c.slider_position(th[i], rz)) for i, c in enumerate(cranks)]  # slider closure
    S = [(d[0], rz), (d[1], rz)]
    ped = np.asarray(pedal_position(device, t1, t2), dtype=float)
    if not np.all(np.isfinite(ped)):
        raise DesignError(
            f"theta1, theta2: the A-frame cannot close at ({t1:g}, {t2:g}) rad (slider "
            f"separation {d[1] - d[0]:g} m; expected at most 2 * link_length = "
            f"{2 * pg.link_length:g} m)", field="theta1")
    pedal = _pt(ped)
    h = (pedal[1] - rz) / pg.ratio  # A-frame apex height (robot.device Pantograph)
    apex = (pedal[0], rz + h)

    if pedal_path is None:
        t3, t4 = 0.5 * (t1 + t2), 0.5 * (t1 - t2)  # DeJong eq. (1), integrated
        s3 = t3 + 2 * np.pi * np.arange(n_path) / n_path
        with np.errstate(invalid="ignore"):
            loop = np.asarray(pedal_position(device, s3 + t4, s3 - t4), dtype=float)
        path_pts = loop
        path_label = f"constant phase {math.degrees(t1 - t2):.1f} deg"
    else:
        path_pts = _as_points(pedal_path, n_path, "pedal_path")
        path_label = str(getattr(pedal_path, "name", "") or "pedal path")

    strokes = [c.stroke(rz) for c in cranks]
    finite_path = path_pts[np.all(np.isfinite(path_pts), axis=1)]
    allp = np.vstack([np.array(O + B + S + [apex, pedal]),
                      np.array([[s[0], rz] for s in strokes] + [[s[1], rz] for s in strokes]),
                      finite_path if finite_path.size else np.empty((0, 2))])
    size = float(np.max(np.ptp(allp, axis=0))) or 1.0
    jr = 0.012 * size if joint_radius is None else float(joint_radius)
    tx = 0.03 * size if text_height is None else float(text_height)
    _check_positive("joint_radius", jr)
    _check_positive("text_height", tx)

    lo = min(s[0] for s in strokes) - 4 * jr
    hi = max(s[1] for s in strokes) + 4 * jr
    rail = Layer("rail", 6, [Line((lo, rz), (hi, rz), dashed=True),
                             Text("rail", (hi, rz - 1.5 * tx), tx)])
    layers = [rail]
    for i in range(2):
        w, hh = 3.0 * jr, 1.6 * jr
        x0, x1 = S[i][0] - w, S[i][0] + w
        slider = np.array([[x0, rz - hh], [x1, rz - hh], [x1, rz + hh], [x0, rz + hh]])
        items: list[Item] = [Line(O[i], B[i]), Line(B[i], S[i]), Polyline(slider, closed=True),
                             Circle(O[i], jr), Circle(B[i], jr), Circle(S[i], jr),
                             Text(f"O{i + 1}", (O[i][0] + (2 * i - 1) * 1.2 * tx,
                                                O[i][1] - 1.5 * jr - tx), tx),
                             Text(f"S{i + 1}", (S[i][0], rz - 1.6 * jr - 1.2 * tx), tx)]
        layers.append(Layer(f"crank{i + 1}", 1 + i, items))  # red, green
    panto: list[Item] = [Line(S[0], apex), Line(S[1], apex), Circle(apex, jr)]
    if abs(pg.ratio - 1.0) > 1e-12:
        panto.append(Line(apex, pedal, dashed=True))
    layers.append(Layer("pantograph", 0, panto))  # blue
    layers.append(Layer("pedal", 3, [Circle(pedal, 1.5 * jr),
                                     Text("pedal", (pedal[0] + 2.5 * jr + 2 * tx, pedal[1]), tx)]))
    path_items = _curve_items(path_pts)
    if finite_path.size:
        top = finite_path[np.argmax(finite_path[:, 1])]
        path_items.append(Text(path_label, (float(top[0]), float(top[1]) + 1.5 * tx), tx))
    layers.append(Layer("path", 4, path_items))
    return Scene(tuple(layers), title="cyclic robot (DeJong et al. 2011, Fig. 5)")


# ------------------------------------------------------------------------------ back ends
def _unit(unit: str, scale: float) -> tuple[float, int]:
    if unit not in DXF_INSUNITS:
        raise DesignError(f"unit: {unit!r} is not a drawing unit; expected one of "
                          + ", ".join(repr(u) for u in DXF_INSUNITS), field="unit")
    if isinstance(scale, bool) or not (isinstance(scale, int | float) and math.isfinite(scale)
                                       and scale > 0):
        raise DesignError(f"scale: {scale!r}; expected a drawing scale > 0 (1: full size)",
                          field="scale")
    per_m, code = DXF_INSUNITS[unit]
    return per_m * float(scale), code


def write_dxf(scene: Scene, path: str | os.PathLike[str], *, unit: str = "cm",
              scale: float = 1.0) -> None:
    """Write ``scene`` as a DXF R2010 file (atomically).

    Parameters
    ----------
    scene : Scene
    path : path-like
        Target file.
    unit : {"mm", "cm", "m"}
        Drawing unit: coordinates are written in it and ``$INSUNITS`` states it.
    scale : float
        Drawing scale (1: full size; 0.5: half size) [-].
    """
    import ezdxf
    from ezdxf.enums import TextEntityAlignment

    k, code = _unit(unit, scale)
    doc = ezdxf.new("R2010", setup=True)
    doc.header["$INSUNITS"] = code
    doc.header["$MEASUREMENT"] = 1  # metric
    msp = doc.modelspace()

    def xy(p: tuple[float, float]) -> tuple[float, float]:
        return (p[0] * k, p[1] * k)

    for layer in scene.layers:
        doc.layers.add(layer.name, color=_PALETTE[layer.color % len(_PALETTE)][0])
        base = {"layer": layer.name}
        dashed = {"layer": layer.name, "linetype": "DASHED"}
        for it in layer.items:
            if isinstance(it, Line):
                msp.add_line(xy(it.p), xy(it.q), dxfattribs=dashed if it.dashed else base)
            elif isinstance(it, Polyline):
                msp.add_lwpolyline([tuple(v) for v in it.points * k], close=it.closed,
                                   dxfattribs=dashed if it.dashed else base)
            elif isinstance(it, Circle):
                msp.add_circle(xy(it.c), it.r * k, dxfattribs=base)
            else:
                txt = msp.add_text(it.text, height=it.height * k, dxfattribs=base)
                txt.set_placement(xy(it.at), align=TextEntityAlignment.MIDDLE_CENTER)
    with atomic_open(path, "w", encoding="utf-8", newline="") as fh:
        doc.write(cast(TextIO, fh))


def _num(v: float) -> str:
    return f"{v:.6g}"


def write_svg(scene: Scene, path: str | os.PathLike[str], *, unit: str = "cm",
              scale: float = 1.0, stroke: float | None = None) -> None:
    """Write ``scene`` as an SVG file (atomically), one ``<g>`` per layer.

    The ``viewBox`` is in ``unit`` (y negated: SVG's y axis points down); ``width`` and
    ``height`` carry physical units so the drawing prints at ``scale`` (for ``unit = "m"``
    they are given in cm, CSS having no metre).

    Parameters
    ----------
    scene : Scene
    path : path-like
    unit : {"mm", "cm", "m"}
    scale : float
        Printed size per true size [-].
    stroke : float, optional
        Line width in ``unit``; default 0.2 % of the drawing's diagonal.
    """
    k, _ = _unit(unit, 1.0)
    _unit(unit, scale)
    x0, y0, x1, y1 = scene.bounds()
    margin = 0.04 * max(x1 - x0, y1 - y0, 1e-9)
    vx, vy = (x0 - margin) * k, -(y1 + margin) * k
    vw, vh = (x1 - x0 + 2 * margin) * k, (y1 - y0 + 2 * margin) * k
    sw = 0.002 * math.hypot(vw, vh) if stroke is None else float(stroke)
    phys, pk = (unit, 1.0) if unit != "m" else ("cm", 100.0)
    ET.register_namespace("", _SVG_NS)
    ET.register_namespace("inkscape", _INKSCAPE_NS)
    root = ET.Element(f"{{{_SVG_NS}}}svg", {
        "version": "1.1",
        "viewBox": f"{_num(vx)} {_num(vy)} {_num(vw)} {_num(vh)}",
        "width": f"{_num(vw * scale * pk)}{phys}",
        "height": f"{_num(vh * scale * pk)}{phys}",
    })
    ET.SubElement(root, f"{{{_SVG_NS}}}title").text = scene.title or "pedalpath drawing"
    for i, layer in enumerate(scene.layers):
        colour = _PALETTE[layer.color % len(_PALETTE)][1]
        g = ET.SubElement(root, f"{{{_SVG_NS}}}g", {
            "id": f"layer{i + 1}",
            f"{{{_INKSCAPE_NS}}}groupmode": "layer",
            f"{{{_INKSCAPE_NS}}}label": layer.name,
            "stroke": colour, "fill": "none", "stroke-width": _num(sw),
            "stroke-linejoin": "round", "stroke-linecap": "round",
        })
        ET.SubElement(g, f"{{{_SVG_NS}}}title").text = layer.name
        dash = {"stroke-dasharray": f"{_num(4 * sw)} {_num(3 * sw)}"}
        for it in layer.items:
            if isinstance(it, Line):
                attrs = {"x1": _num(it.p[0] * k), "y1": _num(-it.p[1] * k),
                         "x2": _num(it.q[0] * k), "y2": _num(-it.q[1] * k)}
                ET.SubElement(g, f"{{{_SVG_NS}}}line", {**attrs, **(dash if it.dashed else {})})
            elif isinstance(it, Polyline):
                pts = " ".join(f"{_num(x * k)},{_num(-y * k)}" for x, y in it.points)
                tag = "polygon" if it.closed else "polyline"
                ET.SubElement(g, f"{{{_SVG_NS}}}{tag}",
                              {"points": pts, **(dash if it.dashed else {})})
            elif isinstance(it, Circle):
                ET.SubElement(g, f"{{{_SVG_NS}}}circle", {
                    "cx": _num(it.c[0] * k), "cy": _num(-it.c[1] * k), "r": _num(it.r * k)})
            else:
                t = ET.SubElement(g, f"{{{_SVG_NS}}}text", {
                    "x": _num(it.at[0] * k), "y": _num(-it.at[1] * k),
                    "font-size": _num(it.height * k * 1.4), "font-family": "sans-serif",
                    "text-anchor": "middle", "dominant-baseline": "middle",
                    "fill": colour, "stroke": "none"})
                t.text = it.text
    tree = ET.ElementTree(root)
    ET.indent(tree)
    with atomic_open(path, "wb") as fh:
        tree.write(fh, encoding="utf-8", xml_declaration=True)


# ------------------------------------------------------------------------------ public writers
def export_fourbar_dxf(mechanisms: Any, path: str | os.PathLike[str], *,
                       names: Sequence[str] | None = None, unit: str = "cm", scale: float = 1.0,
                       **scene_kw: Any) -> Scene:
    """Write the adjustable four-bar as DXF: one layer per path (see :func:`fourbar_scene`).

    Parameters
    ----------
    mechanisms : sequence of FourBar, or an object with ``.fourbars()``
        Lengths in metres.
    path : path-like
        Target ``.dxf`` file (written atomically).
    names : sequence of str, optional
        Path names, used as layer names.
    unit : {"mm", "cm", "m"}
        Drawing unit; sets ``$INSUNITS`` (4, 5, 6).
    scale : float
        Drawing scale (1: full size) [-].
    **scene_kw
        ``phi``, ``n_curve``, ``desired``, ``joint_radius``, ``text_height`` of
        :func:`fourbar_scene`.

    Returns
    -------
    Scene
        What was drawn (metres).
    """
    scene = fourbar_scene(mechanisms, names=names, **scene_kw)
    write_dxf(scene, path, unit=unit, scale=scale)
    return scene


def export_fourbar_svg(mechanisms: Any, path: str | os.PathLike[str], *,
                       names: Sequence[str] | None = None, unit: str = "cm", scale: float = 1.0,
                       **scene_kw: Any) -> Scene:
    """Write the adjustable four-bar as SVG, one ``<g>`` layer per path (see
    :func:`export_fourbar_dxf` for the parameters)."""
    scene = fourbar_scene(mechanisms, names=names, **scene_kw)
    write_svg(scene, path, unit=unit, scale=scale)
    return scene


def export_device_dxf(device: Any, theta1: float, theta2: float, path: str | os.PathLike[str],
                      *, unit: str = "cm", scale: float = 1.0, **scene_kw: Any) -> Scene:
    """Write the cyclic robot at (theta1, theta2) [rad] as DXF (see :func:`device_scene`).

    Parameters
    ----------
    device : pedalpath.robot.device.Device
    theta1, theta2 : float
        Crank angles [rad].
    path : path-like
        Target ``.dxf`` file (written atomically).
    unit : {"mm", "cm", "m"}
        Drawing unit, sets ``$INSUNITS``.
    scale : float
        Drawing scale [-].
    **scene_kw
        ``pedal_path``, ``n_path``, ``joint_radius``, ``text_height``.
    """
    scene = device_scene(device, theta1, theta2, **scene_kw)
    write_dxf(scene, path, unit=unit, scale=scale)
    return scene


def export_device_svg(device: Any, theta1: float, theta2: float, path: str | os.PathLike[str],
                      *, unit: str = "cm", scale: float = 1.0, **scene_kw: Any) -> Scene:
    """Write the cyclic robot at (theta1, theta2) [rad] as SVG (see :func:`export_device_dxf`)."""
    scene = device_scene(device, theta1, theta2, **scene_kw)
    write_svg(scene, path, unit=unit, scale=scale)
    return scene


# ------------------------------------------------------------------------------ CSV
def write_csv(path: str | os.PathLike[str], columns: Mapping[str, ArrayLike],
              units: Mapping[str, str], *, precision: int = 17) -> None:
    """Write named columns as CSV, header ``name [unit]``, one row per sample (atomically).

    Floats are written with ``precision`` significant digits (``%.17g``: every float64
    round-trips exactly; ``nan``, ``inf``, ``-inf`` as such), integers as integers, booleans
    as ``1``/``0``; any other value (strings, objects) as ``str(value)``, quoted as the
    :mod:`csv` module reads it back when it holds a comma, quote or line break.

    The columns are formatted a block of rows at a time by one C-level ``%`` over a repeated
    row template (no per-cell Python call for numeric columns; text and object columns are
    converted per cell): a 10,668 x 30 float table (6.5 MB) takes about 0.14 s, 4-5x faster
    than row by row through :mod:`csv` and as fast as ``np.savetxt``, with the same bytes
    (``benchmarks/bench_export.py``).

    Parameters
    ----------
    path : path-like
        Target file.
    columns : mapping of str to 1-D array_like
        Column name -> values, all of the same length (written in mapping order).
    units : mapping of str to str
        Unit of every column (``"s"``, ``"rad"``, ``"W"``; ``"-"`` for dimensionless).
    precision : int
        Significant digits of floats (17: float64 values round-trip exactly).

    Raises
    ------
    DesignError
        On an empty column set, a column without unit, columns of unequal length, a name or
        unit with ``[``, ``]``, a comma, quote or newline, or a precision that is not a
        positive integer.
    """
    if not columns:
        raise DesignError("columns: empty; expected at least one column", field="columns")
    if isinstance(precision, bool) or not isinstance(precision, int | np.integer) \
            or precision < 1:
        raise DesignError(f"precision: {precision!r}; expected a positive integer (significant "
                          "digits, 17 for an exact round trip)", field="precision")
    bad = re.compile(r'[\[\],"\n\r]')
    arrays: list[NDArray[Any]] = []
    header: list[str] = []
    for name, values in columns.items():
        if not isinstance(name, str) or not name.strip() or bad.search(name):
            raise DesignError(f"columns: name {name!r}; expected a non-empty name without "
                              "brackets, commas, quotes or newlines", field="columns")
        if name not in units:
            raise DesignError(f"units[{name!r}]: missing; expected a unit for every column "
                              '("-" if dimensionless)', field="units")
        u = units[name]
        if not isinstance(u, str) or not u.strip() or bad.search(u):
            raise DesignError(f"units[{name!r}]: {u!r}; expected a non-empty unit without "
                              "brackets, commas, quotes or newlines", field="units")
        a = np.asarray(values)
        if a.ndim != 1:
            raise DesignError(f"columns[{name!r}]: shape {a.shape}; expected a 1-D array",
                              field="columns")
        arrays.append(a)
        header.append(f"{name} [{u}]")
    extra = sorted(set(units) - set(columns))
    if extra:
        raise DesignError(f"units[{extra[0]!r}]: no such column; expected units only for "
                          "the columns given", field="units")
    n = arrays[0].shape[0]
    for name, a in zip(columns, arrays, strict=True):
        if a.shape[0] != n:
            raise DesignError(f"columns[{name!r}]: {a.shape[0]} values but the first column "
                              f"has {n}; expected columns of equal length", field="columns")

    lone = len(arrays) == 1
    cells = [_csv_column(a, int(precision), lone) for a in arrays]
    row = ",".join(spec for spec, _ in cells) + "\n"
    block = max(1, _CSV_BLOCK_CELLS // len(arrays))
    with atomic_open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(header) + "\n")
        for lo in range(0, n, block):
            hi = min(n, lo + block)
            # row-major values of rows lo..hi-1, then one C-level % over the repeated row
            block_cols = [conv(col[lo:hi]) for col, (_, conv) in zip(arrays, cells, strict=True)]
            flat = tuple(chain.from_iterable(zip(*block_cols, strict=True)))
            fh.write((row * (hi - lo)) % flat)


#: Cells formatted per ``%`` call in :func:`write_csv` (bounds the memory of one block).
_CSV_BLOCK_CELLS = 1 << 14


def _csv_cell(v: Any, precision: int) -> str:
    """One value of an object or string column as text (the generic, per-cell path)."""
    if isinstance(v, bool | np.bool_):
        return "1" if v else "0"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        return f"{float(v):.{precision}g}"
    return str(v)


def _csv_quote(text: str, lone: bool) -> str:
    """``text`` as a CSV field (RFC 4180 quoting where the csv module needs it)."""
    if any(c in text for c in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    if lone and not text:
        return '""'  # a lone empty field, written as csv.writer does (not a blank line)
    return text


def _csv_column(a: NDArray[Any], precision: int, lone: bool
                ) -> tuple[str, Callable[[NDArray[Any]], list[Any]]]:
    """The ``%`` conversion of one column and the function turning a slice into its values.

    Numeric columns convert with ``tolist`` (C) and format in C; others per cell.
    """
    kind = a.dtype.kind
    if kind == "f":
        return f"%.{precision}g", lambda s: s.astype(np.float64, copy=False).tolist()
    if kind == "b":
        return "%d", lambda s: s.astype(np.int8).tolist()
    if kind in "iu":
        return "%d", lambda s: s.tolist()
    return "%s", lambda s: [_csv_quote(_csv_cell(v, precision), lone) for v in s]


#: (attribute of the simulation result, column index or None, column name, unit)
_SIM_COLUMNS: tuple[tuple[str, int | None, str, str], ...] = (
    ("t", None, "t", "s"),
    ("q", 0, "theta1", "rad"), ("q", 1, "theta2", "rad"),
    ("qd", 0, "omega1", "rad/s"), ("qd", 1, "omega2", "rad/s"),
    ("theta34", 0, "theta3", "rad"), ("theta34", 1, "theta4", "rad"),
    ("omega34", 0, "omega3", "rad/s"), ("omega34", 1, "omega4", "rad/s"),
    ("tau12", 0, "tau1", "N m"), ("tau12", 1, "tau2", "N m"),
    ("tau34", 0, "tau3", "N m"), ("tau34", 1, "tau4", "N m"),
    ("tau_damper", None, "tau_damper", "N m"),
    ("power", 0, "P1", "W"), ("power", 1, "P2", "W"), ("power", 2, "P3", "W"),
    ("power", 3, "P4", "W"),
    ("user_force", 0, "Fx", "N"), ("user_force", 1, "Fz", "N"),
    ("user_power", None, "P_user", "W"),
    ("pedal", 0, "x", "m"), ("pedal", 1, "z", "m"),
    ("pedal_velocity", 0, "vx", "m/s"), ("pedal_velocity", 1, "vz", "m/s"),
    ("error_desired", None, "error_desired", "m"),
    ("error_commanded", None, "error_commanded", "m"),
    ("error_theta4", None, "error_theta4", "rad"),
    ("kinetic_energy", None, "kinetic_energy", "J"),
    ("potential_energy", None, "potential_energy", "J"),
)


def simulation_columns(result: Any) -> tuple[dict[str, FloatArray], dict[str, str]]:
    """The time series of a simulation result as CSV columns and units (SI).

    Duck-typed on the fields of :class:`pedalpath.robot.simulate.SimulationResult`
    (``t``, ``q``, ``qd``, ``theta34``, ``omega34``, ``tau12``, ``tau34``, ``tau_damper``,
    ``power`` (P1..P4 of DeJong eq. (6)), ``user_force``, ``user_power``, ``pedal``,
    ``pedal_velocity``, ``error_desired``, ``error_commanded``, ``error_theta4``,
    ``kinetic_energy``, ``potential_energy``); fields the object lacks, or that are None,
    are left out.  ``t`` is required.

    Returns
    -------
    (columns, units)
        For :func:`write_csv`: ``t [s]``, ``theta1 [rad]`` ... ``P1 [W]`` ... in that order.
    """
    if getattr(result, "t", None) is None:
        raise DesignError("result.t: missing; expected a simulation result with a time "
                          "series t [s]", field="result.t")
    n = np.asarray(result.t).shape[0]
    columns: dict[str, FloatArray] = {}
    units: dict[str, str] = {}
    for attr, col, name, unit in _SIM_COLUMNS:
        value = getattr(result, attr, None)
        if value is None:
            continue
        a = np.asarray(value, dtype=float)
        a = a if col is None else a[:, col]
        if a.shape != (n,):
            raise DesignError(f"result.{attr}: shape {np.shape(value)}; expected {n} samples "
                              "(one per time step)", field=f"result.{attr}")
        columns[name] = a
        units[name] = unit
    return columns, units


def write_simulation_csv(result: Any, path: str | os.PathLike[str]) -> list[str]:
    """Write a simulation's time series as CSV (see :func:`simulation_columns`), atomically.

    Returns the header (column names with units).
    """
    columns, units = simulation_columns(result)
    write_csv(path, columns, units)
    return [f"{k} [{units[k]}]" for k in columns]
