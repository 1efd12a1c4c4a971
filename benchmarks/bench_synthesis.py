"""Benchmark of the adjustable four-bar synthesis (Vilas & Ghosal, Example 1 and 2).

Prints, all measured in this run on this machine:

1. Example 1 (sec. 5.1, crank-length adjustment) with the paper's grids: seconds per stage and
   E_max per path per stage (exact and with the paper's 100 crank positions), beside the
   paper's printed E_max and its printed mechanism evaluated under the same metrics.
2. The plain-scipy baseline (the paper's literal method: SLSQP from every cell midpoint, f
   by a Gauss-Newton circle fit inside every evaluation), timed on a reduced grid and
   extrapolated to the paper's grid (said so in the output), and the speed ratio.
3. Example 2 (sec. 5.2) reconstructed from Table 1's Type I mechanism: recovery error for
   rocker-pivot synthesis and for ``adjustment="auto"``.
4. Single-path synthesis of Example 1's path 3 (50 points) beside pylinkage's particle-swarm
   optimizer on the same target and metric (pylinkage is a benchmark-only dependency).

Run: ``python benchmarks/bench_synthesis.py`` (about a minute).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from pedalpath.fourbar import stage1 as s1
from pedalpath.fourbar import stage2 as s2
from pedalpath.fourbar import stage3 as s3
from pedalpath.fourbar.synthesis import (
    Adjustment,
    Mechanism,
    SynthesisSettings,
    stage_errors,
    synthesize,
)

CM = 0.01
PAPER_EMAX = np.array([2.8592, 3.0108, 1.5172])  # sec. 5.1 [cm]


def d_path_20(a: float, y0: float) -> np.ndarray:
    """Sec. 5.1 "D" path, 20 points [cm] (11 on the arc incl. corners, 9 on the chord)."""
    t = np.linspace(0, np.pi, 11)
    arc = np.c_[a * np.cos(t), y0 + 0.4 * a * np.sin(t)]
    x = np.linspace(-a, a, 11)[1:-1]
    return np.vstack([arc, np.c_[x, np.full_like(x, y0)]])


def refine(p: np.ndarray, n: int = 50) -> np.ndarray:
    """20 -> 50 points, cubic spline over the point index (our reading of sec. 5.1)."""
    return CubicSpline(np.arange(len(p), dtype=float), p)(np.linspace(0, len(p) - 1, n))


EX1 = [(20, 4), (27, 2.25), (35, 0)]
GIVEN = [d_path_20(a, y0) * CM for a, y0 in EX1]
PTS = np.stack([refine(p) for p in GIVEN])


def paper_mechanism(mode: float) -> Mechanism:
    """The mechanism printed in sec. 5.1 (cm -> m); the paper does not print the mode."""
    A = np.array([15.271, -80.0]) * CM
    l1, delta = 19.980 * CM, 2.3803
    D = A + l1 * np.array([np.cos(delta), np.sin(delta)])
    ones = np.ones(3)
    return Mechanism(
        Adjustment.CRANK_LENGTH, A, l1 * ones, np.array([5.2428, 6.991, 9.236]) * CM,
        29.740 * CM * ones, 24.750 * CM * ones, 89.246 * CM * ones, 0.3146 * ones,
        delta * ones, np.tile(D, (3, 1)), mode * ones,
    )


def fmt(v: np.ndarray) -> str:
    return " / ".join(f"{x:6.3f}" for x in v)


def example1() -> float:
    st = SynthesisSettings.vilas_example1(resample=None)
    synthesize(list(PTS), Adjustment.CRANK_LENGTH, st, refine=False)  # warm caches
    rows = []
    for obj in ("lsq", "minimax"):
        t0 = time.perf_counter()
        r = synthesize(list(PTS), Adjustment.CRANK_LENGTH, st, refine=True, objective=obj)
        rows.append((obj, r, time.perf_counter() - t0))
    r = rows[0][1]
    sec = r.seconds
    print("== Example 1 (sec. 5.1), paper grids: 40 x 40 Stage I cells, 15 x 4 Stage II cells")
    print(f"Stage I {sec['stage1']:.3f} s, Stage II {sec['stage2']:.3f} s, errors "
          f"{sec['errors']:.3f} s, Stage III lsq {sec['stage3']:.3f} s, "
          f"minimax {rows[1][1].seconds['stage3']:.3f} s (paper: 67 s + 1150 s in MATLAB)")
    print(f"Stage I: {r.constraints.stage1_passed} pivots passed (paper: 21); "
          f"S = {r.S / 1e-4:.5f} cm^2, f = {r.f / 1e-4:.4f} cm^2")
    m2 = r.stage2_mechanism
    print(f"Stage II mechanism [cm]: A = ({m2.A[0] / CM:.3f}, {m2.A[1] / CM:.3f}), l2 = "
          f"{fmt(m2.l2 / CM)}, l5 = {m2.l5[0] / CM:.3f}, l3 = {m2.l3[0] / CM:.3f}, l4 = "
          f"{m2.l4[0] / CM:.3f}, l1 = {m2.l1[0] / CM:.3f}, beta = {m2.beta[0]:.4f}, delta = "
          f"{m2.delta[0]:.4f}, mode {m2.mode[0]:+.0f}")
    print("E_max per path [cm]                      exact                    printed (100 pos.)")
    print(f"  paper, as printed                      {'':24s} {fmt(PAPER_EMAX)}")
    for mode in (1.0, -1.0):
        e = stage_errors(paper_mechanism(mode), GIVEN, 100)
        print(f"  paper's mechanism, mode {mode:+.0f}            {fmt(e.e_max_exact / CM)}   "
              f"{fmt(e.e_max_printed / CM)}")
    e2 = r.errors["stage2"]
    print(f"  Stage II (ours)                        {fmt(e2.e_max_exact / CM)}   "
          f"{fmt(e2.e_max_printed / CM)}")
    for obj, rr, _ in rows:
        e3 = rr.errors["stage3"]
        print(f"  Stage III {obj:8s}                     {fmt(e3.e_max_exact / CM)}   "
              f"{fmt(e3.e_max_printed / CM)}")
    print(f"  half the paper's printed               {fmt(PAPER_EMAX / 2)}")
    print(f"E_total exact [cm]: Stage II {e2.e_total_exact / CM:.2f}, Stage III lsq "
          f"{rows[0][1].e_total / CM:.2f}, minimax {rows[1][1].e_total / CM:.2f}")
    return sec["stage1"] + sec["stage2"]


def baseline(ours: float) -> None:
    """The paper's literal method with plain scipy, on a reduced grid, extrapolated."""
    box, cells = (-1.0, 1.0, -1.0, 1.0), (10, 10)
    hx = hy = 2.0 / 10
    t0 = time.perf_counter()
    for ix in range(cells[0]):
        for iy in range(cells[1]):
            x0 = np.array([box[0] + (ix + 0.5) * hx, box[2] + (iy + 0.5) * hy])
            case = s1.dyad_case(PTS, x0) or s1.CASE_LT
            bounds = [(box[0] + ix * hx, box[0] + (ix + 1) * hx),
                      (box[2] + iy * hy, box[2] + (iy + 1) * hy)]

            def cost(a: np.ndarray, case: str = case) -> float:
                lmx, lmn = s1.distance_extremes(PTS, a[None])
                return float(s1.stage1_cost(lmx, lmn, s1.KIND_CRANK, case)[0])

            minimize(cost, x0, method="SLSQP", bounds=bounds)
    t1 = (time.perf_counter() - t0) * 16  # 100 -> 1600 cells
    r1 = s1.run_stage1(PTS, s1.KIND_CRANK, box=box, cells=(40, 40), s_max=1e-6, l5_max=0.9,
                       l2_max=0.2)
    dyads = r1.candidates
    k = 2
    t0 = time.perf_counter()
    for d in dyads[:k]:
        B, q = s2.dyad_frames(PTS, d)
        for il in range(15):
            for ib in range(4):
                lo, hi = 0.2 + il * 1.3 / 15, 0.2 + (il + 1) * 1.3 / 15
                blo, bhi = ib * np.pi / 2, (ib + 1) * np.pi / 2

                def f(u: np.ndarray, B: np.ndarray = B, q: np.ndarray = q) -> float:
                    C = B + u[0] * np.exp(-1j * u[1]) * q
                    return float(s2.fit_circles(C[None], s2.FIT_SINGLE, iterations=10)[2][0])

                minimize(f, [(lo + hi) / 2, (blo + bhi) / 2], method="SLSQP",
                         bounds=[(lo, hi), (blo, bhi)])
    t2 = (time.perf_counter() - t0) * len(dyads) / k
    print("== Plain-scipy baseline (SLSQP from every cell midpoint, the paper's method)")
    print(f"Stage I measured on 10 x 10 cells, x16 -> {t1:.1f} s; Stage II measured on {k} of "
          f"{len(dyads)} pivots x 60 cells, extrapolated -> {t2:.1f} s")
    print(f"baseline {t1 + t2:.1f} s (extrapolated) vs ours {ours:.3f} s: ratio "
          f"{(t1 + t2) / ours:.0f}x")


