//! Robust estimation: `estimate_homography` and `estimate_homography_batch` (worker threads,
//! GIL released while solving). `find_homography` (OpenCV's signature) is in `opencv.rs`, which
//! builds on this file's `Call`.
//!
//! The keyword names are exactly `RobustOptions::FIELD_NAMES` and the defaults come from
//! `RobustOptions::default()`; the `text_signature`s repeat them for `help()` and
//! `inspect.signature`, and `tests/python/test_parity.py` checks that they agree.

use homog_core::{Point2, RobustMethod, RobustOptions, RobustReport};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert;
use crate::errors::to_py_err;
use crate::result::RobustResult;

/// The core's defaults, the one source of the keyword defaults below.
fn defaults() -> RobustOptions<'static> {
    RobustOptions::default()
}

/// Options shared by every problem of a call (everything but `quality`), validated.
#[allow(clippy::too_many_arguments)]
fn base_options(
    method: &str,
    threshold: f64,
    confidence: f64,
    max_iterations: usize,
    min_iterations: usize,
    max_sample_draws: usize,
    seed: u64,
    refine: bool,
) -> PyResult<RobustOptions<'static>> {
    let opts = RobustOptions {
        method: method.parse::<RobustMethod>().map_err(to_py_err)?,
        threshold,
        confidence,
        max_iterations,
        min_iterations,
        max_sample_draws,
        seed,
        quality: None,
        refine,
    };
    opts.validate().map_err(to_py_err)?;
    Ok(opts)
}

/// One correspondence problem of a batch, ready to be solved on a pool thread (no GIL): each
/// point set is a view of the caller's array (see [`PointsView`]) or a converted copy.
struct Problem {
    src: PointsView,
    dst: PointsView,
    quality: Option<Vec<f64>>,
}

/// A batch item's points: a converted copy, or a read-only view of a caller's array that
/// [`convert::PointsArg`] found readable in place. A view does not keep its array alive: the
/// batch holds a reference to every viewed array (`Keep`) until every item is solved.
///
/// Views are taken only when `pairs` is a list or tuple and the item a tuple or list (exactly
/// those types, not subclasses), so that taking the items runs none of the caller's code: an
/// iterator could hand out one buffer again and again, rewriting it in place after each item,
/// and every view would then read its last contents; such items are copied. A viewed array
/// is under a single call's contract: nothing may write to it until the batch returns.
/// Reading the caller's arrays in place spares an allocation and a copy per array, which
/// costs a batch more than a single call: the copy is made on the converting thread and
/// freed on a pool thread.
enum PointsView {
    /// The array's data: `len` points from `ptr`.
    Borrowed {
        ptr: *const Point2,
        len: usize,
    },
    Owned(Vec<Point2>),
}

// SAFETY: a `Borrowed` view is only read, and only while the batch holds a reference to its
// array (`solve_overlapped` drops its `Keep` after the pool's scope has ended), the contract
// a single call has while it reads its arguments with the GIL released.
#[allow(unsafe_code)]
unsafe impl Send for PointsView {}

impl PointsView {
    /// View `arg`, recording the array it borrows in `keep`; a borrowed array is copied
    /// unless `view` (a converted one is already a copy).
    fn new(arg: convert::PointsArg<'_>, view: bool, keep: &mut Keep) -> Self {
        match arg {
            convert::PointsArg::Owned(v) => PointsView::Owned(v),
            convert::PointsArg::Borrowed(_) if !view => PointsView::Owned(arg.as_slice().to_vec()),
            convert::PointsArg::Borrowed(ref a) => {
                keep.push(a.clone().into_any().unbind());
                let s = arg.as_slice();
                PointsView::Borrowed {
                    ptr: s.as_ptr(),
                    len: s.len(),
                }
            }
        }
    }

