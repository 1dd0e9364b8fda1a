//! Python ↔ Rust conversion of points, per-point values and matrices.
//!
//! Inputs may be numpy arrays of any real dtype (aligned float64 is read without a copy;
//! float32, float16, integers and unaligned data are converted), in any memory order, or anything
//! `numpy.asarray` accepts (nested lists, tuples, pandas frames). Errors name the argument and
//! are raised before homog-core is called:
//! * `TypeError` for a dtype that is not real numbers (complex, object, strings, bool);
//! * `ValueError` for a wrong shape, or for input numpy cannot make an array of.
//!
//! Lengths and finiteness are checked by homog-core, so those errors are always the
//! `LengthMismatchError` / `NonFiniteError` / `TooFewPointsError` subclasses.

use homog_core::Point2;
use numpy::ndarray::{Array1, Array2, ArrayView2, Axis, Ix2};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyUntypedArray};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// `(5, 3)`, `(5,)`, `()` — a shape as Python prints it.
fn shape_str(shape: &[usize]) -> String {
    if let [n] = shape {
        return format!("({n},)");
    }
    let parts: Vec<String> = shape.iter().map(ToString::to_string).collect();
    format!("({})", parts.join(", "))
}

/// `obj` as a float64 ndarray (no copy when it already is one).
fn real_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let arr: Bound<'py, PyUntypedArray> = if let Ok(a) = obj.cast::<PyUntypedArray>() {
        a.clone()
    } else {
        let asarray = ASARRAY.import(py, "numpy", "asarray")?;
        let converted = asarray.call1((obj,)).map_err(|e| {
            if e.is_instance_of::<PyValueError>(py) || e.is_instance_of::<PyTypeError>(py) {
                PyValueError::new_err(format!(
                    "{name} could not be converted to an array: {}",
                    e.value(py)
                ))
            } else {
                e
            }
        })?;
        converted.cast_into::<PyUntypedArray>()?
    };
    // Unaligned float64 (e.g. from pickle protocol 5 buffers, as Dask sends them, or
    // `np.frombuffer` at an odd offset) cannot be viewed in place: copy it below.
    if let Ok(a) = arr.cast::<PyArrayDyn<f64>>() {
        if arr.is_aligned() {
            return Ok(a.clone());
        }
    }
    let dtype = arr.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers (float64, float32 or integers), got dtype {dtype}"
        )));
    }
    Ok(arr
        .call_method1("astype", ("float64",))?
        .cast_into::<PyArrayDyn<f64>>()?)
}

/// Read `obj` as a 2-D float64 array whose shape `accepts` allows; a 3-D `(N, 1, 2)` (the
/// only 3-D shape any caller accepts) is read as `(N, 2)`.
fn with_view2<T>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: impl Fn() -> String,
    accepts: impl Fn(&[usize]) -> bool,
    read: impl FnOnce(ArrayView2<'_, f64>) -> T,
) -> PyResult<T> {
    let arr = real_array(obj, name)?;
    let ro = arr
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
    let view = ro.as_array();
    let shape_err = || {
        PyValueError::new_err(format!(
            "{name} must have shape {}, got {}",
            expected(),
            shape_str(view.shape())
        ))
    };
    if !accepts(view.shape()) {
        return Err(shape_err());
    }
    let view2 = if view.ndim() == 3 {
        view.index_axis(Axis(1), 0)
    } else {
        view.view()
    };
    Ok(read(
        view2
            .into_dimensionality::<Ix2>()
            .map_err(|_| shape_err())?,
    ))
}

/// Row-major `x, y, x, y, …` as points (the shape check guarantees an even length).
fn xy_pairs(flat: &[f64]) -> Vec<Point2> {
    flat.as_chunks::<2>()
        .0
        .iter()
        .map(|&[x, y]| Point2::new(x, y))
        .collect()
}

/// An `(N, 2)` or `(N, 1, 2)` point array (OpenCV's layout) as points.
pub fn points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Point2>> {
    with_view2(
        obj,
        name,
        || "(N, 2) or (N, 1, 2)".to_owned(),
        |s| matches!(s, [_, 2] | [_, 1, 2]),
        |v| match v.as_slice() {
            // the common case, a C-ordered (N, 2) float64 array: read it straight
            Some(flat) => xy_pairs(flat),
            // any other layout: copied in logical (row-major) order first
            None => xy_pairs(&v.iter().copied().collect::<Vec<_>>()),
        },
    )
}

/// An `(N, 2)` or `(N, 1, 2)` point array read in place when it is a C-contiguous, aligned,
/// native-endian float64 array (the common case: no copy), else converted like [`points`].
///
/// The in-place case reads the array's header fields (type number, byte order, flags, shape)
/// and its data pointer directly, without numpy's C API and without rust-numpy's borrow
/// tracking (a process-wide hash map under a mutex, with an allocation per borrowed array):
/// right after other libraries' calls those code paths are out of the caches and cost more
/// than the whole read (measured: 1.2–2.3 µs of a 20 µs call at N = 200). What this gives
/// up is rust-numpy's check that no *other Rust extension* holds a mutable borrow of the same
/// array while the GIL is released; Python code writing the array from another thread
/// meanwhile was never prevented (numpy does not consult those flags), and OpenCV and pybind11
/// extensions read their arguments the same way.
pub enum PointsArg<'py> {
    /// The caller's array (kept alive by this reference), read in place.
    Borrowed(Bound<'py, PyUntypedArray>),
    /// A converted copy.
    Owned(Vec<Point2>),
}

