//! The direct solvers: `homography_4pt`, `homography_gauss_jordan`, `homography_dlt`.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert;
use crate::errors::to_py_err;

/// Homography from exactly four correspondences (closed form), `x_dst ~ H · x_src`.
///
/// Arguments:
///     src: (4, 2) source points (or (4, 1, 2); float64, float32, integers or nested lists).
///     dst: (4, 2) destination points.
///
/// Returns:
///     The (3, 3) float64 H, scaled to ``H[2, 2] == 1`` (unit Frobenius norm when
///     ``|h33|`` is below ``1e-8 * ||H||``).
///
/// Raises:
///     DegenerateError: three points are collinear, or the map folds the plane.
///     TooFewPointsError: fewer than 4 points. InvalidOptionError: more than 4 (use
///     homography_dlt). NonFiniteError, LengthMismatchError: bad input.
///
/// Example:
///     >>> import homog
///     >>> H = homog.homography_4pt([[0, 0], [1, 0], [1, 1], [0, 1]],
///     ...                          [[0, 0], [2, 0], [2, 2], [0, 2]])
///     >>> (H.round(12) + 0.0).tolist()            # + 0.0 turns -0.0 into 0.0
///     [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]
#[pyfunction]
pub fn homography_4pt<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
    dst: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (s, d) = (convert::points(src, "src")?, convert::points(dst, "dst")?);
    let h = py
        .detach(|| homog_core::homography_4pt(&s, &d))
        .map_err(to_py_err)?;
    Ok(convert::mat3(py, &h.to_rows()))
}

/// `(H, scales)` of the seed-form solver.
type SeedForm<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The seed's 12-unknown linear system for four correspondences, solved by Gauss–Jordan.
///
/// Unknowns are h11 … h33 and the scales s1, s2, s3 of the first three points; the fourth
/// point fixes the scale (``H @ [x4, y4, 1] == [u4, v4, 1]``), so ``H[2, 2]`` is generally
/// not 1. ``homog.normalize(H)`` gives the usual ``h33 = 1`` form, equal to
/// ``homography_4pt`` on the same points.
///
/// Arguments:
///     src: (4, 2) source points.
///     dst: (4, 2) destination points.
///
/// Returns:
///     ``(H, scales)``: the (3, 3) H at the seed's scale and the (3,) array s1, s2, s3.
///
/// Raises:
///     DegenerateError: three points collinear or a vanishing pivot. TooFewPointsError,
///     InvalidOptionError (not exactly 4), NonFiniteError, LengthMismatchError.
///
/// Example:
///     >>> import homog
///     >>> H, s = homog.homography_gauss_jordan([[0, 0], [1, 0], [1, 1], [0, 1]],
///     ...                                      [[0, 0], [2, 0], [2, 2], [0, 2]])
///     >>> H.shape, s.shape
///     ((3, 3), (3,))
///     >>> (homog.normalize(H).round(12) + 0.0).tolist()
///     [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]
#[pyfunction]
pub fn homography_gauss_jordan<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
    dst: &Bound<'py, PyAny>,
) -> PyResult<SeedForm<'py>> {
    let (s, d) = (convert::points(src, "src")?, convert::points(dst, "dst")?);
    let sol = py
        .detach(|| homog_core::homography_gauss_jordan(&s, &d))
        .map_err(to_py_err)?;
    let rows: [[f64; 3]; 3] = sol.h.transpose().into();
    Ok((convert::mat3(py, &rows), convert::array1(py, &sol.scales)))
}

/// Hartley-normalised DLT for N ≥ 4 correspondences, optionally weighted.
///
/// Arguments:
///     src: (N, 2) source points.
///     dst: (N, 2) destination points.
///     weights: optional (N,) non-negative weights; each correspondence's equations are
///         scaled by ``sqrt(w)`` (at least 4 must be positive).
///
/// Returns:
///     The (3, 3) float64 least-squares (algebraic) H, ``x_dst ~ H · x_src``, ``H[2, 2] == 1``.
///
/// Raises:
///     DegenerateError: the points do not fix a homography (collinear, coincident).
///     TooFewPointsError, LengthMismatchError, NonFiniteError, InvalidOptionError (negative
///     weight).
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [2, 1]], dtype=float)
///     >>> H = homog.homography_dlt(src, src + [10, -5])
///     >>> (H.round(9) + 0.0).tolist()
///     [[1.0, 0.0, 10.0], [0.0, 1.0, -5.0], [0.0, 0.0, 1.0]]
#[pyfunction]
#[pyo3(signature = (src, dst, weights=None))]
pub fn homography_dlt<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
    dst: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (s, d) = (convert::points(src, "src")?, convert::points(dst, "dst")?);
    let w = convert::optional_values(weights, "weights")?;
    let h = py
        .detach(|| homog_core::homography_dlt(&s, &d, w.as_deref()))
        .map_err(to_py_err)?;
    Ok(convert::mat3(py, &h.to_rows()))
}

/// Add the solvers to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(homography_4pt, m)?)?;
    m.add_function(wrap_pyfunction!(homography_gauss_jordan, m)?)?;
    m.add_function(wrap_pyfunction!(homography_dlt, m)?)?;
    Ok(())
}