def example2() -> None:
    l1 = np.array([9.850, 15.290]) * CM
    delta = np.array([2.583, 2.451])
    D = np.array([[-8.352, -12.771], [-11.783, -8.259]]) * CM
    mech = Mechanism(
        Adjustment.ROCKER_PIVOT, np.array([0.0, -18.0]) * CM, l1, np.full(2, 3.0562 * CM),
        np.full(2, 9.874 * CM), np.full(2, 9.992 * CM), np.full(2, 19.398 * CM),
        np.full(2, 6.266), delta, D, np.ones(2),
    )
    th = mech.delta[:, None] + 2 * np.pi * np.arange(20)[None] / 20
    P = s3.trace(mech.arrays(), th)
    paths = list(np.stack([P.real, P.imag], axis=-1))
    size = max(np.ptp(p, axis=0).max() for p in paths)
    print("== Example 2 (sec. 5.2), paths traced from Table 1's Type I mechanism (mode +1)")
    for adj in (Adjustment.ROCKER_PIVOT, "auto"):
        t0 = time.perf_counter()
        r = synthesize(paths, adj, SynthesisSettings.vilas_example2())  # type: ignore[arg-type]
        dt = time.perf_counter() - t0
        e2 = r.errors["stage2"].e_max_exact / size
        e3 = r.errors["stage3"].e_max_exact / size
        name = adj if isinstance(adj, str) else adj.value
        print(f"{name:13s} -> {r.adjustment.value:14s} {dt:.2f} s; E_max / path size: "
              f"Stage II {fmt(e2 * 1e3)} e-3, Stage III {fmt(e3 * 1e3)} e-3")
        if adj == "auto":
            for t in r.types:
                print(f"   {t.adjustment.value:14s} passed={t.passed!s:5s} f = "
                      f"{t.f / 1e-4:.4g} cm^2, E_total = {t.e_total_exact / CM:.4g} cm")


