//! The tira-teima pictures from Python: `homog.draw_offside`, `homog.birds_eye`,
//! `homog.snap_calibration` (also methods of `PitchCalibration`) and
//! `homog.render_broadcast_frame`. Conversion only: frames in as a path or an (H, W, 3) uint8
//! array, out as an (H, W, 3) uint8 array or a file; the drawing is homog-core's.

// The docstrings are Python (doctests), whose `["a", "b"]` lists look like Rust doc links.
#![allow(clippy::doc_link_with_quotes)]

use std::path::PathBuf;

use homog_core::pitch::birds_eye::{birds_eye as core_birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::render::{render_broadcast_frame as core_render, Figure, RenderOptions};
use homog_core::pitch::snap::{snap_calibration as core_snap, SnapOptions};
use homog_core::pitch::{Attacking, Pitch};
use homog_core::{Error, Homography, Point2};
use image::{Rgb, RgbImage};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::to_py_err;
use crate::pitch_classes::{PitchCalibration, PyPitch};

/// A frame argument: a path (`str` or `os.PathLike`) read with the core's limited reader, or
/// an (H, W, 3) uint8 array.
fn frame(obj: &Bound<'_, PyAny>) -> PyResult<RgbImage> {
    if let Ok(path) = obj.extract::<PathBuf>() {
        return homog_core::image_io::read_image(&path)
            .map(|i| i.to_rgb8())
            .map_err(to_py_err);
    }
    let arr: PyReadonlyArray3<'_, u8> = obj.extract().map_err(|_| {
        PyValueError::new_err(
            "frame must be a path or an (H, W, 3) uint8 array (RGB, rows top to bottom)",
        )
    })?;
    let shape = arr.shape();
    let (h, w) = match *shape {
        [h, w, 3] if h > 0 && w > 0 => (h as u32, w as u32),
        _ => {
            return Err(PyValueError::new_err(format!(
                "frame must be an (H, W, 3) uint8 array with H, W > 0, got shape {shape:?}"
            )))
        }
    };
    let raw: Vec<u8> = arr.as_array().iter().copied().collect();
    RgbImage::from_raw(w, h, raw)
        .ok_or_else(|| PyValueError::new_err("frame: inconsistent array size"))
}

/// The image as an (H, W, 3) uint8 array, or written to `path` (format from the extension;
/// then `None`).
fn image_out(
    py: Python<'_>,
    img: RgbImage,
    path: Option<PathBuf>,
) -> PyResult<Option<Bound<'_, PyArray3<u8>>>> {
    if let Some(p) = path {
        img.save(&p).map_err(|e| {
            to_py_err(Error::Image {
                reason: format!("{}: {e}", p.display()),
            })
        })?;
        return Ok(None);
    }
    let (w, h) = img.dimensions();
    let arr = PyArray1::from_vec(py, img.into_raw());
    Ok(Some(arr.reshape([h as usize, w as usize, 3])?))
}

/// The overlay of `cal` with the offside decision (when an attacker and defenders are given).
#[allow(clippy::too_many_arguments)]
fn overlay<'py>(
    cal: &homog_core::pitch::PitchCalibration,
    attacker_px: Option<&Bound<'py, PyAny>>,
    defenders_px: Option<&Bound<'py, PyAny>>,
    ball_px: Option<&Bound<'py, PyAny>>,
    attacking: &str,
    free_kick_circle: bool,
) -> PyResult<Overlay> {
    let mut o = Overlay::from_calibration(cal);
    let some = |b: Option<&Bound<'py, PyAny>>| b.filter(|b| !b.is_none()).cloned();
    let ball = some(ball_px)
        .map(|b| convert::points(&b, "ball_px"))
        .transpose()?
        .and_then(|v| v.first().copied());
    match (some(attacker_px), some(defenders_px)) {
        (Some(a), Some(d)) => {
            let a = single(&a, "attacker_px")?;
            let d = convert::points(&d, "defenders_px")?;
            let dir = Attacking::parse(attacking).map_err(to_py_err)?;
            let r = cal.offside(a, &d, ball, dir).map_err(to_py_err)?;
            o.add_offside(cal, &r, &d, ball).map_err(to_py_err)?;
        }
        (None, None) => {
            if let Some(b) = ball {
                o.ball = Some(cal.image_to_pitch(b).map_err(to_py_err)?);
            }
        }
        _ => {
            return Err(PyValueError::new_err(
                "attacker_px and defenders_px go together (both or neither)",
            ))
        }
    }
    o.free_kick_circle = free_kick_circle;
    Ok(o)
}

