//! `homog.robot`: ellipse fit, calibration from the robot's rim ellipses, the virtual map
//! (re-exported by `python/homog/robot.py`).
//!
//! Conventions (those of `homog_core::robot`): lengths in mm, image points in px (u right,
//! v down), angles in degrees where the name ends in `_deg` and radians otherwise; world frame
//! with the origin at the rim centre of robot position 1, +X toward position 2, Z up; tilt from
//! the downward vertical, pan = heading of the image x-axis.

use homog_core::robot::from_images::calibrate_from_detections;
use homog_core::robot::{
    calibrate_camera, fit_ellipse as core_fit_ellipse, CalibrationOptions, Ellipse as CoreEllipse,
    Intrinsics, RobotCalibration as CoreCalibration, VirtualMap as CoreMap,
};
use homog_core::{Error, Point2};
use nalgebra::Matrix3;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert;
use crate::errors::to_py_err;
use crate::robot_image;

fn invalid(what: &'static str, reason: impl Into<String>) -> PyErr {
    to_py_err(Error::InvalidInput {
        what,
        reason: reason.into(),
    })
}

fn matrix_of(rows: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_row_slice(rows.as_flattened())
}

fn rows_of(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    m.transpose().into()
}

/// An ellipse in the image (pixels, u right, v down).
///
/// ``Ellipse(center, axes, angle)``: centre ``(u, v)``, semi-axes ``(a, b)`` (either order)
/// and the angle of the *first* axis from +u toward +v, in radians. The stored ``axes`` are
/// ``(major, minor)`` and ``angle`` is the major axis' direction in ``[0, π)``.
///
/// Attributes:
///     center: ``(u0, v0)``, px.
///     axes: semi-axes ``(major, minor)``, px.
///     angle: major-axis direction from +u toward +v, radians in ``[0, π)``; ``angle_deg`` in
///         degrees.
///     conic: (3, 3) matrix C with ``pᵀCp = 0`` on the ellipse for ``p = (u, v, 1)``,
///         ``‖C‖_F = 1``, ``pᵀCp < 0`` inside.
///     residual: RMS Sampson distance of the fitted points, px (0 when not fitted).
///     num_points: number of points fitted (the rim points of :func:`detect`; 0 when not
///         fitted).
///
/// Example:
///     >>> import math, homog.robot
///     >>> e = homog.robot.Ellipse((320.0, 240.0), (70.0, 120.0), 0.0)
///     >>> [round(v, 9) for v in e.axes], round(e.angle_deg, 9)
///     ([120.0, 70.0], 90.0)
#[pyclass(frozen, module = "homog.robot", name = "Ellipse", skip_from_py_object)]
#[derive(Debug, Clone)]
pub struct PyEllipse {
    inner: CoreEllipse,
    num_points: usize,
}

impl PyEllipse {
    /// An ellipse fitted to `num_points` points (0 when given by parameters or a conic).
    pub fn fitted(inner: CoreEllipse, num_points: usize) -> Self {
        PyEllipse { inner, num_points }
    }
}

#[pymethods]
impl PyEllipse {
    #[new]
    fn new(center: (f64, f64), axes: (f64, f64), angle: f64) -> PyResult<Self> {
        CoreEllipse::from_parameters(Point2::new(center.0, center.1), [axes.0, axes.1], angle)
            .map(|inner| PyEllipse::fitted(inner, 0))
            .map_err(to_py_err)
    }

    /// The ellipse of a (3, 3) conic matrix (any scale and sign).
    ///
    /// Raises:
    ///     DegenerateError: the conic is not a real ellipse.
    #[staticmethod]
    fn from_conic(conic: &Bound<'_, PyAny>) -> PyResult<Self> {
        let m = matrix_of(convert::matrix3(conic, "conic")?);
        CoreEllipse::from_conic(&m)
            .map(|inner| PyEllipse::fitted(inner, 0))
            .map_err(to_py_err)
    }

    #[getter]
    fn center(&self) -> (f64, f64) {
        (self.inner.center.x, self.inner.center.y)
    }
    #[getter]
    fn axes(&self) -> (f64, f64) {
        (self.inner.axes[0], self.inner.axes[1])
    }
    #[getter]
    fn angle(&self) -> f64 {
        self.inner.angle
    }
    #[getter]
    fn angle_deg(&self) -> f64 {
        self.inner.angle.to_degrees()
    }
    #[getter]
    fn conic<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &rows_of(&self.inner.conic))
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }
    #[getter]
    fn num_points(&self) -> usize {
        self.num_points
    }

    fn __repr__(&self) -> String {
        let e = &self.inner;
        format!(
            "Ellipse(center=({}, {}), axes=({}, {}), angle_deg={}, residual={})",
            convert::short(e.center.x),
            convert::short(e.center.y),
            convert::short(e.axes[0]),
            convert::short(e.axes[1]),
            convert::short(e.angle.to_degrees()),
            convert::short(e.residual)
        )
    }
}

