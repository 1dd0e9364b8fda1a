//! `homog._homog`: the Python bindings of homog-core (pyo3 + numpy, built by maturin).
//!
//! Each binding converts its arguments (`convert.rs`, shape/dtype errors before any work),
//! releases the GIL around one homog-core call, and maps errors through
//! `errors::to_py_err`. No numerics live here. `python/homog/__init__.py` re-exports
//! everything; `python/homog/_homog.pyi` holds the stubs.
//!
//! | file | Python names |
//! |---|---|
//! | `errors.rs` | `HomogError` and its subclasses |
//! | `solvers.rs` | `homography_4pt`, `homography_gauss_jordan`, `homography_dlt` |
//! | `refine.rs` | `refine_homography`, `RefineResult` |
//! | `homography.rs` | `project`, `invert`, `compose`, `normalize` |
//! | `homography_class.rs` | `Homography` |
//! | `robust.rs` | `estimate_homography`, `estimate_homography_batch` |
//! | `opencv.rs` | `find_homography` (OpenCV's `cv2.findHomography` signature) |
//! | `result.rs` | `RobustResult`, `Degeneracy` |
//! | `pitch.rs` | `Pitch`, `calibrate_pitch`, `PitchCalibration`, tira-teima results |
//! | `robot.rs` | `homog.robot`: `detect`, `calibrate`, `VirtualMap` |
//! | `robot_image.rs` | image arguments of `homog.robot` (arrays, paths), `render` |

#![deny(clippy::indexing_slicing)] // every argument comes from Python

use pyo3::prelude::*;

mod convert;
mod errors;
mod homography;
mod homography_class;
mod names;
mod opencv;
mod pictures;
mod pitch;
mod pitch_classes;
mod refine;
mod result;
mod robot;
mod robot_image;
mod robust;
mod solvers;

/// Fast, robust planar homography estimation (``x_dst ~ H · x_src``, pixels, row-major 3×3).
#[pymodule]
fn _homog(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    solvers::register(m)?;
    homography::register(m)?;
    homography_class::register(m)?;
    refine::register(m)?;
    result::register(m)?;
    robust::register(m)?;
    opencv::register(m)?;
    pitch::register(m)?;
    pictures::register(m)?;
    robot::register(m)?;
    Ok(())
}
