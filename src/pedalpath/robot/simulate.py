"""Time simulation of the cyclic robot with its path controller and a user (DeJong 2011, sec. 6).

:func:`simulate` integrates ``M(q) q'' + h(q, q') = Q`` (:mod:`pedalpath.robot.dynamics`)
in ``q = (theta1, theta2)`` with the damper ``b`` on 3, the controller of
:mod:`pedalpath.robot.control` on 3-4 and the user force of :mod:`pedalpath.robot.user`
at the pedal, by fixed-step RK4 at ``rate`` (numba; optionally a sampled controller with
zero-order hold and encoder quantization) or adaptively (``scipy.integrate.solve_ivp``,
DOP853).  It returns a :class:`SimulationResult` with the time series of the state, the
torques and powers at 1-4 (DeJong eqs. (2), (6)), the pedal, the path errors, the
energies and the steady-state detection.

Numerical guards: a NaN state, a blow-up (a crank rate beyond ``blowup_speed``) or the
A-frame failing to close (slider separation beyond twice the link length) stops the run
with :class:`~pedalpath.exceptions.SimulationError` and a diagnosis.

References
----------
.. [1] B. P. DeJong, J. E. Colgate, M. A. Peshkin, "A Cyclic Robot for Lower Limb
   Exercise", J. Mech. Des. 133 (2011), doi:10.1115/1.4004648, sec. 6.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pedalpath.exceptions import DesignError, SimulationError
from pedalpath.robot import _dyn_kernels as K
from pedalpath.robot import dynamics as dyn
from pedalpath.robot.control import PathController, Projection, Theta4Reference, controller_torque
from pedalpath.robot.device import Device, tau12_from_tau34
from pedalpath.robot.user import UserForce

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


class PathLike(Protocol):
    """Anything with ``evaluate(u) -> (..., 2)`` [m], periodic in ``u`` with period 1
    (:class:`pedalpath.paths.Path`, :class:`pedalpath.paths.FourierPath`)."""

    def evaluate(self, u: ArrayLike, der: int = 0) -> FloatArray: ...


def polyline_distance(vertices: ArrayLike, points: ArrayLike) -> FloatArray:
    """Distance [m] from each point to the closed polyline through ``vertices``.

    Nearest vertex by a k-d tree, then the exact distance to its two adjacent segments;
    with a few thousand vertices on a smooth path the chord error is below 1e-6 m.
    """
    from scipy.spatial import cKDTree

    V = np.asarray(vertices, dtype=float)
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    n = V.shape[0]
    _, k = cKDTree(V).query(P)
    best = np.full(P.shape[0], np.inf)
    for a, b in ((k - 1) % n, k), (k, (k + 1) % n):
        A, B = V[a], V[b]
        AB = B - A
        t = np.clip(np.sum((P - A) * AB, axis=1) / np.maximum(np.sum(AB * AB, axis=1), 1e-300),
                    0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(A + t[:, None] * AB - P, axis=1))
    return best


@dataclass(frozen=True)
class SimulationResult:
    """Time series of one simulation (all SI; ``n`` samples at ``t``).

    Attributes
    ----------
    t : (n,) [s]
    q, qd : (n, 2)
        Crank angles theta1, theta2 [rad] and rates [rad/s].
    theta34, omega34 : (n, 2)
        Differential angles theta3, theta4 [rad] and rates [rad/s] (DeJong eq. (1)).
    tau34 : (n, 2)
        Torques of the actuators at 3 (damper + controller) and 4 (controller) [N m].
    tau12 : (n, 2)
        The same generalized torques applied at 1 and 2 instead (DeJong eq. (2)) [N m].
    tau_damper : (n,)
        The damper's part of ``tau3``, ``-b theta3'`` [N m].
    power : (n, 4)
        ``P1 .. P4 = tau_i theta_i'`` (DeJong eq. (6)) [W]; positive: actuator to device.
    user_force : (n, 2)
        Pedal force ``(Fx, Fz)`` of the user [N].
    user_power : (n,)
        ``F . v_pedal`` [W].
    pedal, pedal_velocity : (n, 2)
        Pedal position [m] and velocity [m/s].
    error_desired : (n,) or None
        Distance of the pedal from the desired path [m] (None if no path was given).
    error_commanded : (n,)
        Distance of the pedal from the commanded path, the image of
        ``theta4 = f(theta3)`` [m].
    error_theta4 : (n,)
        ``theta4 - f(theta3)`` [rad].
    kinetic_energy, potential_energy : (n,) [J]
    cycle_start : (c + 1,) [s]
        Times at which theta3 completed each whole turn from its start.
    cycle_cadence : (c,) [rad/s]
        Mean theta3 rate of each complete cycle.
    steady : bool
        The last two complete cycles' cadences differ by less than ``steady_tol``.
    steady_cycle : int
        First cycle from which every consecutive change is below ``steady_tol`` (-1: none).
    method : str
    dt : float
        Integration step [s] (RK4) or output spacing (adaptive).
    n_rhs : int
        Right-hand-side evaluations.
    wall_seconds : float
        Integration wall time [s].
    solver : Any
        The raw ``solve_ivp`` result (adaptive) or None.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    theta34: FloatArray
    omega34: FloatArray
    tau34: FloatArray
    tau12: FloatArray
    tau_damper: FloatArray
    power: FloatArray
    user_force: FloatArray
    user_power: FloatArray
    pedal: FloatArray
    pedal_velocity: FloatArray
    error_desired: FloatArray | None
    error_commanded: FloatArray
    error_theta4: FloatArray
    kinetic_energy: FloatArray
    potential_energy: FloatArray
    cycle_start: FloatArray
    cycle_cadence: FloatArray
    steady: bool
    steady_cycle: int
    method: str
    dt: float
    n_rhs: int
    wall_seconds: float
    solver: Any = None

    @property
    def simulated_seconds(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def cadence(self) -> float:
        """Mean |theta3 rate| over the last complete cycle [rad/s] (whole run if none)."""
        if self.cycle_cadence.size:
            return float(self.cycle_cadence[-1])
        return float(abs(np.mean(self.omega34[:, 0])))

    def window(self, cycles: int = 2) -> slice:
        """Index slice of the last ``cycles`` complete cycles (fewer if the run is short)."""
        nc = self.cycle_cadence.size
        if nc == 0:
            return slice(0, self.t.size)
        c = max(1, min(cycles, nc))
        t0, t1 = self.cycle_start[nc - c], self.cycle_start[nc]
        i0 = int(np.searchsorted(self.t, t0, side="left"))
        i1 = int(np.searchsorted(self.t, t1, side="right"))
        return slice(i0, max(i1, i0 + 2))


def _ctl_vector(controller: PathController, user_on: bool, blowup: float) -> FloatArray:
    return np.array([controller.projection.code, controller.stiffness, controller.damping,
                     1.0 if user_on else 0.0, 1.0 if controller.enabled else 0.0, blowup])


def _diagnose(status: int, k: int, t: float, x: FloatArray, p: FloatArray,
              controller: PathController, reference: Theta4Reference) -> str:
    th3, th4 = 0.5 * (x[0] + x[1]), 0.5 * (x[0] - x[1])
    err = math.degrees(th4 - float(reference.evaluate(th3)))
    sep = float(dyn.slider_separation(p, x[:2]))
    where = (f"at t = {t:.4f} s (step {k}): theta3 = {math.degrees(th3):.1f} deg, "
             f"phase theta1 - theta2 = {math.degrees(2 * th4):.1f} deg "
             f"({err:+.2f} deg from the commanded theta4), slider separation {sep:.4f} m "
             f"(A-frame limit {2 * p[dyn.P_A]:.4f} m)")
    if not controller.enabled:
        hint = ("the controller is off, so the phase drifted freely (DESIGN.md: into the "
                "unreachable region within ~0.3 s)")
    elif status == K.NO_CLOSURE:
        hint = "the controller could not hold the path: raise the stiffness K or the damping B"
    else:
        hint = ("the step is too long for the gains: lower the D gain B (RK4 stability: "
                "B dt / m4 < 2.8) or K, or raise the rate")
    if status == K.NO_CLOSURE:
        return f"the A-frame cannot close {where}; {hint}"
    if status == K.BLOWUP:
        return f"blow-up (crank rate beyond the limit) {where}; {hint}"
    return f"the state became NaN {where}; {hint}"


def _cycles(t: FloatArray, th3: FloatArray, direction: int,
            tol: float) -> tuple[FloatArray, FloatArray, bool, int]:
    prog = direction * (th3 - th3[0]) / TWO_PI
    n = int(np.floor(prog[-1] + 1e-12))
    starts = [float(t[0])]
    for c in range(1, n + 1):
        i = int(np.searchsorted(prog, c))  # prog is monotonic in normal operation
        i = min(max(i, 1), t.size - 1)
        f = (c - prog[i - 1]) / (prog[i] - prog[i - 1]) if prog[i] != prog[i - 1] else 0.0
        starts.append(float(t[i - 1] + f * (t[i] - t[i - 1])))
    st = np.asarray(starts)
    cad = TWO_PI / np.diff(st) if st.size > 1 else np.zeros(0)
    rel = np.abs(np.diff(cad)) / cad[1:] if cad.size > 1 else np.zeros(0)
    steady = bool(rel.size and rel[-1] < tol)
    first = -1
    if steady:
        bad = np.flatnonzero(rel >= tol)
        first = int(bad[-1] + 2) if bad.size else 1
    return st, cad, steady, first


def commanded_path_error(p: FloatArray, reference: Theta4Reference, theta3: ArrayLike,
                         pedal: ArrayLike, iterations: int = 4) -> FloatArray:
    """Distance of ``pedal`` from the image of ``theta4 = f(theta3)`` [m].

    Gauss-Newton on the path parameter from the current theta3 (the closest point is
    close to it): minimizes ``|x(t, f(t)) - pedal|`` over ``t``.
    """
    t = np.array(theta3, dtype=float)
    P = np.asarray(pedal, dtype=float)
    for _ in range(iterations):
        f, fp = reference.evaluate(t), reference.derivative(t, 1)
        q = np.stack([t + f, t - f], axis=-1)  # theta12 from theta34, DeJong eq. (1)
        x = dyn.pedal_xz(p, q)
        J = dyn.pedal_jacobian(p, q)
        tan = J[..., :, 0] * (1.0 + fp)[..., None] + J[..., :, 1] * (1.0 - fp)[..., None]
        g = np.sum((x - P) * tan, axis=-1)
        t = t - g / np.maximum(np.sum(tan * tan, axis=-1), 1e-300)
    f = reference.evaluate(t)
    x = dyn.pedal_xz(p, np.stack([t + f, t - f], axis=-1))
    return np.asarray(np.linalg.norm(x - P, axis=-1))


def simulate(
    device: Device,
    reference: Theta4Reference,
    user: UserForce,
    controller: PathController,
    *,
    cycles: float = 15.0,
    duration: float | None = None,
    rate: float = 1000.0,
    method: Literal["rk4", "adaptive"] = "rk4",
    initial_cadence: float = 9.42,
    theta3_start: float = 0.0,
    direction: int = 1,
    desired_path: PathLike | None = None,
    gravity: float = dyn.GRAVITY,
    steady_tol: float = 1e-3,
    blowup_speed: float = 200.0,
    rtol: float = 1e-9,
    atol: float = 1e-9,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the device, controller and user from a state on the commanded path.

    Parameters
    ----------
    device : Device
        The mechanism (its differential holds I3, b, I4).
    reference : Theta4Reference
        Commanded path ``theta4 = f(theta3)`` [rad].
    user : UserForce
        Pedal force as a Fourier series in theta3 (``UserForce.zero()``: no user).
    controller : PathController
        Gains, projection and sampling of the path controller.
    cycles : float
        Length of the run in cycles at ``initial_cadence`` (ignored if ``duration``).
    duration : float, optional
        Length of the run [s].
    rate : float
        RK4 steps per second [Hz] (adaptive: output samples per second).
    method : {"rk4", "adaptive"}
        Fixed-step RK4 (numba) or scipy's DOP853 with ``rtol``/``atol``.
    initial_cadence : float
        Initial |theta3 rate| [rad/s] (9.42 = 90 rpm).
    theta3_start : float
        Initial theta3 [rad]; theta4 starts on the commanded path.
    direction : {+1, -1}
        Sense of rotation of the cranks (``JointPath.direction``).
    desired_path : PathLike, optional
        The desired pedal path (``evaluate(u)``, period 1), for the path error against it.
    gravity : float
        [m/s^2] (0 switches gravity off).
    steady_tol : float
        Relative change of the per-cycle cadence that counts as steady [-].
    blowup_speed : float
        Largest crank rate before the run is declared blown up [rad/s].
    rtol, atol : float
        Tolerances of the adaptive method.
    progress : callable, optional
        Called with the completed fraction (0..1) during the run.

    Returns
    -------
    SimulationResult

    Raises
    ------
    DesignError
        On bad arguments.
    SimulationError
        On NaN, blow-up or an A-frame that cannot close, with a diagnosis.
    """
    device.validate()
    if method not in ("rk4", "adaptive"):
        raise DesignError(f"simulation.method: {method!r}; expected 'rk4' or 'adaptive'",
                          field="simulation.method")
    if direction not in (1, -1):
        raise DesignError(f"direction: {direction!r}; expected +1 or -1", field="direction")
    for name, v in (("rate", rate), ("initial_cadence", initial_cadence),
                    ("blowup_speed", blowup_speed)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise DesignError(f"simulation.{name}: {v!r}; expected a finite positive number",
                              field=f"simulation.{name}")
    if duration is None:
        if not (math.isfinite(cycles) and cycles > 0):
            raise DesignError(f"simulation.cycles: {cycles!r}; expected a positive number",
                              field="simulation.cycles")
        duration = cycles * TWO_PI / initial_cadence
    if not (math.isfinite(duration) and duration > 0):
        raise DesignError(f"simulation.duration: {duration!r}; expected a positive time [s]",
                          field="simulation.duration")
    dt = 1.0 / rate
    n_steps = max(1, int(round(duration * rate)))
    p = dyn.pack_device(device, gravity)
    ref = reference.packed()
    usr = np.ascontiguousarray(user.coefficients, dtype=float)
    user_on = bool(np.any(usr != 0.0))
    ctl = _ctl_vector(controller, user_on, blowup_speed)
    w3 = direction * initial_cadence
    f0 = float(reference.evaluate(theta3_start))
    w4 = float(reference.derivative(theta3_start, 1)) * w3
    x0 = np.array([theta3_start + f0, theta3_start - f0, w3 + w4, w3 - w4])  # eq. (1)

    wall0 = time.perf_counter()
    solver = None
    if method == "rk4":
        sub = 0
        if controller.sample_rate is not None:
            sub = max(1, int(round(rate / controller.sample_rate)))
        states = np.empty((n_steps + 1, 4))
        torques = np.empty((n_steps + 1, 2))
        x = x0.copy()
        chunks = 1 if progress is None else 50
        edges = np.linspace(0, n_steps, chunks + 1).astype(int)
        if sub:
            edges = (edges // sub) * sub
            edges[-1] = n_steps
        mem = np.array([x0[0] - x0[2] * dt * max(sub, 1), x0[1] - x0[3] * dt * max(sub, 1),
                        0.0, 0.0])
        q0 = controller.quantum
        mem[:2] = [K._quantize(mem[0], q0), K._quantize(mem[1], q0)]
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if b <= a:
                continue
            status, k = K.run_rk4(p, ctl, ref, usr, x, dt, int(b - a), sub, q0, mem,
                                  states[a:], torques[a:])
            if status != K.OK:
                kk = a + k
                raise SimulationError(_diagnose(status, kk, kk * dt, states[max(kk - 1, 0)],
                                                p, controller, reference))
            x = states[b].copy()
            if progress is not None:
                progress(b / n_steps)
        n_rhs = 4 * n_steps
        t = np.arange(n_steps + 1, dtype=np.float64) * dt
    else:
        if controller.sample_rate is not None or controller.encoder_counts is not None:
            raise DesignError("controller.sample_rate: a sampled controller needs method "
                              "'rk4'; expected no sample_rate/encoder_counts with 'adaptive'",
                              field="controller.sample_rate")
        from scipy.integrate import solve_ivp

        t = np.arange(n_steps + 1, dtype=np.float64) * dt
        sol = solve_ivp(lambda _t, y: K.rhs_vector(p, ctl, ref, usr, y), (0.0, t[-1]), x0,
                        method="DOP853", t_eval=t, rtol=rtol, atol=atol)
        solver = sol
        states = np.asarray(sol.y.T, dtype=np.float64).copy()
        n_rhs = int(sol.nfev)
        if not sol.success or states.shape[0] != t.size or not np.all(np.isfinite(states)):
            good = np.all(np.isfinite(states), axis=1)
            kk = int(np.argmin(good)) if not good.all() else states.shape[0] - 1
            st = K.NO_CLOSURE if not sol.success else K.NAN
            raise SimulationError(_diagnose(st, kk, float(t[min(kk, t.size - 1)]),
                                            states[max(kk - 1, 0)], p, controller, reference)
                                  + f" (solver: {sol.message})")
        if np.max(np.abs(states[:, 2:])) > blowup_speed:
            kk = int(np.argmax(np.max(np.abs(states[:, 2:]), axis=1) > blowup_speed))
            raise SimulationError(_diagnose(K.BLOWUP, kk, float(t[kk]), states[kk], p,
                                            controller, reference))
        torques = np.empty((t.size, 2))
        if progress is not None:
            progress(1.0)
    wall = time.perf_counter() - wall0
    return _assemble(p, device, reference, user, controller, t, states, torques, method, dt,
                     n_rhs, wall, solver, direction, desired_path, steady_tol)


def _assemble(p: FloatArray, device: Device, reference: Theta4Reference, user: UserForce,
              controller: PathController, t: FloatArray, states: FloatArray,
              torques: FloatArray, method: str, dt: float, n_rhs: int, wall: float,
              solver: Any, direction: int, desired_path: PathLike | None,
              steady_tol: float) -> SimulationResult:
    q, qd = states[:, :2], states[:, 2:]
    th34 = np.column_stack([0.5 * (q[:, 0] + q[:, 1]), 0.5 * (q[:, 0] - q[:, 1])])  # eq. (1)
    om34 = np.column_stack([0.5 * (qd[:, 0] + qd[:, 1]), 0.5 * (qd[:, 0] - qd[:, 1])])
    cont = controller_torque(controller, reference, th34[:, 0], th34[:, 1], om34[:, 0],
                             om34[:, 1])
    ctrl = np.column_stack(cont)
    if method == "rk4" and controller.sample_rate is not None:
        ctrl[:-1] = torques[:-1]  # held torques in force during each step
        ctrl[-1] = torques[-2]
    tau_d = -device.differential.damping * om34[:, 0]  # damper on 3
    tau34 = ctrl + np.column_stack([tau_d, np.zeros_like(tau_d)])
    t1, t2 = tau12_from_tau34(tau34[:, 0], tau34[:, 1])  # DeJong eq. (2)
    tau12 = np.column_stack([t1, t2])
    power = np.column_stack([tau12 * qd, tau34 * om34])  # DeJong eq. (6)
    pedal = dyn.pedal_xz(p, q)
    J = dyn.pedal_jacobian(p, q)
    v = np.einsum("nij,nj->ni", J, qd)  # pedal velocity from the forward Jacobian
    F = user.evaluate(th34[:, 0]) if np.any(user.coefficients) else np.zeros_like(v)
    err_d = None
    if desired_path is not None:
        dense = np.asarray(desired_path.evaluate(np.arange(8192) / 8192.0), dtype=float)
        err_d = polyline_distance(dense, pedal)
    err_c = commanded_path_error(p, reference, th34[:, 0], pedal)
    e4 = th34[:, 1] - reference.evaluate(th34[:, 0])
    T = dyn.kinetic_energy(p, q, qd)
    V = dyn.potential_energy(p, q)
    cs, cad, steady, first = _cycles(t, th34[:, 0], direction, steady_tol)
    return SimulationResult(t, q, qd, th34, om34, tau34, tau12, tau_d, power, F,
                            np.sum(F * v, axis=1), pedal, v, err_d, err_c, e4, T, V, cs, cad,
                            steady, first, method, dt, n_rhs, wall, solver)


def path_spring_energy(controller: PathController, reference: Theta4Reference,
                       theta34: ArrayLike) -> FloatArray:
    """Potential ``K/2 (theta4 - f(theta3))^2`` [J] of the GRADIENT projection (energy checks)."""
    if controller.projection is not Projection.GRADIENT:
        raise DesignError("controller.projection: energy of a path spring needs 'gradient'; "
                          f"got {controller.projection.value!r}", field="controller.projection")
    th = np.asarray(theta34, dtype=float)
    e = th[..., 1] - reference.evaluate(th[..., 0])
    return 0.5 * controller.stiffness * e * e


def feasibility_case(
    *,
    link_length: float = 0.70,
    axes: tuple[float, float] = (0.25, 0.11),
    center_z: float = 0.50,
    masses: bool = True,
    flywheel_inertia: float = 10.0,
    damping: float = 3.5,
    order: int = 3,
    n: int = 720,
) -> tuple[Device, Any, Theta4Reference, Any]:
    """The DESIGN.md feasibility-study device built in code (no design file needed).

    A plain A-frame (``link_length``), in-line slider-cranks on a common axis at the rail
    height, each sized from its slider's range along an ellipse of semi-axes ``axes``
    centred ``center_z`` above the rail (radius = half range, rod = mid-range position),
    so the path touches all four singularity boundaries (DeJong sec. 5.4.1).  Link masses
    (``masses=True``) are those of ``examples/dejong_section6.toml``.

    Returns
    -------
    (device, joint_path, reference, path)
        The device, the :class:`~pedalpath.robot.kinematics.JointPath` of the ellipse,
        its ``order``-harmonic theta4 reference and the :class:`~pedalpath.paths.Path`.
    """
    from pedalpath.paths import ellipse
    from pedalpath.robot.device import CrankArm, Differential, Pantograph
    from pedalpath.robot.kinematics import inverse_path, slider_profile

    path = ellipse(center=(0.0, center_z), axes=axes, n=200)
    pg = Pantograph(link_length, 1.0, 0.0, None, 1.5 if masses else 0.0,
                    1.5 * link_length**2 / 12 if masses else 0.0, 2.0 if masses else 0.0)
    probe = Device(CrankArm(0.1, 10.0), CrankArm(0.1, 10.0), pg)
    prof = slider_profile(probe, path, n)
    lo, hi = prof.extreme_d[:, 0], prof.extreme_d[:, 1]
    # place the common crank axis behind slider 1's range (the slider lies on +x)
    px = float(lo[0] - 0.6)
    cranks = []
    for i in range(2):
        r = 0.5 * (hi[i] - lo[i])
        L = 0.5 * (hi[i] + lo[i]) - px
        mc, mr = (2.0, 1.5) if masses else (0.0, 0.0)
        cranks.append(CrankArm(r, L, (px, 0.0), 1, mc, mr, 1.0 if masses else 0.0,
                               mc * r * r / 12, mr * L * L / 12))
    dev = Device(cranks[0], cranks[1], pg,
                 Differential(flywheel_inertia, damping, 0.05 if masses else 0.0,
                              0.02 if masses else 0.0), 0.0).validate()
    jp = inverse_path(dev, path, n)
    ref = Theta4Reference.fit(jp.theta3, jp.theta4, order)
    return dev, jp, ref, path


def state_derivative(p: FloatArray, controller: PathController, reference: Theta4Reference,
                     user: UserForce, x: ArrayLike) -> FloatArray:
    """Plain-numpy right-hand side ``x' = (q', q'')`` of the closed loop (continuous control).

    The same model as the numba kernel (a reference implementation for tests and the
    benchmark baseline), vectorized over states ``x = (theta1, theta2, theta1', theta2')``
    of shape ``(..., 4)``.
    """
    X = np.asarray(x, dtype=float)
    q, qd = X[..., :2], X[..., 2:]
    th3, th4 = 0.5 * (q[..., 0] + q[..., 1]), 0.5 * (q[..., 0] - q[..., 1])  # eq. (1)
    w3, w4 = 0.5 * (qd[..., 0] + qd[..., 1]), 0.5 * (qd[..., 0] - qd[..., 1])
    c3, c4 = controller_torque(controller, reference, th3, th4, w3, w4)
    tau3 = c3 - p[dyn.P_B] * w3  # damper on 3
    t1, t2 = tau12_from_tau34(tau3, c4)  # DeJong eq. (2)
    Q = np.stack([t1, t2], axis=-1)
    if np.any(user.coefficients):
        J = dyn.pedal_jacobian(p, q)
        Q = Q + np.einsum("...ji,...j->...i", J, user.evaluate(th3))  # J_p^T F
    return np.concatenate([qd, dyn.forward_dynamics(p, q, qd, Q)], axis=-1)


def simulate_batch(cases: Sequence[Mapping[str, Any]], workers: int | None = None
                   ) -> list[SimulationResult]:
    """Run many simulations (a sweep) in threads; the RK4 kernel releases the GIL.

    Parameters
    ----------
    cases : sequence of mappings
        Keyword arguments of :func:`simulate` for each run (``device``, ``reference``,
        ``user``, ``controller`` and any options).
    workers : int, optional
        Threads (default: ``os.cpu_count()``).

    Returns
    -------
    list of SimulationResult
        In the order of ``cases``; the first failing run's exception is raised.
    """
    import os
    from concurrent.futures import ThreadPoolExecutor

    n = workers if workers is not None else (os.cpu_count() or 1)
    if not (isinstance(n, int) and n >= 1):
        raise DesignError(f"workers: {workers!r}; expected a positive integer", field="workers")
    with ThreadPoolExecutor(max_workers=n) as ex:
        futures = [ex.submit(lambda kw: simulate(**kw), dict(c)) for c in cases]
        return [f.result() for f in futures]
