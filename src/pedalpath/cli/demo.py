"""``pedalpath demo``: the main job on the shipped example designs.

For now it traces the printed Example 1 mechanism of Vilas & Ghosal (section
5.1) through its three crank-length adjustments, draws the coupler curves
against the three "D" stride paths to ``OUT/coupler_curves.png`` (and SVG) and
prints the exact and as-printed E_max beside the paper's.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from pedalpath.paths import d_stride

#: Vilas & Ghosal section 5.1, the printed Example 1 mechanism [cm, rad].
EXAMPLE1: dict[str, Any] = {
    "A": (15.271, -80.0), "l1": 19.980, "l3": 29.740, "l4": 24.750, "l5": 89.246,
    "beta": 0.3146, "delta": 2.3803, "l2": (5.2428, 6.991, 9.236),
}
#: The three D paths of section 5.1 (a, y0) [cm], b = 2a/5, and the printed E_max [cm].
EXAMPLE1_PATHS = ((20.0, 4.0), (27.0, 2.25), (35.0, 0.0))
EXAMPLE1_EMAX = (2.8592, 3.0108, 1.5172)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main job on the shipped example designs")
    p.add_argument("--out", default="report", help="output folder (default: report/)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import matplotlib.pyplot as plt
    import numpy as np

    from pedalpath._output import OutputDir
    from pedalpath.fourbar import FourBar, coupler_curve, path_errors_exact, path_errors_printed
    from pedalpath.plots import save_figure

    t0 = time.perf_counter()
    e = EXAMPLE1
    fig, ax = plt.subplots(figsize=(7, 4.5))
    rows = []
    for k, ((a, y0), l2, emax_paper) in enumerate(
        zip(EXAMPLE1_PATHS, e["l2"], EXAMPLE1_EMAX, strict=True)
    ):
        fb = FourBar(A=e["A"], l1=e["l1"], l2=l2, l3=e["l3"], l4=e["l4"], l5=e["l5"],
                     beta=e["beta"], delta=e["delta"])
        path = d_stride(a, 2 * a / 5, y0, name=f"path {k + 1}")
        curve = coupler_curve(fb, n=720)
        exact = path_errors_exact(path.points, fb)
        printed = path_errors_printed(path.points, coupler_curve(fb, n=100))
        rows.append((k + 1, 2 * a, l2, exact.e_max, printed.e_max, emax_paper))
        closed = np.vstack([curve, curve[:1]])
        (line,) = ax.plot(closed[:, 0], closed[:, 1], lw=1.2, label=f"coupler curve, l2 = {l2} cm")
        ax.plot(*np.vstack([path.points, path.points[:1]]).T, "o", ms=3, color=line.get_color(),
                label=f"D path {k + 1} (stride {2 * a:g} cm)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title("Vilas & Ghosal Example 1: printed mechanism vs the three D paths (cf. Fig. 4)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    with OutputDir(args.out) as out:
        save_figure(fig, out.path("."), "coupler_curves")
    print("Vilas & Ghosal Example 1 (sec. 5.1), printed mechanism, E_max [cm]")
    print(f"{'path':>4} {'stride':>7} {'l2':>7} {'exact':>8} {'100 pts':>8} {'paper':>8}")
    for r in rows:
        print(f"{r[0]:>4} {r[1]:>7.1f} {r[2]:>7.4f} {r[3]:>8.4f} {r[4]:>8.4f} {r[5]:>8.4f}")
    print(f"figure: {args.out}/coupler_curves.png  ({time.perf_counter() - t0:.2f} s)",
          file=sys.stderr)
    return 0