/// Fit an ellipse to rim edge points (normalised direct least squares, Halir–Flusser).
///
/// Arguments:
///     points: (N, 2) edge points of one circle's rim, px, N ≥ 6 (use ≥ 20).
///
/// Returns:
///     Ellipse, with ``residual`` the RMS Sampson distance of the points (px).
///
/// Raises:
///     TooFewPointsError, NonFiniteError, DegenerateError (collinear or coincident points).
///
/// Example:
///     >>> import numpy as np, homog.robot
///     >>> t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
///     >>> e = homog.robot.fit_ellipse(np.c_[300 + 80 * np.cos(t), 200 + 50 * np.sin(t)])
///     >>> [round(v, 6) for v in e.center + e.axes]
///     [300.0, 200.0, 80.0, 50.0]
#[pyfunction]
fn fit_ellipse(py: Python<'_>, points: &Bound<'_, PyAny>) -> PyResult<PyEllipse> {
    let pts = convert::points(points, "points")?;
    py.detach(|| core_fit_ellipse(&pts))
        .map(|inner| PyEllipse::fitted(inner, pts.len()))
        .map_err(to_py_err)
}

/// A conic from an ``Ellipse`` or a (3, 3) array.
fn conic_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    if let Ok(e) = obj.cast::<PyEllipse>() {
        return Ok(e.get().inner.conic);
    }
    if robot_image::is_image(obj) {
        let d = robot_image::detect_arg(obj.py(), obj, "image")?;
        return Ok(d.ellipse.conic);
    }
    Ok(matrix_of(convert::matrix3(obj, name)?))
}

/// A camera calibrated from the robot's rim at ≥ 2 positions (from :func:`calibrate`).
///
/// World frame: origin at the rim centre of position 1, +X toward position 2, Z up.
///
/// Attributes:
///     height_mm: optical centre above the floor (rim plane + robot height).
///     plane_height_mm: optical centre above the rim plane.
///     tilt_deg: optical axis from the downward vertical (0 = straight down).
///     pan_deg: heading of the image x-axis, ``atan2(−e_Y, e_X)``.
///     pan_axis_deg: azimuth of the optical axis, from +Y toward +X.
///     roll_deg: roll about the optical axis (0 = image rows horizontal).
///     position_mm: ``(Cx, Cy)``, the camera's foot.
///     positions_mm: (m, 2) rim centres of every position.
///     r_wc: (3, 3) world→camera rotation.
///     focal_px, principal_point, radius_mm, robot_height_mm: the inputs.
///     diagnostics: dict with ``spread_deg``, ``margin_deg`` (None without a runner-up),
///         ``heights_mm``, ``height_disagreement``, ``displacement_est_mm``, ``hypotheses``,
///         ``frontal``, ``principal_point_source``.
#[pyclass(
    frozen,
    module = "homog.robot",
    name = "RobotCalibration",
    skip_from_py_object
)]
#[derive(Debug, Clone)]
pub struct PyCalibration {
    inner: CoreCalibration,
    principal_point_source: &'static str,
}

