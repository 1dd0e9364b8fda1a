//! `homog.Pitch`, `homog.calibrate_pitch`, `homog.PitchCalibration` and the tira-teima results
//! (`Measurement`, `GroundPosition`, `OffsideResult`). Conversion only: the numerics are
//! homog-core's `pitch` module.

#![allow(non_snake_case)] // `H` is the Python name

use std::collections::BTreeMap;

use homog_core::pitch::{
    calibrate_pitch as core_calibrate, Attacking, CalibrationMethod, CalibrationOptions, Click,
    LineDefinedBy, UncertaintyMethod,
};
use homog_core::Point2;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert;
use crate::errors::to_py_err;
pub use crate::pitch_classes::{PitchCalibration, PyPitch};

/// A single `(x, y)` point argument.
fn point(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Point2> {
    let v = convert::values(obj, name)?;
    match v.as_slice() {
        [x, y] => Ok(Point2::new(*x, *y)),
        _ => Err(PyValueError::new_err(format!(
            "{name} must be one point (x, y), got {} values",
            v.len()
        ))),
    }
}

#[pymethods]
impl PyPitch {
    #[new]
    #[pyo3(signature = (length = 105.0, width = 68.0))]
    fn new(length: f64, width: f64) -> PyResult<Self> {
        homog_core::pitch::Pitch::new(length, width)
            .map(PyPitch)
            .map_err(to_py_err)
    }
    /// A preset: ``"standard"`` (105 × 68) or ``"seed000"`` (110 × 75, seed 000's pitch).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        homog_core::pitch::Pitch::preset(name)
            .map(PyPitch)
            .map_err(to_py_err)
    }
    /// Length (m, x).
    #[getter]
    fn length(&self) -> f64 {
        self.0.length()
    }
    /// Width (m, y).
    #[getter]
    fn width(&self) -> f64 {
        self.0.width()
    }
    /// Every named landmark: dict name → (x, y) in metres.
    #[getter]
    fn landmarks(&self) -> BTreeMap<&'static str, (f64, f64)> {
        self.0
            .landmarks()
            .into_iter()
            .map(|l| (l.name, (l.position.x, l.position.y)))
            .collect()
    }
    /// One landmark's (x, y) in metres; an unknown name raises UnknownNameError naming the
    /// nearest one.
    fn landmark(&self, name: &str) -> PyResult<(f64, f64)> {
        let p = self.0.landmark(name).map_err(to_py_err)?;
        Ok((p.x, p.y))
    }
    /// Every marking as an (N, 2) polyline in metres, points at most ``spacing_m`` apart:
    /// dict name → array.
    #[pyo3(signature = (spacing_m = 0.5))]
    fn markings<'py>(
        &self,
        py: Python<'py>,
        spacing_m: f64,
    ) -> PyResult<BTreeMap<&'static str, Bound<'py, PyArray2<f64>>>> {
        self.0
            .markings()
            .into_iter()
            .map(|m| {
                let pts = m.marking.sample(spacing_m).map_err(to_py_err)?;
                Ok((m.name, convert::points_array(py, &pts)))
            })
            .collect()
    }
    fn __repr__(&self) -> String {
        format!(
            "Pitch(length={}, width={})",
            convert::short(self.0.length()),
            convert::short(self.0.width())
        )
    }
}

/// A measured value with its standard deviation and 95 % interval (same unit as the value).
///
/// Example:
///     >>> import homog
///     >>> H = [[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]
///     >>> pitch_pts = [[60, 0], [105, 0], [105, 68], [60, 68], [80, 30]]
///     >>> cal = homog.calibrate_pitch(homog.project(H, pitch_pts), pitch_points=pitch_pts)
///     >>> m = cal.distance(*homog.project(H, [[94, 34], [105, 34]]))
///     >>> round(m.value, 6), m.std > 0, m.ci95[0] < 11 < m.ci95[1]
///     (11.0, True, True)
#[pyclass(frozen, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone, Copy)]
pub struct Measurement(homog_core::pitch::Measurement);

