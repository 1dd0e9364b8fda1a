//! The exception hierarchy of `homog` and the one mapping from [`homog_core::Error`].
//!
//! ```text
//! ValueError
//! └── HomogError                 anything homog-core reports (unknown variants land here)
//!     ├── DegenerateError        the data do not determine a homography
//!     ├── NoConsensusError       no model has enough support
//!     ├── TooFewPointsError      fewer correspondences than the method needs
//!     ├── LengthMismatchError    src / dst / weights / quality lengths differ
//!     ├── NonFiniteError         NaN or infinity in an input
//!     ├── AtInfinityError        a point maps to the line at infinity
//!     ├── InvalidOptionError     an option is out of range or unknown
//!     ├── NumericalError         a numerical stage failed
//!     ├── UnknownNameError       an unknown landmark / preset name (suggests the nearest)
//!     ├── InvalidInputError      a non-array input out of range (pitch size, radius …)
//!     ├── ImageError             an image that cannot be read, decoded or is too large
//!     ├── NotDetectedError       nothing plausible found (no robot in the image …)
//!     ├── InconsistentError      measurements that must agree do not
//!     ├── AmbiguousError         several solutions fit equally well
//!     └── ScaleMismatchError     a measured length disagrees with the known one
//! ```
//!
//! Shape and dtype problems are caught in `convert.rs` before homog-core is called and raise
//! plain `ValueError` / `TypeError`. A panic (a bug, never bad input) is left as pyo3's
//! `PanicException` (see `force_panic_for_tests`); `docs/errors.md` has the whole table.

use homog_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    homog,
    HomogError,
    PyValueError,
    "Base class of every error homog reports (a ValueError)."
);
create_exception!(
    homog,
    DegenerateError,
    HomogError,
    "The data do not determine a homography (collinear, coincident or folded points)."
);
create_exception!(
    homog,
    NoConsensusError,
    HomogError,
    "The data are well posed but no model has enough inliers."
);
create_exception!(
    homog,
    TooFewPointsError,
    HomogError,
    "Fewer correspondences than the method needs."
);
create_exception!(
    homog,
    LengthMismatchError,
    HomogError,
    "Inputs that must have one entry per correspondence have different lengths."
);
create_exception!(
    homog,
    NonFiniteError,
    HomogError,
    "An input holds NaN or infinity; the message names the input and the index."
);
create_exception!(
    homog,
    AtInfinityError,
    HomogError,
    "A point maps to the line at infinity; the message names the point index."
);
create_exception!(
    homog,
    InvalidOptionError,
    HomogError,
    "An option is out of its valid range or not a known name."
);
create_exception!(
    homog,
    NumericalError,
    HomogError,
    "A numerical stage failed unexpectedly."
);

create_exception!(
    homog,
    UnknownNameError,
    HomogError,
    "A name (pitch landmark, preset …) that is not known; the message suggests the nearest."
);
create_exception!(
    homog,
    InvalidInputError,
    HomogError,
    "A non-array input is malformed or out of range (pitch size, radius, image size …)."
);
create_exception!(
    homog,
    ImageError,
    HomogError,
    "An image could not be read or decoded, or breaks the decoding limits."
);
create_exception!(
    homog,
    NotDetectedError,
    HomogError,
    "Nothing plausible was found (no robot in the image, two equal blobs, cut by the border)."
);
create_exception!(
    homog,
    InconsistentError,
    HomogError,
    "Measurements that must agree do not (e.g. circle poses disagree on the floor plane)."
);
create_exception!(
    homog,
    AmbiguousError,
    HomogError,
    "Several solutions explain the data equally well."
);
create_exception!(
    homog,
    ScaleMismatchError,
    HomogError,
    "A measured length disagrees with the known one (e.g. the robot displacement)."
);

