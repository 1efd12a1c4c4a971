"""One-line reasons for supervisor trips: each layer's trigger and the measured value."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pedalpath.robot.safety.faultcase import FaultCase
from pedalpath.robot.safety.faults_limits import supervisor_path_error
from pedalpath.robot.safety.faultsim import FaultRun
from pedalpath.robot.safety.supervisor_types import LAYER_TABLE, Layer

__all__ = ["trip_reasons"]

TWO_PI = 2.0 * math.pi
_TRIGGER = {s.layer: s.trigger for s in LAYER_TABLE}


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def trip_reasons(case: FaultCase, run: FaultRun,
                 user_events: Sequence[tuple[float, str]] = ()) -> list[str]:
    """One line per trip of ``run``: the layer's trigger and, where the run's samples show
    it, the measured value at the trip against the threshold (SI, sec. 3.9 layers).

    Why a layer of DeJong sec. 3.9's safety checks stopped the machine (beyond the paper).

    Parameters
    ----------
    case : FaultCase
        The case (its thresholds).
    run : FaultRun
        A supervised run.
    user_events : sequence of (float, str)
        Times [s] and names of user switches.

    Returns
    -------
    list of str
        The lines.
    """
    lim = case.limits
    out = []
    for lay, t in run.trips:
        i = min(int(np.searchsorted(run.t, t - 1e-9)), run.t.size - 1)
        what = _TRIGGER[lay]
        if lay is Layer.PATH_DEVIATION:
            e = float(supervisor_path_error(run, case.device, case.reference)[i])
            what += f": {e * 1e3:.2f} mm > {lim.max_path_error * 1e3:.2f} mm"
        elif lay is Layer.SENSOR_STALE:
            what += (f": an encoder unchanged for {lim.stale_time * 1e3:.1f} ms while the "
                     f"pedal moved at {float(run.pedal_speed[i]):.2f} m/s")
        elif lay is Layer.OVERSPEED:
            w, v = abs(float(run.omega34[i, 0])), float(run.pedal_speed[i])
            what += (f": cadence {w:.2f} rad/s (limit {lim.max_cadence:.2f}), pedal speed "
                     f"{v:.2f} m/s (limit {lim.max_pedal_speed:.2f})")
        elif lay is Layer.REVERSE:
            what += (f": theta3' = {float(run.omega34[i, 0]):.2f} rad/s against direction "
                     f"{lim.direction:+d} (limit {lim.reverse_speed:.2f})")
        elif lay is Layer.USER_STOPPED:
            turn = lim.direction * (run.theta34[: i + 1, 0] - run.theta34[i, 0])
            back = np.flatnonzero(turn <= -TWO_PI)  # a whole turn of theta3 before the trip
            j = int(back[-1]) if back.size else 0
            span = float(run.t[i] - run.t[j])
            p = float(run.books[i, 0] - run.books[j, 0]) / span if span > 0 else math.nan
            what += (f": user's mean power over the last {span:.2f} s {p:.1f} W < "
                     f"{lim.min_user_power:.1f} W")
        elif lay is Layer.USER_LEFT:
            f = _pedal_force(case, run, i, user_events)
            what += (f": pedal force {f:.1f} N < {lim.min_pedal_force:.1f} N for "
                     f"{lim.left_time:.2f} s")
        elif lay is Layer.OVERLOAD:
            what += (f": actuator 4 at its rating {lim.torque_rating_4:.0f} N m / "
                     f"{lim.power_rating_4:.0f} W for > {lim.overload_time * 1e3:.0f} ms")
        out.append(what)
    return out


def _pedal_force(case: FaultCase, run: FaultRun, i: int,
                 user_events: Sequence[tuple[float, str]]) -> float:
    """|F| of the user in force at sample ``i`` [N] (the pedal load cell)."""
    name = "run"
    for te, nm in user_events:
        if te <= run.t[i] + 1e-12:
            name = nm
    u = case.users.get(name)
    if u is None:
        return math.nan
    return float(np.linalg.norm(u.evaluate(float(run.theta34[i, 0]))))
