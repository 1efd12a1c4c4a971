"""The synthesized four-bar in the designer page: drawn over the target paths, its table, and
its DXF / SVG / CSV / TOML files.

The oracles are the command line and the job layer, never the page: the table's numbers
(each cell carries the ``--json`` value it shows in ``data-value`` and its key path in
``data-key``) equal those of ``pedalpath synth examples/vilas_example1.toml --json`` run as
a subprocess, to 1e-9 relative; the files the page downloads equal the files ``pedalpath
synth --export dxf,svg,csv`` writes for the same design (DXF entity by entity with ezdxf,
SVG element by element at the 6 digits it prints, CSV number by number), and the TOML runs
again under the CLI to the same four-bar.  The route behind the buttons,
``POST /api/fourbar/export``, is checked without a browser against
:func:`pedalpath.jobs.exports.export_synth` of the outcome itself.

Without /usr/bin/chromium the browser tests are skipped, except under ``CI=true`` where that
fails.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import math
import re
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import ezdxf
import numpy as np
import pytest

from _browser import ARGS, CHROMIUM, need_browser

ROOT = Path(__file__).resolve().parents[1]
EX1 = ROOT / "examples" / "vilas_example1.toml"
SVG = "{http://www.w3.org/2000/svg}"
INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"
#: The table against ``synth --json`` (the page's job and the CLI are separate processes:
#: equal up to round-off in the last digits).
REL = 1e-9
#: The files against the CLI's: the mechanism crosses JSON in the file's unit (cm) and back
#: to metres, a few ulps [cm].
FILE_TOL = 1e-9
JOB_TIMEOUT_MS = 240_000
#: The buttons of the Four-bar panel: data-testid -> the file the CLI writes (stem "fourbar").
BUTTONS = {"download-dxf": "fourbar.dxf", "download-svg": "fourbar.svg",
           "download-csv": "fourbar_curves.csv", "download-points-csv": "fourbar_points.csv",
           "download-fourbar-toml": "fourbar.toml"}
_NUM = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


# ------------------------------------------------------------------ the files, compared
def _same_csv(got: bytes, ref: Path) -> list[list[str]]:
    """Same header, rows and names; every number within FILE_TOL; returns the rows."""
    a = list(csv.reader(io.StringIO(got.decode("utf-8"))))
    b = list(csv.reader(ref.open(newline="", encoding="utf-8")))
    assert a[0] == b[0]
    assert len(a) == len(b)
    for ra, rb in zip(a[1:], b[1:], strict=True):
        assert ra[0] == rb[0]  # the path's name
        np.testing.assert_allclose([float(v) for v in ra[1:]], [float(v) for v in rb[1:]],
                                   rtol=1e-12, atol=FILE_TOL)
    return a


def _same_svg(got: bytes, ref: Path) -> ET.Element:
    """Well-formed, the same elements and attributes; numbers at the 6 digits printed."""
    root = ET.fromstring(got)
    assert root.tag == f"{SVG}svg"
    a, b = got.decode("utf-8"), ref.read_text(encoding="utf-8")
    assert _NUM.sub("#", a) == _NUM.sub("#", b)
    na = np.array([float(v) for v in _NUM.findall(a)])
    nb = np.array([float(v) for v in _NUM.findall(b)])
    # 6 significant digits: a last digit may round the other way
    np.testing.assert_allclose(na, nb, rtol=1.1e-5, atol=1e-6 * np.abs(nb).max())
    return root


def _entity(e: Any) -> tuple[str, str, list[float], str]:
    kind = e.dxftype()
    if kind == "LINE":
        xy = [*e.dxf.start, *e.dxf.end]
    elif kind == "CIRCLE":
        xy = [*e.dxf.center, e.dxf.radius]
    elif kind == "LWPOLYLINE":
        xy = [v for p in e.get_points("xy") for v in p]
    elif kind == "TEXT":
        xy = [*e.dxf.insert, e.dxf.height]
    else:
        xy = []
    return kind, e.dxf.layer, [float(v) for v in xy], e.dxf.text if kind == "TEXT" else ""


def _same_dxf(got: Path, ref: Path) -> Any:
    """Parsed by ezdxf; the same units, layers and entities, coordinates within FILE_TOL."""
    a, b = ezdxf.readfile(got), ezdxf.readfile(ref)
    assert a.header["$INSUNITS"] == b.header["$INSUNITS"]
    assert [la.dxf.name for la in a.layers] == [la.dxf.name for la in b.layers]
    ea, eb = [_entity(e) for e in a.modelspace()], [_entity(e) for e in b.modelspace()]
    assert [(k, la, len(v), t) for k, la, v, t in ea] == [(k, la, len(v), t)
                                                          for k, la, v, t in eb]
    for (_, _, va, _), (_, _, vb, _) in zip(ea, eb, strict=True):
        np.testing.assert_allclose(va, vb, rtol=0, atol=FILE_TOL)
    return a


# ------------------------------------------------------------------ the route, no browser
@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Example 1 on a 12 x 12 Stage I grid (the page's fast setting) through the job layer,
    and its ``--export dxf,svg,csv`` files written by the CLI's writer."""
    from pedalpath import jobs
    from pedalpath.io.output import OutputDir
    from pedalpath.jobs.exports import export_synth

    doc = tomllib.loads(EX1.read_text(encoding="utf-8"))
    doc.pop("paper")
    doc["stage1"]["cells"] = [12, 12]
    doc["stage2"].update(l3_cells=4, beta_cells=2)
    doc["stage3"]["refine"] = False  # the files need a four-bar, not the best one
    out = jobs.run("synth", jobs.load_design(doc, "synth", allow_files=False))
    folder = tmp_path_factory.mktemp("cli_files")
    with OutputDir(folder) as od:
        export_synth(out, ["dxf", "svg", "csv"], od, "fourbar")  # type: ignore[arg-type]
    return {"doc": doc, "result": json.loads(json.dumps(out.to_dict())), "folder": folder}


