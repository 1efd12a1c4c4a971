"""Numba kernels of the workout programmes and the DC energy bus: RK4 with books and clamps.

The plant is the model of :mod:`pedalpath.robot.dynamics.model` (DeJong 2011, sec. 6.1), reused
through the compiled :func:`pedalpath.robot.dynamics._kernels.accel`, ``pedal_jac``, ``series``
and ``control`` (the path controller of DeJong eq. (5), continuous, as in
:func:`pedalpath.robot.simulation.simulate.simulate`).  This module adds, inside every RK4 stage,

* the workout's brake on 3, ``tau_b = -b_cmd theta3'`` (``b_cmd >= 0``: a passive element
  that only takes power, DeJong sec. 4.2), and an assist torque ``tau_a`` on 3;
* a user-force gain (the segment's effort);
* the drives on the DC bus (:func:`drive`) and their losses;

and integrates the powers with the RK4 weights of the state (the *books*), so that the
works balance ``Delta(T + V)`` to the integration accuracy.  The capacitor energy
``E_c = C V^2 / 2`` is a state: ``E_c' = -(P_bus,A + P_bus,B + P_aux)``, integrated with
the same weights; after each step a brake chopper burns what would lift the bus above
``v_max`` and the wall supply adds what would let it fall below ``v_min`` (ideal
regulators: the chopper runs only when the bus would exceed ``v_max``).

Packed inputs (float64):

* ``cmd`` (3,): ``[b_cmd, tau_assist, user_gain]``, held over a step (zero-order hold);
* ``el`` (:data:`N_EL`,): ``[on, layout (0: drives on 3-4, 1: on 1-2), regenerative,
  aux_w, drive A (7), drive B (7)]``, each drive ``[gear_ratio, gear_eff, k_t, R,
  viscous, coulomb, drive_eff]``;
* ``wk`` (:data:`N_WK`,): the segment ``[mode, b, target, kp, ki, t_max, p_max, b_min,
  direction, theta3_0]`` (target: power [W] or cadence [rad/s]; theta3_0: the session's
  start, from which whole cycles are counted);
* ``mem`` (:data:`N_MEM`,): controller memory carried across segments.

Books ``books`` (:data:`N_BOOKS`,) [J]: see :data:`BOOKS`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pedalpath.robot.dynamics._kernels import accel, control, pedal_jac, series
from pedalpath.robot.dynamics.model import P_A

OK, NAN, NO_CLOSURE, BLOWUP = 0, 1, 2, 3
#: Names of the books (integrated powers) [J], in kernel order.
BOOKS = ("user", "brake", "assist", "control3", "control4", "bus_a", "bus_b", "gear",
         "friction", "copper", "drive", "brake_heat", "auxiliary", "regenerated")
N_BOOKS = 14
#: ``cmd`` layout: the brake setting b_cmd on 3 [N m s/rad], the assist torque on 3 [N m], the
#: user-force gain (the segment's effort).
CMD_BRAKE, CMD_ASSIST, CMD_USER_GAIN = 0, 1, 2
N_CMD = 3
N_EL = 18
N_WK = 10
#: ``mem``: [integral, user torque estimate, cadence set point, cycles done, user work at
#: the last cycle, E_c, set-point correction, step of the last cycle end (local), net
#: torque estimate (user + controller on 3), controller-3 work at the last cycle]
N_MEM = 10
MODE_DAMPING, MODE_POWER, MODE_ISOKINETIC, MODE_ASSIST = 0, 1, 2, 3
TWO_PI = 2.0 * math.pi


@njit(cache=True, error_model="numpy")
def drive(tau, w, el, off):  # type: ignore[no-untyped-def]
    """Bus power and losses of one drive delivering joint torque ``tau`` at joint speed ``w``.

    The joint power of DeJong 2011 eq. (6), ``P = tau w``, carried to the bus (the drive
    model is beyond the paper).  Motor speed ``w_m = n w``; gear: ``P_g = tau w / eta_g``
    when the joint is driven (``tau w >= 0``), ``eta_g tau w`` when it drives the motor;
    friction at the motor shaft ``T_f = c_v w_m + T_c sgn(w_m)`` is compensated by the
    drive (the joint sees exactly ``tau``); current ``I = (T_g + T_f)/k_t``; terminal power
    ``P_e = (T_g + T_f) w_m + I^2 R``; bus ``P_e / eta_d`` (motoring) or ``eta_d P_e``.
    Returns ``(P_bus, gear, friction, copper, drive)`` [W], the losses all >= 0, each from
    its own formula and not as a difference of the chain above, so that the electrical
    books (:func:`pedalpath.robot.workout.bus.electrical_books`) test the chain:
    gear ``(1/eta_g - 1) tau w`` or ``(1 - eta_g)(-tau w)``; friction
    ``c_v w_m^2 + T_c |w_m|``; copper ``I^2 R``; inverter ``(1/eta_d - 1) P_t`` or
    ``(1 - eta_d)(-P_t)`` on the winding's terminal power ``P_t = k_t w_m I + I^2 R``
    (back EMF times current plus copper).
    """
    n = el[off]
    eg = el[off + 1]
    kt = el[off + 2]
    R = el[off + 3]
    cv = el[off + 4]
    tc = el[off + 5]
    ed = el[off + 6]
    pout = tau * w
    wm = n * w
    if pout >= 0.0:
        tg = tau / (n * eg)
    else:
        tg = tau * eg / n
    tf = cv * wm
    if wm > 0.0:
        tf += tc
    elif wm < 0.0:
        tf -= tc
    te = tg + tf
    cur = te / kt
    cu = cur * cur * R
    pe = te * wm + cu
    if pe >= 0.0:
        pbus = pe / ed
    else:
        pbus = pe * ed
    # the losses, each from its own formula (docstring)
    gear = pout * (1.0 / eg - 1.0) if pout >= 0.0 else -pout * (1.0 - eg)
    fric = cv * wm * wm + tc * abs(wm)
    pt = kt * wm * cur + cu
    inv = pt * (1.0 / ed - 1.0) if pe >= 0.0 else -pt * (1.0 - ed)
    return pbus, gear, fric, cu, inv


@njit(cache=True, error_model="numpy")
def stage(p, ctl, ref, usr, t1, t2, w1, w2, cmd, el, pw):  # type: ignore[no-untyped-def]
    """Accelerations ``(a1, a2, separation)`` at one state; ``pw`` receives the powers."""
    th3 = 0.5 * (t1 + t2)  # DeJong 2011, eq. (1)
    th4 = 0.5 * (t1 - t2)
    w3 = 0.5 * (w1 + w2)
    w4 = 0.5 * (w1 - w2)
    f, fp, fx, fz = series(ref, usr, th3)
    g = cmd[CMD_USER_GAIN]
    fx *= g
    fz *= g
    c3 = 0.0
    c4 = 0.0
    if ctl[4] != 0.0:
        c3, c4 = control(ctl, f, fp, th4, w3, w4)  # DeJong eq. (5), projected
    tb = -cmd[CMD_BRAKE] * w3  # the brake on 3: b_cmd >= 0, passive
    ta = cmd[CMD_ASSIST]
    tau3 = c3 + tb + ta
    tau4 = c4
    q1 = 0.5 * (tau3 + tau4)  # DeJong eq. (2), inverted
    q2 = 0.5 * (tau3 - tau4)
    a1, a2, sep = accel(p, t1, t2, w1, w2, q1, q2, fx, fz)  # J_p^T F added inside
    j11, j12, j21, j22 = pedal_jac(p, t1, t2)
    pw[0] = fx * (j11 * w1 + j12 * w2) + fz * (j21 * w1 + j22 * w2)  # user F . v
    pw[1] = tb * w3
    pw[2] = ta * w3
    pw[3] = c3 * w3  # DeJong eq. (6)
    pw[4] = c4 * w4
    for i in range(5, N_BOOKS):
        pw[i] = 0.0
    if el[0] != 0.0:
        act3 = c3 + ta
        if el[2] != 0.0:
            act3 += tb  # regenerative: the machine on 3 implements b w as a generator
        else:
            pw[11] = -tb * w3  # passive brake: heat
        if el[1] == 0.0:
            pa, ga, fa, ca, da = drive(act3, w3, el, 4)
            pb, gb, fb, cb, db = drive(c4, w4, el, 11)
        else:
            pa, ga, fa, ca, da = drive(0.5 * (act3 + c4), w1, el, 4)  # DeJong eq. (2)
            pb, gb, fb, cb, db = drive(0.5 * (act3 - c4), w2, el, 11)
        pw[5] = pa
        pw[6] = pb
        pw[7] = ga + gb
        pw[8] = fa + fb
        pw[9] = ca + cb
        pw[10] = da + db
        pw[12] = el[3]
        pw[13] = max(-pa, 0.0) + max(-pb, 0.0)  # fed into the bus by a generating drive
    else:
        pw[11] = -tb * w3
    return a1, a2, sep


@njit(cache=True, error_model="numpy")
def _command(wk, mem, cmd, th3, w3, dt):  # type: ignore[no-untyped-def]
    """The workout controller at one sample: updates ``cmd`` (b_cmd, tau_assist)."""
    mode = wk[0]
    d = wk[8]
    s = d * w3  # forward cadence [rad/s]
    tmax = wk[5]
    cmd[CMD_ASSIST] = 0.0
    if mode == MODE_DAMPING:
        cmd[CMD_BRAKE] = wk[1]
    elif mode == MODE_POWER:
        # cadence servo at w_t = c P / T_u (T_u: the user's measured mean torque on 3, c:
        # a slow correction), the feed-forward T_net / w_t balancing the net mean torque
        wt = mem[2]
        bff = mem[8] / wt if wt > 0.0 else 0.0  # balances the net torque at w_t
        tq = bff * s + wk[3] * (s - wt)
        tq = min(max(tq, 0.0), tmax)
        cmd[CMD_BRAKE] = wk[7] + (tq / s if s > 0.1 else bff)
    elif mode == MODE_ISOKINETIC:
        e = s - wk[2]
        mem[0] = min(max(mem[0] + wk[4] * e * dt, 0.0), tmax)  # clamped integral
        tq = min(max(wk[3] * e + mem[0], 0.0), tmax)
        cmd[CMD_BRAKE] = wk[7] + (tq / s if s > 0.1 else 0.0)
    else:
        cmd[CMD_BRAKE] = wk[1]
        e = wk[2] - s
        mem[0] = min(max(mem[0] + wk[4] * e * dt, 0.0), tmax)
        lim = tmax
        if s > 0.0 and wk[6] / s < lim:
            lim = wk[6] / s  # max_assist_w
        tq = min(max(wk[3] * e + mem[0], 0.0), lim)
        cmd[CMD_ASSIST] = d * tq


@njit(cache=True, error_model="numpy")
def _bus_step(mem, de, e_min, e_max, wall, eta_w, books_w):  # type: ignore[no-untyped-def]
    """Capacitor energy update with the chopper and the wall clamps; ``books_w`` (5,):
    chopper, wall to bus, wall-supply loss [J], lowest and highest capacitor energy [J]."""
    e = mem[5] + de
    if e > e_max:
        books_w[0] += e - e_max  # chopper heat
        e = e_max
    elif e < e_min and wall:
        books_w[1] += e_min - e  # delivered by the wall supply to the bus
        books_w[2] += (e_min - e) * (1.0 / eta_w - 1.0)  # its own loss
        e = e_min
    mem[5] = e
    if e < books_w[3]:
        books_w[3] = e
    if e > books_w[4]:
        books_w[4] = e


@njit(cache=True, error_model="numpy")
def pcad(mem, k, dt):  # type: ignore[no-untyped-def]
    """Mean cadence of the cycle that ends at step ``k`` [rad/s]."""
    return TWO_PI / ((k + 1 - mem[7]) * dt)


@njit(cache=True, error_model="numpy", nogil=True)
def run_segment(p, ctl, ref, usr, x, dt, n, cmd, el, wk, mem, bus, books, books_w, dec,
                out, cyc, pnet):  # type: ignore[no-untyped-def]
    """``n`` RK4 steps of ``dt`` [s] of one workout segment from ``x`` (updated in place).

    ``bus`` = ``[e_min, e_max, wall_on, eta_wall]`` (energies [J]); ``books`` and
    ``books_w`` (chopper, wall to bus, wall loss) are cumulative [J].  Every ``dec`` steps
    a row ``[t_step, theta3, theta3', b_cmd, tau_a, E_c, W_user, W_brake, W_assist]``
    goes to ``out`` (row 0 is the state at entry); ``cyc`` receives rows
    ``[step, W_user, E_c]`` at each completed theta3 cycle (``mem[3]`` counts them);
    ``pnet[k]`` the mean net power into the capacitor over step ``k`` [W].
    Returns (status, steps done, output rows, cycle rows).
    """
    pa = np.empty(N_BOOKS)
    pb = np.empty(N_BOOKS)
    pc = np.empty(N_BOOKS)
    pd = np.empty(N_BOOKS)
    h = 0.5 * dt
    t1 = x[0]
    t2 = x[1]
    w1 = x[2]
    w2 = x[3]
    nrow = 0
    ncyc = 0
    for k in range(n):
        th3 = 0.5 * (t1 + t2)
        w3 = 0.5 * (w1 + w2)
        _command(wk, mem, cmd, th3, w3, dt)
        if k % dec == 0 and nrow < out.shape[0]:
            out[nrow, 0] = k
            out[nrow, 1] = th3
            out[nrow, 2] = w3
            out[nrow, 3] = cmd[CMD_BRAKE]
            out[nrow, 4] = cmd[CMD_ASSIST]
            out[nrow, 5] = mem[5]
            out[nrow, 6] = books[0]
            out[nrow, 7] = books[1]
            out[nrow, 8] = books[2]
            nrow += 1
        ka1, ka2, sa = stage(p, ctl, ref, usr, t1, t2, w1, w2, cmd, el, pa)
        bw1 = w1 + h * ka1
        bw2 = w2 + h * ka2
        kb1, kb2, sb = stage(p, ctl, ref, usr, t1 + h * w1, t2 + h * w2, bw1, bw2, cmd, el,
                             pb)
        cw1 = w1 + h * kb1
        cw2 = w2 + h * kb2
        kc1, kc2, sc = stage(p, ctl, ref, usr, t1 + h * bw1, t2 + h * bw2, cw1, cw2, cmd,
                             el, pc)
        dw1 = w1 + dt * kc1
        dw2 = w2 + dt * kc2
        kd1, kd2, sd = stage(p, ctl, ref, usr, t1 + dt * cw1, t2 + dt * cw2, dw1, dw2, cmd,
                             el, pd)
        # classical RK4 on (theta, omega), the same arithmetic as dynamics._kernels.run_rk4
        t1 = t1 + dt / 6.0 * (w1 + 2.0 * bw1 + 2.0 * cw1 + dw1)
        t2 = t2 + dt / 6.0 * (w2 + 2.0 * bw2 + 2.0 * cw2 + dw2)
        w1 = w1 + dt / 6.0 * (ka1 + 2.0 * kb1 + 2.0 * kc1 + kd1)
        w2 = w2 + dt / 6.0 * (ka2 + 2.0 * kb2 + 2.0 * kc2 + kd2)
        if not (math.isfinite(t1) and math.isfinite(t2) and math.isfinite(w1)
                and math.isfinite(w2)):
            x[0] = t1
            x[1] = t2
            x[2] = w1
            x[3] = w2
            smax = max(abs(sa), abs(sb), abs(sc), abs(sd))
            if not smax < 2.0 * p[P_A]:
                return NO_CLOSURE, k, nrow, ncyc
            return NAN, k, nrow, ncyc
        de = 0.0
        for i in range(N_BOOKS):  # the works, with the same RK4 weights as the state
            e = dt / 6.0 * (pa[i] + 2.0 * pb[i] + 2.0 * pc[i] + pd[i])
            books[i] += e
            if i == 5 or i == 6 or i == 12:
                de -= e
        if el[0] != 0.0:
            _bus_step(mem, de, bus[0], bus[1], bus[2] != 0.0, bus[3], books_w)
        pnet[k] = de / dt
        # cycle detection: theta3 progress in whole turns from the session start
        prog = wk[8] * (0.5 * (t1 + t2) - wk[9]) / TWO_PI
        if prog >= mem[3] + 1.0:
            mem[3] += 1.0
            wcyc = books[0] - mem[4]
            mem[4] = books[0]
            if ncyc < cyc.shape[0]:
                cyc[ncyc, 0] = k + 1
                cyc[ncyc, 1] = books[0]
                cyc[ncyc, 2] = mem[5]
                ncyc += 1
            tu = wcyc / TWO_PI  # the user's mean torque on 3 over the cycle (load cell)
            mem[1] = tu
            mem[8] = tu + (books[3] - mem[9]) / TWO_PI  # + the path controller's on 3
            mem[9] = books[3]
            if wk[0] == MODE_POWER:
                # slow correction of the set point once the cadence has settled: the
                # time-mean and angle-mean torques differ when the cadence ripples
                pm = wcyc / ((k + 1 - mem[7]) * dt) if k + 1 > mem[7] else 0.0
                if (abs(pm - wk[2]) < 0.05 * wk[2]
                        and abs(pcad(mem, k, dt) - mem[2]) < 0.03 * mem[2]):
                    mem[6] = min(max(mem[6] * math.sqrt(wk[2] / pm), 0.9), 1.1)
                mem[2] = mem[6] * wk[2] / tu if tu > 0.0 else 1.0e3
            mem[7] = k + 1
        if abs(w1) > ctl[5] or abs(w2) > ctl[5]:
            x[0] = t1
            x[1] = t2
            x[2] = w1
            x[3] = w2
            return BLOWUP, k + 1, nrow, ncyc
    x[0] = t1
    x[1] = t2
    x[2] = w1
    x[3] = w2
    return OK, n, nrow, ncyc


@njit(cache=True, error_model="numpy")
def replay_bus(pnet, dt, e0, e_min, e_max, wall_until, e_trip):  # type: ignore[no-untyped-def]
    """Replay the capacitor on a recorded net power ``pnet`` [W] per step of ``dt`` [s].

    Starts at energy ``e0`` [J]; the chopper clamps at ``e_max``; the wall clamps at
    ``e_min`` for steps before ``wall_until``; afterwards the energy may fall freely.
    Returns ``(lowest energy after wall_until, first step after wall_until at which the
    energy is below e_trip (-1: never), chopper energy, wall energy to the bus, final
    energy)``.
    """
    e = e0
    low = math.inf
    trip = -1
    chop = 0.0
    wall = 0.0
    for k in range(pnet.shape[0]):
        e += pnet[k] * dt
        if e > e_max:
            chop += e - e_max
            e = e_max
        elif e < e_min and k < wall_until:
            wall += e_min - e
            e = e_min
        if k >= wall_until:
            if e < low:
                low = e
            if trip < 0 and e < e_trip:
                trip = k
    return low, trip, chop, wall, e
