"""The self-contained HTML report (pedalpath.views.report)."""

from __future__ import annotations

import base64
import io
import math
import os
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pedalpath.exceptions import DesignError
from pedalpath.views.report import Report, format_cell, image_mime

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")


class Collect(HTMLParser):
    """Every start tag with its attributes, plus the text of <style>."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.style = ""
        self._in_style = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        self._in_style = tag == "style"

    def handle_endtag(self, tag: str) -> None:
        if tag == "style":
            self._in_style = False

    def handle_data(self, data: str) -> None:
        if self._in_style:
            self.style += data


def png_bytes() -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3), dpi=80)
    t = np.linspace(0, 2 * np.pi, 100)
    ax.plot(20 * np.cos(t), 4 + 8 * np.abs(np.sin(t)))
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def gif_bytes(frames: int = 3) -> bytes:
    imgs = []
    for k in range(frames):
        im = Image.new("RGB", (60, 40), "white")
        for x in range(10 + 10 * k, 20 + 10 * k):
            for y in range(10, 30):
                im.putpixel((x, y), (200, 30, 30))
        imgs.append(im)
    buf = io.BytesIO()
    imgs[0].save(buf, format="GIF", save_all=True, append_images=imgs[1:], duration=100, loop=0)
    return buf.getvalue()


def build(tmp_path: Path) -> tuple[Report, Path]:
    png = tmp_path / "fig4.png"
    png.write_bytes(png_bytes())
    rep = Report("Vilas & Ghosal Example 1", subtitle="examples/vilas_example1.toml")
    rep.section("Stage II").paragraph("Generated against desired paths.\n\nSecond paragraph.")
    rep.figure(png, "Generated vs desired paths", source="Vilas & Ghosal Fig. 4")
    rep.section("Animation").gif(gif_bytes(), "The mechanism through its strides",
                                 source="Vilas & Ghosal Fig. 3")
    rep.section("Errors").table(
        ["path", "E_max [cm]", "paper [cm]", "ok"],
        [["stride 40 cm", 2.85919, 2.8592, True], ["stride 54 cm", 3.0108, math.nan, False]],
        caption="Maximum path errors", source="Vilas & Ghosal sec. 5.1")
    rep.code("pedalpath synth examples/vilas_example1.toml --json")
    out = rep.write(tmp_path / "report" / "index.html")
    return rep, out


def data_uris(html_text: str) -> list[str]:
    p = Collect()
    p.feed(html_text)
    return [a["src"] or "" for t, a in p.tags if t == "img"]


def test_report_self_contained_and_images_decode(tmp_path: Path) -> None:
    rep, out = build(tmp_path)
    text = out.read_text(encoding="utf-8")
    p = Collect()
    p.feed(text)
    imgs = [a for t, a in p.tags if t == "img"]
    assert len(imgs) == 2 == rep.n_figures
    formats = []
    for a in imgs:
        src = a["src"] or ""
        head, b64 = src.split(",", 1)
        assert head in ("data:image/png;base64", "data:image/gif;base64")
        im = Image.open(io.BytesIO(base64.b64decode(b64, validate=True)))
        im.load()
        formats.append((im.format, getattr(im, "n_frames", 1)))
    assert formats == [("PNG", 1), ("GIF", 3)]
    # no external reference of any kind
    for tag, attrs in p.tags:
        assert tag not in ("link", "script", "iframe", "object", "embed")
        for k, v in attrs.items():
            if k in ("src", "href", "srcset", "poster", "data"):
                assert v is not None and (v.startswith("data:") or v.startswith("#")), (tag, k)
    assert "url(" not in p.style and "@import" not in p.style
    assert "http://" not in text and "https://" not in text
    # captions name the paper figures
    assert "cf. Vilas &amp; Ghosal Fig. 4" in text and "cf. Vilas &amp; Ghosal Fig. 3" in text
    assert text.count("<figcaption>") == 2
    # contents list the three sections
    assert [a["href"] for t, a in p.tags if t == "a"] == ["#stage-ii", "#animation", "#errors"]


def test_report_table_cells_formatted(tmp_path: Path) -> None:
    _, out = build(tmp_path)
    text = out.read_text(encoding="utf-8")
    assert '<td class="num">2.859</td>' in text  # 4 significant digits
    assert '<td class="num">\u2013</td>' in text  # NaN
    assert "<td>yes</td>" in text and "<td>no</td>" in text
    assert text.count("<tr>") == 3  # header + two rows
    assert "<b>Table 1.</b> Maximum path errors" in text


@pytest.mark.parametrize(("value", "text"), [
    (2.85919, "2.859"), (11.0268, "11.03"), (1150.0, "1150"), (0.0023, "0.002300"),
    (0.00012345, "1.234e-04"), (1234567.0, "1.235e+06"), (-0.0, "0"), (0.0, "0"),
    (math.nan, "\u2013"), (math.inf, "inf"), (-math.inf, "-inf"), (True, "yes"),
    (np.bool_(False), "no"), (21, "21"), (np.int64(-3), "-3"), (np.float32(0.5), "0.5000"),
    ("stride", "stride"), (-4.99996e-4, "-5.000e-04"),
])
def test_format_cell(value: object, text: str) -> None:
    assert format_cell(value) == text


def test_report_is_byte_identical_without_timestamp(tmp_path: Path) -> None:
    rep = Report("t").paragraph("x").table(["a [m]"], [[1.5]])
    a = rep.write(tmp_path / "a.html", timestamp=False).read_bytes()
    b = rep.write(tmp_path / "b.html", timestamp=False).read_bytes()
    assert a == b and a.decode() == rep.to_html(timestamp=False)


def test_report_escapes_text() -> None:
    html_text = Report("<b>x</b>").paragraph("a < b & c").code("<script>").to_html()
    assert "<b>x</b>" not in html_text.split("<style>")[0]
    assert "a &lt; b &amp; c" in html_text and "&lt;script&gt;" in html_text


def test_matplotlib_figure_embedded_as_png() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    text = Report("m").figure(fig, "line", source="DeJong et al. 2011 Fig. 12").to_html()
    plt.close(fig)
    im = Image.open(io.BytesIO(base64.b64decode(data_uris(text)[0].split(",", 1)[1])))
    assert im.format == "PNG" and im.size == (220, 110)  # 2 x 1 in at FIGURE_DPI = 110


def test_svg_figure_embedded(tmp_path: Path) -> None:
    svg = (b'<?xml version="1.0"?><svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1">'
           b'<circle cx=".5" cy=".5" r=".4"/></svg>')
    text = Report("s").figure(svg, "circle").to_html()
    uri = data_uris(text)[0]
    assert uri.startswith("data:image/svg+xml;base64,")
    assert base64.b64decode(uri.split(",", 1)[1]) == svg


def _numbers(text: str, what: str) -> list[int]:
    import re

    return [int(n) for n in re.findall(rf"<b>{what} (\d+)\.</b>", text)]


def test_extend_numbers_the_joined_page_as_if_built_in_one() -> None:
    """Reports built apart (pickled through a worker process) and joined with ``extend``
    render exactly as the same calls made on one report: figures and tables numbered 1, 2,
    ... in page order, one anchor per section, a repeated title's anchor suffixed."""
    import pickle

    gif = gif_bytes(2)

    def part_a(r: Report) -> Report:
        return (r.section("Results").table(["x"], [[1.0]], caption="first")
                .figure(gif, "a figure").table(["y"], [[2.0]], caption="second"))

    def part_b(r: Report) -> Report:
        return (r.section("Results").figure(gif, "b figure", source="paper Fig. 2")
                .table(["z"], [[3]], caption="third").section("Closing").paragraph("end"))

    whole = part_b(part_a(Report("joined", subtitle="s")))
    head = Report("joined", subtitle="s")
    a = pickle.loads(pickle.dumps(part_a(Report("a"))))
    b = pickle.loads(pickle.dumps(part_b(Report("b"))))
    joined = head.extend(a).extend(b)
    text = joined.to_html(timestamp=False)
    assert text == whole.to_html(timestamp=False)
    assert _numbers(text, "Figure") == [1, 2] and _numbers(text, "Table") == [1, 2, 3]
    assert '<figure id="fig1">' in text and '<figure id="fig2">' in text
    assert text.index("a figure") < text.index("b figure")
    p = Collect()
    p.feed(text)
    assert [a["href"] for t, a in p.tags if t == "a"] == ["#results", "#results-2",
                                                          "#closing"]
    assert [a["id"] for t, a in p.tags if t == "h2"] == ["results", "results-2", "closing"]
    assert joined.n_figures == 2 and joined.n_tables == 3
    assert "\x00" not in text
    # the parts themselves are unchanged and still number from 1
    assert _numbers(b.to_html(), "Figure") == [1] and _numbers(b.to_html(), "Table") == [1]
    with pytest.raises(DesignError, match="other: str; expected a Report"):
        head.extend("not a report")  # type: ignore[arg-type]


