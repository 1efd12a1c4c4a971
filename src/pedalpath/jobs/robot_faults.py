"""The fault job (DeJong 2011 sec. 3.9): every fault scenario under the safety supervisor."""
# TEMPORARY SHIM: the implementation still lives in pedalpath.cli.robot_faults.

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pedalpath.jobs import CancelFn, ProgressFn, check_cancel


@dataclass(frozen=True)
class FaultsJobOutcome:
    outcome: Any

    def to_dict(self) -> dict[str, Any]:
        from pedalpath.cli.robot_faults import to_json

        return to_json(self.outcome)


def run(design: Any, *, progress: ProgressFn | None = None,
        cancel: CancelFn | None = None) -> FaultsJobOutcome:
    from pedalpath.cli.robot_faults import run_faults

    check_cancel(cancel, "fault scenarios")
    done = [0]

    def prog(name: str) -> None:
        check_cancel(cancel, name)
        done[0] += 1
        if progress is not None:
            progress(min(1.0, done[0] / 14), name)

    return FaultsJobOutcome(run_faults(design, prog))
