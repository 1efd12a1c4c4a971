"""The simulation job (DeJong 2011 sec. 6): path controller, user, power and sizing."""
# TEMPORARY SHIM: the implementation still lives in pedalpath.cli.robot_simulate.

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pedalpath.jobs import CancelFn, ProgressFn, check_cancel


@dataclass(frozen=True)
class SimulateJobOutcome:
    outcome: Any

    def to_dict(self) -> dict[str, Any]:
        from pedalpath.cli.robot_simulate import to_json

        return to_json(self.outcome)


def run(design: Any, *, progress: ProgressFn | None = None,
        cancel: CancelFn | None = None) -> SimulateJobOutcome:
    from pedalpath.cli.robot_simulate import run_simulation

    check_cancel(cancel, "simulation")

    def prog(f: float) -> None:
        check_cancel(cancel, "simulation")
        if progress is not None:
            progress(f, "simulate")

    return SimulateJobOutcome(run_simulation(design, prog))