def single_path() -> None:
    target = PTS[2:3]
    given = [GIVEN[2]]
    st = SynthesisSettings.vilas_example1(resample=None)
    t0 = time.perf_counter()
    r = synthesize([target[0]], Adjustment.CRANK_LENGTH, st)
    t_ours = time.perf_counter() - t0
    e_ours = r.errors["stage3"].e_max_exact[0]
    print("== Single path (Example 1 path 3, 50 points): E_max exact on its 20 given points")
    print(f"pedalpath Stages I-III   {t_ours:6.2f} s   E_max {e_ours / CM:.3f} cm")
    try:
        from pylinkage.optimization import particle_swarm_optimization
        from pylinkage.synthesis.conversion import fourbar_from_lengths
    except ImportError:
        print("pylinkage not installed (pip install pylinkage): PSO comparison skipped")
        return
    carrier = fourbar_from_lengths(1.0, 3.0, 3.0, 4.0)
    lo = np.array([-1.0, -1.0, 0.05, 0.02, 0.05, 0.05, 0.05, 0.0, 0.0])
    hi = np.array([1.0, 1.0, 1.5, 0.3, 1.5, 1.5, 1.5, 2 * np.pi, 2 * np.pi])

    def decode(x: np.ndarray) -> s3.MechanismArrays:
        A = np.array(x[:2])
        D = A + x[2] * np.array([np.cos(x[8]), np.sin(x[8])])
        one = np.ones(1)
        return s3.MechanismArrays(A, x[3] * one, x[4] * one, x[5] * one, x[6] * one,
                                  x[7] * one, D[None], one)

    def fitness(_linkage: object, dims: list[float], _pos: object) -> float:
        x = np.asarray(dims)
        l1, l2, l3, l4 = x[2], x[3], x[4], x[5]
        links = [l1, l3, l4]
        if not (l2 < min(links) and l2 + max(links) < sum(links) - max(links)):
            return 1e3  # not a Grashof crank-rocker
        e = s3.point_errors(decode(x), target, n_samples=100)
        return float(np.nan_to_num(e.max(), nan=1e3))

    runs = []
    for _ in range(3):  # pylinkage's PSO draws from an unseeded default_rng: 3 runs shown
        t0 = time.perf_counter()
        ens = particle_swarm_optimization(
            fitness, carrier, dimensions=9, n_particles=100, iterations=200,  # type: ignore[arg-type]
            bounds=(lo.tolist(), hi.tolist()), order_relation=min, verbose=False,
        )
        t_pso = time.perf_counter() - t0
        best = np.asarray(ens[0].dimensions if hasattr(ens, "__getitem__") else ens.dimensions)
        runs.append((t_pso, s3.point_errors(decode(best), given[0][None], exact=True).max()))
    t_pso = float(np.mean([r[0] for r in runs]))
    e_txt = " / ".join(f"{r[1] / CM:.3f}" for r in runs)
    print(f"pylinkage PSO 100 x 200  {t_pso:6.2f} s   E_max {e_txt} cm (3 runs; fitness: max "
          f"error at 100 crank positions with our vectorized kinematics, mode +1)")


if __name__ == "__main__":
    ours = example1()
    baseline(ours)
    example2()
    single_path()
