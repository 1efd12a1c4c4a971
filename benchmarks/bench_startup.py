"""Start-up time of the commands that should answer at once.

Measures, in fresh processes on this machine, the wall-clock time of

* the baselines, measured in the same run: ``python -c pass`` (the interpreter alone),
  ``python -c "import numpy"`` (the array library every model needs) and the *numba floor*,
  a process that imports numba (what any command running a compiled kernel pays before its
  own work; ``validate`` and ``robot check`` run none),
* ``pedalpath --version`` (goal: under 0.2 s),
* ``pedalpath validate examples/dejong_default.toml`` (goal: under 0.4 s; reads and checks
  the design, computes nothing, needs no compiled kernel),
* ``pedalpath robot check examples/dejong_default.toml`` with a warm kernel cache (goal:
  under 0.6 s),

and prints each one's median and fastest of ``--repeat`` runs (after one warm-up run, which
also fills the kernel cache), the ratios of the medians against the baselines, and the load
average before and after (the machine is shared: compare ratios, not raw seconds, between
runs).  The runs are interleaved, one of each command per round, so that a change in the
machine's load hits every command alike.

Then, for ``validate`` and ``robot check``, the heaviest imports (``python -X importtime``,
cumulative, each import counted under the first module that asked for it), and the
third-party packages each command imports at all.

``--compare DIR`` times the same commands with another source tree first on the path (a
checkout's ``src``, say the commit before a change), in the same rounds, so before and
after share the machine's load.  ``--demo`` finally runs ``pedalpath demo`` once on an empty
kernel cache (a fresh ``NUMBA_CACHE_DIR``: every kernel compiles; must hold under 60 s).

Usage::

    python benchmarks/bench_startup.py [--repeat 7] [--compare OLD/src] [--demo]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
EXAMPLE = "examples/dejong_default.toml"
#: The numba floor: what any command that runs a compiled kernel pays before its own work
#: (``robot check`` and ``validate`` run none).
NUMBA_FLOOR = "import numpy, numba\n"
GOALS = {"pedalpath --version": 0.2, "pedalpath validate": 0.4, "pedalpath robot check": 0.6}


def cli(*args: str) -> list[str]:
    """The ``pedalpath`` command line (``python -m pedalpath.cli``, the console script's
    entry point, so that ``PYTHONPATH`` picks the source tree)."""
    return [sys.executable, "-m", "pedalpath.cli", *args]


COMMANDS: dict[str, list[str]] = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
    "numba floor (import numba)": [sys.executable, "-c", NUMBA_FLOOR],
    "pedalpath --version": cli("--version"),
    "pedalpath --help": cli("--help"),
    "pedalpath validate": cli("validate", EXAMPLE),
    "pedalpath robot check": cli("robot", "check", EXAMPLE),
}
BASELINES = ("python -c pass", "python -c 'import numpy'", "numba floor (import numba)")


def env_for(src: Path, **extra: str) -> dict[str, str]:
    """The environment with ``src`` first on the path."""
    env = dict(os.environ, PYTHONPATH=str(src), **extra)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # the warm-up writes the byte code once
    return env


def run_once(cmd: list[str], env: dict[str, str]) -> float:
    """Wall time [s] of one run of ``cmd``; exits on a status other than 0 or 1."""
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, check=False)
    dt = time.perf_counter() - t0
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.decode()[-400:]}")
    return dt


def measure(trees: dict[str, Path], repeat: int) -> dict[tuple[str, str], list[float]]:
    """Wall times [s] of every command under every source tree, ``repeat`` interleaved
    rounds after one warm-up round."""
    envs = {t: env_for(src) for t, src in trees.items()}
    for t in trees:
        for cmd in COMMANDS.values():
            run_once(cmd, envs[t])
    times: dict[tuple[str, str], list[float]] = {}
    for _ in range(repeat):
        for t in trees:
            for name, cmd in COMMANDS.items():
                if t != "this tree" and name in BASELINES:
                    continue
                times.setdefault((t, name), []).append(run_once(cmd, envs[t]))
    return times


def import_profile(cmd: list[str], src: Path) -> tuple[list[tuple[float, str]], list[str]]:
    """The imports of ``cmd`` by cumulative time [s], heaviest first, and the third-party
    top-level packages it imports."""
    r = subprocess.run([cmd[0], "-X", "importtime", *cmd[1:]], cwd=ROOT, env=env_for(src),
                       capture_output=True, text=True, check=False)
    rows, packages = [], set()
    for line in r.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cum, name = (p.strip() for p in line[len("import time:"):].split("|"))
        if cum.isdigit():
            rows.append((int(cum) / 1e6, name))
            packages.add(name.split(".")[0])
    third = sorted(p for p in packages if p in {"numpy", "scipy", "numba", "llvmlite",
                                                 "matplotlib", "PIL", "tqdm", "fastapi",
                                                 "dask", "distributed", "pyarrow"})
    return sorted(rows, reverse=True), third


def report(times: dict[tuple[str, str], list[float]], trees: dict[str, Path]) -> None:
    med = {k: statistics.median(v) for k, v in times.items()}
    base = {b: med[("this tree", b)] for b in BASELINES}
    print(f"{'command':30s} {'tree':>10s} {'median':>8s} {'fastest':>8s} {'x pass':>7s} "
          f"{'x numpy':>8s} {'x floor':>8s}  goal (median)")
    for name in COMMANDS:
        for t in trees:
            if (t, name) not in med:
                continue
            m = med[(t, name)]
            goal = GOALS.get(name)
            verdict = "" if goal is None else f"< {goal:g} s: {'met' if m < goal else 'MISSED'}"
            print(f"{name:30s} {t:>10s} {m:8.3f} {min(times[(t, name)]):8.3f} "
                  f"{m / base[BASELINES[0]]:7.1f} {m / base[BASELINES[1]]:8.2f} "
                  f"{m / base[BASELINES[2]]:8.2f}  {verdict}")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="timed rounds (default 7)")
    ap.add_argument("--compare", metavar="SRC", type=Path,
                    help="another source tree (a checkout's src folder) timed alike")
    ap.add_argument("--top", type=int, default=12, help="import-profile rows per command")
    ap.add_argument("--demo", action="store_true",
                    help="also time `pedalpath demo` once on an empty kernel cache")
    args = ap.parse_args()
    trees = {"this tree": SRC}
    if args.compare is not None:
        trees["compare"] = args.compare.resolve()
    print(f"python {sys.version.split()[0]} on {os.cpu_count()} cores; load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min) at the start")
    for t, src in trees.items():
        print(f"  {t}: {src}")
    times = measure(trees, args.repeat)
    print(f"\n{args.repeat} rounds; seconds; ratios of medians against this run's baselines")
    report(times, trees)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end of "
          "the timed rounds")
    for name in ("pedalpath validate", "pedalpath robot check"):
        for t, src in trees.items():
            rows, third = import_profile(COMMANDS[name], src)
            print(f"\n{name} ({t}): third-party packages imported: {', '.join(third) or 'none'}"
                  f"; heaviest imports (cumulative, one run):")
            for sec, mod in rows[: args.top]:
                print(f"  {sec:7.3f} s  {mod}")
    dbg = subprocess.run(COMMANDS["pedalpath robot check"], cwd=ROOT,
                         env=env_for(SRC, NUMBA_DEBUG_CACHE="1"), capture_output=True,
                         text=True, check=False).stdout
    print(f"\nwarm pedalpath robot check: {dbg.count('[cache] data loaded')} kernel(s) "
          f"loaded from the numba cache, {dbg.count('[cache] data saved')} compiled")
    if args.demo:
        with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            r = subprocess.run(cli("demo", "--out", out), cwd=ROOT,
                               env=env_for(SRC, NUMBA_CACHE_DIR=cache),
                               capture_output=True, text=True, check=False)
            dt = time.perf_counter() - t0
        print(f"\npedalpath demo on an empty kernel cache: {dt:.1f} s wall, exit "
              f"{r.returncode} (must hold: < 60 s: {'met' if dt < 60 else 'MISSED'}); load "
              f"average {' '.join(f'{x:.2f}' for x in os.getloadavg())} after")
        if r.returncode != 0:
            print(r.stderr[-600:])


if __name__ == "__main__":
    main()