#[pymethods]
impl PyCalibration {
    #[getter]
    fn height_mm(&self) -> f64 {
        self.inner.height_above_floor_mm()
    }
    #[getter]
    fn plane_height_mm(&self) -> f64 {
        self.inner.pose.height_mm
    }
    #[getter]
    fn tilt_deg(&self) -> f64 {
        self.inner.pose.tilt_rad.to_degrees()
    }
    #[getter]
    fn pan_deg(&self) -> f64 {
        self.inner.pose.pan_rad.to_degrees()
    }
    #[getter]
    fn pan_axis_deg(&self) -> f64 {
        self.inner.pose.pan_axis_rad.to_degrees()
    }
    #[getter]
    fn roll_deg(&self) -> f64 {
        self.inner.pose.roll_rad.to_degrees()
    }
    #[getter]
    fn position_mm(&self) -> (f64, f64) {
        (
            self.inner.pose.position_mm[0],
            self.inner.pose.position_mm[1],
        )
    }
    #[getter]
    fn positions_mm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let pts: Vec<Point2> = self
            .inner
            .positions_mm
            .iter()
            .map(|p| Point2::new(p[0], p[1]))
            .collect();
        convert::points_array(py, &pts)
    }
    #[getter]
    fn r_wc<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &rows_of(&self.inner.pose.r_wc))
    }
    #[getter]
    fn focal_px(&self) -> f64 {
        self.inner.intrinsics.focal_px
    }
    #[getter]
    fn principal_point(&self) -> (f64, f64) {
        (self.inner.intrinsics.cx, self.inner.intrinsics.cy)
    }
    #[getter]
    fn radius_mm(&self) -> f64 {
        self.inner.radius_mm
    }
    #[getter]
    fn robot_height_mm(&self) -> f64 {
        self.inner.robot_height_mm
    }
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = &self.inner.diagnostics;
        let out = PyDict::new(py);
        out.set_item("spread_deg", d.spread_deg)?;
        out.set_item(
            "margin_deg",
            d.margin_deg.is_finite().then_some(d.margin_deg),
        )?;
        out.set_item("heights_mm", PyList::new(py, &d.heights_mm)?)?;
        out.set_item("height_disagreement", d.height_disagreement)?;
        out.set_item("displacement_est_mm", d.displacement_est_mm)?;
        out.set_item("hypotheses", PyList::new(py, &d.hypotheses)?)?;
        out.set_item("frontal", PyList::new(py, &d.frontal)?)?;
        out.set_item("principal_point_source", self.principal_point_source)?;
        Ok(out)
    }

    /// Locate the robot from an image of it (numpy array or file path, as :func:`detect`) or
    /// its rim ellipse (an :class:`Ellipse` or a (3, 3) conic): its rim centre
    /// ``(X_mm, Y_mm)`` in the calibration's world frame.
    ///
    /// Raises:
    ///     DegenerateError: the conic is not the image of a circle in front of the camera.
    ///     NotDetectedError: no robot found in the image.
    fn locate(&self, image_or_ellipse: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let c = conic_arg(image_or_ellipse, "image_or_ellipse")?;
        let l = self.inner.locate_conic(&c).map_err(to_py_err)?;
        Ok((l.position_mm[0], l.position_mm[1]))
    }

    fn __repr__(&self) -> String {
        let p = &self.inner.pose;
        format!(
            "RobotCalibration(height_mm={}, tilt_deg={}, pan_deg={}, roll_deg={}, position_mm=({}, {}))",
            convert::short(self.inner.height_above_floor_mm()),
            convert::short(p.tilt_rad.to_degrees()),
            convert::short(p.pan_rad.to_degrees()),
            convert::short(p.roll_rad.to_degrees()),
            convert::short(p.position_mm[0]),
            convert::short(p.position_mm[1])
        )
    }
}

