"""The robot check job (DeJong 2011 sec. 4-5): validity, dimensions, Fourier model."""
# TEMPORARY SHIM: the implementation still lives in pedalpath.cli.robot_check; issue 10 moves it.

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pedalpath.jobs import CancelFn, ProgressFn, check_cancel


@dataclass(frozen=True)
class CheckJobOutcome:
    outcome: Any
    programme: bool

    def to_dict(self) -> dict[str, Any]:
        if self.programme:
            from pedalpath.cli.robot_check import programme_to_json

            return programme_to_json(self.outcome)
        from pedalpath.cli.robot_check import to_json

        return to_json(self.outcome)

    @property
    def valid(self) -> bool:
        return bool(self.outcome.valid if self.programme else self.outcome.report.valid)


def run(design: Any, *, progress: ProgressFn | None = None,
        cancel: CancelFn | None = None) -> CheckJobOutcome:
    from pedalpath.cli.robot_check import run_check, run_programme
    from pedalpath.design.robot import RobotProgramme

    check_cancel(cancel, "robot check")
    if isinstance(design, RobotProgramme):
        o: Any = run_programme(design)
        prog = True
    else:
        o = run_check(design)
        prog = False
    if progress is not None:
        progress(1.0, "robot check")
    return CheckJobOutcome(o, prog)
