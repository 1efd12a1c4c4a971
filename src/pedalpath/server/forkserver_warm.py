"""Imported last by the job pool's forkserver (:data:`pedalpath.server.worker.PRELOAD`):
numba's CPU target built and the synthesis kernels loaded from numba's cache once (a
four-bar synthesis on a 2 x 2 grid), and the preloaded objects frozen out of the garbage
collector, so that a forked job worker neither rebuilds the target nor loads those kernels
on its first compiled call, nor touches every inherited object's page when it first
collects (copy-on-write would copy them all).
"""

from __future__ import annotations

import gc
import os
import tomllib

from numba.core.registry import cpu_target

cpu_target.target_context  # noqa: B018  (the lazy property builds the target)
if os.environ.get("PEDALPATH_WARM_SYNTH", "1") != "0":
    try:
        from pedalpath import jobs
        from pedalpath.io.templates import render

        _d = tomllib.loads(render("synth", single=True))
        _d["stage1"]["cells"] = [2, 2]
        _d["stage2"].update(l3_cells=2, beta_cells=2)
        jobs.run("synth", jobs.load_design(_d, "synth"))
    except Exception:  # noqa: BLE001  (a warm-up; the job itself reports any error)
        pass
gc.freeze()