/// Map a homog-core error to its Python exception.
// By value so that it reads `.map_err(to_py_err)`.
#[allow(clippy::needless_pass_by_value)]
pub fn to_py_err(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::Degenerate { .. } => DegenerateError::new_err(message),
        Error::NoConsensus { .. } => NoConsensusError::new_err(message),
        Error::TooFewPoints { .. } | Error::TooFewDistinct { .. } => {
            TooFewPointsError::new_err(message)
        }
        Error::LengthMismatch { .. } => LengthMismatchError::new_err(message),
        Error::NonFinite { .. } => NonFiniteError::new_err(message),
        Error::AtInfinity { .. } => AtInfinityError::new_err(message),
        Error::InvalidOption { .. } => InvalidOptionError::new_err(message),
        Error::Numerical { .. } => NumericalError::new_err(message),
        Error::UnknownName { .. } => UnknownNameError::new_err(message),
        Error::InvalidInput { .. } => InvalidInputError::new_err(message),
        Error::Image { .. } => ImageError::new_err(message),
        Error::NotDetected { .. } => NotDetectedError::new_err(message),
        Error::Inconsistent { .. } => InconsistentError::new_err(message),
        Error::Ambiguous { .. } => AmbiguousError::new_err(message),
        Error::ScaleMismatch { .. } => ScaleMismatchError::new_err(message),
        // `Error` is #[non_exhaustive]: a variant added later is still a HomogError.
        _ => HomogError::new_err(message),
    }
}

/// The environment variable that arms [`force_panic_for_tests`].
const FORCE_PANIC_VAR: &str = "HOMOG_TEST_FORCE_PANIC";

/// Test-only: panic inside the extension when `HOMOG_TEST_FORCE_PANIC=1` is set, to check that
/// a panic (always a bug: bad input is a `HomogError`) surfaces as pyo3's `PanicException` and
/// the interpreter lives on; without the variable it raises `InvalidOptionError`.
///
/// Panics are deliberately not converted to a `HomogError`: that is a `ValueError`, and
/// `except ValueError` around a call meant for bad input would then swallow a bug.
/// `PanicException` derives from `BaseException`, so only a bare `except` (or one naming it)
/// catches it.
#[pyfunction]
#[pyo3(name = "_force_panic_for_tests")]
// the panic is the purpose, not an assertion
#[allow(clippy::manual_assert, clippy::panic)]
fn force_panic_for_tests() -> PyResult<()> {
    if std::env::var(FORCE_PANIC_VAR).is_ok_and(|v| v == "1") {
        panic!("homog: forced panic for tests ({FORCE_PANIC_VAR}=1)");
    }
    Err(InvalidOptionError::new_err(format!(
        "_force_panic_for_tests only panics with {FORCE_PANIC_VAR}=1 in the environment"
    )))
}

/// Add the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // private, for tests: `setattr` keeps it out of `__all__`
    m.setattr(
        "_force_panic_for_tests",
        wrap_pyfunction!(force_panic_for_tests, m)?,
    )?;
    m.add("HomogError", py.get_type::<HomogError>())?;
    m.add("DegenerateError", py.get_type::<DegenerateError>())?;
    m.add("NoConsensusError", py.get_type::<NoConsensusError>())?;
    m.add("TooFewPointsError", py.get_type::<TooFewPointsError>())?;
    m.add("LengthMismatchError", py.get_type::<LengthMismatchError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("AtInfinityError", py.get_type::<AtInfinityError>())?;
    m.add("InvalidOptionError", py.get_type::<InvalidOptionError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("UnknownNameError", py.get_type::<UnknownNameError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("ImageError", py.get_type::<ImageError>())?;
    m.add("NotDetectedError", py.get_type::<NotDetectedError>())?;
    m.add("InconsistentError", py.get_type::<InconsistentError>())?;
    m.add("AmbiguousError", py.get_type::<AmbiguousError>())?;
    m.add("ScaleMismatchError", py.get_type::<ScaleMismatchError>())?;
    Ok(())
}