impl<'py> PointsArg<'py> {
    /// Read `obj` (named `name` in errors).
    pub fn new(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        if let Ok(a) = obj.cast::<PyUntypedArray>() {
            let dtype = a.dtype();
            let in_place = dtype.num() == numpy::npyffi::NPY_TYPES::NPY_DOUBLE as std::ffi::c_int
                && dtype.is_native_byteorder() != Some(false)
                && matches!(a.shape(), [_, 2] | [_, 1, 2])
                && a.is_c_contiguous()
                && a.is_aligned();
            if in_place {
                return Ok(PointsArg::Borrowed(a.clone()));
            }
        }
        points(obj, name).map(PointsArg::Owned)
    }

    /// The points.
    #[allow(unsafe_code, clippy::cast_ptr_alignment)] // aligned: numpy's ALIGNED flag, checked
    pub fn as_slice(&self) -> &[Point2] {
        match self {
            PointsArg::Borrowed(a) => {
                let n = a.shape().first().copied().unwrap_or(0);
                if n == 0 {
                    return &[];
                }
                // SAFETY: `new` checked that the array holds native-endian float64 in one
                // C-contiguous, aligned block of shape (n, 2) or (n, 1, 2), i.e. 2·n values
                // from its data pointer (non-null for n > 0); the array object, which owns or
                // keeps alive that block, is referenced by `self` for the slice's lifetime.
                let flat = unsafe {
                    std::slice::from_raw_parts((*a.as_array_ptr()).data as *const f64, 2 * n)
                };
                bytemuck::cast_slice(flat)
            }
            PointsArg::Owned(v) => v,
        }
    }
}

/// A `(rows, cols)` matrix, row-major.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str, rows: usize, cols: usize) -> PyResult<Vec<f64>> {
    with_view2(
        obj,
        name,
        || format!("({rows}, {cols})"),
        |s| s == [rows, cols],
        |v| v.iter().copied().collect(),
    )
}

/// A 3×3 matrix as rows.
pub fn matrix3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[[f64; 3]; 3]> {
    let [a, b, c, d, e, f, g, h, i]: [f64; 9] = matrix(obj, name, 3, 3)?
        .try_into()
        .map_err(|_| PyValueError::new_err(format!("{name} must have shape (3, 3)")))?;
    Ok([[a, b, c], [d, e, f], [g, h, i]])
}

/// A 1-D array of per-point values (weights, quality).
pub fn values(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let arr = real_array(obj, name)?;
    let ro = arr
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
    let view = ro.as_array();
    if view.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N,), got {}",
            shape_str(view.shape())
        )));
    }
    Ok(view.iter().copied().collect())
}

/// An optional per-point array (`None` stays `None`).
pub fn optional_values(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<f64>>> {
    obj.filter(|o| !o.is_none())
        .map(|o| values(o, name))
        .transpose()
}

/// A row-major `rows × cols` buffer as a new 2-D float64 array (`ValueError` if `data` does
/// not hold `rows × cols` numbers).
pub fn array2<'py>(
    py: Python<'py>,
    data: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), data.to_vec()).map_err(|e| {
        PyValueError::new_err(format!("{} numbers as ({rows}, {cols}): {e}", data.len()))
    })?;
    Ok(PyArray2::from_owned_array(py, a))
}

/// A 3×3 matrix (rows) as a new `(3, 3)` float64 array.
pub fn mat3<'py>(py: Python<'py>, rows: &[[f64; 3]; 3]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from(rows.to_vec()))
}

/// Points as a new `(N, 2)` float64 array.
pub fn points_array<'py>(py: Python<'py>, pts: &[Point2]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(
        py,
        Array2::from(pts.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()),
    )
}

/// A slice as a new 1-D array.
pub fn array1<'py, T: numpy::Element + Copy>(py: Python<'py>, v: &[T]) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_owned_array(py, Array1::from_vec(v.to_vec()))
}

/// A float with about 6 significant digits, for reprs.
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor();
    if !(-4.0..6.0).contains(&mag) {
        return format!("{v:.5e}");
    }
    let decimals = (5.0 - mag).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// A 3×3 matrix for reprs: `[[1, 0.5, 3], …]`.
pub fn rows_repr(rows: &[[f64; 3]; 3]) -> String {
    let r: Vec<String> = rows
        .iter()
        .map(|row| {
            let v: Vec<String> = row.iter().map(|v| short(*v)).collect();
            format!("[{}]", v.join(", "))
        })
        .collect();
    format!("[{}]", r.join(", "))
}