#[pymethods]
impl Measurement {
    /// The estimate.
    #[getter]
    fn value(&self) -> f64 {
        self.0.value
    }
    /// Its standard deviation.
    #[getter]
    fn std(&self) -> f64 {
        self.0.std
    }
    /// The 95 % interval (lo, hi).
    #[getter]
    fn ci95(&self) -> (f64, f64) {
        self.0.ci95
    }
    /// ``"first_order"`` or ``"sampled"`` (image-space Monte Carlo).
    #[getter]
    fn method(&self) -> &'static str {
        self.0.method.as_str()
    }
    fn __repr__(&self) -> String {
        format!(
            "Measurement(value={}, std={}, ci95=({}, {}))",
            convert::short(self.0.value),
            convert::short(self.0.std),
            convert::short(self.0.ci95.0),
            convert::short(self.0.ci95.1)
        )
    }
}

/// A ground position (m) with its 2×2 covariance (m²).
///
/// Example:
///     >>> import homog
///     >>> H = [[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]
///     >>> pitch_pts = [[60, 0], [105, 0], [105, 68], [60, 68], [80, 30]]
///     >>> cal = homog.calibrate_pitch(homog.project(H, pitch_pts), pitch_points=pitch_pts)
///     >>> p = cal.position(homog.project(H, [[90, 30]])[0])
///     >>> [round(v, 6) for v in p.xy], p.covariance.shape
///     ([90.0, 30.0], (2, 2))
#[pyclass(frozen, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone, Copy)]
pub struct GroundPosition(homog_core::pitch::Position);

#[pymethods]
impl GroundPosition {
    /// (x, y) in metres.
    #[getter]
    fn xy(&self) -> (f64, f64) {
        (self.0.xy.x, self.0.xy.y)
    }
    /// (2, 2) covariance in m².
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = &self.0.covariance;
        convert::array2(py, &[c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]], 2, 2)
    }
    fn __repr__(&self) -> String {
        format!(
            "GroundPosition(xy=({}, {}))",
            convert::short(self.0.xy.x),
            convert::short(self.0.xy.y)
        )
    }
}

/// The offside verdict for one attacker (IFAB Law 11): the offside line is the second-last
/// defender marked (with one marked, that one), the ball if nearer the goal line, or the
/// halfway line; level is onside.
///
/// Example:
///     >>> import homog
///     >>> H = [[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]
///     >>> pitch_pts = [[60, 0], [105, 0], [105, 68], [60, 68], [80, 30]]
///     >>> cal = homog.calibrate_pitch(homog.project(H, pitch_pts), pitch_points=pitch_pts)
///     >>> px = homog.project(H, [[90, 30], [103, 34], [88, 40]])
///     >>> r = cal.offside(px[0], px[1:], attacking="right")
///     >>> r.offside, round(r.margin, 6), r.defining_defender, r.too_close_to_call
///     (True, 2.0, 1, False)
#[pyclass(frozen, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone)]
pub struct OffsideResult(homog_core::pitch::OffsideResult);