@pytest.fixture(scope="module")
def client() -> Any:
    from fastapi.testclient import TestClient

    from pedalpath.server import Settings, create_app

    with TestClient(create_app(Settings(workers=1, check_workers=0))) as c:
        yield c


def _export(client: Any, doc: dict[str, Any], mech: dict[str, Any], fmt: str) -> Any:
    return client.post("/api/fourbar/export", json={"design": doc, "mechanism": mech,
                                                    "format": fmt})


def test_export_route_writes_the_files_of_synth_export(small_run: dict[str, Any], client: Any,
                                                       tmp_path: Path) -> None:
    doc, mech, ref = small_run["doc"], small_run["result"]["mechanism"], small_run["folder"]
    for fmt, name in (("dxf", "fourbar.dxf"), ("svg", "fourbar.svg"),
                      ("curves_csv", "fourbar_curves.csv"),
                      ("points_csv", "fourbar_points.csv")):
        r = _export(client, doc, mech, fmt)
        assert r.status_code == 200, r.text
        assert r.headers["content-disposition"] == f'attachment; filename="{name}"'
        if fmt == "dxf":
            (tmp_path / name).write_bytes(r.content)
            dxf = _same_dxf(tmp_path / name, ref / name)
            assert dxf.header["$INSUNITS"] == 5  # cm, the design's unit
        elif fmt == "svg":
            _same_svg(r.content, ref / name)
        else:
            _same_csv(r.content, ref / name)


def test_export_route_toml_is_the_design_with_the_four_bar_in_its_comment(
        small_run: dict[str, Any], client: Any) -> None:
    doc, mech = small_run["doc"], small_run["result"]["mechanism"]
    r = _export(client, doc, mech, "toml")
    assert r.status_code == 200
    text = r.text
    assert tomllib.loads(text) == doc
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert "adjusted between paths: l2" in head[4]
    for i, p in enumerate(mech["paths"]):  # every number as Python prints it: exact
        assert f"#   path {i + 1}: l1 = {p['l1']!r}, l2 = {p['l2']!r}" in text


