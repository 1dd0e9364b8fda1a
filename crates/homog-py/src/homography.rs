//! Functions on a homography matrix: `project`, `invert`, `compose`, `normalize`.
//!
//! Each takes H as a (3, 3) array-like, builds a [`homog_core::Homography`] (which rejects
//! non-finite and singular matrices) and returns new arrays.

#![allow(non_snake_case)] // `H`, `A`, `B` are the Python keyword names, as in the math

use homog_core::{Homography, Normalization};
use nalgebra::Matrix3;
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::convert;
use crate::errors::{to_py_err, DegenerateError, InvalidOptionError};

/// `H` as a homography, kept at its own scale (finite and non-singular, else an error).
pub fn homography_arg(H: &Bound<'_, PyAny>, name: &str) -> PyResult<Homography> {
    let rows = convert::matrix3(H, name)?;
    Homography::from_matrix_unnormalized(Matrix3::from_row_slice(rows.as_flattened()))
        .map_err(to_py_err)
}

/// Map points: ``(u, v) = (h1·p / h3·p, h2·p / h3·p)`` with ``p = (x, y, 1)``.
///
/// Arguments:
///     H: (3, 3) homography, ``x_dst ~ H · x_src`` (any non-zero scale).
///     pts: (N, 2) or (N, 1, 2) points in the source frame.
///
/// Returns:
///     (N, 2) float64 points in the destination frame.
///
/// Raises:
///     AtInfinityError: a point lies on H's vanishing line; the message names its index.
///     NonFiniteError: NaN/inf in H or pts. DegenerateError: H is singular.
///
/// Example:
///     >>> import homog
///     >>> H = [[2, 0, 1], [0, 2, 0], [0, 0, 1]]
///     >>> homog.project(H, [[1, 1], [0, 0]]).tolist()
///     [[3.0, 2.0], [1.0, 0.0]]
#[pyfunction]
pub fn project<'py>(
    py: Python<'py>,
    H: &Bound<'py, PyAny>,
    pts: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let h = homography_arg(H, "H")?;
    let p = convert::points(pts, "pts")?;
    let out = py.detach(|| h.map_points(&p)).map_err(to_py_err)?;
    Ok(convert::points_array(py, &out))
}

/// The inverse homography (``x_src ~ inv(H) · x_dst``), scaled to ``h33 = 1``.
///
/// Arguments:
///     H: (3, 3) homography.
///
/// Returns:
///     (3, 3) float64 inverse, ``h33 = 1`` (unit Frobenius norm when its h33 is ~0, or when
///     H itself was in unit-norm form).
///
/// Raises:
///     DegenerateError: H is singular. NonFiniteError: NaN/inf in H.
///
/// Example:
///     >>> import homog
///     >>> (homog.invert([[2, 0, 4], [0, 2, 0], [0, 0, 1]]) + 0.0).tolist()
///     [[0.5, 0.0, -2.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0]]
#[pyfunction]
pub fn invert<'py>(py: Python<'py>, H: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let inv = homography_arg(H, "H")?
        .inverse()
        .ok_or_else(|| DegenerateError::new_err("H is numerically singular: it has no inverse"))?;
    Ok(convert::mat3(py, &inv.to_rows()))
}

/// Composition ``A ∘ B``: the map that applies B first, then A (the matrix ``A @ B``),
/// scaled to ``h33 = 1``.
///
/// Arguments:
///     A: (3, 3) homography applied second.
///     B: (3, 3) homography applied first.
///
/// Returns:
///     (3, 3) float64 ``A @ B``, normalised.
///
/// Raises:
///     DegenerateError: A or B is singular. NonFiniteError: NaN/inf.
///
/// Example:
///     >>> import homog
///     >>> shift = [[1, 0, 1], [0, 1, 0], [0, 0, 1]]
///     >>> scale = [[2, 0, 0], [0, 2, 0], [0, 0, 1]]
///     >>> homog.project(homog.compose(shift, scale), [[1, 1]]).tolist()  # scale, then shift
///     [[3.0, 2.0]]
#[pyfunction]
pub fn compose<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    B: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (a, b) = (homography_arg(A, "A")?, homography_arg(B, "B")?);
    Ok(convert::mat3(py, &a.compose(&b).to_rows()))
}

/// Rescale H by homog's rule.
///
/// Arguments:
///     H: (3, 3) homography at any non-zero scale.
///     how: ``"h33"`` (default) divides by ``H[2, 2]``, falling back to unit Frobenius norm
///         when ``|h33| < 1e-8 * ||H||``; ``"unit"`` scales to unit Frobenius norm with
///         ``h33 >= 0`` (or the largest entry positive when h33 ~ 0).
///
/// Returns:
///     (3, 3) float64 matrix of the same map.
///
/// Raises:
///     InvalidOptionError: unknown ``how``. DegenerateError: H singular. NonFiniteError.
///
/// Example:
///     >>> import homog
///     >>> homog.normalize([[2, 0, 4], [0, 2, 0], [0, 0, 2]]).tolist()
///     [[1.0, 0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
#[pyfunction]
#[pyo3(signature = (H, how = "h33".to_owned()), text_signature = "(H, how='h33')")]
// pyo3 extracts `String` by value (`&str` needs Python ≥ 3.10 under abi3).
#[allow(clippy::needless_pass_by_value)]
pub fn normalize<'py>(
    py: Python<'py>,
    H: &Bound<'py, PyAny>,
    how: String,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let h = homography_arg(H, "H")?;
    Ok(convert::mat3(py, &h.normalized(parse_how(&how)?).to_rows()))
}

/// The `how` of `normalize`: `"h33"` or `"unit"`.
pub fn parse_how(how: &str) -> PyResult<Normalization> {
    [Normalization::H33, Normalization::UnitNorm]
        .into_iter()
        .find(|n| n.as_str() == how)
        .ok_or_else(|| {
            InvalidOptionError::new_err(format!(
                "invalid option `how`: expected 'h33' or 'unit', got {how:?}"
            ))
        })
}

/// Add the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(project, m)?)?;
    m.add_function(wrap_pyfunction!(invert, m)?)?;
    m.add_function(wrap_pyfunction!(compose, m)?)?;
    m.add_function(wrap_pyfunction!(normalize, m)?)?;
    Ok(())
}