    #[allow(unsafe_code)]
    fn as_slice(&self) -> &[Point2] {
        match self {
            // SAFETY: `ptr`/`len` came from `PointsArg::as_slice` of an array that `Keep`
            // keeps alive for as long as the problem exists (see `Send` above); an empty
            // array gives a dangling but aligned pointer and `len = 0`, which is valid.
            PointsView::Borrowed { ptr, len } => unsafe { std::slice::from_raw_parts(*ptr, *len) },
            PointsView::Owned(v) => v,
        }
    }
}

/// The arrays a batch's items view, referenced until every item is solved.
type Keep = Vec<Py<PyAny>>;

impl Problem {
    fn new(
        src: &Bound<'_, PyAny>,
        dst: &Bound<'_, PyAny>,
        quality: Option<&Bound<'_, PyAny>>,
        view: bool,
        keep: &mut Keep,
    ) -> PyResult<Self> {
        let Call { src, dst, quality } = Call::new(src, dst, quality)?;
        Ok(Problem {
            src: PointsView::new(src, view, keep),
            dst: PointsView::new(dst, view, keep),
            quality,
        })
    }

    fn solve(&self, base: &RobustOptions<'static>) -> homog_core::Result<RobustReport> {
        solve(
            self.src.as_slice(),
            self.dst.as_slice(),
            self.quality.as_deref(),
            base,
        )
    }
}

/// The arguments of one call, the point arrays read in place where possible (no copy: see
/// [`convert::PointsArg`]).
pub(crate) struct Call<'py> {
    pub src: convert::PointsArg<'py>,
    pub dst: convert::PointsArg<'py>,
    pub quality: Option<Vec<f64>>,
}

impl<'py> Call<'py> {
    pub fn new(
        src: &Bound<'py, PyAny>,
        dst: &Bound<'py, PyAny>,
        quality: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        Ok(Call {
            src: convert::PointsArg::new(src, "src")?,
            dst: convert::PointsArg::new(dst, "dst")?,
            quality: convert::optional_values(quality, "quality")?,
        })
    }

    /// Solve with the GIL released.
    pub fn solve(
        &self,
        py: Python<'_>,
        base: &RobustOptions<'static>,
    ) -> homog_core::Result<RobustReport> {
        let (s, d, q) = (
            self.src.as_slice(),
            self.dst.as_slice(),
            self.quality.as_deref(),
        );
        py.detach(|| solve(s, d, q, base))
    }
}

fn solve(
    src: &[Point2],
    dst: &[Point2],
    quality: Option<&[f64]>,
    base: &RobustOptions<'static>,
) -> homog_core::Result<RobustReport> {
    let opts = RobustOptions { quality, ..*base };
    homog_core::estimate_homography(src, dst, &opts)
}

