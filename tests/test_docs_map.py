"""The equation-to-module map of the docs stays current: every name in it resolves.

docs/theory/equation_map.md holds the map of both papers (moved from the README).
"""

from __future__ import annotations

import importlib
import pathlib
import re

MAP = pathlib.Path(__file__).resolve().parents[1] / "docs" / "theory" / "equation_map.md"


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
    text = MAP.read_text()
    assert "**Vilas & Ghosal" in text and "**DeJong, Colgate & Peshkin 2011" in text
    names = sorted(set(re.findall(r"`(pedalpath(?:\.\w+)+)`", text)))
    assert len(names) > 40
    missing = []
    for name in names:
        try:
            _resolve(name)
        except (ModuleNotFoundError, AttributeError):
            missing.append(name)
    assert missing == []


def test_every_table_row_names_an_equation_and_a_module() -> None:
    rows = [r for r in MAP.read_text().splitlines()
            if r.startswith("| ") and not r.startswith("| equation") and "---" not in r]
    assert len(rows) > 40
    for r in rows:
        cells = [c.strip() for c in r.strip("|").split("|")]
        assert len(cells) == 2 and cells[0] and "`pedalpath." in cells[1], r


def test_citation_file_cites_the_software_and_both_papers() -> None:
    yaml = __import__("pytest").importorskip("yaml")
    cff = yaml.safe_load((MAP.parents[2] / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["title"].startswith("pedalpath")
    import pedalpath

    assert str(cff["version"]) == pedalpath.__version__
    titles = [r["title"] for r in cff["references"]]
    assert any("Cyclic Robot for Lower Limb Exercise" in t for t in titles)
    assert any("adjustable planar four-bar" in t for t in titles)
    assert cff["references"][0]["doi"] == "10.1115/1.4004648"
