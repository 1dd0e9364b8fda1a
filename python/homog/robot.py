"""homog.robot — fixed-camera calibration from a cylindrical robot.

Fit an ellipse to the robot's top-rim edge points in each image, take the closed-form pose of
a circle of known radius from each ellipse, and calibrate the camera's height, tilt, pan and
roll from two or more robot positions with the known displacement between positions 1 and 2.
``VirtualMap`` is the floor↔image homography from ≥ 4 robot positions. ``detect`` finds the
robot's top rim in an image (numpy array or file path) and ``calibrate(images=…)`` calibrates
straight from images; ``render`` draws synthetic images of the robot to try them on.

Conventions: lengths in mm, image points in px (u right, v down); angles in degrees where the
name ends in ``_deg``, radians otherwise. World frame: origin at the rim centre of position 1,
+X toward position 2, Z up. Tilt is measured from the downward vertical (0 = looking straight
down), pan is the heading of the image x-axis, roll is about the optical axis.

Everything is implemented in Rust (``homog._homog.robot``); this file only re-exports it.
"""

from ._homog import robot as _robot

Ellipse = _robot.Ellipse
RobotCalibration = _robot.RobotCalibration
VirtualMap = _robot.VirtualMap
calibrate = _robot.calibrate
detect = _robot.detect
fit_ellipse = _robot.fit_ellipse
render = _robot.render

__all__ = ["Ellipse", "RobotCalibration", "VirtualMap", "calibrate", "detect", "fit_ellipse", "render"]
