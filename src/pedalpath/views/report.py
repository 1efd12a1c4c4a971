"""A self-contained HTML report: one file, readable offline, nothing fetched.

:class:`Report` collects sections, paragraphs, figures (PNG, GIF, JPEG or SVG, embedded as
base64 ``data:`` URIs), tables and code blocks, and :meth:`Report.write` writes a single HTML
page with inline CSS and no external reference of any kind (no scripts, fonts, style sheets
or images from elsewhere), atomically (:func:`pedalpath.io.output.atomic_open`).

Every figure carries a numbered caption and, where it reproduces one, the paper figure it
corresponds to (``source="Vilas & Ghosal Fig. 4"``), so a reader can set ours beside the
published one.

>>> rep = Report("Example 1")                                    # doctest: +SKIP
>>> rep.section("Stage II").figure("fig4.png", "Generated vs desired paths",
...                                source="Vilas & Ghosal Fig. 4")
>>> rep.table(["path", "E_max [cm]"], [["40 cm", 2.8592]], caption="Errors")
>>> rep.write("report/index.html")
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import math
import numbers
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from pedalpath.exceptions import DesignError
from pedalpath.io.output import atomic_open

__all__ = ["FIGURE_DPI", "Report", "format_cell", "image_mime"]

MAX_IMAGE_BYTES = 50_000_000  # an embedded image larger than this is refused
FIGURE_DPI = 110  # resolution of matplotlib figures passed to Report.figure

_CSS = """
:root { --ink: #1d2330; --muted: #5b6475; --rule: #d6dbe4; --band: #f3f5f9; --accent: #1f5fbf; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: #fff;
       font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial,
             sans-serif; }
main { max-width: 60rem; margin: 0 auto; padding: 2rem 1.5rem 4rem; }
h1 { font-size: 1.9rem; margin: 0 0 .3rem; }
h2 { font-size: 1.35rem; margin: 2.2rem 0 .6rem; padding-bottom: .2rem;
     border-bottom: 1px solid var(--rule); }
.meta { color: var(--muted); font-size: .9rem; margin: 0 0 1.2rem; }
nav { background: var(--band); border-radius: 6px; padding: .6rem 1rem; font-size: .95rem; }
nav ol { margin: .2rem 0; padding-left: 1.4rem; }
a { color: var(--accent); }
figure { margin: 1.4rem 0; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--rule); border-radius: 4px; }
figcaption { color: var(--muted); font-size: .92rem; margin-top: .4rem; text-align: left; }
figcaption b, caption b { color: var(--ink); }
.source { font-style: italic; }
table { border-collapse: collapse; margin: 1.2rem 0; font-size: .93rem;
        font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; color: var(--muted); padding-bottom: .3rem; }
th, td { border-bottom: 1px solid var(--rule); padding: .3rem .7rem; }
th { background: var(--band); text-align: left; font-weight: 600; }
td.num { text-align: right; white-space: nowrap; }
pre { background: var(--band); padding: .8rem 1rem; border-radius: 6px; overflow-x: auto;
      font-size: .88rem; line-height: 1.4; }
footer { margin-top: 3rem; color: var(--muted); font-size: .85rem;
         border-top: 1px solid var(--rule); padding-top: .6rem; }