#[pymethods]
impl OffsideResult {
    /// In an offside position (margin > 0; level is onside).
    #[getter]
    fn offside(&self) -> bool {
        self.0.offside
    }
    /// Signed margin in metres: positive = beyond the offside line.
    #[getter]
    fn margin(&self) -> f64 {
        self.0.margin.value
    }
    /// Standard deviation of the margin (m).
    #[getter]
    fn std(&self) -> f64 {
        self.0.margin.std
    }
    /// 95 % interval of the margin (m).
    #[getter]
    fn ci95(&self) -> (f64, f64) {
        self.0.margin.ci95
    }
    /// The margin as a Measurement.
    #[getter]
    fn measurement(&self) -> Measurement {
        Measurement(self.0.margin)
    }
    /// The interval contains 0: the frame cannot decide.
    #[getter]
    fn too_close_to_call(&self) -> bool {
        self.0.too_close_to_call
    }
    /// The offside line's x (m).
    #[getter]
    fn line_x(&self) -> f64 {
        self.0.line_x
    }
    /// Index of the defender defining the line, or None (the ball or the halfway line does).
    #[getter]
    fn defining_defender(&self) -> Option<usize> {
        match self.0.defined_by {
            LineDefinedBy::Defender(i) => Some(i),
            _ => None,
        }
    }
    /// ``"defender N"``, ``"ball"`` or ``"halfway_line"``.
    #[getter]
    fn defined_by(&self) -> String {
        self.0.defined_by.label()
    }
    /// The attacker's ground position (x, y) in metres.
    #[getter]
    fn attacker(&self) -> (f64, f64) {
        (self.0.attacker.x, self.0.attacker.y)
    }
    /// (2, 2) image end points (px) of the offside line across the pitch.
    #[getter]
    fn line_image<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::points_array(py, &self.0.line_image)
    }
    fn __repr__(&self) -> String {
        format!(
            "OffsideResult(offside={}, margin={}, ci95=({}, {}), too_close_to_call={})",
            if self.0.offside { "True" } else { "False" },
            convert::short(self.0.margin.value),
            convert::short(self.0.margin.ci95.0),
            convert::short(self.0.margin.ci95.1),
            if self.0.too_close_to_call {
                "True"
            } else {
                "False"
            }
        )
    }
}

