"""homog.robot: calibration from rim ellipses, the virtual map, error classes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import homog
import homog.robot as robot

DATA = Path(__file__).resolve().parents[1] / "data" / "robot"


def scene_ellipses() -> list[robot.Ellipse]:
    """The ellipses of tests/data/robot/ellipses.txt (r = 150 mm, W = 900 mm, f = 800 px)."""
    rows = np.loadtxt(DATA / "ellipses.txt")
    return [robot.Ellipse((u, v), (a, b), math.radians(t)) for u, v, a, b, t in rows]


def calibrate(**kw: object) -> robot.RobotCalibration:
    args: dict[str, object] = dict(
        ellipses=scene_ellipses(), displacement_mm=900.0, radius_mm=150.0, robot_height_mm=240.0,
        focal_px=800.0, principal_point=(320.0, 240.0),
    )
    args.update(kw)
    return robot.calibrate(**args)  # type: ignore[arg-type]


def test_calibrate_from_ellipses() -> None:
    cal = calibrate()
    assert cal.height_mm == pytest.approx(1540.0, abs=1e-6)
    assert cal.plane_height_mm == pytest.approx(1300.0, abs=1e-6)
    assert cal.tilt_deg == pytest.approx(48.0, abs=1e-9)
    assert cal.pan_deg == pytest.approx(-15.0, abs=1e-9)
    assert cal.pan_axis_deg == pytest.approx(-15.0, abs=1e-9)
    assert cal.roll_deg == pytest.approx(0.0, abs=1e-9)
    assert cal.position_mm == pytest.approx((800.0, -1200.0), abs=1e-6)
    assert cal.positions_mm.shape == (2, 2)
    assert cal.positions_mm[1] == pytest.approx([900.0, 0.0], abs=1e-6)
    d = cal.diagnostics
    assert d["displacement_est_mm"] == pytest.approx(900.0, abs=1e-6)
    assert d["margin_deg"] > 2.0 and d["spread_deg"] < 1e-9
    assert d["principal_point_source"] == "given"
    r = cal.r_wc
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-12)
    # Conics work as well as Ellipse objects.
    cal2 = calibrate(ellipses=np.stack([e.conic for e in scene_ellipses()]))
    assert cal2.tilt_deg == pytest.approx(cal.tilt_deg, abs=1e-9)


def test_locate_position_two_and_a_new_one() -> None:
    cal = calibrate()
    e1, e2 = scene_ellipses()
    assert cal.locate(e2) == pytest.approx((900.0, 0.0), abs=1e-6)
    assert cal.locate(e1.conic) == pytest.approx((0.0, 0.0), abs=1e-6)


def test_fit_ellipse_noise_free_and_noisy() -> None:
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    c, s = math.cos(0.4), math.sin(0.4)
    pts = np.c_[320 + 120 * np.cos(t) * c - 70 * np.sin(t) * s, 240 + 120 * np.cos(t) * s + 70 * np.sin(t) * c]
    e = robot.fit_ellipse(pts)
    assert e.center == pytest.approx((320.0, 240.0), abs=1e-9)
    assert e.axes == pytest.approx((120.0, 70.0), abs=1e-9)
    assert e.angle == pytest.approx(0.4, abs=1e-12) and e.angle_deg == pytest.approx(math.degrees(0.4))
    assert np.linalg.norm(e.conic) == pytest.approx(1.0)
    rng = np.random.default_rng(3)
    noisy = robot.fit_ellipse(pts + rng.normal(0, 0.3, pts.shape))
    assert 0.1 < noisy.residual < 0.5
    with pytest.raises(homog.TooFewPointsError):
        robot.fit_ellipse(pts[:5])
    with pytest.raises(homog.DegenerateError):
        robot.fit_ellipse(np.c_[np.arange(10.0), 2 * np.arange(10.0)])
    with pytest.raises(homog.DegenerateError):
        robot.Ellipse.from_conic(np.diag([1.0, -1.0, -1.0]))


def test_virtual_map_locate_and_decompose() -> None:
    rows = np.loadtxt(DATA / "square.txt")
    m = robot.VirtualMap(rows[:, :2], rows[:, 2:])
    assert m.rms_px < 1e-5
    assert m.H.shape == (3, 3)
    assert m.locate((123.872193, 262.043959)) == pytest.approx((0.0, 0.0), abs=1e-3)
    back = m.locate(rows[:, 2:])
    assert isinstance(back, np.ndarray) and np.allclose(back, rows[:, :2], atol=1e-3)
    assert np.allclose(m.project(rows[:, :2]), rows[:, 2:], atol=1e-5)
    d = m.decompose((320.0, 240.0))
    assert d["focal_px"] == pytest.approx(800.0, abs=1e-3)
    assert d["height_mm"] == pytest.approx(1300.0, abs=1e-3)
    assert d["tilt_deg"] == pytest.approx(48.0, abs=1e-5)
    assert d["pan_deg"] == pytest.approx(-15.0, abs=1e-5)
    # The seed's own table: the two focal-length estimates disagree by more than 10 %.
    seed = np.loadtxt(DATA / "floor.txt")
    with pytest.raises(homog.InconsistentError):
        robot.VirtualMap(seed[:, :2], seed[:, 2:]).decompose((320.0, 240.0))
    with pytest.raises(homog.DegenerateError):
        robot.VirtualMap(np.c_[np.arange(5.0), np.zeros(5)], rows[:, 2:])


def test_error_classes() -> None:
    with pytest.raises(homog.InconsistentError):
        calibrate(focal_px=1000.0)
    with pytest.raises(homog.ScaleMismatchError):
        calibrate(displacement_mm=1200.0)
    e1, _ = scene_ellipses()
    with pytest.raises(homog.DegenerateError):
        calibrate(ellipses=[e1, e1])
    with pytest.raises(homog.InvalidInputError, match="principal_point"):
        calibrate(principal_point=None)
    with pytest.raises(homog.InvalidInputError, match="images or ellipses"):
        calibrate(images=["a.png", "b.png"])
    with pytest.raises(homog.ImageError, match="a.png"):
        calibrate(images=["a.png", "b.png"], ellipses=None)
    with pytest.raises(homog.InvalidInputError):
        calibrate(radius_mm=-1.0)
    with pytest.raises(homog.TooFewPointsError):
        calibrate(ellipses=[e1])
    for cls in (homog.InconsistentError, homog.AmbiguousError, homog.ScaleMismatchError):
        assert issubclass(cls, homog.HomogError) and issubclass(cls, ValueError)


@pytest.mark.parametrize("name", ["Ellipse", "fit_ellipse", "calibrate", "VirtualMap"])
def test_docstring_examples_run(name: str) -> None:
    import doctest

    obj = getattr(robot, name)
    test = doctest.DocTestParser().get_doctest(obj.__doc__ or "", {}, name, None, 0)
    assert test.examples, f"{name} has no example"
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0
