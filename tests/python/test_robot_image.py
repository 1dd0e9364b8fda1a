"""homog.robot on images: detect on numpy arrays and paths, calibrate(images=…), locate(image)."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

import homog
import homog.robot

SCENE = dict(radius_mm=180.0, robot_height_mm=200.0, camera_height_mm=2000.0, tilt_deg=40.0,
             pan_axis_deg=80.0, camera_position_mm=(-1400.0, 100.0), focal_px=380.0)


@functools.lru_cache(maxsize=None)
def render(p: tuple[float, float], seed: int = 1) -> tuple[np.ndarray, homog.robot.Ellipse]:
    img, rims = homog.robot.render(robots_mm=[p], seed=seed, **SCENE)  # type: ignore[arg-type]
    return img, rims[0]


@functools.lru_cache(maxsize=None)
def empty_floor() -> np.ndarray:
    img, rims = homog.robot.render(robots_mm=[], **SCENE)  # type: ignore[arg-type]
    assert rims == []
    return img


def test_detect_on_numpy_images_recovers_the_rim() -> None:
    img, truth = render((0.0, 0.0))
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    grey = (img.astype(np.float64) @ [0.2126, 0.7152, 0.0722]).round().astype(np.uint8)
    for arr in (img, grey, grey.astype(np.uint16) * 257):
        e = homog.robot.detect(arr)
        assert math.dist(e.center, truth.center) < 0.05
        assert max(abs(a - b) for a, b in zip(e.axes, truth.axes)) < 0.06
        assert e.num_points > 100 and 0 < e.residual < 0.3
        assert e.conic.shape == (3, 3)


def test_detect_on_a_path(tmp_path: Path) -> None:
    cv2 = pytest.importorskip("cv2", reason="opencv-python-headless is in the [test] extra")
    img, truth = render((500.0, 0.0), seed=2)
    path = tmp_path / "robot.png"
    assert cv2.imwrite(str(path), np.ascontiguousarray(img[..., ::-1]))  # RGB → OpenCV's BGR
    for arg in (path, str(path)):
        e = homog.robot.detect(arg)
        assert math.dist(e.center, truth.center) < 0.05
    with pytest.raises(homog.ImageError, match="missing.png"):
        homog.robot.detect(tmp_path / "missing.png")


def test_detect_refuses_an_empty_floor_and_bad_arrays() -> None:
    with pytest.raises(homog.NotDetectedError):
        homog.robot.detect(empty_floor())
    with pytest.raises(homog.InvalidInputError):
        homog.robot.detect(np.zeros((4, 4, 2), np.uint8))
    with pytest.raises(homog.InvalidInputError):
        homog.robot.detect(np.zeros((10, 10), np.float64))


def test_calibrate_from_images_and_locate() -> None:
    images = [render((0.0, 0.0))[0], render((500.0, 0.0), seed=2)[0]]
    cal = homog.robot.calibrate(images=images, displacement_mm=500, radius_mm=180,
                                robot_height_mm=200, focal_px=380)
    assert abs(cal.height_mm - 2200.0) < 0.005 * 2200.0
    assert abs(cal.tilt_deg - 40.0) < 0.25
    assert "image centre" in cal.diagnostics["principal_point_source"]
    assert cal.principal_point == (319.5, 239.5)
    x, y = cal.locate(render((250.0, 400.0), seed=30)[0])
    assert abs(x - 250.0) < 10 and abs(y - 400.0) < 10
    given = homog.robot.calibrate(images=images, displacement_mm=500, radius_mm=180,
                                  robot_height_mm=200, focal_px=380, principal_point=(319.5, 239.5))
    assert given.diagnostics["principal_point_source"] == "given"
    with pytest.raises(homog.NotDetectedError, match="image 2"):
        homog.robot.calibrate(images=[images[0], empty_floor()], displacement_mm=500, radius_mm=180,
                              focal_px=380)
