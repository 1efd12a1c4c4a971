"""Sphinx directives of the pedalpath docs: the design-file reference from the readers.

``.. design-keys:: KIND`` renders a table of every key the readers accept that ``KIND``
adds (``synth``, ``path``, ``robot_check``, ``robot_simulate``, ``robot_faults``), from
:func:`pedalpath.design._schema.extract` (type, unit, default, range: what the reader's
getters say) and ``docs/reference/design_keys.toml`` (the meaning, written by hand).
``tests/test_docs_schema.py`` keeps the two key sets equal.
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from pathlib import Path
from typing import Any

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList

DESCRIPTIONS = Path(__file__).resolve().parents[1] / "reference" / "design_keys.toml"
SECTIONS = ("path", "synth", "robot_check", "robot_simulate", "robot_faults")


@functools.cache
def check_tables() -> frozenset[str]:
    """Top-level keys the robot reader reads on a plain robot file (``pedalpath new robot``,
    no simulation tables): the "robot design" section; other robot tables are the
    simulation's, ``[safety]`` and ``[faults]`` the fault runs'."""
    import tomllib as _t

    from pedalpath.design._schema import extract
    from pedalpath.io import templates
    from pedalpath.jobs import load_design

    keys, _ = extract([("new robot", _t.loads(templates.render("robot")), ".")],
                      load=load_design)
    return frozenset(k.split(".")[0].split("[")[0] for k, s in keys.items()
                     if "robot_check" in s.kinds)


@functools.cache
def schema() -> tuple[dict[str, Any], set[str]]:
    """``(canonical key -> KeySpec, path tables)``, extracted once per build."""
    from pedalpath.design._schema import canonical, extract
    from pedalpath.jobs import load_design

    keys, tables = extract(load=load_design)
    out: dict[str, Any] = {}
    for k, spec in keys.items():
        c = canonical(k, tables)
        if c in out:
            out[c].merge(spec)
        else:
            spec.key = c
            out[c] = spec
    return out, tables


def descriptions() -> dict[str, Any]:
    """The hand-written meanings, by canonical key (a string or a table with ``meaning``
    and optional ``default`` / ``allowed`` / ``unit`` / ``type`` overrides)."""
    return dict(tomllib.loads(DESCRIPTIONS.read_text())["keys"])


def section_of(spec: Any) -> str:
    """The reference section a key belongs to: path keys, synthesis, or the first robot
    kind (check < simulate < faults) whose reader asks for it."""
    from pedalpath.design._schema import PATH

    if spec.key.startswith(PATH + "."):
        return "path"
    if "synth" in spec.kinds and not spec.kinds - {"synth"}:
        return "synth"
    top = spec.key.split(".")[0].split("[")[0]
    if top in ("safety", "faults"):
        return "robot_faults"
    return "robot_check" if top in check_tables() else "robot_simulate"


def _num(x: float) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return f"{x:,}".replace(",", " ") if abs(x) >= 100_000 else str(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.3g}"
    return f"{x:.6g}"


def fmt_default(spec: Any) -> str:
    d = spec.default
    if d == "required":
        return "**required**"
    if d is None:
        return "not set"
    if d == "derived":
        return "derived"
    if isinstance(d, str):
        return f'``"{d}"``'
    if isinstance(d, tuple):
        return "[" + ", ".join(_num(x) for x in d) + "]"
    return _num(d)


def fmt_allowed(spec: Any) -> str:
    if spec.choices:
        return ", ".join(f'``"{c}"``' for c in spec.choices)
    parts = []
    lo, hi = spec.minimum, spec.maximum
    if lo == "derived" or hi == "derived":
        return "depends on the design"
    if lo is not None:
        parts.append(f"{'>=' if spec.min_inclusive else '>'} {_num(lo)}")
    if hi is not None and not (isinstance(hi, float) and math.isclose(hi, 1000.0)
                               and spec.unit == "m"):
        parts.append(f"{'<=' if spec.max_inclusive else '<'} {_num(hi)}")
    elif hi is not None:
        parts.append("<= 1000 m")
    return ", ".join(parts)


def _cell(text: str) -> str:
    """One table cell: on one line, Markdown-style `code` as reStructuredText ``code``."""
    one = " ".join(str(text).split())
    return re.sub(r"(?<!`)`([^`]+)`(?!`)", r"``\1``", one) or " "


def table_rst(section: str) -> list[str]:
    """The list-table of one section, as reStructuredText lines."""
    keys, _ = schema()
    desc = descriptions()
    rows = sorted((s for s in keys.values() if section_of(s) == section), key=lambda s: s.key)
    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 24 9 7 13 13 34",
             "   :class: design-keys", "",
             "   * - key", "     - type", "     - unit", "     - default", "     - allowed",
             "     - meaning"]
    for s in rows:
        d = desc.get(s.key, "")
        extra = d if isinstance(d, dict) else {"meaning": d}
        unit = extra.get("unit", s.unit or (f"{s.unit}" if s.unit else ""))
        if unit == "m":
            unit = "length"
        elif unit == "m^2":
            unit = "length^2"
        lines += [f"   * - ``{s.key}``",
                  f"     - {_cell(extra.get('type', s.type))}",
                  f"     - {_cell(unit)}",
                  f"     - {_cell(extra.get('default', fmt_default(s)))}",
                  f"     - {_cell(extra.get('allowed', fmt_allowed(s)))}",
                  f"     - {_cell(extra.get('meaning', ''))}"]
    return lines


class DesignKeys(Directive):
    """``.. design-keys:: SECTION``: the generated table of one section's keys."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        section = self.arguments[0]
        if section not in SECTIONS:
            raise self.error(f"design-keys: unknown section {section!r}; expected one of "
                             f"{', '.join(SECTIONS)}")
        node = nodes.container()
        self.state.nested_parse(StringList(table_rst(section), source="design-keys"),
                                self.content_offset, node)
        return node.children


