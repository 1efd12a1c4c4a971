"""Imported last by the job pool's forkserver (:data:`pedalpath.server.worker.PRELOAD`):
numba's CPU target built once, and the preloaded objects frozen out of the garbage
collector, so that a forked job worker neither rebuilds the target (LLVM, the type
registry) on its first compiled call nor touches every inherited object's page when it
first collects (copy-on-write would copy them all).
"""

from __future__ import annotations

import gc

from numba.core.registry import cpu_target

cpu_target.target_context  # noqa: B018  (the lazy property builds the target)
gc.freeze()
