"""The work of one batch of samples: a pure function of plain data, run on Dask workers.

``payload`` (scattered to every worker once) holds the job, the base design document, its
folder and the outputs; a batch is a list of ``(sample_id, values)``.  Each sample sets its
axis keys in a copy of the base, is read by :func:`pedalpath.jobs.load_design`, run by
:func:`pedalpath.jobs.run` and its outputs are picked from ``Outcome.to_dict()`` (the
command's ``--json`` object).
"""

from __future__ import annotations

import copy
import json
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

from pedalpath.exceptions import DesignError
from pedalpath.sweep.keys import get_path, parse_key, set_path

STATUS_OK, STATUS_INVALID, STATUS_ERROR = "ok", "invalid", "error"
MAX_ERROR_CHARS = 400


def make_payload(job: str, base: Mapping[str, Any], base_dir: str, keys: Sequence[str],
                 outputs: Sequence[str]) -> dict[str, Any]:
    """The plain-data payload every batch of a sweep shares.

    A ``robot_simulate`` base gets ``simulation.series = "window"`` unless it sets it: a
    sample is only its ``--json`` numbers, which come from the analysed cycles alone, so the
    series before them are not post-processed (about 10 ms a sample; the numbers are the
    same to the last digit).  A ``robot_faults`` base gets ``faults.remedies.enabled = false``
    unless it sets it: a sample is its verdict, and the search for remedies of a failing
    sample costs up to 24 runs a scenario.
    """
    doc = dict(base)
    sim = doc.get("simulation", {})
    if job == "robot_simulate" and isinstance(sim, Mapping) and "series" not in sim:
        doc["simulation"] = {**sim, "series": "window"}
    faults = doc.get("faults", {})
    rem = faults.get("remedies", {}) if isinstance(faults, Mapping) else None
    if job == "robot_faults" and isinstance(rem, Mapping) and "enabled" not in rem:
        doc["faults"] = {**faults, "remedies": {**rem, "enabled": False}}
    return {"job": job, "base": doc, "base_dir": base_dir, "keys": list(keys),
            "outputs": list(outputs)}


def verdict(job: str, out: Mapping[str, Any]) -> bool:
    """The job's own verdict on a run (the command's exit status 0 vs 1).

    ``robot_check``: ``ok`` where the object has it, else ``valid``; ``robot_simulate``:
    ``ok`` (a runnable path, a steady run, every target the design itself states met: a
    design without ``[[targets]]`` is judged against no paper's numbers);
    ``robot_faults``: ``passed``; ``synth`` has no negative verdict.
    """
    if job == "robot_check":
        return bool(out.get("ok", out.get("valid", True)))
    if job in ("robot_simulate", "robot_size"):
        return bool(out.get("ok", True))
    if job == "robot_faults":
        return bool(out.get("passed", True))
    return True


def cell(v: Any) -> Any:
    """One output value as a table cell: a number (float), bool, str, or JSON text."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, float)):
        return float(v) if math.isfinite(v) else None
    return json.dumps(v, sort_keys=True, separators=(",", ":"))


def one_line(exc: BaseException) -> str:
    """``"Type: message"`` on one line, at most :data:`MAX_ERROR_CHARS` characters."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= MAX_ERROR_CHARS else text[: MAX_ERROR_CHARS - 3] + "..."


def run_sample(payload: Mapping[str, Any], sample_id: str,
               values: Sequence[Any]) -> dict[str, Any]:
    """Run one sample; never raises.

    Status ``ok``; ``invalid`` for the job's negative :func:`verdict` or a design the reader
    or the job refuses (a :class:`DesignError`, e.g. a path out of reach: its message is the
    row's ``error``); ``error`` for anything else (a :class:`SimulationError`, a crash).
    """
    from pedalpath import jobs

    t0 = time.perf_counter()
    row: dict[str, Any] = {"sample_id": sample_id}
    row.update(zip(payload["keys"], values, strict=True))
    for o in payload["outputs"]:
        row[o] = None
    try:
        doc = copy.deepcopy(payload["base"])
        for k, v in zip(payload["keys"], values, strict=True):
            set_path(doc, parse_key(k, "axis"), v)
        design = jobs.load_design(doc, payload["job"], base_dir=payload["base_dir"])
        out = jobs.run(payload["job"], design).to_dict()
        ok = verdict(payload["job"], out)
        refused = not ok and out.get("valid") is False  # nothing ran: its numbers are null
        missing = []
        for o in payload["outputs"]:
            try:
                row[o] = cell(_pick(out, parse_key(o, "outputs"), refused))
            except KeyError:
                missing.append(o)
        if missing:
            raise KeyError(f"outputs {', '.join(missing)} not in the {payload['job']} --json "
                           "object")
        row["status"] = STATUS_OK if ok else STATUS_INVALID
        row["error"] = None
    except DesignError as exc:  # the reader or the job refused this sample's design
        row["status"], row["error"] = STATUS_INVALID, one_line(exc)
    except Exception as exc:  # noqa: BLE001 - a failing sample is recorded, the sweep goes on
        row["status"], row["error"] = STATUS_ERROR, one_line(exc)
    row["seconds"] = time.perf_counter() - t0
    return row


def _pick(out: Mapping[str, Any], tokens: tuple[Any, ...], refused: bool) -> Any:
    """The output at ``tokens``; None where a null lies on the way (a refused check has no
    ``dimensions``) or, for a refused design, where the key is absent."""
    cur: Any = out
    for i in range(len(tokens)):
        if cur is None:
            return None
        try:
            cur = get_path(cur, tokens[i : i + 1])
        except KeyError:
            if refused:
                return None
            raise
    return cur


def run_batch(payload: Mapping[str, Any],
              batch: Sequence[tuple[str, Sequence[Any]]]) -> list[dict[str, Any]]:
    """Run a batch of ``(sample_id, values)``; one row per sample, in order."""
    return [run_sample(payload, sid, vals) for sid, vals in batch]