""".strip()


def image_mime(data: bytes) -> str:
    """MIME type of image ``data`` from its magic bytes (PNG, GIF, JPEG, SVG).

    Raises
    ------
    DesignError
        If ``data`` is none of these.
    """
    if data.startswith(b"\x89PNG\r\n\x1a\n"):
        return "image/png"
    if data[:6] in (b"GIF87a", b"GIF89a"):
        return "image/gif"
    if data.startswith(b"\xff\xd8\xff"):
        return "image/jpeg"
    head = data[:2048].lstrip().lower()
    if head.startswith(b"<svg") or (head.startswith(b"<?xml") and b"<svg" in head):
        return "image/svg+xml"
    raise DesignError(f"image: {data[:8]!r}... is not a PNG, GIF, JPEG or SVG image; expected "
                      "one of those", field="image")


def format_cell(value: Any, digits: int = 4) -> str:
    """Text of one table cell.

    Floats get ``digits`` significant digits, in fixed notation between 1e-3 and 1e6 and
    in scientific notation outside; ``-0`` prints as ``0``; NaN as an en dash, infinities as
    ``inf``; booleans as ``yes``/``no``; integers in full; anything else with ``str``.
    """
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        x = float(value)
        if math.isnan(x):
            return "\u2013"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        if x == 0.0:
            return "0"
        mag = math.floor(math.log10(abs(x)))
        if -3 <= mag < 6:
            decimals = max(digits - 1 - mag, 0)
            text = f"{x:.{decimals}f}"
            return "0" if float(text) == 0.0 else text
        return f"{x:.{digits - 1}e}"
    return str(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _slug(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in taken:
        slug, k = f"{base}-{k}", k + 1
    taken.add(slug)
    return slug


#: Stands for a figure's or table's number (or a section's anchor) in a block's HTML until
#: :meth:`Report.to_html` numbers the blocks in page order (NUL never occurs in escaped text
#: or base64).
_NUM = "\x00n\x00"


@dataclass(frozen=True)
class _Block:
    kind: str
    html: str
    title: str = ""  # a section's title (its anchor is made from it when the page renders)


class Report:
    """Builder of a one-file HTML report.

    Each method appends a block and returns the report, so calls chain.  Nothing is
    written until :meth:`write`.  Figures and tables are numbered, and sections given their
    anchors, when the page is rendered (:meth:`to_html`), in page order: reports built
    apart (in other processes) and joined with :meth:`extend` number as one.

    Parameters
    ----------
    title : str
        Page title and top heading.
    subtitle : str, optional
        A line under the title (the design file, the command).
    contents : bool
        Put a table of contents of the sections at the top.
    """

    def __init__(self, title: str, *, subtitle: str = "", contents: bool = True) -> None:
        if not isinstance(title, str) or not title.strip():
            raise DesignError(f"title: {title!r}; expected a non-empty string", field="title")
        self.title = title
        self.subtitle = subtitle
        self.contents = contents
        self._blocks: list[_Block] = []

    # ------------------------------------------------------------------ text
    def section(self, title: str) -> Report:
        """Start a section (an ``<h2>`` with an anchor, listed in the contents)."""
        self._blocks.append(_Block("section", f'<h2 id="{_NUM}">{html.escape(title)}</h2>',
                                   str(title)))
        return self

    def extend(self, other: Report) -> Report:
        """Append every block of ``other`` (its sections, text, figures and tables) after
        this report's; its title and subtitle are dropped.  Numbers and anchors follow the
        joined page's order (a section title already present gets the anchor ``-2``)."""
        if not isinstance(other, Report):
            raise DesignError(f"other: {type(other).__name__}; expected a Report",
                              field="other")
        self._blocks.extend(other._blocks)
        return self

    def paragraph(self, text: str) -> Report:
        """A paragraph of plain text (escaped; blank lines split paragraphs)."""
        for part in re.split(r"\n\s*\n", str(text).strip()):
            if part:
                self._blocks.append(_Block("p", f"<p>{html.escape(part)}</p>"))
        return self

    def code(self, text: str) -> Report:
        """A preformatted block (a command line, a design file, a JSON result)."""
        self._blocks.append(_Block("code", f"<pre><code>{html.escape(str(text))}</code></pre>"))
        return self

    # ------------------------------------------------------------------ images
    @staticmethod
    def _read_image(image: Any) -> bytes:
        if hasattr(image, "savefig"):  # a matplotlib Figure: rendered to PNG
            import io

            buf = io.BytesIO()
            image.savefig(buf, format="png", dpi=FIGURE_DPI)
            return buf.getvalue()
        if isinstance(image, bytes | bytearray | memoryview):
            data = bytes(image)
        else:
            p = FsPath(image)
            if not p.is_file():
                raise DesignError(f"image: {os.fspath(image)!r} is not a file; expected an "
                                  "image file or its bytes", field="image")
            if p.stat().st_size > MAX_IMAGE_BYTES:
                raise DesignError(f"image: {p} is over {MAX_IMAGE_BYTES} bytes; expected a "
                                  "smaller image", field="image")
            data = p.read_bytes()
        if not data:
            raise DesignError("image: empty; expected image bytes", field="image")
        return data

    def figure(self, image: Any, caption: str, *,
               source: str | None = None, alt: str | None = None,
               width: str | None = None) -> Report:
        """An embedded figure with a numbered caption.

        Parameters
        ----------
        image : path-like, bytes or matplotlib Figure
            A PNG, GIF, JPEG or SVG file, or its bytes, or a Figure (rendered to PNG at
            :data:`FIGURE_DPI`).
        caption : str
            What the figure shows.
        source : str, optional
            The paper figure it corresponds to (``"DeJong et al. 2011 Fig. 12"``); printed
            as "cf. <source>".  ``None``: a figure without a published counterpart.
        alt : str, optional
            Alternative text (default: the caption).
        width : str, optional
            CSS width of the image (``"60%"``, ``"480px"``); default its natural size, at
            most the page width.
        """
        data = self._read_image(image)
        mime = image_mime(data)
        return self._add_image(data, mime, caption, source, alt, width)

    def gif(self, image: str | os.PathLike[str] | bytes, caption: str, *,
            source: str | None = None, alt: str | None = None,
            width: str | None = None) -> Report:
        """An embedded animated GIF (an animation of the mechanism); see :meth:`figure`.

        Raises
        ------
        DesignError
            If the data is not a GIF.
        """
        data = self._read_image(image)
        if image_mime(data) != "image/gif":
            raise DesignError("gif: the data is not a GIF image; expected GIF87a/GIF89a data",
                              field="gif")
        return self._add_image(data, "image/gif", caption, source, alt, width)

    def _add_image(self, data: bytes, mime: str, caption: str, source: str | None,
                   alt: str | None, width: str | None) -> Report:
        if width is not None and not re.fullmatch(r"\d+(\.\d+)?(%|px|em|rem)", width):
            raise DesignError(f"width: {width!r}; expected a CSS width like '60%' or '480px'",
                              field="width")
        uri = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
        style = f' style="width:{width}"' if width else ""
        cap = f"<b>Figure {_NUM}.</b> {html.escape(caption)}"
        if source:
            cap += f' <span class="source">(cf. {html.escape(source)})</span>'
        self._blocks.append(_Block("figure", (
            f'<figure id="fig{_NUM}"><img src="{uri}" '
            f'alt="{html.escape(alt if alt is not None else caption, quote=True)}"{style}>'
            f"<figcaption>{cap}</figcaption></figure>")))
        return self

    # ------------------------------------------------------------------ tables
    def table(self, header: Sequence[str], rows: Iterable[Sequence[Any]],
              caption: str | None = None, *, digits: int = 4,
              source: str | None = None) -> Report:
        """A table; numbers are right-aligned and formatted by :func:`format_cell`.

        Parameters
        ----------
        header : sequence of str
            Column titles, with units (``"E_max [cm]"``).
        rows : iterable of sequences
            Cells; every row as long as the header.
        caption : str, optional
            Numbered caption.
        digits : int
            Significant digits of float cells.
        source : str, optional
            The paper table it corresponds to (``"Vilas & Ghosal Table 1"``).
        """
        head = [str(h) for h in header]
        if not head:
            raise DesignError("header: empty; expected at least one column", field="header")
        body = []
        for i, row in enumerate(rows):
            cells = list(row)
            if len(cells) != len(head):
                raise DesignError(f"rows[{i}]: {len(cells)} cells; expected {len(head)} (one "
                                  "per header column)", field="rows")
            tds = "".join(
                f'<td class="num">{html.escape(format_cell(c, digits))}</td>' if _is_number(c)
                else f"<td>{html.escape(format_cell(c, digits))}</td>" for c in cells)
            body.append(f"<tr>{tds}</tr>")
        cap = ""
        if caption or source:
            cap = f"<b>Table {_NUM}.</b> {html.escape(caption or '')}"
            if source:
                cap += f' <span class="source">(cf. {html.escape(source)})</span>'
            cap = f"<caption>{cap}</caption>"
        ths = "".join(f"<th>{html.escape(h)}</th>" for h in head)
        self._blocks.append(_Block("table", (
            f"<table>{cap}<thead><tr>{ths}</tr></thead><tbody>{''.join(body)}</tbody>"
            "</table>")))
        return self

    # ------------------------------------------------------------------ output
    @property
    def n_figures(self) -> int:
        """Figures (and GIFs) added so far."""
        return sum(b.kind == "figure" for b in self._blocks)

    @property
    def n_tables(self) -> int:
        """Tables added so far."""
        return sum(b.kind == "table" for b in self._blocks)

    def _numbered(self) -> tuple[list[str], list[tuple[str, str]]]:
        """The blocks' HTML with figures and tables numbered 1, 2, ... in page order and
        unique section anchors; and the contents, ``(anchor, title)`` per section."""
        count = {"figure": 0, "table": 0}
        taken: set[str] = set()
        sections: list[tuple[str, str]] = []
        out = []
        for b in self._blocks:
            if b.kind == "section":
                slug = _slug(b.title, taken)
                sections.append((slug, b.title))
                out.append(b.html.replace(_NUM, slug))
            elif b.kind in count:
                count[b.kind] += 1
                out.append(b.html.replace(_NUM, str(count[b.kind])))
            else:
                out.append(b.html)
        return out, sections

    def to_html(self, *, timestamp: bool = True) -> str:
        """The whole page as a string (``timestamp=False`` for byte-identical reruns)."""
        from pedalpath import __version__

        parts = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
                 '<meta name="viewport" content="width=device-width, initial-scale=1">',
                 f"<title>{html.escape(self.title)}</title>",
                 f"<style>\n{_CSS}\n</style>", "</head>", "<body>", "<main>",
                 f"<h1>{html.escape(self.title)}</h1>"]
        meta = html.escape(self.subtitle) if self.subtitle else ""
        if timestamp:
            stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
            meta = f"{meta} &middot; {stamp}" if meta else stamp
        if meta:
            parts.append(f'<p class="meta">{meta}</p>')
        blocks, sections = self._numbered()
        if self.contents and len(sections) > 1:
            items = "".join(f'<li><a href="#{s}">{html.escape(t)}</a></li>'
                            for s, t in sections)
            parts.append(f"<nav><b>Contents</b><ol>{items}</ol></nav>")
        parts += blocks
        parts += [f"<footer>Generated by pedalpath {html.escape(__version__)}. "
                  "Self-contained page: every image is embedded.</footer>",
                  "</main>", "</body>", "</html>"]
        return "\n".join(parts) + "\n"

    def write(self, path: str | os.PathLike[str], *, timestamp: bool = True) -> FsPath:
        """Write the page to ``path`` atomically (UTF-8); return the path."""
        target = FsPath(path)
        with atomic_open(target, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(self.to_html(timestamp=timestamp))
        return target