@pytest.mark.parametrize(("change", "field", "words"), [
    (lambda m: m["paths"].pop(), "mechanism.paths", "2 settings; expected one per path"),
    (lambda m: m.update(length_unit="mm"), "mechanism.length_unit", "expected the design's"),
    (lambda m: m["paths"][1].update(l2=-1.0), "mechanism.paths[1].l2",
     "-1.0; expected a finite length > 0 [cm]"),
    (lambda m: m["paths"][0].update(mode=0), "mechanism.paths.0.mode", "mode"),
], ids=["settings", "unit", "length", "mode"])
def test_export_route_refuses_a_four_bar_that_is_not_the_design_s(
        small_run: dict[str, Any], client: Any, change: Any, field: str, words: str) -> None:
    mech = copy.deepcopy(small_run["result"]["mechanism"])
    change(mech)
    r = _export(client, small_run["doc"], mech, "dxf")
    assert r.status_code == 422
    assert r.json()["field"] == field
    assert words in r.json()["error"]


def test_export_route_refuses_a_bad_design_and_format(small_run: dict[str, Any],
                                                      client: Any) -> None:
    mech = small_run["result"]["mechanism"]
    bad = {**small_run["doc"], "adjustment": "sideways"}
    assert _export(client, bad, mech, "dxf").json()["field"] == "adjustment"
    assert _export(client, small_run["doc"], mech, "pdf").status_code == 422


# ------------------------------------------------------------------ the page
def _key(doc: Any, key: str) -> Any:
    for part in key.split("."):
        doc = doc[int(part)] if part.isdigit() else doc[part]
    return doc


_CELLS = """() => [...document.querySelectorAll('#fb-mechanism [data-key]')].map((e) =>
  [e.dataset.key, e.dataset.value === undefined ? null : e.dataset.value, e.textContent])"""
_DRAWING = """() => { const q = (s) => [...document.querySelectorAll('#fourbar ' + s)];
  return { targets: q('[data-testid=fourbar-target]').length,
    traces: q('[data-testid=fourbar-trace]').map((e) => e.getAttribute('d').split('L').length),
    pivots: q('[data-testid=fourbar-pivot]').map((e) =>
      [e.dataset.name, +e.dataset.x, +e.dataset.y]),
    links: q('[data-testid=fourbar-link]').map((e) => e.dataset.link).sort(),
    xlabel: q('[data-testid=fourbar-xlabel]')[0].textContent,
    ylabel: q('[data-testid=fourbar-ylabel]')[0].textContent,
    xticks: q('[data-testid=fourbar-tick-x]').length,
    yticks: q('[data-testid=fourbar-tick-y]').length,
    legend: q('[data-testid=fourbar-legend-item]').map((e) => e.textContent) }; }"""


def _open(p: Any, server_url: str, errors: list[str]) -> tuple[Any, Any]:
    browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
    ctx = browser.new_context(accept_downloads=True, viewport={"width": 1400, "height": 1000})
    page = ctx.new_page()
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server_url)
    page.wait_for_function("() => window.pp && window.pp.verdicts > 0 && window.pp.fourbar "
                           "&& document.querySelectorAll('#fb-paths .fbpath').length === 3",
                           timeout=60_000)
    return browser, page


def _synthesize(page: Any) -> dict[str, Any]:
    n = page.evaluate("() => window.pp.fourbar.drawn")
    page.get_by_test_id("run-synth").click()
    page.wait_for_function(f"() => window.pp.fourbar.drawn > {n}", timeout=JOB_TIMEOUT_MS)
    return page.evaluate("() => ({design: window.pp.fourbar.design, job: window.pp.fourbar.job})")


def _download(page: Any, testid: str, folder: Path) -> Path:
    with page.expect_download() as dl:
        page.get_by_test_id(testid).click()
    target = folder / dl.value.suggested_filename
    dl.value.save_as(target)
    return target