/// Calibrate a fixed camera from the top-rim ellipses of a cylindrical robot at ≥ 2
/// positions on a flat floor (closed-form circle poses, the orientation all positions agree
/// on, checked against the known displacement between positions 1 and 2).
///
/// Arguments:
///     images: images of the robot, one per position, in order: numpy arrays (H, W) or
///         (H, W, 3) of uint8/uint16, or file paths (see :func:`detect`).
///     ellipses: the rim ellipses, one per position, in order: :class:`Ellipse` objects or
///         (3, 3) conics.
///     displacement_mm: distance between positions 1 and 2 (None skips the scale check).
///     radius_mm: rim radius.
///     robot_height_mm: rim height above the floor.
///     focal_px: focal length.
///     principal_point: ``(cx, cy)`` px; required with ``ellipses``; with images, None takes
///         the images' centre ``((W − 1)/2, (H − 1)/2)`` and ``diagnostics`` says so.
///
/// Returns:
///     RobotCalibration.
///
/// Raises:
///     InconsistentError: the positions disagree on the floor plane (wrong focal length or
///         radius, bad rims).
///     ScaleMismatchError: the measured displacement is not ``displacement_mm``.
///     AmbiguousError: two plane orientations fit almost equally well (add a position).
///     DegenerateError: two positions closer than a rim diameter.
///     NotDetectedError: no robot found in one of the images.
///     InvalidInputError: bad or missing inputs.
///
/// Example:
///     >>> import homog.robot
///     >>> ells = [homog.robot.Ellipse((123.184004606, 264.648835788), (65.670204044, 42.775587228), 2.928752),
///     ...         homog.robot.Ellipse((511.076386180, 340.586379086), (72.607029076, 51.708975242), 0.268714)]
///     >>> cal = homog.robot.calibrate(ellipses=ells, displacement_mm=900, radius_mm=150,
///     ...                             focal_px=800, principal_point=(320, 240))
///     >>> round(cal.height_mm), round(cal.tilt_deg, 1), round(cal.pan_deg, 1)
///     (1300, 48.0, -15.0)
#[pyfunction]
#[pyo3(signature = (images=None, ellipses=None, *, displacement_mm=None, radius_mm, robot_height_mm=0.0, focal_px, principal_point=None))]
#[allow(clippy::too_many_arguments)]
fn calibrate(
    py: Python<'_>,
    images: Option<&Bound<'_, PyAny>>,
    ellipses: Option<&Bound<'_, PyAny>>,
    displacement_mm: Option<f64>,
    radius_mm: f64,
    robot_height_mm: f64,
    focal_px: f64,
    principal_point: Option<(f64, f64)>,
) -> PyResult<PyCalibration> {
    if let Some(images) = images.filter(|i| !i.is_none()) {
        if ellipses.is_some_and(|e| !e.is_none()) {
            return Err(invalid("images", "give images or ellipses, not both"));
        }
        let detections = images
            .try_iter()?
            .enumerate()
            .map(|(i, img)| {
                robot_image::detect_arg(py, &img?, "images").map_err(|e| {
                    let msg = format!("image {}: {}", i + 1, e.value(py));
                    let ty = e.get_type(py);
                    PyErr::from_type(ty, msg)
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let mut opts = CalibrationOptions::new(radius_mm);
        opts.robot_height_mm = robot_height_mm;
        opts.displacement_mm = displacement_mm;
        let pp = principal_point.map(|(x, y)| [x, y]);
        let cal = py
            .detach(|| calibrate_from_detections(detections, focal_px, pp, &opts))
            .map_err(to_py_err)?;
        return Ok(PyCalibration {
            inner: cal.calibration,
            principal_point_source: if cal.principal_point_is_image_centre {
                "image centre ((width - 1)/2, (height - 1)/2)"
            } else {
                "given"
            },
        });
    }
    let Some(ellipses) = ellipses.filter(|e| !e.is_none()) else {
        return Err(invalid("ellipses", "give the rim ellipses (or images)"));
    };
    let Some((cx, cy)) = principal_point else {
        return Err(invalid(
            "principal_point",
            "is needed with ellipses (the image centre is only known from images)",
        ));
    };
    let conics = ellipses
        .try_iter()?
        .map(|e| conic_arg(&e?, "ellipses"))
        .collect::<PyResult<Vec<_>>>()?;
    let k = Intrinsics::new(focal_px, cx, cy).map_err(to_py_err)?;
    let mut opts = CalibrationOptions::new(radius_mm);
    opts.robot_height_mm = robot_height_mm;
    opts.displacement_mm = displacement_mm;
    let inner = py
        .detach(|| calibrate_camera(&conics, &k, &opts))
        .map_err(to_py_err)?;
    Ok(PyCalibration {
        inner,
        principal_point_source: "given",
    })
}

/// The floor↔image homography from ≥ 4 robot floor positions and their image positions.
///
/// Arguments:
///     floor_mm: (N, 2) floor positions, mm (right-handed: Z = X × Y up).
///     image_px: (N, 2) image positions, px.
///
/// Attributes:
///     H: (3, 3) floor → image homography.
///     rms_px: RMS reprojection distance of the points, px.
///
/// Example:
///     >>> import numpy as np, homog.robot
///     >>> floor = np.array([[0, 0], [900, 0], [900, 900], [0, 900]], float)
///     >>> image = np.array([[92.8, 247.9], [538.7, 328.3], [560.2, 109.7], [237.3, 51.5]])
///     >>> m = homog.robot.VirtualMap(floor, image)
///     >>> np.round(m.locate([538.7, 328.3]), 6).tolist()
///     [900.0, 0.0]
#[pyclass(
    frozen,
    module = "homog.robot",
    name = "VirtualMap",
    skip_from_py_object
)]
#[derive(Debug, Clone)]
pub struct PyVirtualMap {
    inner: CoreMap,
}

#[pymethods]
impl PyVirtualMap {
    #[new]
    fn new(
        py: Python<'_>,
        floor_mm: &Bound<'_, PyAny>,
        image_px: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let f = convert::points(floor_mm, "floor_mm")?;
        let i = convert::points(image_px, "image_px")?;
        py.detach(|| CoreMap::fit(&f, &i))
            .map(|inner| PyVirtualMap { inner })
            .map_err(to_py_err)
    }

    #[getter]
    #[allow(non_snake_case)]
    fn H<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &self.inner.floor_to_image.to_rows())
    }
    #[getter]
    fn rms_px(&self) -> f64 {
        self.inner.rms_px
    }

    /// Floor positions (mm) of image points: ``(u, v)`` → ``(X, Y)``, or (N, 2) → (N, 2).
    ///
    /// Raises:
    ///     AtInfinityError: a point on or above the horizon.
    fn locate<'py>(
        &self,
        py: Python<'py>,
        image_px: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Self::map_points(py, image_px, "image_px", |p| self.inner.locate(p))
    }

    /// Image positions (px) of floor points (mm): ``(X, Y)`` → ``(u, v)``, or (N, 2) → (N, 2).
    fn project<'py>(
        &self,
        py: Python<'py>,
        floor_mm: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Self::map_points(py, floor_mm, "floor_mm", |p| self.inner.project(p))
    }

    /// The camera of the map with square pixels and the given principal point: a dict with
    /// ``focal_px``, ``focal_estimates_px``, ``height_mm`` (above the plane of the points),
    /// ``tilt_deg``, ``pan_deg``, ``pan_axis_deg``, ``roll_deg``, ``position_mm``.
    ///
    /// Raises:
    ///     InconsistentError: the two focal-length estimates disagree (> 10 %) or f² ≤ 0.
    ///     DegenerateError: a floor axis parallel to the image plane.
    fn decompose<'py>(
        &self,
        py: Python<'py>,
        principal_point: (f64, f64),
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = self
            .inner
            .decompose(Point2::new(principal_point.0, principal_point.1))
            .map_err(to_py_err)?;
        let out = PyDict::new(py);
        out.set_item("focal_px", d.focal_px)?;
        out.set_item(
            "focal_estimates_px",
            (d.focal_estimates_px[0], d.focal_estimates_px[1]),
        )?;
        out.set_item("height_mm", d.pose.height_mm)?;
        out.set_item("tilt_deg", d.pose.tilt_rad.to_degrees())?;
        out.set_item("pan_deg", d.pose.pan_rad.to_degrees())?;
        out.set_item("pan_axis_deg", d.pose.pan_axis_rad.to_degrees())?;
        out.set_item("roll_deg", d.pose.roll_rad.to_degrees())?;
        out.set_item(
            "position_mm",
            (d.pose.position_mm[0], d.pose.position_mm[1]),
        )?;
        Ok(out)
    }
}

