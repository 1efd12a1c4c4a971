"""Supervisor ratings and trip thresholds derived from nominal probe runs (DeJong sec. 6.2)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from pedalpath.robot.dynamics import model as dyn
from pedalpath.robot.dynamics.control import Theta4Reference
from pedalpath.robot.dynamics.user import UserForce
from pedalpath.robot.mechanism.device import Device
from pedalpath.robot.safety.faultsim import FaultRun
from pedalpath.robot.safety.supervisor_types import SafetyLimits

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


#: USER_STOPPED trips below this fraction of the nominal user's smallest mean power over a
#: whole turn (start-up included).  A user standing on the pedal delivers no net work per
#: turn (a force that depends on the position only is conservative, its work around the
#: closed path is zero); a user pushing 70 % less than the design's user is "stopped".
USER_STOPPED_FRACTION = 0.3
#: Trip margins on the nominal maxima (path error, pedal speed, cadence) [-]: the probes
#: see the nominal user at the fastest and the slowest control loop; a trip needs a
#: departure of 3x (path), 1.5x (speed) and 1.25x (cadence) from anything nominal.
PATH_MARGIN, SPEED_MARGIN, CADENCE_MARGIN = 3.0, 1.5, 1.25
#: Margins of the derived actuator ratings on the nominal run's peaks [-], used only where
#: the design states neither drives nor ratings: torque 1.25 x the nominal peak (actuator 4
#: also at least 1.1 x what the double-force user loads it with), power 2.5 x.  The
#: paper's 470 W and 750 W motors (DeJong sec. 6.2) belong to its machine and are no floor:
#: a design that wants them states them in ``[safety]`` or as drives.
TORQUE_MARGIN, POWER_MARGIN = 1.25, 2.5
#: The ratings :func:`default_limits` derives when the design does not state them.
RATINGS = ("torque_rating_4", "power_rating_4", "torque_rating_3", "power_rating_3")


def supervisor_path_error(run: FaultRun, device: Device,
                          reference: Theta4Reference) -> FloatArray:
    """The supervisor's estimate of the path error along ``run`` [m]: ``|theta4 - f(theta3)|``
    times ``|d pedal / d theta4|`` (what PATH_DEVIATION compares with its threshold).

    The path error of the theta4 = f(theta3) model of DeJong sec. 5.5, as the safety supervisor
    (sec. 3.9) estimates it.

    Parameters
    ----------
    run : FaultRun
        A fault run.
    device : Device
        The mechanism.
    reference : Theta4Reference
        The commanded path.
    """
    p = dyn.pack_device(device)
    J = dyn.pedal_jacobian(p, run.q)
    xt4 = np.hypot(J[:, 0, 0] - J[:, 0, 1], J[:, 1, 0] - J[:, 1, 1])
    e4 = run.theta34[:, 1] - reference.evaluate(run.theta34[:, 0])
    return np.asarray(np.abs(e4) * xt4)


def cycle_powers(run: FaultRun, direction: int) -> FloatArray:
    """The user's mean power over each complete turn of theta3 in ``run`` [W].

    The user's power per cycle, the 300 W of DeJong sec. 6.2.

    Parameters
    ----------
    run : FaultRun
        A fault run.
    direction : int
        Sense of pedalling, +1 or -1.
    """
    from pedalpath.robot.simulation.postprocess import cycles

    starts, _cad, _s, _f = cycles(run.t, run.theta34[:, 0], direction, 1e-3)
    if starts.size < 2:
        return np.zeros(0)
    W = np.interp(starts, run.t, run.books[:, 0])
    return np.asarray(np.diff(W) / np.diff(starts))


def default_limits(case_device: Device, nominal: FaultRun, users: dict[str, UserForce],
                   reference: Theta4Reference, *, probes: tuple[FaultRun, ...] = (),
                   **overrides: float) -> SafetyLimits:
    """Ratings and thresholds derived from the design and its nominal run(s).

    ``nominal`` and ``probes`` are runs of the nominal user from the initial cadence (the
    start-up transient included), at the control rates the scenarios use.
    Ratings (only where the design states neither drives nor ``[safety]`` ratings, which
    come in through ``overrides``; never the paper's motors as a floor): actuator 4 is sized
    for a user pushing twice as hard, torque rating the larger of 1.25 x the nominal peak
    and 1.1 x the largest static torque of the double-force user on 4 along the path, power
    rating 2.5 x the nominal peak (:data:`TORQUE_MARGIN`, :data:`POWER_MARGIN`); actuator 3
    (the controller part): 1.25 x the nominal peak torque (at least 1 N m) and 2.5 x the
    nominal peak power (at least 10 W).  Eddy-current damper ``b_max`` = 8 x the
    nominal damping (``I3/b_max`` = 0.36 s for DeJong's 10 kg m^2 and 3.5 N m s).
    Holding brakes: 2 x (on 3) and 1.5 x (on 4) the largest torque the double-force user
    exerts on that shaft along the path (the brake on 3 also makes the category-0 stop:
    a shorter stop keeps the pedal nearer the path once the phase is locked).
    Trips (:data:`PATH_MARGIN` ...): path deviation at 3 x the largest nominal value of
    the supervisor's own estimate (:func:`supervisor_path_error`, at least 4 mm); pedal
    speed at 1.5 x and cadence at 1.25 x (at least 130 rpm) the nominal peaks; user left
    below the smaller of 20 N and half the nominal user's smallest force; user stopped
    below :data:`USER_STOPPED_FRACTION` of the nominal user's smallest mean power per turn.

    Parameters
    ----------
    case_device : Device
        The device of the case.
    nominal : FaultRun
        The nominal probe run.
    users : dict of str to UserForce
        The scenarios' users (:func:`user_variants`).
    reference : Theta4Reference
        The commanded path.
    probes : tuple of FaultRun
        Further nominal runs at other control rates.
    **overrides : float
        SafetyLimits field -> value (SI), replacing derived values.
    """
    p = dyn.pack_device(case_device)
    th3 = np.linspace(0.0, TWO_PI, 721)
    f = reference.evaluate(th3)
    q = np.stack([th3 + f, th3 - f], axis=-1)
    J = dyn.pedal_jacobian(p, q)
    F = users["double"].evaluate(th3)
    Q = np.einsum("nki,nk->ni", J, F)  # J^T F on theta1, theta2
    t3u, t4u = np.abs(Q[:, 0] + Q[:, 1]), np.abs(Q[:, 0] - Q[:, 1])  # DeJong eq. (2)
    runs = (nominal,) + tuple(probes)
    pk4 = float(np.max(np.abs(nominal.tau34[:, 1])))
    pp4 = float(np.max(np.abs(nominal.power34[:, 1])))
    pk3 = float(np.max(np.abs(nominal.tau34[:, 0])))
    pp3 = float(np.max(np.abs(nominal.power34[:, 0])))
    est = max(float(np.max(supervisor_path_error(r, case_device, reference))) for r in runs)
    speed = max(float(np.max(r.pedal_speed)) for r in runs)
    cad = max(float(np.max(np.abs(r.omega34[:, 0]))) for r in runs)
    fmin = float(np.min(np.linalg.norm(users["nominal"].evaluate(th3), axis=-1)))
    direction = int(overrides.get("direction", 1))
    pcyc = np.concatenate([cycle_powers(r, direction) for r in runs])
    kw: dict[str, float] = {
        "torque_rating_4": max(TORQUE_MARGIN * pk4, 1.1 * float(np.max(t4u))),
        "power_rating_4": max(POWER_MARGIN * pp4, 10.0),
        "torque_rating_3": max(TORQUE_MARGIN * pk3, 1.0),
        "power_rating_3": max(POWER_MARGIN * pp3, 10.0),
        "damping_max": 8.0 * max(case_device.differential.damping, 0.5),
        "hold_torque_3": 2.0 * float(np.max(t3u)),
        "hold_torque_4": 1.5 * float(np.max(t4u)),
        "max_path_error": max(PATH_MARGIN * est, 0.004),
        "max_pedal_speed": SPEED_MARGIN * speed,
        "max_cadence": max(CADENCE_MARGIN * cad, 130.0 * math.pi / 30.0),
        "min_pedal_force": min(20.0, 0.5 * fmin),
        "min_user_power": (USER_STOPPED_FRACTION * float(np.min(pcyc)) if pcyc.size
                           and np.min(pcyc) > 0 else 15.0),
    }
    kw.update(overrides)
    return SafetyLimits(**kw)  # type: ignore[arg-type]
