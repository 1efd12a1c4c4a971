"""Benchmark: the designer page's click-to-drawing time of a four-bar synthesis.

Goals (issue, "In the page"): a drawn single path synthesized and drawn in under 1 s, and
Vilas & Ghosal's Example 1 (three strides) in under 3 s, from the click on Synthesize to the
four-bar drawn over the target paths.

Starts ``pedalpath serve``'s app under uvicorn (its own process), opens the page in Debian's
Chromium (Playwright, ``/usr/bin/chromium``) and, once the page is idle, clicks Synthesize
``--repeats`` times for each case:

* **single drawn path**: the Four-bar panel's paths removed, one point of the editor's
  default ellipse dragged (so the path is the drawn points), "Add the edited path"; the
  adjustment and Stage I grid as the form has them after Example 1 loaded (its
  ``crank_length``, 40 x 40: one path has nothing to adjust);
* **Example 1 (3 paths)**: "Example 1 strides" (``examples/vilas_example1.toml`` as the
  server ships it: ``crank_length``, a 40 x 40 Stage I grid).

The page stamps ``performance.now()`` (``window.pp.fourbar.times``) at the click, when
``POST /api/jobs`` has accepted the job, when the job's "done" event arrives, when ``GET
/api/jobs/{id}`` has brought the result and the curves, and when the drawing is on screen.
Printed per case (median, min and max over the repeats) is each phase:

* ``submit``: click to the job accepted (the server validates the design);
* ``job``: accepted to the done event: the worker process (start, load, the three stages,
  the JSON) and the event stream; ``stages`` is the sum of the result's own Stage I-III
  ``seconds``, the synthesis proper, and ``job - stages`` the worker's and the stream's
  overhead;
* ``fetch``: the result and its curves over loopback;
* ``draw``: the table and the drawing;

and, for reference, :func:`pedalpath.jobs.run` of the page's design document in this process
(no server, no browser), best of ``--repeats``.  The machine's state (CPUs, load average
before and after, memory) is printed with the numbers.

    python benchmarks/bench_page_synth.py [--repeats 5] [--cells N] [--pause]
"""

from __future__ import annotations

import argparse
import os
import platform
import socket
import statistics
import subprocess
import sys
import time
from typing import Any

import httpx

ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
SERVER = """
import uvicorn, sys
from pedalpath.server import create_app
if __name__ == "__main__":
    uvicorn.run(create_app(), host="127.0.0.1", port=int(sys.argv[1]), log_level="warning")
"""
GOALS = {"single drawn path": 1.0, "Example 1 (3 paths)": 3.0}
PHASES = (("submit", "click", "accepted"), ("job", "accepted", "done"),
          ("fetch", "done", "fetched"), ("draw", "fetched", "drawn"),
          ("click to drawing", "click", "drawn"))


def _server() -> tuple[subprocess.Popen[bytes], str]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-c", SERVER, str(port)], env=dict(os.environ))
    url = f"http://127.0.0.1:{port}/"
    t0 = time.monotonic()
    while True:
        try:
            httpx.get(url + "api/health", timeout=1)
            return proc, url
        except httpx.TransportError:
            if time.monotonic() - t0 > 60:
                raise
            time.sleep(0.1)


