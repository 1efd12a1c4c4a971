"""Unit conversion at the edges.  Everything inside pedalpath is SI.

Design files state their ``length_unit``; :func:`length_scale` gives the factor
that turns a file length into metres.
"""

from __future__ import annotations

import math

from pedalpath.exceptions import DesignError

LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
RPM = 2.0 * math.pi / 60.0  # [rad/s] per rpm
DEG = math.pi / 180.0  # [rad] per degree


def length_scale(unit: object, field: str = "length_unit") -> float:
    """Metres per unit of ``unit`` (``"m"``, ``"cm"`` or ``"mm"``).

    Raises
    ------
    DesignError
        If ``unit`` is not one of the known length units.
    """
    if not isinstance(unit, str) or unit not in LENGTH_UNITS:
        raise DesignError(
            f"{field}: {unit!r} is not a length unit; expected one of "
            + ", ".join(f'"{u}"' for u in LENGTH_UNITS),
            field=field,
        )
    return LENGTH_UNITS[unit]
