"""Loading a sweep file: its entries, then its base design and axis keys against the job's
own design reader (:func:`load_sweep`)."""

from __future__ import annotations

import copy
import os
from typing import Any

from pedalpath.exceptions import DesignError
from pedalpath.sweep.keys import has_path, set_path
from pedalpath.sweep.spec import Axis, SweepSpec, parse_sweep


def _probe_values(axis: Axis) -> list[Any]:
    """Values the reader must accept for the key itself: each value, or the bounds."""
    if axis.values:
        return list(dict.fromkeys(axis.values))[:64]
    if axis.range is not None:
        return list(axis.range)
    if axis.clip is not None:
        return list(axis.clip)
    import numpy as np

    from pedalpath.sweep.sampling import from_unit

    return from_unit(axis, np.array([0.5]))


def _about(field: str | None, key: str) -> bool:
    """Whether a reader's error at ``field`` is about the swept ``key`` itself.

    The key, an entry below it, or the list it is an element of (``path.axes`` for
    ``path.axes[0]``); not the table that holds it (``path``: a consequence of the value).
    """
    if not field:
        return False
    return field == key or key.startswith(field + "[") or \
        field.startswith((key + ".", key + "["))


def check_axes(spec: SweepSpec) -> None:
    """Load the base design, then the base with each axis at its probe values.

    Raises
    ------
    DesignError
        ``base.<key>`` for a bad base design; ``axis[i].key`` for a key the design has not
        (neither in the base document nor accepted by the job's reader) or a value of an
        axis the reader refuses for that key.  Errors the reader reports at other keys (a
        consequence such as an unreachable path) are left to the samples.
    """
    from pedalpath import jobs

    try:
        jobs.load_design(copy.deepcopy(spec.base), spec.job, base_dir=spec.base_dir)
    except DesignError as exc:
        f = f"base.{exc.field}" if exc.field else "base"
        raise DesignError(f"base: {exc}", field=f) from None
    for i, a in enumerate(spec.axes):
        where = f"axis[{i}].key"
        in_base = has_path(spec.base, a.tokens)
        for v in _probe_values(a):
            doc = copy.deepcopy(spec.base)
            try:
                set_path(doc, a.tokens, v)
            except KeyError:
                raise DesignError(f"{where}: {a.key!r} is not a key of the base design "
                                  f"(no entry {a.key!r}); expected a dotted key of the "
                                  f"{spec.job} design", field=where) from None
            try:
                jobs.load_design(doc, spec.job, base_dir=spec.base_dir)
            except DesignError as exc:
                if not in_base and _about(exc.field, a.key) or "unknown key" in str(exc) \
                        and _about(exc.field, a.key):
                    raise DesignError(f"{where}: {a.key!r} is not a key of the {spec.job} "
                                      f"design ({exc})", field=where) from None
                if _about(exc.field, a.key):
                    raise DesignError(f"axis[{i}]: the {spec.job} design refuses {a.key} = "
                                      f"{v!r} ({exc})", field=f"axis[{i}]") from None


def load_sweep(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a sweep file; the base design and every axis key are checked too.

    Raises
    ------
    DesignError
        One line naming the key: an unknown key, an axis key the job's design does not have,
        a value the design refuses for its key, an empty range, inverted bounds, NaN, or more
        samples than :data:`~pedalpath.sweep.spec.MAX_SAMPLES`.
    """
    spec = parse_sweep(path)
    check_axes(spec)
    return spec
