"""A strict TOML writer for the subset design files use (tables, arrays of tables, numbers,
strings, booleans, arrays); ``tomllib.loads(dumps(doc)) == doc`` for every such document."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from pedalpath.exceptions import DesignError

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE.match(k) else _string(k)


def _string(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"')
    out = "".join(c if c >= " " and c != "\x7f" else f"\\u{ord(c):04x}" for c in out)
    return f'"{out}"'


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise DesignError(f"{where}: {v!r}; expected a finite number", field=where)
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    if isinstance(v, Mapping):
        items = ", ".join(f"{_key(str(k))} = {_value(x, f'{where}.{k}')}" for k, x in v.items())
        return "{" + items + "}"
    raise DesignError(f"{where}: {type(v).__name__}; expected a number, string, boolean, "
                      "array or table", field=where)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list | tuple) and len(v) > 0 and all(isinstance(x, Mapping) for x in v)


def _emit(doc: Mapping[str, Any], prefix: list[str], out: list[str], header: str | None) -> None:
    simple = [(k, v) for k, v in doc.items()
              if not isinstance(v, Mapping) and not _is_table_array(v)]
    if header is not None:
        out.append("")
        out.append(header)
    dotted = ".".join(prefix)
    for k, v in simple:
        where = f"{dotted}.{k}" if dotted else str(k)
        out.append(f"{_key(str(k))} = {_value(v, where)}")
    for k, v in doc.items():
        path = [*prefix, _key(str(k))]
        if isinstance(v, Mapping):
            _emit(v, path, out, "[" + ".".join(path) + "]")
        elif _is_table_array(v):
            for item in v:
                _emit(item, path, out, "[[" + ".".join(path) + "]]")


def dumps(doc: Mapping[str, Any]) -> str:
    """``doc`` (a TOML document as a dict) as TOML text."""
    out: list[str] = []
    _emit(doc, [], out, None)
    return "\n".join(out).lstrip("\n") + "\n"
