"""The Fourier model a check reports when no order meets the tolerance (DeJong 2011, sec. 5.5):
the most accurate order tried, never an order whose pedal error does not exist (NaN: its
constant theta4 leaves the A-frame unassembled somewhere)."""

from __future__ import annotations

import math

from pedalpath import jobs


def _dented_circle() -> dict[str, object]:
    # a bicycle pedal circle (17 cm at z = 40 cm, 72 points) with one point near the bottom
    # pushed 1.7 cm inward: a kink no low order follows within 0.33 mm
    t = [2 * math.pi * k / 72 for k in range(72)]
    pts = [[round(17 * math.cos(a), 3), round(40 + 17 * math.sin(a), 3)] for a in t]
    pts[53] = [-0.708, 24.214]
    return {"title": "dented circle", "length_unit": "cm",
            "path": {"name": "dented circle", "points": pts},
            "dimensioning": {"pantograph_link_length": 70.0}}


def test_no_order_meets_the_tolerance_reports_the_most_accurate() -> None:
    d = jobs.load_design(_dented_circle(), "robot_check", allow_files=False)
    out = jobs.run("robot_check", d).to_dict()
    fo = out["fourier"]
    rows = fo["by_order"]
    assert out["valid"] and not fo["meets_tolerance"] and not out["ok"]
    assert rows[0]["order"] == 0 and rows[0]["max_pedal_error_mm"] is None  # the NaN order
    finite = [r for r in rows if r["max_pedal_error_mm"] is not None]
    best = min(finite, key=lambda r: r["max_pedal_error_mm"])
    assert len(finite) == len(rows) - 1 and best["order"] > 0
    assert fo["order"] == best["order"] and fo["n_coefficients"] == 2 * best["order"] + 1
    assert fo["max_pedal_error_mm"] == best["max_pedal_error_mm"] > fo["tolerance_mm"]
    assert len(fo["coefficients_rad"]) == fo["n_coefficients"]
