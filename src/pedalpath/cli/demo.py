"""``pedalpath demo [--out DIR] [--quick] [--jobs N]``: the main job on the shipped examples.

Runs Vilas & Ghosal Examples 1 and 2, the robot check of the default pedal path, the
DeJong section 6 simulation (and its variants), the fault scenarios and the scorecard
(:func:`pedalpath.demo.run_demo`), and writes ``DIR/index.html`` (one self-contained page)
and ``DIR/results.json``.  The stages run in ``N`` worker processes (default: the CPUs
available; ``--jobs 1`` runs them one after another, with a progress bar per stage).
Progress goes to stderr when it is a terminal; stdout ends with a summary table and the
path of the report.  A failed run writes nothing.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``pedalpath demo``."""
    p = sub.add_parser(
        "demo", help="run the main job on the shipped example designs (HTML report)",
        description="Run both papers' examples (Vilas & Ghosal Examples 1-2; DeJong et al. "
                    "2011 robot check, section 6 simulation, faults, scorecard) and write "
                    "DIR/index.html and DIR/results.json.")
    p.add_argument("--out", default="report", metavar="DIR",
                   help="output folder (default: report/)")
    p.add_argument("--quick", action="store_true",
                   help="reduced setting (fewer simulated cycles, short fault runs and GIFs)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="worker processes running the stages (default: the CPUs available; "
                        "1: one after another); the report is the same for any N")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``pedalpath demo``; exit 0 (DesignError for user errors)."""
    from pedalpath.demo import run_demo, summary

    result = run_demo(args.out, quick=bool(getattr(args, "quick", False)), progress=True,
                      jobs=getattr(args, "jobs", None))
    sys.stdout.write(summary(result) + "\n")
    return 0
