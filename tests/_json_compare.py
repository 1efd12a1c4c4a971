"""Comparing ``--json`` objects across faces (CLI, API, page): drop the run-to-run keys."""

from __future__ import annotations


def without(d: object, keys: set[str]) -> object:
    """``d`` with every mapping entry named in ``keys`` removed, at any depth."""
    if isinstance(d, dict):
        return {k: without(v, keys) for k, v in d.items() if k not in keys}
    if isinstance(d, list):
        return [without(v, keys) for v in d]
    return d
