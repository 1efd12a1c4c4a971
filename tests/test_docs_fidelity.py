"""The fidelity page's own numbers are what the code computes today.

docs/theory/fidelity.md sets pedalpath's figures beside the papers'.  Each figure below
is looked up on the page as printed and recomputed through the job layer on the shipped
design file it names; the test fails when the page and the code part.
"""

from __future__ import annotations

import pathlib

import pytest

from pedalpath.jobs import load_design, run

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "theory" / "fidelity.md").read_text()


def _printed(text: str, value: float, decimals: int) -> None:
    """``text`` (one figure as the page prints it) is on the page and ``value`` rounds to it."""
    assert text in PAGE, f"{text!r} is not on the fidelity page"
    assert f"{value:.{decimals}f}" == text, (text, value)


@pytest.fixture(scope="module")
def check() -> dict:
    return run("robot_check", load_design(ROOT / "examples" / "dejong_default.toml",
                                          "robot_check")).to_dict()


@pytest.fixture(scope="module")
def simulate() -> dict:
    return run("robot_simulate", load_design(ROOT / "examples" / "dejong_section6.toml",
                                             "robot_simulate")).to_dict()


def test_robot_check_of_the_default_path(check: dict) -> None:
    # DeJong 2011 sec. 5.5: order 3 for 0.33 mm; Fig. 11: m_app / I3
    assert check["valid"] and check["fourier"]["order"] == 3
    assert "| 3 (0.040 mm; order 1: 2.58 mm)" in PAGE
    assert f"{check['fourier']['max_pedal_error_mm']:.3f}" == "0.040"
    ai = check["apparent_inertia_ratio"]
    assert "14.5-113, mean 38.9 (gear ratio 6.2)" in PAGE
    assert (f"{ai['min']:.1f}", f"{ai['max']:.0f}", f"{ai['mean']:.1f}",
            f"{ai['gear_ratio']:.1f}") == ("14.5", "113", "38.9", "6.2")


def test_section_6_simulation(simulate: dict) -> None:
    # DeJong 2011 sec. 6.2: 90 rpm, 300 W, peak powers 1400 / 1650 / 750 / 470 W
    assert "| cadence | 88.4 rpm | 90 rpm |" in PAGE
    assert f"{simulate['cadence_rpm']:.1f}" == "88.4"
    user, damper = simulate["user_power_w"], simulate["damper_power_w"]
    assert f"| {user:.1f} / {damper:.1f} W | 300 W |" in PAGE
    assert f"| {simulate['max_path_error_mm']:.2f} / {simulate['rms_path_error_mm']:.2f} mm |" \
        in PAGE
    peaks = " / ".join(f"{simulate['actuators'][k]['peak_power_w']:.0f}" for k in "1234")
    assert f"| peak power at 1 / 2 / 3 / 4 | {peaks} W | 1400 / 1650 / 750 / 470 W |" in PAGE
    _printed("2.88", simulate["size_ratio_12_over_34"], 2)
    assert simulate["power_identity_max_error_w"] < 1e-9   # "identity" on the page


def test_vilas_example_1() -> None:
    out = run("synth", load_design(ROOT / "examples" / "vilas_example1.toml",
                                   "synth")).to_dict()
    stage2 = " | ".join(f"{p['e_max']:.3f}" for p in out["stage2"]["paths"])
    final = " | ".join(f"{p['e_max']:.3f}" for p in out["paths"])
    assert f"| pedalpath Stage II | {stage2} |" in PAGE
    assert f"| pedalpath Stage III (lsq) | {final} |" in PAGE
    assert f"Stage I finds S = {out['stage1']['S']:.6f} cm^2" in PAGE
