"""Shared test configuration.

Under CI (``CI=true``) hypothesis runs derandomized, so a CI run is reproducible; locally it
explores new examples each run (and keeps failures in ``.hypothesis/``).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

from _browser import server_url  # noqa: F401  (the served app, for the page tests)

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI") == "true":
    settings.load_profile("ci")


def pytest_configure(config: pytest.Config) -> None:
    """The ``slow`` marker: tests too long for ``make test`` (run by ``make test-all``)."""
    config.addinivalue_line(
        "markers", "slow: longer than a few seconds; deselect with -m 'not slow'")


#: The heaviest checks, measured with ``pytest --durations`` on a fresh clone of 2 cores
#: (seconds of one worker, fixture set-up included), left to ``make test-all`` so that
#: ``make test`` stays under 6 minutes with its install.  Each is a whole-command run whose
#: parts have faster tests of their own; a node id listed here is marked ``slow`` (a prefix
#: marks every test of a module or every parameter of a test).
HEAVY: dict[str, float] = {
    "tests/test_docs_build.py::test_docs_build_with_warnings_as_errors": 58,  # Sphinx, -W
    "tests/test_demo.py::": 70,  # the quick demo (44 s set-up) and its report
    "tests/test_robot_faults.py::test_cli_json_and_exit_codes": 50,  # every scenario, twice
    "tests/test_robot_faults.py::test_two_leg_design_appends_the_two_leg_scenarios": 24,
    "tests/test_robot_faults.py::test_cli_prints_two_leg_trips": 3,  # the same set-up
    "tests/test_design_synth_bounds.py::test_two_ellipses_with_auto_give_a_buildable": 25,
    "tests/test_synthesis_stage3_checks.py::test_two_ellipses_auto_gives_a_buildable": 25,
    "tests/test_robustness_cli.py::test_out_writes_every_file_and_no_staging_is_left"
    "[robot_faults": 17,
    "tests/test_robustness_cli.py::test_a_figure_writer_failing_on_the_3rd_call_leaves_out"
    "_untouched[robot_faults": 11,
    "tests/test_jobs_simulate_extras.py::test_two_legs_cli_json_text_and_figures": 16,
    "tests/test_robot_programme.py::test_out_writes_one_folder_per_path_and_check_json": 14,
    "tests/test_robot_dynamics.py::test_mass_matrix_and_bias_match_sympy_lagrangian": 15,
    "tests/test_robot_dynamics.py::test_velocity_terms_are_quadratic_in_rates": 1,
    "tests/test_twoleg_dynamics.py::test_machine_matches_sympy_lagrangian": 14,
    "tests/test_synth_cli.py::test_out_for_a_driving_side_type_has_no_fig6": 11,
    "tests/test_robot_simulate_cli.py::test_out_writes_figures_and_gif": 11,
    "tests/test_cli_export.py::test_synth_": 30,  # Example 2 synthesised and exported
    "tests/test_cli_export.py::test_robot_simulate_export": 11,
    "tests/test_page.py::test_designer_page": 26,  # the other page tests stay
    "tests/test_design_synth_bounds.py::test_a_far_pivot_exact_mechanism_is_recovered": 13,
    "tests/test_robot_control.py::test_path_error_is_quasi_static_and_scales_as_one": 11,
    "tests/test_jobs_simulate_extras.py::test_safety_two_legs_uses_the_two_leg_supervisor": 11,
    "tests/test_jobs_simulate_extras.py::test_workout_cli_text_and_figure": 9,
    "tests/test_robot_dynamics.py::test_adaptive_agrees_with_rk4": 9,
    "tests/test_synth_cli.py::test_out_writes_the_figures_and_the_json": 9,
    "tests/test_robot_design.py::test_cli_out_writes_figures_6_to_11": 7,
    "tests/test_plots_fourbar.py::test_fig3_atlas_varies_one_parameter_per_panel": 7,
    "tests/test_robustness_design.py::test_a_million_point_csv_is_refused": 6,  # the TOML
    "tests/test_robustness_design.py::test_a_million_point_path_in_the_nth_paths": 7,  # stays
}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark the :data:`HEAVY` checks ``slow``."""
    slow = pytest.mark.slow
    for item in items:
        if any(item.nodeid.startswith(k) for k in HEAVY):
            item.add_marker(slow)
