"""The tira-teima pictures from Python: draw_offside, birds_eye, snap, render_broadcast_frame."""

from __future__ import annotations

import numpy as np
import pytest

import homog
from conftest import broadcast_h


H = broadcast_h((60.0, -40.0, 22.0), (84.0, 32.0), 40.0, (1280, 720))
NAMES = [
    "right_penalty_area_bottom_corner",
    "right_penalty_area_top_corner",
    "right_penalty_area_bottom_goal_line",
    "right_penalty_area_top_goal_line",
    "right_penalty_mark",
]
ATTACKER, DEFENDERS = (90.0, 30.0), [(103.0, 34.0), (88.6, 40.0)]


@pytest.fixture(scope="module")
def scene():
    lm = homog.Pitch().landmarks
    rng = np.random.default_rng(7)
    px = homog.project(H, [lm[n] for n in NAMES]) + rng.normal(0, 0.7, (len(NAMES), 2))
    cal = homog.calibrate_pitch(px, landmarks=NAMES)
    frame = homog.render_broadcast_frame(H, 1280, 720, attackers=[ATTACKER], defenders=DEFENDERS, seed=3)
    return cal, frame


def test_render_is_a_deterministic_rgb_frame(scene):
    _, frame = scene
    assert frame.shape == (720, 1280, 3) and frame.dtype == np.uint8
    again = homog.render_broadcast_frame(H, 1280, 720, attackers=[ATTACKER], defenders=DEFENDERS, seed=3)
    assert np.array_equal(frame, again)
    # The penalty area front line (x = 88.5 m) is white-ish at its image.
    u, v = homog.project(H, [(88.5, 25.0)])[0]
    assert frame[round(v), round(u)].min() > 150


def test_draw_offside_returns_the_frame_shape_and_paints_the_line(scene):
    cal, frame = scene
    a_px, d_px = homog.project(H, [ATTACKER])[0], homog.project(H, DEFENDERS)
    out = cal.draw_offside(frame, a_px, d_px, attacking="right")
    assert out.shape == frame.shape and out.dtype == np.uint8
    assert not np.array_equal(out, frame)
    u, v = homog.project(cal.H, [(88.6, 10.0)])[0]
    r, g, b = out[round(v), round(u)]
    assert r > 200 and g < 90 and b < 90  # the offside line's red
    same = homog.draw_offside(cal, frame, a_px, d_px)
    assert np.array_equal(out, same)


def test_birds_eye_and_files(scene, tmp_path):
    cal, frame = scene
    a_px, d_px = homog.project(H, [ATTACKER])[0], homog.project(H, DEFENDERS)
    view = cal.birds_eye(frame, a_px, d_px)
    assert view.shape == (624, 920, 3)
    diagram = homog.birds_eye(cal)  # no frame: a plain diagram
    assert diagram.shape == (624, 920, 3)
    path = tmp_path / "overlay.png"
    assert cal.draw_offside(frame, a_px, d_px, path=path) is None
    assert path.stat().st_size > 1000
    # A frame given as a path reads back to the same picture.
    frame_png = tmp_path / "frame.png"
    homog.render_broadcast_frame(H, 1280, 720, attackers=[ATTACKER], defenders=DEFENDERS, seed=3, path=frame_png)
    assert np.array_equal(cal.draw_offside(str(frame_png), a_px, d_px), cal.draw_offside(frame, a_px, d_px))


def test_snap_improves_the_fit(scene):
    cal, frame = scene
    snapped, report = cal.snap(frame)
    assert report["after_rms_px"] < report["before_rms_px"]
    assert snapped.uncertainty == "first_order"
    p = np.array([(80.0, 20.0), (95.0, 45.0)])
    err = lambda c: np.abs(c.pitch_to_image(p) - homog.project(H, p)).max()  # noqa: E731
    assert err(snapped) < err(cal)


def test_bad_frames_raise(scene, tmp_path):
    cal, _ = scene
    with pytest.raises(homog.ImageError):
        cal.draw_offside(tmp_path / "missing.png")
    bad = tmp_path / "cut.png"
    homog.render_broadcast_frame(H, 64, 48, path=bad)
    bad.write_bytes(bad.read_bytes()[:100])
    with pytest.raises(homog.ImageError):
        cal.draw_offside(bad)
    with pytest.raises(ValueError):
        cal.draw_offside(np.zeros((10, 10, 4), np.uint8))
    with pytest.raises(ValueError):
        cal.draw_offside(np.zeros((10, 10, 3), np.uint8), attacker_px=(1.0, 2.0))
    with pytest.raises(homog.NotDetectedError):
        cal.snap(np.full((720, 1280, 3), 90, np.uint8))
