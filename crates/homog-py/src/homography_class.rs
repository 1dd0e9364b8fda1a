//! The `Homography` class: a checked, normalised H with `map`, `inverse`, `compose`.

#![allow(non_snake_case)] // `H` is the Python name

use homog_core::{Homography, Normalization};
use nalgebra::Matrix3;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{self, rows_repr};
use crate::errors::{to_py_err, DegenerateError};
use crate::homography::parse_how;
use crate::names;

/// A planar homography, ``x_dst ~ H · x_src`` (immutable; compares by value; pickles).
///
/// ``Homography(H)`` (or ``Homography.from_matrix(H)``) normalises H to ``h33 = 1`` (unit
/// Frobenius norm when h33 is ~0) and rejects non-finite or singular matrices. It converts
/// to a numpy array (``np.asarray(h)``), so it can be passed wherever an H is expected.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> h = homog.Homography([[2, 0, 4], [0, 2, 0], [0, 0, 2]])
///     >>> h.H.tolist(), h.normalization
///     ([[1.0, 0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 'h33')
///     >>> h.map([[1, 1]]).tolist()
///     [[3.0, 1.0]]
///     >>> (h @ h.inverse()).map([[5, 7]]).tolist()
///     [[5.0, 7.0]]
///     >>> homog.project(h, [[0, 0]]).tolist()       # an H argument like any array
///     [[2.0, 0.0]]
#[pyclass(frozen, eq, module = "homog", name = "Homography", skip_from_py_object)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyHomography {
    // Rows and label rather than a core `Homography`, so unpickling restores the exact bits.
    rows: [[f64; 3]; 3],
    normalization: Normalization,
}

impl PyHomography {
    fn wrap(h: &Homography) -> Self {
        PyHomography {
            rows: h.to_rows(),
            normalization: h.normalization(),
        }
    }

    fn core(&self) -> PyResult<Homography> {
        let r = &self.rows;
        Homography::from_matrix_unnormalized(Matrix3::from_row_slice(r.as_flattened()))
            .map_err(to_py_err)
    }
}

#[pymethods]
impl PyHomography {
    /// Normalise and check a (3, 3) matrix. With ``normalization`` (what unpickling passes)
    /// the matrix keeps its scale and carries that label.
    #[new]
    #[pyo3(signature = (H, normalization = None))]
    // pyo3 extracts `String` by value (`&str` needs Python ≥ 3.10 under abi3).
    #[allow(clippy::needless_pass_by_value)]
    fn new(H: &Bound<'_, PyAny>, normalization: Option<String>) -> PyResult<Self> {
        let rows = convert::matrix3(H, "H")?;
        let m = Matrix3::from_row_slice(rows.as_flattened());
        match normalization {
            None => Ok(Self::wrap(&Homography::from_matrix(m).map_err(to_py_err)?)),
            Some(label) => {
                Homography::from_matrix_unnormalized(m).map_err(to_py_err)?;
                Ok(PyHomography {
                    rows,
                    normalization: names::normalization(&label)?,
                })
            }
        }
    }

    /// Same as ``Homography(H)``.
    #[staticmethod]
    fn from_matrix(H: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::new(H, None)
    }

    /// The (3, 3) float64 matrix (a new array on each access).
    #[getter(H)]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::mat3(py, &self.rows)
    }

    /// ``"h33"`` or ``"unit"``: how the scale was fixed.
    #[getter]
    fn normalization(&self) -> &'static str {
        self.normalization.as_str()
    }

    /// Map (N, 2) points, as :func:`project`.
    fn map<'py>(
        &self,
        py: Python<'py>,
        pts: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (h, p) = (self.core()?, convert::points(pts, "pts")?);
        let out = py.detach(|| h.map_points(&p)).map_err(to_py_err)?;
        Ok(convert::points_array(py, &out))
    }

    /// The inverse map.
    fn inverse(&self) -> PyResult<Self> {
        let inv = self.core()?.inverse().ok_or_else(|| {
            DegenerateError::new_err("H is numerically singular: it has no inverse")
        })?;
        Ok(Self::wrap(&inv))
    }

    /// ``self ∘ first``: apply ``first``, then ``self`` (also written ``self @ first``).
    fn compose(&self, first: &Self) -> PyResult<Self> {
        Ok(Self::wrap(&self.core()?.compose(&first.core()?)))
    }

    fn __matmul__(&self, first: &Self) -> PyResult<Self> {
        self.compose(first)
    }

    /// The same map at another scale: ``"h33"`` or ``"unit"``.
    #[pyo3(signature = (how = "h33".to_owned()), text_signature = "($self, how='h33')")]
    // pyo3 extracts `String` by value (`&str` needs Python ≥ 3.10 under abi3).
    #[allow(clippy::needless_pass_by_value)]
    fn normalized(&self, how: String) -> PyResult<Self> {
        Ok(Self::wrap(&self.core()?.normalized(parse_how(&how)?)))
    }

    /// numpy's conversion protocol: ``np.asarray(h)`` is ``h.H``.
    #[pyo3(signature = (dtype = None, copy = None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = copy; // the array is always a fresh copy
        let a = self.h(py).into_any();
        match dtype {
            Some(d) if !d.is_none() => a.call_method1("astype", (d,)),
            _ => Ok(a),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Homography({}, normalization='{}')",
            rows_repr(&self.rows),
            self.normalization.as_str()
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let h = slf.get();
        let args = (h.h(py), h.normalization.as_str()).into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// Add the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyHomography>()
}