def _check_table(cells: list[list[Any]], ref: dict[str, Any], n: int) -> None:
    """Every number of the table is the reference's at REL; lengths shown to 3 decimals."""
    keys = [k for k, _, _ in cells]
    for i in range(n):  # every setting's lengths, angles and mode, and its path's E_max
        for k in ("l1", "l2", "l3", "l4", "l5", "beta", "delta", "mode"):
            assert f"mechanism.paths.{i}.{k}" in keys
        assert f"paths.{i}.e_max" in keys
    assert {"mechanism.A.0", "mechanism.A.1", "e_total"} <= set(keys)
    for key, value, text in cells:
        want = _key(ref, key)
        assert value is not None, key
        assert math.isclose(float(value), want, rel_tol=REL, abs_tol=1e-12), (key, value, want)
        if key.split(".")[-1] in ("l1", "l2", "l3", "l4", "l5", "e_max", "0", "1"):
            assert text == f"{float(value):.3f}", (key, text)


def _cli(*args: str, cwd: Path) -> dict[str, Any]:
    r = subprocess.run([sys.executable, "-m", "pedalpath.cli", "synth", *args, "--json"],
                       capture_output=True, text=True, check=False, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)  # type: ignore[no-any-return]


@pytest.mark.slow
def test_example1_in_the_page_is_the_cli_s(server_url: str, tmp_path: Path) -> None:
    """Example 1 as the server ships it (crank_length, 40 x 40, Stage III): the drawing, the
    table against ``synth --json`` and every download against ``synth --export``."""
    need_browser()
    from playwright.sync_api import sync_playwright

    cli_dir = tmp_path / "cli"
    cli_dir.mkdir()
    (cli_dir / "fourbar.toml").write_bytes(EX1.read_bytes())  # the stem the page's files use
    ref = _cli("fourbar.toml", "--export", "dxf,svg,csv", "--out", ".", cwd=cli_dir)
    got = tmp_path / "page"
    got.mkdir()
    errors: list[str] = []
    with sync_playwright() as p:
        browser, page = _open(p, server_url, errors)
        # the file's adjustment and grid are the form's
        assert page.input_value("#fb-adjust") == "crank_length"
        assert page.input_value("#fb-cells") == "40"
        assert page.get_by_test_id("download-dxf").is_disabled()
        run = _synthesize(page)
        page.locator("#fourbar").scroll_into_view_if_needed()
        page.screenshot(path=tmp_path / "fourbar.png", full_page=True)
        cells = page.evaluate(_CELLS)
        drawing = page.evaluate(_DRAWING)
        reassembly = page.get_by_test_id("fourbar-reassembly").get_attribute("data-value")
        adjusted = page.locator("table.fourbar th.adjusted").all_text_contents()
        rows = page.get_by_test_id("fourbar-row").count()
        files = {t: _download(page, t, got) for t in BUTTONS}
        browser.close()
    assert errors == []
    doc = tomllib.loads(EX1.read_text(encoding="utf-8"))
    doc.pop("paper")
    assert run["design"] == doc  # the page ran the example itself
    assert run["job"]["state"] == "done"
    names = [p["name"] for p in ref["paths"]]

    # the table: every number that of `pedalpath synth ... --json`
    assert rows == 3
    _check_table(cells, ref, 3)
    assert reassembly == json.dumps(ref["mechanism"]["reassembly"])
    assert adjusted == ref["mechanism"]["adjusted"] == ["l2"]

    # the drawing: three target paths, three traces, the ground pivots where the JSON has
    # them, the four links, labelled axes in the file's unit
    assert drawing["targets"] == 3 and len(drawing["traces"]) == 3
    assert min(drawing["traces"]) > 50  # a crank turn, not a few points
    assert [n for n, _, _ in drawing["pivots"]] == ["A", "D"]
    A, D = ref["mechanism"]["A"], ref["mechanism"]["paths"][0]["D"]
    np.testing.assert_allclose(drawing["pivots"][0][1:], A, rtol=REL, atol=1e-12)
    np.testing.assert_allclose(drawing["pivots"][1][1:], D, rtol=REL, atol=1e-9)
    assert drawing["links"] == ["coupler", "crank", "ground", "rocker"]
    assert (drawing["xlabel"], drawing["ylabel"]) == ("x [cm]", "y [cm]")
    assert drawing["xticks"] >= 4 and drawing["yticks"] >= 4
    assert drawing["legend"] == names

    # the files: those of `pedalpath synth fourbar.toml --export dxf,svg,csv`
    assert {t: f.name for t, f in files.items()} == BUTTONS
    dxf = _same_dxf(files["download-dxf"], cli_dir / "fourbar.dxf")
    assert [la.dxf.name for la in dxf.layers if la.dxf.name in names] == names
    svg = _same_svg(files["download-svg"].read_bytes(), cli_dir / "fourbar.svg")
    assert [g.get(INKSCAPE_LABEL) for g in svg.findall(f"{SVG}g")] == names
    _same_csv(files["download-csv"].read_bytes(), cli_dir / "fourbar_curves.csv")
    pts = _same_csv(files["download-points-csv"].read_bytes(), cli_dir / "fourbar_points.csv")
    for i, name in enumerate(names):  # eq. (30): the points' largest error is the E_max shown
        e = max(float(r[4]) for r in pts[1:] if r[0] == name)
        shown = next(float(v) for k, v, _ in cells if k == f"paths.{i}.e_max")
        assert math.isclose(e, shown, rel_tol=REL)

    # the TOML: the design, the four-bar in its comment, and the CLI finds it again
    text = files["download-fourbar-toml"].read_text(encoding="utf-8")
    assert tomllib.loads(text) == doc
    assert f"l2 = {ref['mechanism']['paths'][2]['l2']!r}" in text
    again = _cli(str(files["download-fourbar-toml"]), cwd=tmp_path)
    for key, _, _ in cells:
        assert math.isclose(_key(again, key), _key(ref, key), rel_tol=REL, abs_tol=1e-12)