/// Robustly estimate H with ``x_dst ~ H · x_src`` from correspondences with outliers.
///
/// Validate → Hartley-normalise → robust loop (sampler, scorer, SPRT, local optimisation,
/// adaptive termination) → DLT polish → LM refinement → degeneracy check. The GIL is released
/// while it runs. The same ``seed`` gives the same result, bit for bit.
///
/// Arguments:
///     src: (N, 2) or (N, 1, 2) source points (float64, float32, integers, nested lists).
///     dst: (N, 2) or (N, 1, 2) destination points.
///     method: ``"lo-ransac"`` (default: MSAC cost + local optimisation), ``"ransac"``
///         (inlier count), ``"msac"`` (truncated quadratic), ``"magsac"`` (MAGSAC++:
///         σ-consensus++ quality and polish, ``threshold`` = 3.64·σ_max) or ``"lmeds"`` (least median of squares: the threshold is
///         derived from the median residual, ``threshold`` is ignored; ≤ 50 % outliers).
///     threshold: inlier threshold on the forward transfer error ``‖π(H·x_src) − x_dst‖``,
///         pixels of the destination image (OpenCV's ``ransacReprojThreshold``). Default 3.
///     confidence: confidence of the adaptive termination, in (0, 1). Default 0.999.
///     max_iterations: cap on scored hypotheses. Default 10000.
///     min_iterations: hypotheses scored before the termination may stop. Default 0.
///     max_sample_draws: cap on minimal-sample draws, rejected ones included; 0 means
///         100 × max_iterations. Default 0.
///     seed: seed of the sampler. Default 0.
///     quality: optional (N,) per-match quality, higher is better (e.g. ``-ratio``); when
///         given, PROSAC draws from the best matches first and (except with ``"magsac"``)
///         may stop as soon as a prefix of the best-ranked matches proves the model.
///     refine: finish with Levenberg–Marquardt on the forward error (points within
///         2 × threshold, Tukey-weighted; the inliers are then recomputed). Default True.
///
/// Returns:
///     A :class:`RobustResult` (``.H``, ``.inliers``, ``.num_inliers``, ``.rms``, …).
///
/// Raises:
///     DegenerateError: the data (or the consensus set) do not determine a homography.
///     NoConsensusError: no model has enough inliers.
///     TooFewPointsError, LengthMismatchError, NonFiniteError, InvalidOptionError: bad input.
///     ValueError / TypeError: wrong shape / dtype (before any work starts).
///
/// Example:
///     >>> import numpy as np, homog
///     >>> rng = np.random.default_rng(0)
///     >>> src = rng.uniform(0, 640, (100, 2))
///     >>> H_true = np.array([[1.0, 0.05, 10], [-0.03, 0.9, 5], [1e-4, 5e-5, 1]])
///     >>> dst = homog.project(H_true, src)
///     >>> dst[::4] = rng.uniform(0, 640, (25, 2))     # 25 % outliers
///     >>> r = homog.estimate_homography(src, dst, threshold=2.0, seed=1)
///     >>> r.num_inliers, r.stop_reason
///     (75, 'converged')
///     >>> bool(np.allclose(r.H, H_true))
///     True
#[pyfunction]
#[pyo3(
    signature = (
        src, dst, *,
        method = defaults().method.as_str().to_owned(),
        threshold = defaults().threshold,
        confidence = defaults().confidence,
        max_iterations = defaults().max_iterations,
        min_iterations = defaults().min_iterations,
        max_sample_draws = defaults().max_sample_draws,
        seed = defaults().seed,
        quality = None,
        refine = defaults().refine,
    ),
    text_signature = "(src, dst, *, method='lo-ransac', threshold=3.0, confidence=0.999, \
                      max_iterations=10000, min_iterations=0, max_sample_draws=0, seed=0, \
                      quality=None, refine=True)"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub fn estimate_homography(
    py: Python<'_>,
    src: &Bound<'_, PyAny>,
    dst: &Bound<'_, PyAny>,
    method: String,
    threshold: f64,
    confidence: f64,
    max_iterations: usize,
    min_iterations: usize,
    max_sample_draws: usize,
    seed: u64,
    quality: Option<&Bound<'_, PyAny>>,
    refine: bool,
) -> PyResult<RobustResult> {
    let call = Call::new(src, dst, quality)?;
    let base = base_options(
        &method,
        threshold,
        confidence,
        max_iterations,
        min_iterations,
        max_sample_draws,
        seed,
        refine,
    )?;
    let report = call.solve(py, &base).map_err(to_py_err)?;
    Ok(report.into())
}

/// `err` again, with `pairs[i]: ` in front of its message and `pair_index = i` set.
fn in_pair(py: Python<'_>, err: &PyErr, index: usize) -> PyErr {
    let rebuilt = err
        .get_type(py)
        .call1((format!("pairs[{index}]: {}", err.value(py)),))
        .and_then(|e| {
            e.setattr("pair_index", index)?;
            Ok(PyErr::from_value(e))
        });
    match rebuilt {
        Ok(e) => {
            e.set_cause(py, Some(err.clone_ref(py)));
            e
        }
        Err(_) => err.clone_ref(py),
    }
}