#[pymethods]
impl PitchCalibration {
    /// (3, 3) homography pitch (m) → image (px).
    #[getter]
    fn H<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &self.0.h.to_rows())
    }
    /// (N,) reprojection residual of each click, px.
    #[getter]
    fn residuals_px<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, &self.0.residuals_px)
    }
    /// RMS of the used clicks' residual components, px.
    #[getter]
    fn rms_px(&self) -> f64 {
        self.0.rms_px
    }
    /// (N,) bool: which clicks were used (the robust method may reject some).
    #[getter]
    fn inliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        convert::array1(py, &self.0.inliers)
    }
    /// ``"first_order"`` or ``"sampled"``: how this calibration's intervals are computed.
    #[getter]
    fn uncertainty(&self) -> &'static str {
        self.0.uncertainty.as_str()
    }
    /// The pitch.
    #[getter]
    fn pitch(&self) -> PyPitch {
        PyPitch(self.0.options.pitch)
    }
    /// Image points (N, 2) px → pitch points (N, 2) m.
    fn image_to_pitch<'py>(
        &self,
        py: Python<'py>,
        pts: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = convert::points(pts, "pts")?;
        let out = self.0.image_to_pitch_points(&p).map_err(to_py_err)?;
        Ok(convert::points_array(py, &out))
    }
    /// Pitch points (N, 2) m → image points (N, 2) px.
    fn pitch_to_image<'py>(
        &self,
        py: Python<'py>,
        pts: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = convert::points(pts, "pts")?;
        let out = self.0.pitch_to_image_points(&p).map_err(to_py_err)?;
        Ok(convert::points_array(py, &out))
    }
    /// The ground position under one image point (px) with its 2×2 covariance (m²).
    fn position(&self, pt_px: &Bound<'_, PyAny>) -> PyResult<GroundPosition> {
        let q = point(pt_px, "pt_px")?;
        self.0.position(q).map(GroundPosition).map_err(to_py_err)
    }
    /// The ground distance (m) between two image points (px), with std and 95 % interval.
    fn distance(&self, a_px: &Bound<'_, PyAny>, b_px: &Bound<'_, PyAny>) -> PyResult<Measurement> {
        let (a, b) = (point(a_px, "a_px")?, point(b_px, "b_px")?);
        self.0.distance(a, b).map(Measurement).map_err(to_py_err)
    }
    /// Offside (Law 11) for the attacker at ``attacker_px`` against ``defenders_px`` (N, 2)
    /// (the goalkeeper included when visible), optionally the ball; ``attacking`` is
    /// ``"right"`` (towards x = length) or ``"left"``.
    #[pyo3(signature = (attacker_px, defenders_px, ball_px = None, attacking = "right"))]
    fn offside(
        &self,
        attacker_px: &Bound<'_, PyAny>,
        defenders_px: &Bound<'_, PyAny>,
        ball_px: Option<&Bound<'_, PyAny>>,
        attacking: &str,
    ) -> PyResult<OffsideResult> {
        let a = point(attacker_px, "attacker_px")?;
        let d = convert::points(defenders_px, "defenders_px")?;
        let b = ball_px
            .filter(|b| !b.is_none())
            .map(|b| point(b, "ball_px"))
            .transpose()?;
        let dir = Attacking::parse(attacking).map_err(to_py_err)?;
        self.0
            .offside(a, &d, b, dir)
            .map(OffsideResult)
            .map_err(to_py_err)
    }
    /// The overlay on ``frame`` (see ``homog.draw_offside``).
    #[pyo3(signature = (frame, attacker_px = None, defenders_px = None, ball_px = None,
        attacking = "right", free_kick_circle = false, path = None))]
    #[allow(clippy::too_many_arguments)]
    fn draw_offside<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
        attacker_px: Option<&Bound<'py, PyAny>>,
        defenders_px: Option<&Bound<'py, PyAny>>,
        ball_px: Option<&Bound<'py, PyAny>>,
        attacking: &str,
        free_kick_circle: bool,
        path: Option<std::path::PathBuf>,
    ) -> PyResult<Option<Bound<'py, numpy::PyArray3<u8>>>> {
        crate::pictures::draw_offside(
            py,
            self,
            frame,
            attacker_px,
            defenders_px,
            ball_px,
            attacking,
            free_kick_circle,
            path,
        )
    }
    /// The bird's-eye view (see ``homog.birds_eye``).
    #[pyo3(signature = (frame = None, attacker_px = None, defenders_px = None, ball_px = None,
        attacking = "right", free_kick_circle = false, scale_px_per_m = 8.0, margin_m = 5.0,
        path = None))]
    #[allow(clippy::too_many_arguments)]
    fn birds_eye<'py>(
        &self,
        py: Python<'py>,
        frame: Option<&Bound<'py, PyAny>>,
        attacker_px: Option<&Bound<'py, PyAny>>,
        defenders_px: Option<&Bound<'py, PyAny>>,
        ball_px: Option<&Bound<'py, PyAny>>,
        attacking: &str,
        free_kick_circle: bool,
        scale_px_per_m: f64,
        margin_m: f64,
        path: Option<std::path::PathBuf>,
    ) -> PyResult<Option<Bound<'py, numpy::PyArray3<u8>>>> {
        crate::pictures::birds_eye(
            py,
            self,
            frame,
            attacker_px,
            defenders_px,
            ball_px,
            attacking,
            free_kick_circle,
            scale_px_per_m,
            margin_m,
            path,
        )
    }
    /// Snap to the painted lines of ``frame`` (see ``homog.snap_calibration``).
    #[pyo3(signature = (frame, search_px = 12.0))]
    fn snap<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
        search_px: f64,
    ) -> PyResult<(PitchCalibration, Bound<'py, pyo3::types::PyDict>)> {
        crate::pictures::snap_calibration(py, self, frame, search_px)
    }
    fn __repr__(&self) -> String {
        format!(
            "PitchCalibration(clicks={}, rms_px={}, uncertainty='{}')",
            self.0.clicks.len(),
            convert::short(self.0.rms_px),
            self.0.uncertainty.as_str()
        )
    }
}