@pytest.mark.parametrize(("call", "match"), [
    (lambda r: r.figure(b"not an image", "x"), "not a PNG"),
    (lambda r: r.figure(b"", "x"), "image: empty"),
    (lambda r: r.figure("/nonexistent/fig.png", "x"), "is not a file"),
    (lambda r: r.gif(png_bytes(), "x"), "not a GIF"),
    (lambda r: r.table(["a", "b"], [[1.0]]), r"rows\[0\]: 1 cells; expected 2"),
    (lambda r: r.table([], []), "header: empty"),
    (lambda r: r.figure(gif_bytes(1), "x", width="100; color: red"), "width"),
])
def test_report_bad_input(call: object, match: str) -> None:
    with pytest.raises(DesignError, match=match):
        call(Report("r"))  # type: ignore[operator]


def test_image_mime_magic() -> None:
    assert image_mime(png_bytes()) == "image/png"
    assert image_mime(gif_bytes(1)) == "image/gif"
    assert image_mime(b"\xff\xd8\xff\xe0rest") == "image/jpeg"
    assert image_mime(b"  <svg xmlns='http://www.w3.org/2000/svg'/>") == "image/svg+xml"


# ------------------------------------------------------------------------------ browser
_CHECK_SCRIPT = (
    "<script>window.addEventListener('load', function () {"
    " var n = 0, broken = 0;"
    " for (const im of document.images) { n++; if (!im.complete || im.naturalWidth === 0)"
    " broken++; }"
    " document.body.setAttribute('data-images', n);"
    " document.body.setAttribute('data-broken', broken); });</script>"
)


