//! `find_homography`: `cv2.findHomography`'s signature, method constants and `(H, mask)`
//! result, on top of homog-core (a drop-in: `homog.find_homography(src, dst, cv2.RANSAC, 5.0)`).
//!
//! OpenCV's integer methods map to homog's as documented in the README's table and the
//! docstring below ([`CV_METHODS`] is that table); homog's own method names and keywords are
//! accepted alongside.

use homog_core::{
    homography_dlt, refine_homography, Point2, RefineOptions, RobustMethod, RobustOptions,
};
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyArrayDescrMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyString};

use crate::convert;
use crate::errors::{to_py_err, InvalidOptionError};
use crate::robust::Call;

/// OpenCV's `ransacReprojThreshold` default, pixels.
const CV_THRESHOLD: f64 = 3.0;
/// OpenCV's `maxIters` default.
const CV_MAX_ITERS: usize = 2000;
/// OpenCV's `confidence` default.
const CV_CONFIDENCE: f64 = 0.995;

/// What a `method` argument asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Plan {
    /// `0`: every point, least squares (normalised DLT), then Levenberg–Marquardt.
    AllPoints,
    /// A robust method; `input_order`: PROSAC drawing the matches in input order (best first),
    /// as OpenCV's `RHO` and `USAC_PROSAC` expect them sorted.
    Robust {
        method: RobustMethod,
        input_order: bool,
    },
}

/// OpenCV's method constants (`cv2.RANSAC` …) and the homog method each runs.
const CV_METHODS: [(i64, &str, Plan); 10] = {
    const fn robust(method: RobustMethod, input_order: bool) -> Plan {
        Plan::Robust {
            method,
            input_order,
        }
    }
    [
        (0, "0", Plan::AllPoints),
        (4, "LMEDS", robust(RobustMethod::Lmeds, false)),
        (8, "RANSAC", robust(RobustMethod::Ransac, false)),
        (16, "RHO", robust(RobustMethod::Msac, true)),
        (32, "USAC_DEFAULT", robust(RobustMethod::LoRansac, false)),
        (33, "USAC_PARALLEL", robust(RobustMethod::LoRansac, false)),
        (35, "USAC_FAST", robust(RobustMethod::LoRansac, false)),
        (36, "USAC_ACCURATE", robust(RobustMethod::LoRansac, false)),
        (37, "USAC_PROSAC", robust(RobustMethod::LoRansac, true)),
        (38, "USAC_MAGSAC", robust(RobustMethod::Magsac, false)),
    ]
};

/// `method` as an OpenCV constant or a homog method name (any case, `_` for `-`).
fn plan_of(method: &Bound<'_, PyAny>) -> PyResult<Plan> {
    if method.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(
            "method must be an OpenCV constant (int) or a method name (str), not bool",
        ));
    }
    if method.is_instance_of::<PyInt>() {
        let code: i64 = method.extract()?;
        return CV_METHODS
            .iter()
            .find(|(c, _, _)| *c == code)
            .map(|(_, _, plan)| *plan)
            .ok_or_else(|| {
                let known: Vec<String> = CV_METHODS
                    .iter()
                    .map(|(c, name, _)| {
                        if *c == 0 {
                            "0".to_string()
                        } else {
                            format!("{name} ({c})")
                        }
                    })
                    .collect();
                let why = if code == 34 {
                    " (USAC_FM_8PTS is for fundamental matrices)"
                } else {
                    ""
                };
                InvalidOptionError::new_err(format!(
                    "invalid option `method`: {code} is not an OpenCV homography method{why}; \
                     expected one of {}",
                    known.join(", ")
                ))
            });
    }
    if method.is_instance_of::<PyString>() {
        let name: String = method.extract()?;
        let key = name.trim().to_ascii_lowercase().replace('_', "-");
        return key
            .parse::<RobustMethod>()
            .map(|m| Plan::Robust {
                method: m,
                input_order: false,
            })
            .map_err(to_py_err);
    }
    Err(PyTypeError::new_err(format!(
        "method must be an OpenCV constant (int) or a method name (str), not {}",
        method.get_type().name()?
    )))
}

/// `cv_value` or `homog_value` (the same option under its OpenCV and its homog name), refusing
/// both; `default` when neither is given.
fn one_of<T>(cv: (&str, Option<T>), homog: (&str, Option<T>), default: T) -> PyResult<T> {
    match (cv.1, homog.1) {
        (Some(_), Some(_)) => Err(PyTypeError::new_err(format!(
            "find_homography() got both {} and {} (the same option under its OpenCV and its \
             homog name): pass one",
            cv.0, homog.0
        ))),
        (Some(v), None) | (None, Some(v)) => Ok(v),
        (None, None) => Ok(default),
    }
}

