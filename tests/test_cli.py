"""The command line: version, help, exit statuses, one-line errors."""

from __future__ import annotations

import subprocess
import sys

import pytest

from pedalpath import __version__
from pedalpath.cli import main


def test_version(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"pedalpath {__version__}"


def test_unknown_command_is_one_line_and_status_2(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice: 'frobnicate'" in err[0]


def test_no_command_prints_help(capsys) -> None:
    assert main([]) == 2
    assert "usage: pedalpath" in capsys.readouterr().out


def test_console_script_runs_as_module() -> None:
    r = subprocess.run([sys.executable, "-m", "pedalpath.cli", "--help"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and "demo" in r.stdout
