"""``pedalpath demo``: the main job on the shipped example designs."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main job on the shipped example designs")
    p.add_argument("--out", default="report", help="output folder (default: report/)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    raise NotImplementedError  # wired once the four-bar core lands (issue 2)
