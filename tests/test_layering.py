"""The numerical core never imports plotting, file formats or the CLI (STYLE.md, practice 1)."""

from __future__ import annotations

import ast
import pathlib

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "pedalpath"
CORE = ["paths.py", "shapes.py", "geometry.py", "units.py", "exceptions.py", "fourbar", "robot"]
FORBIDDEN = ("matplotlib", "pedalpath.cli", "pedalpath.plots", "pedalpath.report",
             "pedalpath.export", "pedalpath.animate", "pedalpath.design", "ezdxf", "tqdm", "PIL")


def _imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_core_modules_import_no_plotting_or_cli() -> None:
    files: list[pathlib.Path] = []
    for entry in CORE:
        p = SRC / entry
        files.extend(sorted(p.rglob("*.py")) if p.is_dir() else [p] if p.exists() else [])
    assert files, "no core modules found"
    offenders = {
        str(f.relative_to(SRC)): sorted(n for n in _imports(f) if n.startswith(FORBIDDEN))
        for f in files
    }
    assert {k: v for k, v in offenders.items() if v} == {}