@pytest.mark.slow
def test_a_drawn_path_alone_is_synthesized_drawn_and_exported(server_url: str,
                                                              tmp_path: Path) -> None:
    """One path drawn in the editor (a point of the ellipse dragged), the 12 x 12 grid: one
    setting, nothing adjusted, its files; the device's own DXF button still gives the robot."""
    need_browser()
    from playwright.sync_api import sync_playwright

    from pedalpath import jobs

    errors: list[str] = []
    with sync_playwright() as p:
        browser, page = _open(p, server_url, errors)
        with page.expect_download() as dl:  # the device's DXF, a button of its own
            page.click("#download-dxf")
        device = dl.value.suggested_filename
        point = page.get_by_test_id("path-point").nth(63)  # 2 px keep the path valid
        point.scroll_into_view_if_needed()  # the click on the Downloads card scrolled
        box = point.bounding_box()
        assert box is not None
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + 2, y, steps=2)
        page.mouse.up()
        page.wait_for_function("() => window.pp.state.doc.path.points && !window.pp.live.busy")
        while page.locator("#fb-paths .fbpath button").count():
            page.locator("#fb-paths .fbpath button").first.click()
        page.click("#fb-add-current")
        page.select_option("#fb-cells", "12")
        run = _synthesize(page)
        cells = page.evaluate(_CELLS)
        drawing = page.evaluate(_DRAWING)
        adjusted = page.locator("table.fourbar th.adjusted").count()
        dxf = _download(page, "download-dxf", tmp_path)
        toml_file = _download(page, "download-fourbar-toml", tmp_path)
        browser.close()
    assert errors == []
    design = run["design"]
    assert len(design["paths"]) == 1 and "points" in design["paths"][0]
    ref = json.loads(json.dumps(
        jobs.run("synth", jobs.load_design(design, "synth", allow_files=False)).to_dict()))
    _check_table(cells, ref, 1)
    assert adjusted == 0 and ref["mechanism"]["adjusted"] == []
    assert drawing["targets"] == 1 and len(drawing["traces"]) == 1
    assert [n for n, _, _ in drawing["pivots"]] == ["A", "D"]
    name = design["paths"][0]["name"]
    assert drawing["legend"] == [name]
    doc = ezdxf.readfile(dxf)
    assert [la.dxf.name for la in doc.layers if la.dxf.name == name] == [name]
    assert tomllib.loads(toml_file.read_text(encoding="utf-8")) == design
    assert device == "robot.dxf"
