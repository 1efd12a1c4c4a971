"""Dotted key paths (``user.body_mass``, ``path.axes[0]``) into designs and ``--json`` objects."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from pedalpath.exceptions import DesignError

_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_\-]*|[0-9]+)((?:\[[0-9]+\])*)$")
_INDEX = re.compile(r"\[([0-9]+)\]")

Token = str | int


def parse_key(key: str, field: str) -> tuple[Token, ...]:
    """Split a dotted key into its tokens: names (str) and list indices (int).

    ``"paths[1].axes[0]"`` -> ``("paths", 1, "axes", 0)``.  A purely numeric part
    (``"actuators.1.peak_power_w"``) stays a name: it is a key of a JSON object, or a list
    index where the container is a list (:func:`get_path`).

    Raises
    ------
    DesignError
        Naming ``field`` when ``key`` is not a string of that form.
    """
    if not isinstance(key, str) or not key:
        raise DesignError(f"{field}: {key!r}; expected a dotted key such as 'user.body_mass'",
                          field=field)
    tokens: list[Token] = []
    for part in key.split("."):
        m = _PART.match(part)
        if m is None:
            raise DesignError(f"{field}: {key!r} is not a dotted key; expected names joined "
                              "by '.' with optional [index], e.g. 'path.axes[0]'", field=field)
        tokens.append(m.group(1))
        tokens.extend(int(i) for i in _INDEX.findall(m.group(2)))
    return tuple(tokens)


def has_path(doc: Any, tokens: tuple[Token, ...]) -> bool:
    """Whether ``tokens`` lead to an existing entry of ``doc``."""
    try:
        get_path(doc, tokens)
    except KeyError:
        return False
    return True


def get_path(doc: Any, tokens: tuple[Token, ...]) -> Any:
    """The entry of ``doc`` at ``tokens``; ``KeyError`` naming the first missing token."""
    cur = doc
    for t in tokens:
        if isinstance(cur, Mapping) and isinstance(t, str) and t in cur:
            cur = cur[t]
        elif isinstance(cur, list) and (isinstance(t, int) or t.isdigit()) \
                and int(t) < len(cur):
            cur = cur[int(t)]
        else:
            raise KeyError(t)
    return cur


def set_path(doc: dict[str, Any], tokens: tuple[Token, ...], value: Any) -> None:
    """Set ``doc`` at ``tokens`` to ``value`` in place, creating missing tables.

    A list index must exist already; a table on the way is created when missing (the job's
    reader then decides whether the key is one of its own).
    """
    cur: Any = doc
    for i, t in enumerate(tokens):
        last = i == len(tokens) - 1
        if isinstance(t, int):
            if not isinstance(cur, list) or t >= len(cur):
                raise KeyError(t)
            if last:
                cur[t] = value
            else:
                cur = cur[t]
        elif isinstance(cur, dict):
            if last:
                cur[t] = value
            else:
                cur = cur.setdefault(t, {})
        else:
            raise KeyError(t)


def format_key(tokens: tuple[Token, ...]) -> str:
    """The canonical text of a key (``("path", "axes", 0)`` -> ``"path.axes[0]"``)."""
    out = ""
    for t in tokens:
        out += f"[{t}]" if isinstance(t, int) else (f".{t}" if out else t)
    return out
