//! `RobustResult` and `Degeneracy`: immutable, comparable, picklable views of
//! [`homog_core::RobustReport`].
//!
//! The classes hold plain data (H as rows, the normalisation and stop reason as core enums)
//! rather than a core `Homography`, so that unpickling gives back exactly the same bits.

#![allow(non_snake_case)] // `H` is the Python name

use homog_core::{Normalization, RobustReport, StopReason};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{self, rows_repr, short};
use crate::names;

/// Degeneracy diagnostics of the final consensus set (immutable; pickles).
///
/// Attributes:
///     off_line_inliers: inliers farther than 3 × threshold from the inliers' dominant line
///         (at least 2 are needed to fix a homography).
///     conditioning: σ8 / σ1 of the inliers' normalised DLT design matrix (0 = rank deficient).
///     singular_gap: σ8 / σ9, how far the solution stands out of the noise (inf on exact data).
///     spread: RMS distance of the destination inliers from their centroid, pixels.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
///     >>> d = homog.estimate_homography(src, src + 3).degeneracy
///     >>> d.off_line_inliers >= 2, d.conditioning > 1e-6
///     (True, True)
#[pyclass(frozen, eq, module = "homog", from_py_object)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degeneracy(homog_core::Degeneracy);

#[pymethods]
impl Degeneracy {
    #[new]
    fn new(off_line_inliers: usize, conditioning: f64, singular_gap: f64, spread: f64) -> Self {
        Degeneracy(homog_core::Degeneracy {
            off_line_inliers,
            conditioning,
            singular_gap,
            spread,
        })
    }
    /// Inliers off the dominant line.
    #[getter]
    fn off_line_inliers(&self) -> usize {
        self.0.off_line_inliers
    }
    /// σ8 / σ1 of the normalised DLT design matrix.
    #[getter]
    fn conditioning(&self) -> f64 {
        self.0.conditioning
    }
    /// σ8 / σ9.
    #[getter]
    fn singular_gap(&self) -> f64 {
        self.0.singular_gap
    }
    /// RMS spread of the destination inliers, pixels.
    #[getter]
    fn spread(&self) -> f64 {
        self.0.spread
    }
    fn __repr__(&self) -> String {
        let d = &self.0;
        format!(
            "Degeneracy(off_line_inliers={}, conditioning={}, singular_gap={}, spread={})",
            d.off_line_inliers,
            short(d.conditioning),
            short(d.singular_gap),
            short(d.spread)
        )
    }
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let d = slf.get().0;
        let args = (d.off_line_inliers, d.conditioning, d.singular_gap, d.spread)
            .into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// The outcome of :func:`estimate_homography` (immutable; compares by value; pickles).
///
/// Attributes:
///     H: (3, 3) float64 homography, ``x_dst ~ H · x_src``, ``h33 = 1`` (see normalization).
///     inliers: (N,) bool mask, forward error < threshold under H, in input order.
///     num_inliers: number of True entries of ``inliers``.
///     iterations: hypotheses scored (samples rejected by the sample checks excluded).
///     sample_draws: minimal samples drawn, rejected ones included.
///     score: the final model's cost under the method's scorer (lower is better).
///     lo_runs: local-optimisation runs.
///     rms: RMS of the inliers' forward residual components, pixels per coordinate.
///     stop_reason: ``"converged"``, ``"max_iterations"`` or ``"max_sample_draws"``.
///     degeneracy: the :class:`Degeneracy` diagnostics of the consensus set.
///     normalization: ``"h33"`` or ``"unit"``, how H's scale was fixed.
///
/// Example:
///     >>> import pickle, numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
///     >>> r = homog.estimate_homography(src, src + 3)
///     >>> r.num_inliers, r.inliers.dtype, r.H.shape
///     (6, dtype('bool'), (3, 3))
///     >>> pickle.loads(pickle.dumps(r)) == r
///     True
#[pyclass(frozen, eq, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone, PartialEq)]
pub struct RobustResult {
    h: [[f64; 3]; 3],
    normalization: Normalization,
    inliers: Vec<bool>,
    num_inliers: usize,
    iterations: usize,
    sample_draws: usize,
    score: f64,
    lo_runs: usize,
    rms: f64,
    stop_reason: StopReason,
    degeneracy: Degeneracy,
}

impl From<RobustReport> for RobustResult {
    fn from(r: RobustReport) -> Self {
        RobustResult {
            h: r.h.to_rows(),
            normalization: r.h.normalization(),
            inliers: r.inliers,
            num_inliers: r.num_inliers,
            iterations: r.iterations,
            sample_draws: r.sample_draws,
            score: r.score,
            lo_runs: r.lo_runs,
            rms: r.rms,
            stop_reason: r.stop_reason,
            degeneracy: Degeneracy(r.degeneracy),
        }
    }
}

#[pymethods]
impl RobustResult {
    /// Rebuild a result from its parts (what pickling uses); ``num_inliers`` is counted.
    #[new]
    #[pyo3(signature = (H, inliers, iterations, sample_draws, score, lo_runs, rms, stop_reason, degeneracy, normalization))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        H: &Bound<'_, PyAny>,
        inliers: Vec<bool>,
        iterations: usize,
        sample_draws: usize,
        score: f64,
        lo_runs: usize,
        rms: f64,
        stop_reason: &str,
        degeneracy: Degeneracy,
        normalization: &str,
    ) -> PyResult<Self> {
        Ok(RobustResult {
            h: convert::matrix3(H, "H")?,
            normalization: names::normalization(normalization)?,
            num_inliers: inliers.iter().filter(|b| **b).count(),
            inliers,
            iterations,
            sample_draws,
            score,
            lo_runs,
            rms,
            stop_reason: names::stop_reason(stop_reason)?,
            degeneracy,
        })
    }

