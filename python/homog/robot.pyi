"""Stubs of ``homog.robot`` (implemented in ``homog._homog.robot``)."""

from collections.abc import Sequence
from typing import Any, final, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Ellipse", "RobotCalibration", "VirtualMap", "calibrate", "detect", "fit_ellipse", "render"]

@final
class Ellipse:
    """An ellipse in the image (px); ``angle`` in radians, ``angle_deg`` in degrees."""

    def __new__(cls, center: tuple[float, float], axes: tuple[float, float], angle: float) -> Ellipse: ...
    @staticmethod
    def from_conic(conic: ArrayLike) -> Ellipse:
        """The ellipse of a (3, 3) conic matrix."""
    @property
    def center(self) -> tuple[float, float]:
        """Centre ``(u0, v0)``, px."""
    @property
    def axes(self) -> tuple[float, float]:
        """Semi-axes ``(major, minor)``, px."""
    @property
    def angle(self) -> float:
        """Major-axis direction from +u toward +v, radians in ``[0, π)``."""
    @property
    def angle_deg(self) -> float:
        """The same in degrees."""
    @property
    def conic(self) -> NDArray[np.float64]:
        """(3, 3) conic, ``‖C‖_F = 1``."""
    @property
    def residual(self) -> float:
        """RMS Sampson distance of the fitted points, px."""
    @property
    def num_points(self) -> int:
        """Number of points fitted (0 when not fitted)."""

@final
class RobotCalibration:
    """A camera calibrated from the robot's rim (world frame of position 1)."""

    @property
    def height_mm(self) -> float:
        """Optical centre above the floor."""
    @property
    def plane_height_mm(self) -> float:
        """Optical centre above the rim plane."""
    @property
    def tilt_deg(self) -> float:
        """Optical axis from the downward vertical."""
    @property
    def pan_deg(self) -> float:
        """Heading of the image x-axis."""
    @property
    def pan_axis_deg(self) -> float:
        """Azimuth of the optical axis."""
    @property
    def roll_deg(self) -> float:
        """Roll about the optical axis."""
    @property
    def position_mm(self) -> tuple[float, float]:
        """The camera's foot ``(Cx, Cy)``."""
    @property
    def positions_mm(self) -> NDArray[np.float64]:
        """(m, 2) rim centres of every position."""
    @property
    def r_wc(self) -> NDArray[np.float64]:
        """(3, 3) world→camera rotation."""
    @property
    def focal_px(self) -> float:
        """Focal length used."""
    @property
    def principal_point(self) -> tuple[float, float]:
        """Principal point used."""
    @property
    def radius_mm(self) -> float:
        """Rim radius."""
    @property
    def robot_height_mm(self) -> float:
        """Rim height above the floor."""
    @property
    def diagnostics(self) -> dict[str, Any]:
        """Spread, margin, per-position heights, measured displacement …"""
    def locate(self, image_or_ellipse: Ellipse | ArrayLike) -> tuple[float, float]:
        """Rim centre ``(X_mm, Y_mm)`` of the robot seen as this ellipse."""

@final
class VirtualMap:
    """The floor↔image homography from ≥ 4 robot positions."""

    def __new__(cls, floor_mm: ArrayLike, image_px: ArrayLike) -> VirtualMap: ...
    @property
    def H(self) -> NDArray[np.float64]:
        """(3, 3) floor → image homography."""
    @property
    def rms_px(self) -> float:
        """RMS reprojection distance of the points, px."""
    @overload
    def locate(self, image_px: tuple[float, float] | list[float]) -> tuple[float, float]: ...
    @overload
    def locate(self, image_px: ArrayLike) -> Any: ...
    @overload
    def project(self, floor_mm: tuple[float, float]) -> tuple[float, float]: ...
    @overload
    def project(self, floor_mm: ArrayLike) -> Any: ...
    def decompose(self, principal_point: tuple[float, float]) -> dict[str, Any]:
        """Focal length and pose of the camera of the map."""

def fit_ellipse(points: ArrayLike) -> Ellipse:
    """Fit an ellipse to rim edge points (px)."""

def calibrate(
    images: Any = None,
    ellipses: Any = None,
    *,
    displacement_mm: float | None = None,
    radius_mm: float,
    robot_height_mm: float = 0.0,
    focal_px: float,
    principal_point: tuple[float, float] | None = None,
) -> RobotCalibration:
    """Calibrate the camera from the robot's rim ellipses at ≥ 2 positions."""

def detect(image: Any) -> Ellipse:
    """The robot's top-rim ellipse in an image (numpy array or file path)."""

def render(
    *,
    robots_mm: Sequence[tuple[float, float]],
    radius_mm: float,
    robot_height_mm: float = 0.0,
    camera_height_mm: float,
    tilt_deg: float,
    pan_axis_deg: float = 0.0,
    roll_deg: float = 0.0,
    camera_position_mm: tuple[float, float] = ...,
    focal_px: float,
    principal_point: tuple[float, float] | None = None,
    size: tuple[int, int] = ...,
    exposure: float = 1.0,
    light_gradient: tuple[float, float] = ...,
    noise_sigma: float = 2.0,
    seed: int = 1,
) -> tuple[NDArray[np.uint8], list[Ellipse]]:
    """A synthetic (H, W, 3) image of cylindrical robots and their true rim ellipses.

    Defaults: ``camera_position_mm=(0, 0)``, ``size=(640, 480)``, ``light_gradient=(0.35, 0.2)``.
    """
