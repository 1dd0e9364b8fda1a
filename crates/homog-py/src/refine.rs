//! `refine_homography` and its result class, `RefineResult`.

#![allow(non_snake_case)] // `H` is the Python name

use homog_core::{Loss, Normalization, RefineOptions, Refinement, Residual};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{self, rows_repr, short};
use crate::errors::{to_py_err, InvalidOptionError};
use crate::homography::homography_arg;
use crate::names;

/// The outcome of :func:`refine_homography` (immutable; pickles).
///
/// Attributes:
///     H: (3, 3) refined homography, ``h33 = 1`` (see ``normalization``).
///     rms: RMS of the residual components (x and y separately) at the end, pixels.
///     initial_rms: the same at the start.
///     sigma: residual standard deviation ``sqrt(SSR / (m - 8))`` (0 when m = 8).
///     covariance: (9, 9) first-order covariance of row-major ``H.ravel()`` at h33 = 1 for
///         the estimated noise ``sigma`` (last row and column zero).
///     covariance_unit: the same for a noise of 1 px per coordinate (scale by σ² for a
///         known σ).
///     iterations: LM iterations taken.
///     converged: whether the cost converged before ``max_iterations``.
///     normalization: ``"h33"`` or ``"unit"``, how H's scale was fixed.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
///     >>> r = homog.refine_homography(src, src + 3, np.eye(3))
///     >>> bool(r.rms < 1e-9), r.converged, r.covariance_unit.shape
///     (True, True, (9, 9))
#[pyclass(frozen, eq, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone, PartialEq)]
pub struct RefineResult {
    h: [[f64; 3]; 3],
    rms: f64,
    initial_rms: f64,
    sigma: f64,
    covariance: Vec<f64>,
    covariance_unit: Vec<f64>,
    iterations: usize,
    converged: bool,
    normalization: Normalization,
}

fn row_major9(m: &homog_core::Matrix9) -> Vec<f64> {
    // nalgebra iterates column-major: the transpose's entries come out row-major
    m.transpose().iter().copied().collect()
}

impl From<Refinement> for RefineResult {
    fn from(r: Refinement) -> Self {
        RefineResult {
            h: r.h.to_rows(),
            rms: r.rms,
            initial_rms: r.initial_rms,
            sigma: r.sigma,
            covariance: row_major9(&r.covariance),
            covariance_unit: row_major9(&r.covariance_unit),
            iterations: r.iterations,
            converged: r.converged,
            normalization: r.h.normalization(),
        }
    }
}