def _chromium() -> str | None:
    """$PEDALPATH_CHROMIUM if set, else the first Chromium on PATH (/usr/bin/chromium)."""
    for name in (os.environ.get("PEDALPATH_CHROMIUM", ""), *CHROMIUM_NAMES):
        if not name:
            continue
        found = shutil.which(name)
        if found:
            return found
    return None


def _run_chromium(exe: str, page: Path, tmp: Path, *extra: str) -> subprocess.CompletedProcess:
    args = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--disable-dev-shm-usage",
            f"--user-data-dir={tmp / 'chromium-profile'}",
            "--window-size=1200,2000", *extra, page.resolve().as_uri()]
    return subprocess.run(args, capture_output=True, text=True, timeout=60, check=False)


def _image_counts(exe: str, html_text: str, tmp: Path, name: str) -> tuple[int, int]:
    page = tmp / name
    page.write_text(html_text.replace("</body>", _CHECK_SCRIPT + "</body>"), encoding="utf-8")
    dom = _run_chromium(exe, page, tmp, "--dump-dom").stdout
    p = Collect()
    p.feed(dom)
    body = next(a for t, a in p.tags if t == "body")
    return int(body["data-images"] or -1), int(body["data-broken"] or -1)


def test_report_renders_in_chromium(tmp_path: Path) -> None:
    """Headless Chromium renders the page: the screenshot is not blank and no image is
    broken (checked by a load-time script; a page with a corrupt image is the control)."""
    exe = _chromium()
    if exe is None:
        msg = ("headless Chromium not found (install Debian's 'chromium' package: "
               "apt-get install -y chromium)")
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(msg + "; it is required under CI")
        pytest.skip(msg)
    rep, out = build(tmp_path)
    shot = tmp_path / "shot.png"
    res = _run_chromium(exe, out, tmp_path, f"--screenshot={shot}")
    assert shot.exists(), res.stderr[-2000:]
    im = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert im.shape == (2000, 1200)
    non_white = float(np.mean(im < 245))
    assert im.std() > 10.0 and 0.01 < non_white < 0.9
    assert _image_counts(exe, out.read_text(encoding="utf-8"), tmp_path, "check.html") == (2, 0)
    # control: the detector does see a corrupt image
    bad = Report("control").figure(b"\x89PNG\r\n\x1a\n" + b"\x00" * 40, "corrupt").to_html()
    assert _image_counts(exe, bad, tmp_path, "control.html") == (1, 1)