fn single(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Point2> {
    let v = convert::values(obj, name)?;
    match v.as_slice() {
        [x, y] => Ok(Point2::new(*x, *y)),
        _ => Err(PyValueError::new_err(format!(
            "{name} must be one point (x, y), got {} values",
            v.len()
        ))),
    }
}

/// Draw the tira-teima overlay on a frame: the pitch markings as the calibration sees them,
/// the clicked landmarks with their residuals (px), and — with ``attacker_px`` and
/// ``defenders_px`` — the offside line and the attacker's line (parallel to the goal line)
/// labelled with the margin, its 95 % interval and the verdict; ``free_kick_circle`` adds the
/// 9.15 m circle about the ball.
///
/// Arguments:
///     calibration: a PitchCalibration.
///     frame: the image (a path, or an (H, W, 3) uint8 RGB array).
///     attacker_px, defenders_px (N, 2), ball_px: clicked pixels, as for ``offside``.
///     attacking: ``"right"`` (towards x = length) or ``"left"``.
///     path: write the picture there (format from the extension) and return None.
///
/// Returns:
///     The (H, W, 3) uint8 picture, or None when ``path`` is given.
///
/// Raises:
///     ImageError: the frame cannot be read, or the picture cannot be written.
///
/// Example:
///     >>> import homog
///     >>> H = [[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]  # top-down, 10 px/m
///     >>> names = ["left_bottom_corner", "right_bottom_corner", "right_top_corner", "left_top_corner"]
///     >>> lm = homog.Pitch().landmarks
///     >>> cal = homog.calibrate_pitch(homog.project(H, [lm[n] for n in names]), landmarks=names)
///     >>> frame = homog.render_broadcast_frame(H, 1100, 720)
///     >>> a, d = homog.project(H, [[90, 30], [88, 40]])
///     >>> out = homog.draw_offside(cal, frame, a, [d])
///     >>> out.shape, tuple(int(c) for c in out[600, 900])  # the offside line x = 88 m, red
///     ((720, 1100, 3), (255, 40, 40))
#[pyfunction]
#[pyo3(signature = (calibration, frame, attacker_px = None, defenders_px = None, ball_px = None,
    attacking = "right", free_kick_circle = false, path = None))]
#[allow(clippy::too_many_arguments)]
pub fn draw_offside<'py>(
    py: Python<'py>,
    calibration: &PitchCalibration,
    frame: &Bound<'py, PyAny>,
    attacker_px: Option<&Bound<'py, PyAny>>,
    defenders_px: Option<&Bound<'py, PyAny>>,
    ball_px: Option<&Bound<'py, PyAny>>,
    attacking: &str,
    free_kick_circle: bool,
    path: Option<PathBuf>,
) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
    let mut img = self::frame(frame)?;
    let o = overlay(
        &calibration.0,
        attacker_px,
        defenders_px,
        ball_px,
        attacking,
        free_kick_circle,
    )?;
    py.detach(|| o.draw(&mut img)).map_err(to_py_err)?;
    image_out(py, img, path)
}