/// One item of `pairs`, `(src, dst)` or `(src, dst, quality)`, as a problem; its arrays are
/// viewed in place (`PointsView`) when `view` (`pairs` is a list or tuple) and the item is a
/// tuple or list, else copied.
fn pair_item(item: &Bound<'_, PyAny>, view: bool, keep: &mut Keep) -> PyResult<Problem> {
    let view =
        view && (item.is_exact_instance_of::<PyTuple>() || item.is_exact_instance_of::<PyList>());
    let n = item.len().ok();
    if !matches!(n, Some(2 | 3)) || item.is_instance_of::<pyo3::types::PyString>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "each item must be a (src, dst) or (src, dst, quality) tuple, got {}",
            item.get_type().name()?
        )));
    }
    let quality = if n == Some(3) {
        Some(item.get_item(2)?)
    } else {
        None
    };
    Problem::new(
        &item.get_item(0)?,
        &item.get_item(1)?,
        quality.as_ref(),
        view,
        keep,
    )
}

/// Solve many problems in parallel (GIL released while solving), with the same options for each.
///
/// Every problem gets the same options, seed included, so result ``i`` is bit-identical to
/// ``estimate_homography(src_i, dst_i, **options)``; the thread count does not change any
/// result. Per-match quality goes in the items, as ``(src, dst, quality)``.
///
/// When ``pairs`` is a list or tuple of tuples or lists, C-contiguous float64 point arrays
/// are read in place, as ``estimate_homography`` reads them: another thread must not write
/// to them during the call. Items of any other iterable are copied as they are taken, so a
/// generator may reuse its buffers.
///
/// Arguments:
///     pairs: a sequence (any iterable) of ``(src, dst)`` or ``(src, dst, quality)``.
///     method, threshold, confidence, max_iterations, min_iterations, max_sample_draws,
///     seed, refine: as in :func:`estimate_homography`.
///     errors: ``"raise"`` (default) or ``"return"``: what a failing pair does (below).
///
/// Returns:
///     A list in the order of ``pairs``: a :class:`RobustResult` per pair; with
///     ``errors="return"``, a failing pair's exception object in its place (the class
///     ``estimate_homography`` would raise, message starting ``pairs[i]: ``, ``pair_index``
///     set to ``i``) and every other result kept. Test with ``isinstance(x, Exception)``.
///
/// Raises:
///     With ``errors="raise"``: one error, of the class ``estimate_homography`` would raise
///     for that pair, its message starting ``pairs[i]: `` and its ``pair_index`` attribute
///     set to ``i``. Every item is converted before anything is solved, so a shape / dtype /
///     structure error (ValueError, TypeError) of any pair comes first; otherwise it is the
///     error of the lowest-index pair whose estimation fails (e.g. NonFiniteError,
///     NoConsensusError). Invalid options and an unknown ``errors`` raise in both modes, and
///     so does an iterable that fails while being iterated.
///
/// Example:
///     >>> import numpy as np, homog
///     >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
///     >>> rs = homog.estimate_homography_batch([(src, src + 5), (src, 2 * src)], seed=3)
///     >>> [r.num_inliers for r in rs]
///     [6, 6]
///     >>> rs[1] == homog.estimate_homography(src, 2 * src, seed=3)
///     True
///     >>> out = homog.estimate_homography_batch([(src, src + 5), (src[:3], src[:3])], errors="return")
///     >>> out[0].num_inliers, type(out[1]).__name__, out[1].pair_index
///     (6, 'TooFewPointsError', 1)
#[pyfunction]
#[pyo3(
    signature = (
        pairs, *,
        method = defaults().method.as_str().to_owned(),
        threshold = defaults().threshold,
        confidence = defaults().confidence,
        max_iterations = defaults().max_iterations,
        min_iterations = defaults().min_iterations,
        max_sample_draws = defaults().max_sample_draws,
        seed = defaults().seed,
        refine = defaults().refine,
        errors = "raise".to_owned(),
    ),
    text_signature = "(pairs, *, method='lo-ransac', threshold=3.0, confidence=0.999, \
                      max_iterations=10000, min_iterations=0, max_sample_draws=0, seed=0, \
                      refine=True, errors='raise')"
)]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
pub fn estimate_homography_batch(
    py: Python<'_>,
    pairs: &Bound<'_, PyAny>,
    method: String,
    threshold: f64,
    confidence: f64,
    max_iterations: usize,
    min_iterations: usize,
    max_sample_draws: usize,
    seed: u64,
    refine: bool,
    errors: String,
) -> PyResult<Vec<Py<PyAny>>> {
    let keep_going = match errors.as_str() {
        "raise" => false,
        "return" => true,
        other => {
            return Err(crate::errors::InvalidOptionError::new_err(format!(
                "invalid option `errors`: expected 'raise' or 'return', got {other:?}"
            )))
        }
    };
    let base = base_options(
        &method,
        threshold,
        confidence,
        max_iterations,
        min_iterations,
        max_sample_draws,
        seed,
        refine,
    )?;
    let reports = solve_overlapped(py, pairs, &base, keep_going)?;
    reports
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            let failed = match r {
                Ok(Ok(report)) => {
                    return Ok(Bound::new(py, RobustResult::from(report))?
                        .into_any()
                        .unbind())
                }
                Ok(Err(e)) => in_pair(py, &to_py_err(e), i),
                Err(converting) => converting,
            };
            if keep_going {
                Ok(failed.into_value(py).into_any())
            } else {
                Err(failed)
            }
        })
        .collect()
}

