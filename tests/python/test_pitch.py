"""The tira-teima from Python: homog.Pitch, homog.calibrate_pitch and PitchCalibration."""

from __future__ import annotations

import numpy as np
import pytest

import homog
from conftest import broadcast_h


H = broadcast_h((70.0, -40.0, 25.0), (80.0, 34.0), 55.0, (1920, 1080))
NAMES = [
    "centre_mark",
    "centre_circle_top",
    "right_penalty_area_bottom_corner",
    "right_penalty_area_top_corner",
    "right_penalty_mark",
    "right_goal_area_bottom_corner",
    "right_goal_area_top_corner",
    "right_penalty_area_bottom_goal_line",
]


def px(*pts):
    return homog.project(H, np.array(pts, float))


def test_pitch_model():
    p = homog.Pitch()
    assert (p.length, p.width) == (105.0, 68.0)
    lm = p.landmarks
    assert len(lm) == 35 and lm["centre_mark"] == (52.5, 34.0)
    assert homog.Pitch(100, 64).landmarks["right_penalty_mark"] == (89.0, 32.0)
    assert homog.Pitch.preset("seed000") == homog.Pitch(110, 75)
    arc = p.markings(0.1)["left_penalty_arc"]
    assert arc.shape[1] == 2 and np.allclose(np.hypot(arc[:, 0] - 11, arc[:, 1] - 34), 9.15)
    with pytest.raises(homog.InvalidInputError, match="Laws of the Game"):
        homog.Pitch(130, 70)
    with pytest.raises(homog.UnknownNameError, match="did you mean `centre_mark`"):
        p.landmark("centre_mrk")


def test_calibration_distances_and_positions():
    lm = homog.Pitch().landmarks
    img = px(*[lm[n] for n in NAMES])
    cal = homog.calibrate_pitch(img, landmarks=NAMES)
    assert cal.H.shape == (3, 3) and np.allclose(cal.H, H, rtol=1e-8, atol=1e-10)
    assert cal.residuals_px.shape == (8,) and cal.residuals_px.max() < 1e-6
    assert cal.uncertainty == "first_order" and cal.inliers.all()
    d = cal.distance(*px((94, 34), (105, 34)))
    assert d.value == pytest.approx(11.0, abs=1e-6) and 0 < d.std < 0.5
    assert d.ci95[0] < 11.0 < d.ci95[1]
    pos = cal.position(px((90, 30))[0])
    assert pos.xy == pytest.approx((90.0, 30.0)) and pos.covariance.shape == (2, 2)
    assert np.all(np.linalg.eigvalsh(pos.covariance) > 0)
    back = cal.pitch_to_image(cal.image_to_pitch(img))
    assert np.allclose(back, img, atol=1e-6)
    same = homog.calibrate_pitch(img, pitch_points=[lm[n] for n in NAMES])
    assert np.allclose(same.H, cal.H)


def test_intervals_cover_the_truth_under_click_noise():
    lm = homog.Pitch().landmarks
    img = px(*[lm[n] for n in NAMES])
    rng = np.random.default_rng(0)
    a, b = px((94, 34), (99.5, 24.84))
    truth = float(np.hypot(94 - 99.5, 34 - 24.84))
    hits = 0
    for i in range(300):
        cal = homog.calibrate_pitch(img + rng.normal(0, 1, img.shape), landmarks=NAMES, seed=i)
        d = cal.distance(a + rng.normal(0, 1, 2), b + rng.normal(0, 1, 2))
        hits += d.ci95[0] <= truth <= d.ci95[1]
    assert 0.91 <= hits / 300 <= 0.99


def test_four_clicks_are_exact_and_sampled():
    four = ["centre_mark", "right_penalty_area_top_corner", "right_penalty_area_bottom_corner", "right_penalty_mark"]
    lm = homog.Pitch().landmarks
    cal = homog.calibrate_pitch(px(*[lm[n] for n in four]), landmarks=four)
    assert cal.uncertainty == "sampled"
    assert cal.distance(*px((94, 34), (105, 34))).method == "sampled"


def test_offside():
    lm = homog.Pitch().landmarks
    cal = homog.calibrate_pitch(px(*[lm[n] for n in NAMES]), landmarks=NAMES)
    r = cal.offside(px((90, 30))[0], px((102, 34), (88.5, 44)), attacking="right")
    assert r.offside and r.margin == pytest.approx(1.5, abs=1e-6) and r.defining_defender == 1
    assert not r.too_close_to_call and r.ci95[0] > 0 and r.line_x == pytest.approx(88.5)
    assert r.line_image.shape == (2, 2)
    r = cal.offside(px((84, 30))[0], px((100, 34), (80, 20)), ball_px=px((86, 25))[0])
    assert not r.offside and r.defined_by == "ball" and r.defining_defender is None
    r = cal.offside(px((85, 30))[0], px((100, 34), (85, 12)))
    assert not r.offside and r.too_close_to_call
    with pytest.raises(homog.UnknownNameError, match="did you mean `right`"):
        cal.offside(px((85, 30))[0], px((100, 34)), attacking="rigth")
    with pytest.raises(ValueError, match="attacker_px"):
        cal.offside([1.0, 2.0, 3.0], px((100, 34)))


def test_refusals():
    lm = homog.Pitch().landmarks
    line = ["halfway_bottom", "centre_mark", "centre_circle_top", "right_penalty_mark"]
    with pytest.raises(homog.DegenerateError, match="halfway line"):
        homog.calibrate_pitch(px(*[lm[n] for n in line]), landmarks=line)
    with pytest.raises(homog.UnknownNameError, match="centre_mark"):
        homog.calibrate_pitch(px(*[lm[n] for n in NAMES]), landmarks=["centre_mrk"] + NAMES[1:])
    with pytest.raises(ValueError, match="exactly one"):
        homog.calibrate_pitch(px(*[lm[n] for n in NAMES]))
    with pytest.raises(homog.LengthMismatchError):
        homog.calibrate_pitch(px(*[lm[n] for n in NAMES]), landmarks=NAMES[:5])