/// Calibrate a broadcast frame from ≥ 4 clicked pitch landmarks: exact at 4, least squares +
/// LM above 4, robust on request.
///
/// Arguments:
///     image_points: (N, 2) clicked pixels (origin at the centre of the top-left pixel, y down).
///     pitch_points: (N, 2) their pitch coordinates in metres — or
///     landmarks: N landmark names (see ``Pitch().landmarks``), parallel to image_points.
///     pitch: the Pitch (default 105 × 68).
///     sigma_px: landmark click noise σ (px). player_sigma_px: player click noise (None = σ).
///     method: ``"auto"`` or ``"robust"``. uncertainty: ``"auto"``, ``"first_order"`` or
///     ``"sampled"``. samples, seed: the Monte Carlo draws.
///
/// Raises:
///     DegenerateError: no four landmarks in general position on the pitch, or a
///     near-degenerate view. UnknownNameError: a landmark name (the nearest is suggested).
///
/// Example:
///     >>> import homog
///     >>> H = [[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]
///     >>> names = ["centre_mark", "halfway_top", "right_penalty_area_top_corner",
///     ...          "right_penalty_area_bottom_corner", "right_penalty_mark"]
///     >>> lm = homog.Pitch().landmarks
///     >>> px = homog.project(H, [lm[n] for n in names])
///     >>> cal = homog.calibrate_pitch(px, landmarks=names)
///     >>> d = cal.distance(px[0], px[4])         # centre mark to penalty mark: 41.5 m
///     >>> round(d.value, 6), d.ci95[0] < 41.5 < d.ci95[1]
///     (41.5, True)
#[pyfunction]
#[pyo3(signature = (image_points, pitch_points = None, landmarks = None, pitch = None,
    sigma_px = 1.0, player_sigma_px = None, method = "auto", uncertainty = "auto",
    samples = 400, seed = 0))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate_pitch(
    py: Python<'_>,
    image_points: &Bound<'_, PyAny>,
    pitch_points: Option<&Bound<'_, PyAny>>,
    landmarks: Option<Vec<String>>,
    pitch: Option<PyPitch>,
    sigma_px: f64,
    player_sigma_px: Option<f64>,
    method: &str,
    uncertainty: &str,
    samples: usize,
    seed: u64,
) -> PyResult<PitchCalibration> {
    let image = convert::points(image_points, "image_points")?;
    let pitch = pitch.map_or_else(homog_core::pitch::Pitch::default, |p| p.0);
    let clicks: Vec<Click> = match (pitch_points.filter(|p| !p.is_none()), landmarks) {
        (Some(pp), None) => {
            let pp = convert::points(pp, "pitch_points")?;
            if pp.len() != image.len() {
                return Err(to_py_err(homog_core::Error::LengthMismatch {
                    what: "pitch_points",
                    expected: image.len(),
                    got: pp.len(),
                }));
            }
            pp.iter()
                .zip(&image)
                .map(|(p, q)| Click::point(*p, *q))
                .collect()
        }
        (None, Some(names)) => {
            if names.len() != image.len() {
                return Err(to_py_err(homog_core::Error::LengthMismatch {
                    what: "landmarks",
                    expected: image.len(),
                    got: names.len(),
                }));
            }
            names
                .iter()
                .zip(&image)
                .map(|(n, q)| Click::landmark(&pitch, n, *q))
                .collect::<Result<_, _>>()
                .map_err(to_py_err)?
        }
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of pitch_points and landmarks",
            ))
        }
    };
    let uncertainty = match uncertainty {
        "auto" => UncertaintyMethod::Auto,
        "first_order" => UncertaintyMethod::FirstOrder,
        "sampled" => UncertaintyMethod::Sampled,
        other => {
            return Err(PyValueError::new_err(format!(
                "uncertainty must be 'auto', 'first_order' or 'sampled', got {other:?}"
            )))
        }
    };
    let opts = CalibrationOptions {
        pitch,
        method: CalibrationMethod::parse(method).map_err(to_py_err)?,
        sigma_px,
        player_sigma_px,
        uncertainty,
        samples,
        seed,
    };
    py.detach(|| core_calibrate(&clicks, &opts))
        .map(PitchCalibration)
        .map_err(to_py_err)
}

/// Add the tira-teima classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPitch>()?;
    m.add_class::<PitchCalibration>()?;
    m.add_class::<Measurement>()?;
    m.add_class::<GroundPosition>()?;
    m.add_class::<OffsideResult>()?;
    m.add_function(wrap_pyfunction!(calibrate_pitch, m)?)?;
    Ok(())
}