    /// (3, 3) homography, ``x_dst ~ H · x_src``.
    #[getter(H)]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &self.h)
    }
    /// (N,) bool inlier mask.
    #[getter]
    fn inliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        convert::array1(py, &self.inliers)
    }
    /// Number of inliers.
    #[getter]
    fn num_inliers(&self) -> usize {
        self.num_inliers
    }
    /// Hypotheses scored.
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }
    /// Minimal samples drawn.
    #[getter]
    fn sample_draws(&self) -> usize {
        self.sample_draws
    }
    /// The final model's cost under the method's scorer.
    #[getter]
    fn score(&self) -> f64 {
        self.score
    }
    /// Local-optimisation runs.
    #[getter]
    fn lo_runs(&self) -> usize {
        self.lo_runs
    }
    /// RMS of the inliers' forward residual components, pixels.
    #[getter]
    fn rms(&self) -> f64 {
        self.rms
    }
    /// Why the loop stopped.
    #[getter]
    fn stop_reason(&self) -> &'static str {
        self.stop_reason.as_str()
    }
    /// Degeneracy diagnostics of the consensus set.
    #[getter]
    fn degeneracy(&self) -> Degeneracy {
        self.degeneracy
    }
    /// ``"h33"`` or ``"unit"``.
    #[getter]
    fn normalization(&self) -> &'static str {
        self.normalization.as_str()
    }

    fn __repr__(&self) -> String {
        format!(
            "RobustResult(num_inliers={} of {}, iterations={}, sample_draws={}, lo_runs={}, score={}, \
             rms={}, stop_reason='{}', normalization='{}', H={})",
            self.num_inliers,
            self.inliers.len(),
            self.iterations,
            self.sample_draws,
            self.lo_runs,
            short(self.score),
            short(self.rms),
            self.stop_reason.as_str(),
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
            r.inliers(py),
            r.iterations,
            r.sample_draws,
            r.score,
            r.lo_runs,
            r.rms,
            r.stop_reason.as_str(),
            r.degeneracy,
            r.normalization.as_str(),
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// Add the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RobustResult>()?;
    m.add_class::<Degeneracy>()?;
    Ok(())
}
