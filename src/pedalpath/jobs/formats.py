"""The ``--export`` formats and the names of the files each job's export writes.

Kept apart from the writers (:mod:`pedalpath.jobs.exports`) so that the command line can
build its parser without importing numpy.
"""

from __future__ import annotations

from collections.abc import Sequence

from pedalpath.exceptions import DesignError

__all__ = ["FORMATS", "export_names", "formats_of"]

#: Export formats, in the order they are written.
FORMATS: tuple[str, ...] = ("dxf", "svg", "csv")


def formats_of(values: Sequence[Sequence[str]] | None) -> tuple[str, ...]:
    """The formats of the parsed ``--export`` values (list of lists), each once, in
    :data:`FORMATS` order; ``()`` when the flag was not given."""
    asked = {f for v in (values or ()) for f in v}
    bad = sorted(asked - set(FORMATS))
    if bad:
        raise DesignError(f"--export: {bad[0]!r} is not an export format; expected one or "
                          "more of " + ", ".join(FORMATS), field="--export")
    return tuple(f for f in FORMATS if f in asked)


def export_names(command: str, formats: Sequence[str], stem: str) -> list[str]:
    """The file names ``command`` (``"synth"``, ``"check"``, ``"simulate"``) writes for
    ``formats``."""
    csv_names = {"synth": [f"{stem}_curves.csv", f"{stem}_points.csv"],
                 "check": [f"{stem}_joint_path.csv"],
                 "simulate": [f"{stem}_simulation.csv"]}
    if command not in csv_names:
        raise DesignError(f"command: {command!r}; expected 'synth', 'check' or 'simulate'",
                          field="command")
    out: list[str] = []
    for f in formats_of([list(formats)]):
        out += csv_names[command] if f == "csv" else [f"{stem}.{f}"]
    return out