/// Write the result mask into the caller's `mask` array, as OpenCV fills a given output array.
fn fill_mask(out: &Bound<'_, PyAny>, mask: &Bound<'_, PyArray2<u8>>) -> PyResult<()> {
    let Ok(arr) = out.cast::<numpy::PyUntypedArray>() else {
        return Err(PyTypeError::new_err(format!(
            "mask must be a numpy uint8 array (or None), not {}",
            out.get_type().name()?
        )));
    };
    let n = mask.len();
    if arr.len() != n || !arr.dtype().is_equiv_to(&numpy::dtype::<u8>(out.py())) {
        return Err(PyTypeError::new_err(format!(
            "mask must be a uint8 array of {n} elements (e.g. shape ({n}, 1)), got {} of shape {:?}",
            arr.dtype(),
            arr.shape()
        )));
    }
    let shaped = mask.call_method1("reshape", (arr.getattr("shape")?,))?;
    out.set_item(out.py().Ellipsis(), shaped)
}

/// ``cv2.findHomography`` with OpenCV's signature, methods and result: a drop-in.
///
/// ``M, mask = homog.find_homography(src_pts, dst_pts, cv2.RANSAC, 5.0)`` runs unchanged
/// (the constants are plain ints, so ``cv2`` need not be installed: ``method=8`` is the same).
/// Points are (N, 2) or OpenCV's (N, 1, 2), float32/float64/int or lists.
///
/// Methods (OpenCV constant → what homog runs):
///
/// ==================================  ==================================================
/// ``0`` (default)                     all points: normalised DLT, then Levenberg–Marquardt;
///                                     mask = the points within the threshold of that fit
/// ``LMEDS`` (4)                       ``"lmeds"``: least median of squares (threshold
///                                     derived from the median, ``ransacReprojThreshold``
///                                     ignored)
/// ``RANSAC`` (8)                      ``"ransac"``: inlier count
/// ``RHO`` (16)                        ``"msac"`` with PROSAC in input order (best first)
/// ``USAC_DEFAULT`` (32)               ``"lo-ransac"`` (MSAC + local optimisation)
/// ``USAC_PARALLEL`` (33)              ``"lo-ransac"`` (one problem runs on one thread;
///                                     use ``estimate_homography_batch`` for many)
/// ``USAC_FAST`` (35)                  ``"lo-ransac"`` (homog's fastest)
/// ``USAC_ACCURATE`` (36)              ``"lo-ransac"`` (homog's most accurate)
/// ``USAC_PROSAC`` (37)                ``"lo-ransac"`` with PROSAC in input order
/// ``USAC_MAGSAC`` (38)                ``"magsac"`` (MAGSAC++, threshold = 3.64·σ_max)
/// ==================================  ==================================================
///
/// A homog method name (``"ransac"``, ``"msac"``, ``"magsac"``, ``"lo-ransac"``, ``"lmeds"``,
/// in any case, ``_`` for ``-``) is accepted too. ``USAC_FM_8PTS`` (34) and other ints are an
/// ``InvalidOptionError``.
///
/// Arguments:
///     srcPoints, dstPoints: (N, 2) / (N, 1, 2) source and destination points.
///     method: an OpenCV constant or a homog method name, see above. Default 0.
///     ransacReprojThreshold: inlier threshold on the forward error ``‖π(H·x_src) − x_dst‖``,
///         pixels. Default 3 (OpenCV's). Must be positive (OpenCV would replace ≤ 0 by 3).
///     mask: ``None``, or a uint8 array of N elements that receives the inlier mask (as
///         OpenCV fills an output array); the mask is also returned.
///     maxIters: cap on scored hypotheses. Default 2000 (OpenCV's).
///     confidence: confidence of the adaptive termination. Default 0.995 (OpenCV's).
///     threshold, max_iterations: homog's names of ``ransacReprojThreshold`` and
///         ``maxIters``; give one name of each pair, not both (``TypeError``).
///     min_iterations, max_sample_draws, seed, refine: as in :func:`estimate_homography`.
///     quality: per-match quality (higher is better) for PROSAC; with ``RHO`` /
///         ``USAC_PROSAC`` it replaces the input order.
///
/// Returns:
///     ``(H, mask)``: H a (3, 3) float64 array with ``H[2, 2] == 1``, mask a (N, 1) uint8
///     array (1 = inlier; for method 0, within ``ransacReprojThreshold`` of the fit, as
///     OpenCV 5 reports it). ``(None, None)`` when no model is found
///     (degenerate data, no consensus), as OpenCV returns. Bad input raises.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], np.float32)
///     >>> M, mask = homog.find_homography(src.reshape(-1, 1, 2), (2 * src + 1).reshape(-1, 1, 2), 8, 5.0)
///     >>> (M.round(9) + 0.0).tolist(), mask.dtype, mask.shape
///     ([[2.0, 0.0, 1.0], [0.0, 2.0, 1.0], [0.0, 0.0, 1.0]], dtype('uint8'), (6, 1))
///     >>> mask.ravel().tolist()
///     [1, 1, 1, 1, 1, 1]
///     >>> homog.find_homography(src, np.zeros((6, 2)), "RANSAC")   # no model: like OpenCV
///     (None, None)
#[pyfunction]
#[pyo3(
    signature = (
        srcPoints, dstPoints,
        method = None,
        ransacReprojThreshold = None,
        mask = None,
        maxIters = None,
        confidence = None,
        *,
        threshold = None,
        max_iterations = None,
        min_iterations = 0,
        max_sample_draws = 0,
        seed = 0,
        quality = None,
        refine = true,
    ),
    text_signature = "(srcPoints, dstPoints, method=0, ransacReprojThreshold=3.0, mask=None, \
                      maxIters=2000, confidence=0.995, *, threshold=None, max_iterations=None, \
                      min_iterations=0, max_sample_draws=0, seed=0, quality=None, refine=True)"
)]
#[allow(
    non_snake_case,
    clippy::too_many_arguments,
    clippy::needless_pass_by_value,
    clippy::type_complexity
)]
pub fn find_homography<'py>(
    py: Python<'py>,
    srcPoints: &Bound<'py, PyAny>,
    dstPoints: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    ransacReprojThreshold: Option<f64>,
    mask: Option<&Bound<'py, PyAny>>,
    maxIters: Option<usize>,
    confidence: Option<f64>,
    threshold: Option<f64>,
    max_iterations: Option<usize>,
    min_iterations: usize,
    max_sample_draws: usize,
    seed: u64,
    quality: Option<&Bound<'py, PyAny>>,
    refine: bool,
) -> PyResult<(
    Option<Bound<'py, PyArray2<f64>>>,
    Option<Bound<'py, PyArray2<u8>>>,
)> {
    let plan = match method {
        None => Plan::AllPoints,
        Some(m) => plan_of(m)?,
    };
    let threshold = one_of(
        ("ransacReprojThreshold", ransacReprojThreshold),
        ("threshold", threshold),
        CV_THRESHOLD,
    )?;
    let max_iterations = one_of(
        ("maxIters", maxIters),
        ("max_iterations", max_iterations),
        CV_MAX_ITERS,
    )?;
    let mut opts = RobustOptions {
        threshold,
        confidence: confidence.unwrap_or(CV_CONFIDENCE),
        max_iterations,
        min_iterations,
        max_sample_draws,
        seed,
        refine,
        ..RobustOptions::default()
    };
    let mut call = Call::new(srcPoints, dstPoints, quality)?;
    if let Plan::Robust {
        method,
        input_order,
    } = plan
    {
        opts.method = method;
        if input_order && call.quality.is_none() {
            // best first: the first match has the highest quality
            let n = call.src.as_slice().len();
            call.quality = Some((0..n).map(|i| -(i as f64)).collect());
        }
    }
    opts.validate().map_err(to_py_err)?;
    let found = match plan {
        Plan::AllPoints => {
            let (src, dst) = (call.src.as_slice(), call.dst.as_slice());
            py.detach(|| all_points(src, dst, refine, threshold))
        }
        Plan::Robust { .. } => call.solve(py, &opts).map(|r| (r.h.to_rows(), r.inliers)),
    };
    match found {
        Ok((h, inliers)) => {
            let m = Array2::from(inliers.iter().map(|&b| [u8::from(b)]).collect::<Vec<_>>());
            let m = PyArray2::from_owned_array(py, m);
            if let Some(out) = mask.filter(|o| !o.is_none()) {
                fill_mask(out, &m)?;
            }
            Ok((Some(convert::mat3(py, &h)), Some(m)))
        }
        Err(e) if e.is_no_model() => Ok((None, None)),
        Err(e) => Err(to_py_err(e)),
    }
}

/// OpenCV's method 0: the normalised DLT on every point, then (with `refine`) LM on the
/// forward error; the mask marks the points within `threshold` pixels of the fit (as
/// OpenCV 5 reports them).
fn all_points(
    src: &[Point2],
    dst: &[Point2],
    refine: bool,
    threshold: f64,
) -> homog_core::Result<([[f64; 3]; 3], Vec<bool>)> {
    let mut h = homography_dlt(src, dst, None)?;
    if refine {
        h = refine_homography(src, dst, &h, &RefineOptions::default())?.h;
    }
    let within = src
        .iter()
        .zip(dst)
        .map(|(s, d)| h.transfer_error(*s, *d) < threshold)
        .collect();
    Ok((h.to_rows(), within))
}

/// Add `find_homography` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(find_homography, m)?)?;
    Ok(())
}