/// The bird's-eye view: the pitch from above (``scale_px_per_m`` px per metre, a margin of
/// ``margin_m``; the bottom touchline, y = 0, at the bottom) with the players, the ball and
/// the offside line; over the frame rectified through the calibration when ``frame`` is given.
///
/// Arguments:
///     calibration: a PitchCalibration.
///     frame: the image (a path or an (H, W, 3) uint8 array), or None for a plain diagram.
///     attacker_px, defenders_px, ball_px, attacking: as for ``draw_offside``.
///     path: write the picture there and return None.
///
/// Returns:
///     The (H, W, 3) uint8 picture, or None when ``path`` is given.
///
/// Example:
///     >>> import homog
///     >>> H = [[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]  # top-down, 10 px/m
///     >>> names = ["left_bottom_corner", "right_bottom_corner", "right_top_corner", "left_top_corner"]
///     >>> lm = homog.Pitch().landmarks
///     >>> cal = homog.calibrate_pitch(homog.project(H, [lm[n] for n in names]), landmarks=names)
///     >>> frame = homog.render_broadcast_frame(H, 1100, 720)
///     >>> homog.birds_eye(cal, frame).shape
///     (624, 920, 3)
#[pyfunction]
#[pyo3(signature = (calibration, frame = None, attacker_px = None, defenders_px = None,
    ball_px = None, attacking = "right", free_kick_circle = false, scale_px_per_m = 8.0,
    margin_m = 5.0, path = None))]
#[allow(clippy::too_many_arguments)]
pub fn birds_eye<'py>(
    py: Python<'py>,
    calibration: &PitchCalibration,
    frame: Option<&Bound<'py, PyAny>>,
    attacker_px: Option<&Bound<'py, PyAny>>,
    defenders_px: Option<&Bound<'py, PyAny>>,
    ball_px: Option<&Bound<'py, PyAny>>,
    attacking: &str,
    free_kick_circle: bool,
    scale_px_per_m: f64,
    margin_m: f64,
    path: Option<PathBuf>,
) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
    let img = frame
        .filter(|f| !f.is_none())
        .map(self::frame)
        .transpose()?;
    let o = overlay(
        &calibration.0,
        attacker_px,
        defenders_px,
        ball_px,
        attacking,
        free_kick_circle,
    )?;
    let opts = BirdsEyeOptions {
        scale_px_per_m,
        margin_m,
    };
    let view = py
        .detach(|| core_birds_eye(&o, img.as_ref(), &opts))
        .map_err(to_py_err)?;
    image_out(py, view, path)
}

/// Refine a clicked calibration against the painted lines of its frame (line snap).
///
/// Arguments:
///     calibration: a PitchCalibration (its H must put the markings within ``search_px`` of
///     the painted lines).
///     frame: the image (a path or an (H, W, 3) uint8 array).
///     search_px: the first search's half-length along each line's normal (px).
///
/// Returns:
///     ``(snapped, report)``: a PitchCalibration on the snapped H (click residuals against it,
///     first-order intervals from the line fit) and a dict with ``before_rms_px``,
///     ``after_rms_px`` (the line points' distance across the lines, px), ``sigma_px``,
///     ``points``, ``markings``, ``passes``.
///
/// Raises:
///     NotDetectedError: too few painted-line points near the projected markings, or a fit
///     that drifts beyond the search. InconsistentError: the snapped H does not reproduce the
///     clicks within their sigma_px (per-click and joint chi-square at p = 0.999; it locked
///     onto another painted line). DegenerateError: the lines found do not fix H.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> H = [[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]  # top-down, 10 px/m
///     >>> names = ["left_bottom_corner", "right_bottom_corner", "right_top_corner", "left_top_corner"]
///     >>> lm = homog.Pitch().landmarks
///     >>> clicks = homog.project(H, [lm[n] for n in names]) + [[1.0, -0.5], [-0.8, 1.0], [0.6, 0.9], [-1.0, -0.7]]
///     >>> cal = homog.calibrate_pitch(clicks, landmarks=names)
///     >>> snapped, report = homog.snap_calibration(cal, homog.render_broadcast_frame(H, 1100, 720))
///     >>> report["after_rms_px"] < 0.3 < report["before_rms_px"]
///     True
#[pyfunction]
#[pyo3(signature = (calibration, frame, search_px = 12.0))]
pub fn snap_calibration<'py>(
    py: Python<'py>,
    calibration: &PitchCalibration,
    frame: &Bound<'py, PyAny>,
    search_px: f64,
) -> PyResult<(PitchCalibration, Bound<'py, PyDict>)> {
    let img = self::frame(frame)?;
    let opts = SnapOptions {
        search_px,
        ..SnapOptions::default()
    };
    let (cal, rep) = py
        .detach(|| core_snap(&calibration.0, &img, &opts))
        .map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("before_rms_px", rep.before_rms_px)?;
    d.set_item("after_rms_px", rep.after_rms_px)?;
    d.set_item("sigma_px", rep.sigma_px)?;
    d.set_item("points", rep.points)?;
    d.set_item("markings", rep.markings)?;
    d.set_item("passes", rep.passes)?;
    Ok((PitchCalibration(cal), d))
}