/// The batch's worker pool: one thread fewer than rayon's global pool (`RAYON_NUM_THREADS`,
/// default one per CPU), at least one — the calling thread, which converts the items, is the
/// last worker, so the CPUs are not oversubscribed. Should the OS refuse the threads, a
/// one-thread pool is tried, then the batch fails with a `RuntimeError` naming the cause.
fn batch_pool() -> PyResult<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Result<rayon::ThreadPool, String>> =
        std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        let threads = rayon::current_num_threads().saturating_sub(1).max(1);
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("homog-batch-{i}"))
            .build()
            .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
            .map_err(|e| e.to_string())
    })
    .as_ref()
    .map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!(
            "cannot start the batch worker pool: {e}"
        ))
    })
}

/// Items handed to the pool at a time.
const BATCH_CHUNK: usize = 32;

/// Solve every item of `pairs` with `base`: this thread converts the items, a chunk at a time
/// (with the GIL), and hands each chunk to the batch pool (`batch_pool`), which solves it
/// without the GIL while the next chunk is converted. The conversion is serial Python work;
/// overlapping it with the estimation is what lets 2 cores approach 2× over a loop of single
/// calls. When the pool falls behind, this thread solves a chunk itself (GIL released), which
/// keeps only a few converted chunks alive at a time. A conversion error is returned once the
/// chunks already handed over are done (their results are discarded) — unless `keep_going`:
/// then an item that fails to convert gets its error (`pairs[i]: …`) in its place (`Err`) and
/// the rest are solved.
fn solve_overlapped(
    py: Python<'_>,
    pairs: &Bound<'_, PyAny>,
    base: &RobustOptions<'static>,
    keep_going: bool,
) -> PyResult<Vec<Result<homog_core::Result<RobustReport>, PyErr>>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    type Solved = Vec<(usize, Vec<Option<homog_core::Result<RobustReport>>>)>;
    // items that failed to convert (with `keep_going`), by index
    let mut unconverted: Vec<(usize, PyErr)> = Vec::new();
    // the arrays the items view in place: referenced until the pool's scope has ended
    let mut keep: Keep = Vec::new();
    let view = pairs.is_exact_instance_of::<PyList>() || pairs.is_exact_instance_of::<PyTuple>();
    let pairs = pairs.clone().unbind();
    let pool = batch_pool()?;
    let max_pending = 2 * pool.current_num_threads();
    let solved: Mutex<Solved> = Mutex::new(Vec::new());
    let pending = AtomicUsize::new(0);
    let solve_chunk = |first: usize, chunk: Vec<Option<Problem>>| {
        let out: Vec<_> = chunk
            .iter()
            .map(|p| p.as_ref().map(|p| p.solve(base)))
            .collect();
        if let Ok(mut v) = solved.lock() {
            v.push((first, out));
        }
    };
    let total = py.detach(|| {
        pool.in_place_scope(|scope| {
            Python::attach(|py| -> PyResult<usize> {
                let mut chunk = Vec::with_capacity(BATCH_CHUNK);
                let mut first = 0;
                let mut count = 0;
                let hand_over = |first: usize, chunk: Vec<Option<Problem>>| {
                    if pending.load(Ordering::Acquire) >= max_pending {
                        // the pool is behind: solve this chunk here, without the GIL (the pool
                        // has one thread fewer than the CPUs, so this thread is the last one)
                        py.detach(|| solve_chunk(first, chunk));
                    } else {
                        pending.fetch_add(1, Ordering::AcqRel);
                        let (solve_chunk, pending) = (&solve_chunk, &pending);
                        scope.spawn(move |_| {
                            solve_chunk(first, chunk);
                            pending.fetch_sub(1, Ordering::AcqRel);
                        });
                    }
                };
                for (i, item) in pairs.bind(py).try_iter()?.enumerate() {
                    let item = item?; // a failing iterator ends the batch in both modes
                    match pair_item(&item, view, &mut keep).map_err(|e| in_pair(py, &e, i)) {
                        Ok(p) => chunk.push(Some(p)),
                        Err(e) if keep_going => {
                            unconverted.push((i, e));
                            chunk.push(None);
                        }
                        Err(e) => return Err(e),
                    }
                    count += 1;
                    if chunk.len() == BATCH_CHUNK {
                        hand_over(first, std::mem::take(&mut chunk));
                        first = count;
                    }
                }
                if !chunk.is_empty() {
                    hand_over(first, chunk);
                }
                Ok(count)
            })
        })
    })?;
    let mut solved = solved
        .into_inner()
        .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("a batch worker panicked"))?;
    solved.sort_unstable_by_key(|(i, _)| *i);
    let out: Vec<_> = solved.into_iter().flat_map(|(_, r)| r).collect();
    if out.len() != total {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "a batch worker panicked",
        ));
    }
    let mut unconverted = unconverted.into_iter().peekable();
    out.into_iter()
        .enumerate()
        .map(|(i, r)| match r {
            Some(r) => Ok(Ok(r)),
            None => match unconverted.next_if(|(j, _)| *j == i) {
                Some((_, e)) => Ok(Err(e)),
                None => Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "a batch item lost its conversion error",
                )),
            },
        })
        .collect()
}

