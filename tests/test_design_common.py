"""The strict design-file reader: every error names the key and what was expected."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pedalpath.design.common import Table, load_toml
from pedalpath.exceptions import DesignError
from pedalpath.units import length_scale


def test_length_units_convert_to_metres() -> None:
    assert length_scale("m") == 1.0
    assert length_scale("cm") == pytest.approx(0.01)
    assert length_scale("mm") == pytest.approx(0.001)
    with pytest.raises(DesignError, match=r'length_unit: \'in\' .*"m", "cm", "mm"'):
        length_scale("in")


def test_unknown_key_is_named_with_the_allowed_ones() -> None:
    t = Table({"radius": 1.0, "radus": 2.0}, "device.crank1")
    assert t.get_float("radius") == 1.0
    with pytest.raises(DesignError, match=r"device\.crank1\.radus: unknown key \(did you mean "
                                          r"`radius`\?\); expected one of: radius$"):
        t.finish()
    t = Table({"zzz": 1.0}, "t")
    t.expect("axes", "center")  # a shape's optional keys, absent here, are listed too
    with pytest.raises(DesignError, match=r"^t\.zzz: unknown key; expected one of: axes, center$"):
        t.finish()


@pytest.mark.parametrize(
    ("value", "pattern"),
    [
        ("3", r"x: '3' is a string; expected a number"),
        (True, r"x: True is a boolean; expected a number"),
        (math.nan, r"x: nan is not finite"),
        (-1.0, r"x: -1 m is out of range; expected > 0 m"),
    ],
)
def test_float_errors(value: object, pattern: str) -> None:
    t = Table({"x": value}, "")
    with pytest.raises(DesignError, match=pattern):
        t.get_float("x", min=0.0, min_inclusive=False, unit="m")


def test_missing_required_key() -> None:
    with pytest.raises(DesignError, match=r"paths\[0\]\.points: missing"):
        Table({}, "paths[0]").get_points("points")


def test_points_checked_pairwise() -> None:
    t = Table({"p": [[0, 0], [1, 2], [3]]}, "path")
    with pytest.raises(DesignError, match=r"path\.p\[2\]: \[3\]; expected a pair"):
        t.get_points("p")
    arr = Table({"p": [[0, 0], [1, 2.5]]}, "path").get_points("p")
    np.testing.assert_array_equal(arr, [[0.0, 0.0], [1.0, 2.5]])


def test_choices_listed() -> None:
    with pytest.raises(DesignError, match=r"adjustment: 'crank' is not allowed; expected one of "
                                          r"'crank_length', 'auto'"):
        Table({"adjustment": "crank"}, "").get_str("adjustment", choices=["crank_length", "auto"])


def test_load_toml_errors(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b'length_unit = "cm"\nname = "\xff\xfe"\n')
    with pytest.raises(DesignError, match=r"line 2: not valid UTF-8"):
        load_toml(bad)
    broken = tmp_path / "broken.toml"
    broken.write_text("length_unit = \n")
    with pytest.raises(DesignError, match=r"not valid TOML"):
        load_toml(broken)
    with pytest.raises(DesignError, match=r"no such file"):
        load_toml(tmp_path / "absent.toml")
    with pytest.raises(DesignError, match=r"is a directory"):
        load_toml(tmp_path)
    good = tmp_path / "good.toml"
    good.write_text('length_unit = "mm"\n[[paths]]\npoints = [[0, 1]]\n')
    assert load_toml(good) == {"length_unit": "mm", "paths": [{"points": [[0, 1]]}]}


def test_array_of_tables_required() -> None:
    with pytest.raises(DesignError, match=r"paths: empty; expected at least one \[\[paths\]\]"):
        Table({"paths": []}, "").get_tables("paths")
    with pytest.raises(DesignError, match=r"paths: a table; expected an array of tables"):
        Table({"paths": {"a": 1}}, "").get_tables("paths")


def _path_table(data: dict) -> Table:
    return Table(data, "path")


def test_parse_path_points_scaled_to_metres() -> None:
    from pedalpath.design.common import parse_path

    pts = [[0, 0], [10, 0], [10, 5], [0, 5]]
    path, resample = parse_path(_path_table({"points": pts, "name": "box"}), 0.01)
    np.testing.assert_allclose(path.points, np.array(pts) * 0.01)
    assert path.name == "box" and resample is None


def test_parse_path_shape_matches_library_shape() -> None:
    from pedalpath import paths
    from pedalpath.design.common import parse_path

    t = _path_table({"shape": "d_stride", "a": 20, "b": 8, "y0": 4, "resample": 50})
    path, resample = parse_path(t, 0.01, allow_resample=True, resample_default=50)
    ref = paths.d_stride(0.20, 0.08, 0.04)
    np.testing.assert_allclose(path.points, ref.points)
    assert resample == 50
    t = _path_table({"shape": "ellipse", "axes": [25, 11], "tilt_deg": 90})
    path, _ = parse_path(t, 0.01)
    ref = paths.ellipse(axes=(0.25, 0.11), tilt=np.pi / 2)
    np.testing.assert_allclose(path.points, ref.points, atol=1e-15)


def test_parse_path_errors_name_the_key(tmp_path) -> None:
    from pedalpath.design.common import parse_path

    with pytest.raises(DesignError, match=r"path: both points and csv; expected exactly one"):
        parse_path(_path_table({"points": [[0, 0]], "csv": "a.csv"}), 1.0)
    with pytest.raises(DesignError, match=r"path\.shape: 'heart' is not allowed"):
        parse_path(_path_table({"shape": "heart"}), 1.0)
    with pytest.raises(DesignError, match=r"path\.radius: unknown key"):
        parse_path(_path_table({"shape": "ellipse", "radius": 3}), 1.0)
    with pytest.raises(DesignError, match=r"path\.resample: unknown key"):
        parse_path(_path_table({"points": [[0, 0], [1, 0], [1, 1], [0, 1]], "resample": 9}), 1.0)
    (tmp_path / "p.csv").write_text("x,y\n0,0\n1,0\n1,1\n0,1\n")
    path, _ = parse_path(_path_table({"csv": "p.csv"}), 0.001, tmp_path)
    np.testing.assert_allclose(path.points[2], [0.001, 0.001])
    with pytest.raises(DesignError, match=r"path\.points\[2\]"):
        parse_path(_path_table({"points": [[0, 0], [1, 0], [float("nan"), 1], [0, 1]]}), 1.0)
