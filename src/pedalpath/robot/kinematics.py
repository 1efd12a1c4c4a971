"""Kinematics of the cyclic robot (DeJong 2011, Fig. 6): the point level
(:mod:`pedalpath.robot.slidercrank`) and the path level (:mod:`pedalpath.robot.jointpath`)
under one name.
"""

from __future__ import annotations

from pedalpath.robot.jointpath import JointPath as JointPath
from pedalpath.robot.jointpath import PathLike as PathLike
from pedalpath.robot.jointpath import SliderProfile as SliderProfile
from pedalpath.robot.jointpath import _path_sliders as _path_sliders
from pedalpath.robot.jointpath import inverse_path as inverse_path
from pedalpath.robot.jointpath import slider_profile as slider_profile
from pedalpath.robot.slidercrank import TWO_PI as TWO_PI
from pedalpath.robot.slidercrank import _crank_terms as _crank_terms
from pedalpath.robot.slidercrank import _height_slopes as _height_slopes
from pedalpath.robot.slidercrank import _slider_curvature as _slider_curvature
from pedalpath.robot.slidercrank import _slider_rate as _slider_rate
from pedalpath.robot.slidercrank import crank_angle_from_slider as crank_angle_from_slider
from pedalpath.robot.slidercrank import cranks_from_pedal as cranks_from_pedal
from pedalpath.robot.slidercrank import cranks_from_sliders as cranks_from_sliders
from pedalpath.robot.slidercrank import hessian_pedal_cranks as hessian_pedal_cranks
from pedalpath.robot.slidercrank import hessian_pedal_theta34 as hessian_pedal_theta34
from pedalpath.robot.slidercrank import jacobian_pedal_cranks as jacobian_pedal_cranks
from pedalpath.robot.slidercrank import jacobian_pedal_sliders as jacobian_pedal_sliders
from pedalpath.robot.slidercrank import jacobian_pedal_theta34 as jacobian_pedal_theta34
from pedalpath.robot.slidercrank import jacobian_sliders_cranks as jacobian_sliders_cranks
from pedalpath.robot.slidercrank import pedal_bias_cranks as pedal_bias_cranks
from pedalpath.robot.slidercrank import pedal_bias_theta34 as pedal_bias_theta34
from pedalpath.robot.slidercrank import pedal_from_cranks as pedal_from_cranks
from pedalpath.robot.slidercrank import pedal_from_sliders as pedal_from_sliders
from pedalpath.robot.slidercrank import pedal_from_theta34 as pedal_from_theta34
from pedalpath.robot.slidercrank import slider_curvatures as slider_curvatures
from pedalpath.robot.slidercrank import slider_rates as slider_rates
from pedalpath.robot.slidercrank import sliders_from_cranks as sliders_from_cranks
from pedalpath.robot.slidercrank import sliders_from_pedal as sliders_from_pedal

__all__ = [
    "JointPath",
    "PathLike",
    "crank_angle_from_slider",
    "cranks_from_pedal",
    "cranks_from_sliders",
    "hessian_pedal_cranks",
    "hessian_pedal_theta34",
    "inverse_path",
    "jacobian_pedal_cranks",
    "jacobian_pedal_sliders",
    "jacobian_pedal_theta34",
    "jacobian_sliders_cranks",
    "pedal_bias_cranks",
    "pedal_bias_theta34",
    "pedal_from_cranks",
    "pedal_from_sliders",
    "pedal_from_theta34",
    "slider_curvatures",
    "slider_rates",
    "sliders_from_cranks",
    "sliders_from_pedal",
]