/// `RobustOptions::default()` as a dict keyed by `RobustOptions::FIELD_NAMES` (for tests).
#[pyfunction]
fn _robust_option_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = defaults();
    let out = PyDict::new(py);
    for name in RobustOptions::FIELD_NAMES {
        match name {
            "method" => out.set_item(name, d.method.as_str())?,
            "threshold" => out.set_item(name, d.threshold)?,
            "confidence" => out.set_item(name, d.confidence)?,
            "max_iterations" => out.set_item(name, d.max_iterations)?,
            "min_iterations" => out.set_item(name, d.min_iterations)?,
            "max_sample_draws" => out.set_item(name, d.max_sample_draws)?,
            "seed" => out.set_item(name, d.seed)?,
            "quality" => out.set_item(name, py.None())?,
            "refine" => out.set_item(name, d.refine)?,
            // a field added to the core but not here: the parity test then fails on it
            other => out.set_item(other, py.Ellipsis())?,
        }
    }
    Ok(out)
}

/// Add the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(estimate_homography, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_homography_batch, m)?)?;
    // private helpers for the tests: `setattr` keeps them out of `__all__`
    m.setattr(
        "_robust_option_defaults",
        wrap_pyfunction!(_robust_option_defaults, m)?,
    )?;
    m.setattr("_ROBUST_FIELD_NAMES", RobustOptions::FIELD_NAMES.to_vec())?;
    Ok(())
}
