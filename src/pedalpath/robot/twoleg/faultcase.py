"""The two-leg fault case, run and scenario records (dependent machine, one supervisor per leg)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pedalpath.robot.dynamics import model as dyn
from pedalpath.robot.safety.faultcase import FaultBounds, FaultCase
from pedalpath.robot.safety.faultsim import FaultRun
from pedalpath.robot.safety.supervisor_types import Layer
from pedalpath.robot.twoleg.dependent import LegModel, leg_angles, leg_rates

FloatArray = NDArray[np.float64]
SIDES = ("left", "right")
#: Energy books [J]: users, damper, actuators 3 (each leg's controller part) and 4, brakes.
BOOKS2 = ("user_left", "user_right", "damper", "actuator3_left", "actuator3_right",
          "actuator4_left", "actuator4_right", "brake3", "brake4_left", "brake4_right")


@dataclass(frozen=True)
class TwoLegCase:
    """The dependent machine ready for supervised runs (SI).

    ``legs[i]`` is each unit's :class:`~pedalpath.robot.safety.faultcase.FaultCase` (its device
    carries the shaft's flywheel and damper; its ``limits`` are that leg's supervisor's,
    its ``users`` the variants of :func:`pedalpath.robot.safety.faults.user_variants`);
    ``models`` the :class:`~pedalpath.robot.twoleg.dependent.LegModel` of each unit.
    """

    legs: tuple[FaultCase, FaultCase]
    models: tuple[LegModel, LegModel]
    flywheel_inertia: float
    damping: float
    rate: float
    control_rate: float = 1000.0
    hold_torque_3: float = 0.0
    bounds: FaultBounds = FaultBounds()


@dataclass(frozen=True)
class TwoLegRun:
    """A supervised two-leg run, sampled at the control rate (SI).

    ``z, zd`` (n, 3): theta3, theta4 L/R and rates; ``tau`` (n, 4): tau3L, tau4L, tau3R,
    tau4R in force after each sample; ``path_error`` (n, 2) each pedal's distance from its
    desired path [m]; ``pedal_speed`` (n, 2) [m/s]; ``powered`` (n, 2): each leg's
    controller in charge; ``books`` (n, 10) :data:`BOOKS2` [J]; ``energy`` (n,) ``T + V``
    of the machine [J]; ``trips``: (leg index, Layer, time [s]).
    """

    t: FloatArray
    z: FloatArray
    zd: FloatArray
    tau: FloatArray
    power4: FloatArray
    path_error: FloatArray
    pedal_speed: FloatArray
    powered: NDArray[np.bool_]
    mode: NDArray[np.int_]
    books: FloatArray
    energy: FloatArray
    balance_residual: float
    trips: tuple[tuple[int, Layer, float], ...]
    saturations: int

    @property
    def stop_time(self) -> float:
        return min((t for _i, _l, t in self.trips), default=math.nan)

    def time_to_standstill(self, speed: float) -> float:
        """From the first trip until |theta3'| stays below ``speed`` [s] (NaN, inf)."""
        t0 = self.stop_time
        if math.isnan(t0):
            return math.nan
        moving = np.flatnonzero(np.abs(self.zd[:, 0]) >= speed)
        if moving.size and moving[-1] == self.t.size - 1:
            return math.inf
        return max(0.0, float((self.t[moving[-1] + 1] if moving.size else self.t[0]) - t0))

    def leg_view(self, i: int, p: FloatArray, reference: Any) -> FaultRun:
        """Leg ``i`` as a one-leg :class:`FaultRun` (its angles, torques, user work)."""
        q, qd = leg_angles(self.z, i), leg_rates(self.zd, i)
        th34 = np.column_stack([0.5 * (q[:, 0] + q[:, 1]), 0.5 * (q[:, 0] - q[:, 1])])
        om34 = np.column_stack([self.zd[:, 0], self.zd[:, 1 + i]])
        tau = self.tau[:, 2 * i: 2 * i + 2]
        books = np.zeros((self.t.size, 6))
        books[:, 0], books[:, 2], books[:, 3] = (self.books[:, i], self.books[:, 3 + i],
                                                 self.books[:, 5 + i])
        pw = np.column_stack([tau[:, 0] * om34[:, 0], self.power4[:, i]])
        return FaultRun(self.t, q, qd, th34, om34, dyn.pedal_xz(p, q), self.pedal_speed[:, i],
                        self.path_error[:, i], tau, pw, np.zeros(self.t.size), self.mode,
                        self.powered[:, i], np.zeros(self.t.size), self.energy, books,
                        self.balance_residual, tuple((lay, t) for j, lay, t in self.trips
                                                     if j == i), self.saturations)


@dataclass(frozen=True)
class TwoLegScenario:
    """A two-leg fault scenario (times [s]; ``leg``: 0 left, 1 right, the faulted one).

    ``user_events``: ``(time, leg, user name)`` switches of one leg's force (the names of
    :func:`pedalpath.robot.safety.faults.user_variants`); ``power_loss``: ``(time, leg)`` that
    leg's actuator 4 loses its supply; ``expect_trip``: one of these layers must trip on
    ``leg`` (empty: nothing may trip); ``must_stop``: standstill within the bound;
    ``encoder_counts`` / ``encoder_noise`` [rad]: both legs' encoders quantized and noisy;
    ``dropout``: ``(time, length)`` of a loss of ``leg``'s encoder readings (as the one-leg
    scenarios, :class:`pedalpath.robot.safety.faultcase.Scenario`).
    """

    name: str
    description: str
    duration: float
    leg: int = 1
    user_events: tuple[tuple[float, int, str], ...] = ()
    power_loss: tuple[float, int] | None = None
    expect_trip: tuple[Layer, ...] = ()
    must_stop: bool = False
    encoder_counts: int | None = None
    encoder_noise: float = 0.0
    dropout: tuple[float, float] | None = None