/// Render a synthetic broadcast frame through ``H`` (pitch m → image px): striped grass, the
/// pitch's markings 12 cm wide (anti-aliased), a little noise, the ``attackers`` (red) and
/// ``defenders`` (blue) as figures standing at their pitch points (N, 2, m), and the ball.
/// Deterministic for a given ``seed``.
///
/// Returns:
///     The (height, width, 3) uint8 frame, or None when ``path`` is given.
///
/// Example:
///     >>> import homog
///     >>> H = [[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]  # top-down, 10 px/m
///     >>> img = homog.render_broadcast_frame(H, 1100, 720, defenders=[[80.0, 30.0]], seed=1)
///     >>> img.shape, int(img[360, 545].min()) > 200   # on the halfway line, x = 52.5 m
///     ((720, 1100, 3), True)
#[pyfunction]
#[pyo3(signature = (H, width, height, pitch = None, attackers = None, defenders = None,
    ball = None, noise = 4.0, seed = 0, path = None))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub fn render_broadcast_frame<'py>(
    py: Python<'py>,
    H: &Bound<'py, PyAny>,
    width: u32,
    height: u32,
    pitch: Option<PyPitch>,
    attackers: Option<&Bound<'py, PyAny>>,
    defenders: Option<&Bound<'py, PyAny>>,
    ball: Option<&Bound<'py, PyAny>>,
    noise: f64,
    seed: u64,
    path: Option<PathBuf>,
) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
    let h = Homography::from_rows(convert::matrix3(H, "H")?).map_err(to_py_err)?;
    let pitch: Pitch = pitch.map_or_else(Pitch::default, |p| p.0);
    let kit = |obj: Option<&Bound<'py, PyAny>>, name, shirt, shorts| -> PyResult<Vec<Figure>> {
        Ok(match obj.filter(|o| !o.is_none()) {
            Some(o) => convert::points(o, name)?
                .into_iter()
                .map(|feet| Figure {
                    feet,
                    shirt,
                    shorts,
                })
                .collect(),
            None => Vec::new(),
        })
    };
    let mut figures = kit(
        attackers,
        "attackers",
        Rgb([200, 30, 40]),
        Rgb([245, 245, 245]),
    )?;
    figures.extend(kit(
        defenders,
        "defenders",
        Rgb([30, 70, 190]),
        Rgb([20, 25, 60]),
    )?);
    let ball = ball
        .filter(|b| !b.is_none())
        .map(|b| single(b, "ball"))
        .transpose()?;
    let opts = RenderOptions { noise, seed };
    let img = py
        .detach(|| core_render(&pitch, &h, width, height, &figures, ball, &opts))
        .map_err(to_py_err)?;
    image_out(py, img, path)
}

/// Add the picture functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(draw_offside, m)?)?;
    m.add_function(wrap_pyfunction!(birds_eye, m)?)?;
    m.add_function(wrap_pyfunction!(snap_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(render_broadcast_frame, m)?)?;
    Ok(())
}