class ShippedExample(Directive):
    """``.. shipped-example:: examples/NAME.toml``: the file as a TOML block when it is in
    the repository, else a note that it ships with a feature still landing."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        rel = self.arguments[0]
        f = Path(__file__).resolve().parents[2] / rel
        if f.is_file():
            block = nodes.literal_block(f.read_text(), f.read_text())
            block["language"] = "toml"
            cap = nodes.caption(rel, rel)
            box = nodes.container("", literal_block=True, classes=["literal-block-wrapper"])
            box += cap
            box += block
            return [box]
        note = nodes.note()
        note += nodes.paragraph(text=f"{rel} is not in this checkout yet: it ships with the "
                                     "feature this page describes.")
        return [note]


_LITERAL = re.compile(r"(``.*?``|:\w+:`[^`]*`|`[^`]*`_?)")


def escape_bars(lines: list[str]) -> None:
    """Escape the ``|`` of plain-text absolute values (``|x|``, ``|P1 + P2|``) in a
    docstring, in place, so that docutils does not read them as substitutions.  Literals,
    roles, math blocks, tables and line blocks are left as they are."""
    in_math = False
    math_indent = 0
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if in_math:
            if stripped and indent <= math_indent:
                in_math = False
            else:
                continue
        if stripped.startswith(".. math::"):
            in_math, math_indent = True, indent
            continue
        if "|" not in line or stripped.startswith(("| ", "+-", "+=")) or stripped == "|":
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(parts))


def _process_docstring(app: Any, what: str, name: str, obj: Any, options: Any,
                       lines: list[str]) -> None:
    if name in app.config.pedalpath_verbatim_docstrings:
        # a docstring that does not parse as reStructuredText yet: shown as written
        body = ["    " + line for line in lines]
        lines[:] = ["(shown verbatim: this docstring does not parse as reStructuredText)",
                    "", "::", "", *body, ""]
        return
    escape_bars(lines)


def _skip_member(app: Any, what: str, name: str, obj: Any, skip: bool, options: Any
                 ) -> bool | None:
    """Skip a class's data attributes (dataclass fields): the numpydoc ``Attributes``
    section of the class documents them; methods and properties stay."""
    import inspect

    if what == "class" and not (inspect.isroutine(obj) or isinstance(obj, property)
                                or inspect.isclass(obj)):
        return True
    return None


def setup(app: Any) -> dict[str, Any]:
    app.connect("autodoc-skip-member", _skip_member)
    app.add_config_value("pedalpath_verbatim_docstrings", [], "env")
    app.connect("autodoc-process-docstring", _process_docstring, priority=400)
    app.add_directive("design-keys", DesignKeys)
    app.add_directive("shipped-example", ShippedExample)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