#[pymethods]
impl RefineResult {
    /// Rebuild a result from its parts (what pickling uses).
    #[new]
    #[pyo3(signature = (H, rms, initial_rms, sigma, covariance, covariance_unit, iterations, converged, normalization))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        H: &Bound<'_, PyAny>,
        rms: f64,
        initial_rms: f64,
        sigma: f64,
        covariance: &Bound<'_, PyAny>,
        covariance_unit: &Bound<'_, PyAny>,
        iterations: usize,
        converged: bool,
        normalization: &str,
    ) -> PyResult<Self> {
        Ok(RefineResult {
            h: convert::matrix3(H, "H")?,
            rms,
            initial_rms,
            sigma,
            covariance: convert::matrix(covariance, "covariance", 9, 9)?,
            covariance_unit: convert::matrix(covariance_unit, "covariance_unit", 9, 9)?,
            iterations,
            converged,
            normalization: names::normalization(normalization)?,
        })
    }

    /// (3, 3) refined homography.
    #[getter(H)]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &self.h)
    }
    /// RMS of the residual components at the end, pixels.
    #[getter]
    fn rms(&self) -> f64 {
        self.rms
    }
    /// RMS of the residual components at the start, pixels.
    #[getter]
    fn initial_rms(&self) -> f64 {
        self.initial_rms
    }
    /// Residual standard deviation ``sqrt(SSR / (m - 8))``.
    #[getter]
    fn sigma(&self) -> f64 {
        self.sigma
    }
    /// (9, 9) covariance of row-major vec(H) for the estimated noise.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        convert::array2(py, &self.covariance, 9, 9)
    }
    /// (9, 9) covariance of row-major vec(H) for a noise of 1 px.
    #[getter]
    fn covariance_unit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        convert::array2(py, &self.covariance_unit, 9, 9)
    }
    /// LM iterations taken.
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }
    /// Whether the cost converged before max_iterations.
    #[getter]
    fn converged(&self) -> bool {
        self.converged
    }
    /// ``"h33"`` or ``"unit"``.
    #[getter]
    fn normalization(&self) -> &'static str {
        self.normalization.as_str()
    }

    fn __repr__(&self) -> String {
        format!(
            "RefineResult(rms={}, initial_rms={}, sigma={}, iterations={}, converged={}, \
             normalization='{}', H={})",
            short(self.rms),
            short(self.initial_rms),
            short(self.sigma),
            self.iterations,
            if self.converged { "True" } else { "False" },
            self.normalization.as_str(),
            rows_repr(&self.h)
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let r = slf.get();
        let args = (
            r.h(py),
            r.rms,
            r.initial_rms,
            r.sigma,
            r.covariance(py)?,
            r.covariance_unit(py)?,
            r.iterations,
            r.converged,
            r.normalization.as_str(),
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// Parse the `loss` / `loss_scale` pair.
fn parse_loss(loss: &str, loss_scale: Option<f64>) -> PyResult<Loss> {
    let scale = loss_scale.unwrap_or(DEFAULT_LOSS_SCALE);
    match loss {
        "squared" if loss_scale.is_some() => Err(InvalidOptionError::new_err(
            "invalid option `loss_scale`: it has no effect with loss='squared' (use 'huber' or 'cauchy')",
        )),
        "squared" => Ok(Loss::Squared),
        "huber" => Ok(Loss::Huber(scale)),
        "cauchy" => Ok(Loss::Cauchy(scale)),
        other => Err(InvalidOptionError::new_err(format!(
            "invalid option `loss`: expected 'squared', 'huber' or 'cauchy', got {other:?}"
        ))),
    }
}

/// Scale of the Huber / Cauchy loss when `loss_scale` is not given, pixels.
const DEFAULT_LOSS_SCALE: f64 = 1.0;

fn parse_residual(residual: &str) -> PyResult<Residual> {
    match residual {
        "forward" => Ok(Residual::Forward),
        "symmetric" => Ok(Residual::Symmetric),
        other => Err(InvalidOptionError::new_err(format!(
            "invalid option `residual`: expected 'forward' or 'symmetric', got {other:?}"
        ))),
    }
}

/// Levenberg–Marquardt refinement of H on the geometric error, with the covariance of H.
///
/// Residuals are pixels of the destination image (forward error ``π(H·x_src) − x_dst``);
/// ``residual="symmetric"`` adds the backward error in source units. A robust ``loss``
/// (``"huber"`` or ``"cauchy"``, scale ``loss_scale`` px, default 1 px) is applied per
/// correspondence by IRLS.
///
/// Arguments:
///     src: (N, 2) source points, N ≥ 4.
///     dst: (N, 2) destination points.
///     H: (3, 3) initial homography, ``x_dst ~ H · x_src``.
///     residual: ``"forward"`` (default) or ``"symmetric"``.
///     loss: ``"squared"`` (default), ``"huber"`` or ``"cauchy"``.
///     loss_scale: scale of the robust loss in pixels (only with huber / cauchy).
///     max_iterations: LM iterations at most (default 50).
///     tolerance: relative cost decrease below which it stops (default 1e-12).
///
/// Returns:
///     A :class:`RefineResult`.
///
/// Raises:
///     TooFewPointsError, LengthMismatchError, NonFiniteError, InvalidOptionError,
///     DegenerateError (points coincide or map to infinity), NumericalError.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 80], [0, 80], [50, 30], [20, 70]], float)
///     >>> H_true = np.array([[1.1, 0.05, 3], [-0.02, 0.95, 7], [1e-4, 2e-4, 1]])
///     >>> dst = homog.project(H_true, src)
///     >>> r = homog.refine_homography(src, dst, np.eye(3) + [[0, 0, 3], [0, 0, 7], [0, 0, 0]])
///     >>> bool(r.rms < 1e-6 < r.initial_rms), r.covariance.shape
///     (True, (9, 9))
#[pyfunction]
#[pyo3(
    signature = (
        src, dst, H, *,
        residual = "forward".to_owned(),
        loss = "squared".to_owned(),
        loss_scale = None,
        max_iterations = RefineOptions::default().max_iterations,
        tolerance = RefineOptions::default().tolerance,
    ),
    text_signature = "(src, dst, H, *, residual='forward', loss='squared', loss_scale=None, \
                      max_iterations=50, tolerance=1e-12)"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub fn refine_homography(
    py: Python<'_>,
    src: &Bound<'_, PyAny>,
    dst: &Bound<'_, PyAny>,
    H: &Bound<'_, PyAny>,
    residual: String,
    loss: String,
    loss_scale: Option<f64>,
    max_iterations: usize,
    tolerance: f64,
) -> PyResult<RefineResult> {
    let (s, d) = (convert::points(src, "src")?, convert::points(dst, "dst")?);
    let h = homography_arg(H, "H")?;
    let opts = RefineOptions {
        residual: parse_residual(&residual)?,
        loss: parse_loss(&loss, loss_scale)?,
        max_iterations,
        tolerance,
    };
    let r = py
        .detach(|| homog_core::refine_homography(&s, &d, &h, &opts))
        .map_err(to_py_err)?;
    Ok(r.into())
}

/// Add the function and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RefineResult>()?;
    m.add_function(wrap_pyfunction!(refine_homography, m)?)?;
    Ok(())
}
