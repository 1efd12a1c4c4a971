"""Schema of the ``[safety]`` table of a robot design file (``pedalpath robot faults FILE``).

A fault design file is a simulation design file (:mod:`pedalpath.design.simulate`:
``[path]``, ``[device]``, ``[masses]``, ``[user]``, ``[controller]``, ``[simulation]`` ...)
plus an optional ``[safety]`` table: the ratings, thresholds and brake data of the
supervisor (:class:`pedalpath.robot.safety.supervisor_types.SafetyLimits`), the pass criteria of the
scenarios (:class:`pedalpath.robot.safety.faultcase.FaultBounds`) and run options.  Every key is
optional; an omitted rating or threshold is derived from the design and its nominal run
(:func:`pedalpath.robot.safety.faults_limits.default_limits`).  Units are in the key names; unknown
keys are errors::

    [safety]
    torque_rating_4_nm = 1100.0     # phase actuator on 4
    power_rating_4_w = 1000.0
    torque_rating_3_nm = 60.0       # active (controller) part on 3
    power_rating_3_w = 750.0        # DeJong sec. 6.2
    damping_max_nms = 28.0          # eddy-current damper at its maximum (I3 / b_max)
    hold_torque_3_nm = 350.0        # spring-applied holding brakes
    hold_torque_4_nm = 1500.0
    brake_delay_ms = 10.0
    hold_speed_rpm = 4.8
    max_path_error_mm = 4.0         # PATH_DEVIATION trip
    max_pedal_speed_m_s = 3.8       # OVERSPEED trips
    max_cadence_rpm = 130.0
    reverse_speed_rpm = 4.8         # REVERSE trip
    min_pedal_force_n = 20.0        # USER_LEFT trip
    left_time_s = 0.25
    min_user_power_w = 15.0         # USER_STOPPED trip
    power_window_s = 1.0
    sensor_timeout_ms = 50.0        # SENSOR_FAULT trip
    overload_time_ms = 10.0         # OVERLOAD trip
    stale_time_ms = 5.0             # SENSOR_STALE trip (frozen encoder while moving)
    path_error_bound_mm = 10.0      # pass criteria
    unpowered_path_error_bound_mm = 50.0   # omitted: derived from the constant-phase loops
    foot_length_mm = 260.0          # half of it caps the derived bound above
    stale_travel_bound_mm = 10.0    # pedal travel before a stale encoder is caught
    standstill_time_s = 4.0
    balance_tol = 1e-6
    feedforward = true              # load-cell feedforward added to eq. (5)
    rate_hz = 2000.0                # RK4 steps per second
    duration_s = 6.0                # length of each scenario
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any

from pedalpath.design.common import Table, load_toml
from pedalpath.design.simulate import SimulationDesign, parse_simulation_design
from pedalpath.exceptions import DesignError
from pedalpath.robot.safety.faultcase import FaultBounds
from pedalpath.units import RPM

if TYPE_CHECKING:
    from pedalpath.robot.twoleg.legs import LegsSpec

__all__ = ["FaultDesign", "SafetySettings", "load_fault_design", "parse_fault_design",
           "parse_safety"]

#: ``[safety]`` key -> (SafetyLimits field, factor to SI, unit for messages).
LIMIT_KEYS: dict[str, tuple[str, float, str]] = {
    "torque_rating_4_nm": ("torque_rating_4", 1.0, "N m"),
    "power_rating_4_w": ("power_rating_4", 1.0, "W"),
    "torque_rating_3_nm": ("torque_rating_3", 1.0, "N m"),
    "power_rating_3_w": ("power_rating_3", 1.0, "W"),
    "damping_max_nms": ("damping_max", 1.0, "N m s"),
    "hold_torque_3_nm": ("hold_torque_3", 1.0, "N m"),
    "hold_torque_4_nm": ("hold_torque_4", 1.0, "N m"),
    "brake_delay_ms": ("brake_delay", 1e-3, "ms"),
    "hold_speed_rpm": ("hold_speed", RPM, "rpm"),
    "max_path_error_mm": ("max_path_error", 1e-3, "mm"),
    "max_pedal_speed_m_s": ("max_pedal_speed", 1.0, "m/s"),
    "max_cadence_rpm": ("max_cadence", RPM, "rpm"),
    "reverse_speed_rpm": ("reverse_speed", RPM, "rpm"),
    "min_pedal_force_n": ("min_pedal_force", 1.0, "N"),
    "left_time_s": ("left_time", 1.0, "s"),
    "min_user_power_w": ("min_user_power", 1.0, "W"),
    "power_window_s": ("power_window", 1.0, "s"),
    "sensor_timeout_ms": ("sensor_timeout", 1e-3, "ms"),
    "overload_time_ms": ("overload_time", 1e-3, "ms"),
    "stale_time_ms": ("stale_time", 1e-3, "ms"),
}
#: Keys that may be zero (everything else must be positive).
_MAY_BE_ZERO = {"brake_delay_ms", "min_pedal_force_n", "left_time_s", "min_user_power_w"}


@dataclass(frozen=True)
class SafetySettings:
    """The ``[safety]`` table, SI.

    Attributes
    ----------
    limit_overrides : dict[str, float]
        SafetyLimits field -> value for every key given (the rest are derived).
    bounds : FaultBounds
    feedforward : bool
    rate : float
        RK4 steps per second [Hz].
    duration : float
        Length of each scenario [s].
    """

    limit_overrides: dict[str, float]
    bounds: FaultBounds
    feedforward: bool = True
    rate: float = 2000.0
    duration: float = 6.0


@dataclass(frozen=True)
class FaultDesign:
    """A validated fault design file: the simulation design plus ``[safety]``; ``legs`` is
    the simulation's ``[legs]`` (:func:`pedalpath.design.legs.split_legs`), None without."""

    simulation: SimulationDesign
    safety: SafetySettings
    legs: LegsSpec | None = None