impl PyVirtualMap {
    fn map_points<'py>(
        py: Python<'py>,
        obj: &Bound<'py, PyAny>,
        name: &str,
        f: impl Fn(Point2) -> homog_core::Result<Point2>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Ok([u, v]) = obj.extract::<[f64; 2]>() {
            let p = f(Point2::new(u, v)).map_err(to_py_err)?;
            return Ok((p.x, p.y).into_pyobject(py)?.into_any());
        }
        let pts = convert::points(obj, name)?;
        let out = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                f(*p).map_err(|e| match e {
                    Error::AtInfinity { .. } => Error::AtInfinity { index: i },
                    other => other,
                })
            })
            .collect::<homog_core::Result<Vec<_>>>()
            .map_err(to_py_err)?;
        Ok(convert::points_array(py, &out).into_any())
    }
}

/// Add the `robot` submodule to the module.
/// Detect the cylindrical robot in an image and fit an ellipse to its top rim.
///
/// Grey level → Otsu's automatic threshold → morphological opening and closing → the largest
/// blob → the bright top plate → sub-pixel rim points (where the grey profile along rays from
/// the plate's centre crosses the local mid-level between plate and surroundings) → direct
/// least-squares ellipse fit with one outlier pass. Never the silhouette.
///
/// Arguments:
///     image: numpy array (H, W) grey, (H, W, 3) RGB or (H, W, 4) RGBA of uint8 or uint16, or
///         a file path (PNG, JPEG, BMP, TIFF, TGA).
///
/// Returns:
///     Ellipse of the rim (px, origin at the centre of the top-left pixel, v down), with
///     ``residual`` the RMS distance of the rim points and ``num_points`` their number.
///
/// Raises:
///     NotDetectedError: no plausible robot (an empty floor, two blobs of near-equal size, a
///         robot cut by the image border).
///     ImageError: the file cannot be read.
///     InvalidInputError: an array of the wrong shape or type.
///
/// Example:
///     >>> import numpy as np, homog.robot
///     >>> v, u = np.mgrid[0:120, 0:160]
///     >>> img = np.where((u - 80.0) ** 2 + (v - 60.0) ** 2 < 30.0 ** 2, 220, 40).astype(np.uint8)
///     >>> e = homog.robot.detect(img)
///     >>> [round(x) for x in e.center + e.axes], e.num_points > 100
///     ([80, 60, 30, 30], True)
#[pyfunction]
fn detect(py: Python<'_>, image: &Bound<'_, PyAny>) -> PyResult<PyEllipse> {
    let d = robot_image::detect_arg(py, image, "image")?;
    Ok(PyEllipse::fitted(d.ellipse, d.num_points()))
}

