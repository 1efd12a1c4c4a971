"""The README's equation-to-module map stays current: every name in it resolves."""

from __future__ import annotations

import importlib
import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def _resolve(dotted: str) -> object:
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ModuleNotFoundError(dotted)


def test_every_name_in_the_equation_map_exists() -> None:
    text = README.read_text()
    section = text.split("## Paper equations -> modules", 1)[1]
    names = sorted(set(re.findall(r"`(pedalpath(?:\.\w+)+)`", section)))
    assert len(names) > 40
    missing = []
    for name in names:
        try:
            _resolve(name)
        except (ModuleNotFoundError, AttributeError):
            missing.append(name)
    assert missing == []