def parse_safety(t: Table | None) -> SafetySettings:
    """Read a ``[safety]`` table (None: all defaults)."""
    if t is None:
        return SafetySettings({}, FaultBounds())
    over: dict[str, float] = {}
    for key, (name, factor, unit) in LIMIT_KEYS.items():
        v = t.get_float(key, None, min=0.0, min_inclusive=key in _MAY_BE_ZERO, unit=unit)
        if v is not None:
            over[name] = v * factor
    d = FaultBounds()
    stated = frozenset(name for name, key in FaultBounds.KEYS.items() if t.has(key))
    bounds = FaultBounds(
        path_error=t.get_float("path_error_bound_mm", d.path_error * 1e3, min=0.0,
                               min_inclusive=False, unit="mm") * 1e-3,
        unpowered_path_error=t.get_float("unpowered_path_error_bound_mm",
                                         d.unpowered_path_error * 1e3, min=0.0,
                                         min_inclusive=False, unit="mm") * 1e-3,
        standstill_time=t.get_float("standstill_time_s", d.standstill_time, min=0.0,
                                    min_inclusive=False, max=600.0, unit="s"),
        balance=t.get_float("balance_tol", d.balance, min=0.0, min_inclusive=False),
        stale_travel=t.get_float("stale_travel_bound_mm", d.stale_travel * 1e3, min=0.0,
                                 min_inclusive=False, unit="mm") * 1e-3,
        foot_length=t.get_float("foot_length_mm", d.foot_length * 1e3, min=50.0,
                                max=500.0, unit="mm") * 1e-3,
        stated=stated,
    )
    rate = t.get_float("rate_hz", 2000.0, min=1000.0, max=1e6, unit="Hz")
    if abs(rate / 1000.0 - round(rate / 1000.0)) > 1e-9:
        raise DesignError(f"{t.key('rate_hz')}: {rate:g} Hz; expected a multiple of 1000 Hz "
                          "(the control loops run at 250, 500 and 1000 Hz)",
                          field=t.key("rate_hz"))
    s = SafetySettings(over, bounds, t.get_bool("feedforward", True), rate,
                       t.get_float("duration_s", 6.0, min=2.0, max=600.0, unit="s"))
    t.finish()
    return s


def parse_fault_design(data: dict[str, Any], base_dir: str | os.PathLike[str] = ".",
                       source: str = "") -> FaultDesign:
    """Validate parsed TOML ``data``: the simulation tables and ``[safety]``."""
    if not isinstance(data, dict):
        raise DesignError("design: not a table; expected a TOML document", field="design")
    rest = dict(data)
    safety = rest.pop("safety", None)
    sim = parse_simulation_design(rest, base_dir=base_dir, source=source)
    return FaultDesign(sim, parse_safety(None if safety is None else Table(safety, "safety")),
                       sim.legs)


def load_fault_design(filename: str | os.PathLike[str]) -> FaultDesign:
    """Read and validate a fault design file (DesignError names the key)."""
    data = load_toml(filename)
    return parse_fault_design(data, base_dir=FsPath(filename).resolve().parent,
                              source=os.fspath(filename))