def machine() -> str:
    """CPUs, load average and memory, one line."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")),
                       cpu)
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo", encoding="utf-8") as fh:
            info = {ln.split(":")[0]: int(ln.split()[1]) for ln in fh if ln.split()[1].isdigit()}
        mem = (f", memory {info['MemAvailable'] / 2**20:.1f} of "
               f"{info['MemTotal'] / 2**20:.1f} GiB available")
    except (OSError, KeyError, IndexError):
        pass
    la = os.getloadavg()
    return (f"{os.cpu_count()} CPUs ({cpu}), load average {la[0]:.2f} {la[1]:.2f} "
            f"{la[2]:.2f}{mem}")


def _idle(page: Any) -> None:
    page.wait_for_function("() => window.pp && window.pp.verdicts > 0 && !window.pp.live.busy "
                           "&& !window.pp.live.kbusy && window.pp.state.motion", timeout=60_000)


def _paths(page: Any, n: int) -> None:
    page.wait_for_function(f"() => document.querySelectorAll('#fb-paths .fbpath').length "
                           f"=== {n}", timeout=30_000)


def _single_path(page: Any) -> None:
    """The edited path drawn (one point of the default ellipse dragged), as the only path."""
    point = page.get_by_test_id("path-point").nth(63)  # as bench_drag.py: 2 px keep it valid
    point.scroll_into_view_if_needed()
    box = point.bounding_box()
    assert box is not None
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 2, y, steps=2)
    page.mouse.up()
    _idle(page)
    while page.locator("#fb-paths .fbpath button").count():
        page.locator("#fb-paths .fbpath button").first.click()
    page.click("#fb-add-current")
    _paths(page, 1)


def _example1(page: Any) -> None:
    page.click("#fb-reset")
    _paths(page, 3)


def _run(page: Any) -> dict[str, Any]:
    n = page.evaluate("() => window.pp.fourbar.drawn")
    page.get_by_test_id("run-synth").click()
    page.wait_for_function(f"() => window.pp.fourbar.drawn > {n}", timeout=300_000)
    return page.evaluate("() => ({times: window.pp.fourbar.times, design: "
                         "window.pp.fourbar.design, result: window.pp.fourbar.job.result})")


def _stages(result: dict[str, Any]) -> float:
    s3 = result.get("stage3") or {}
    return float(result["stage1"]["seconds"] + result["stage2"]["seconds"]
                 + (s3.get("seconds") or 0.0))


def _in_process(design: dict[str, Any], repeats: int) -> float:
    from pedalpath import jobs

    d = jobs.load_design(design, "synth", allow_files=False)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        jobs.run("synth", d)
        best = min(best, time.perf_counter() - t0)
    return best


def _stat(v: list[float]) -> str:
    return (f"median {statistics.median(v) * 1e3:7.0f} ms  min {min(v) * 1e3:7.0f}  "
            f"max {max(v) * 1e3:7.0f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cells", type=int, default=None,
                    help="Stage I grid (12, 40 or 80; default: the form's, i.e. the file's 40)")
    ap.add_argument("--pause", action="store_true",
                    help="pause the device's animation in the editor first (the Pause button)")
    a = ap.parse_args()
    from playwright.sync_api import sync_playwright

    before = machine()
    runs: dict[str, list[dict[str, Any]]] = {k: [] for k in GOALS}
    proc, url = _server()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
            page = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()
            page.goto(url)
            _idle(page)
            _paths(page, 3)
            if a.pause:
                page.click("#play")
            if a.cells:
                page.select_option("#fb-cells", str(a.cells))
            for case, setup in (("single drawn path", _single_path),
                                ("Example 1 (3 paths)", _example1)):
                setup(page)
                if a.cells:
                    page.select_option("#fb-cells", str(a.cells))
                for _ in range(a.repeats):
                    runs[case].append(_run(page))
            browser.close()
    finally:
        proc.terminate()
        proc.wait(10)
    after = machine()
    print(f"machine before: {before}")
    print(f"machine after:  {after}")
    print(f"python {platform.python_version()}, {platform.system()} {platform.release()}; "
          f"Chromium /usr/bin/chromium; {a.repeats} clicks per case; device animation "
          f"{'paused' if a.pause else 'running'}")
    for case, rs in runs.items():
        d = rs[-1]["design"]
        cells = d["stage1"]["cells"]
        print(f"\n{case}: {len(d['paths'])} path(s), adjustment {d['adjustment']}, Stage I "
              f"{cells[0]} x {cells[1]}")
        for name, t0, t1 in PHASES:
            v = [(r["times"][t1] - r["times"][t0]) / 1e3 for r in rs]
            print(f"  {name:<17} {_stat(v)}")
        st = [_stages(r["result"]) for r in rs]
        job = [(r["times"]["done"] - r["times"]["accepted"]) / 1e3 for r in rs]
        print(f"  {'stages (I-III)':<17} {_stat(st)}")
        print(f"  {'job - stages':<17} {_stat([j - s for j, s in zip(job, st, strict=True)])}")
        ref = _in_process(d, a.repeats)
        total = statistics.median([(r["times"]["drawn"] - r["times"]["click"]) / 1e3 for r in rs])
        goal = GOALS[case]
        print(f"  jobs.run in this process (best of {a.repeats}): {ref * 1e3:.0f} ms")
        print(f"  goal under {goal:g} s: {'met' if total < goal else 'MISSED'} "
              f"(median {total:.2f} s)")


if __name__ == "__main__":
    main()