/// Render a synthetic image of cylindrical robots on a checker floor, seen by a pinhole camera
/// of known pose (to try :func:`detect` and :func:`calibrate`).
///
/// The world frame has Z up, the robots' top rims on Z = 0 and the floor at
/// ``Z = -robot_height_mm``; the camera's optical centre is at ``(*camera_position_mm,
/// camera_height_mm)``, tilted ``tilt_deg`` from the downward vertical, its optical axis at the
/// azimuth ``pan_axis_deg`` (from +Y toward +X), rolled ``roll_deg``. The lighting varies across
/// the image (``exposure`` times a gradient ``light_gradient`` across width and height), edges
/// are 4×4 supersampled and Gaussian noise of ``noise_sigma`` grey levels is added (seeded).
///
/// Returns:
///     ``(image, rims)``: a (H, W, 3) uint8 array and the true rim :class:`Ellipse` of each
///     robot.
///
/// Example:
///     >>> import homog.robot
///     >>> img, rims = homog.robot.render(robots_mm=[(0, 0)], radius_mm=150, camera_height_mm=1500,
///     ...                                tilt_deg=0, focal_px=500)
///     >>> img.shape, [round(a) for a in rims[0].axes]
///     ((480, 640, 3), [50, 50])
#[pyfunction]
#[pyo3(signature = (*, robots_mm, radius_mm, robot_height_mm=0.0, camera_height_mm, tilt_deg, pan_axis_deg=0.0, roll_deg=0.0, camera_position_mm=(0.0, 0.0), focal_px, principal_point=None, size=(640, 480), exposure=1.0, light_gradient=(0.35, 0.2), noise_sigma=2.0, seed=1))]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)] // pyo3 extracts owned values
fn render(
    py: Python<'_>,
    robots_mm: Vec<(f64, f64)>,
    radius_mm: f64,
    robot_height_mm: f64,
    camera_height_mm: f64,
    tilt_deg: f64,
    pan_axis_deg: f64,
    roll_deg: f64,
    camera_position_mm: (f64, f64),
    focal_px: f64,
    principal_point: Option<(f64, f64)>,
    size: (u32, u32),
    exposure: f64,
    light_gradient: (f64, f64),
    noise_sigma: f64,
    seed: u64,
) -> PyResult<(Bound<'_, numpy::PyArray3<u8>>, Vec<PyEllipse>)> {
    let (img, rims) = robot_image::render(
        py,
        &robots_mm,
        radius_mm,
        robot_height_mm,
        camera_height_mm,
        tilt_deg,
        pan_axis_deg,
        roll_deg,
        camera_position_mm,
        focal_px,
        principal_point,
        size,
        exposure,
        light_gradient,
        noise_sigma,
        seed,
    )?;
    Ok((
        numpy::PyArray3::from_owned_array(py, img),
        rims.into_iter().map(|e| PyEllipse::fitted(e, 0)).collect(),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let sub = PyModule::new(py, "robot")?;
    sub.add_class::<PyEllipse>()?;
    sub.add_class::<PyCalibration>()?;
    sub.add_class::<PyVirtualMap>()?;
    sub.add_function(wrap_pyfunction!(fit_ellipse, &sub)?)?;
    sub.add_function(wrap_pyfunction!(calibrate, &sub)?)?;
    sub.add_function(wrap_pyfunction!(detect, &sub)?)?;
    sub.add_function(wrap_pyfunction!(render, &sub)?)?;
    m.add_submodule(&sub)?;
    Ok(())
}
