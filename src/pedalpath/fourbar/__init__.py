"""Four-bar linkages: kinematics (Vilas & Ghosal eqs. (26)-(29)) and path errors
(eqs. (30)-(32)).  Synthesis (eqs. (1)-(25)) lives in :mod:`pedalpath.fourbar.synthesis`."""

from pedalpath.fourbar.errors import (
    PathErrors,
    path_errors_exact,
    path_errors_printed,
    total_error,
)
from pedalpath.fourbar.kinematics import (
    FourBar,
    GrashofClass,
    Positions,
    coupler_curve,
    coupler_curves,
    coupler_path,
    crank_rotatable,
    dead_centre_angles,
    grashof_class,
    grashof_classes,
    positions,
    transmission_angle,
)

__all__ = [
    "FourBar",
    "GrashofClass",
    "PathErrors",
    "Positions",
    "coupler_curve",
    "coupler_curves",
    "coupler_path",
    "crank_rotatable",
    "dead_centre_angles",
    "grashof_class",
    "grashof_classes",
    "path_errors_exact",
    "path_errors_printed",
    "positions",
    "total_error",
    "transmission_angle",
]
