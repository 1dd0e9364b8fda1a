//! `homog.Pitch`, `homog.calibrate_pitch`, `homog.PitchCalibration` and the tira-teima results.

use pyo3::prelude::*;

/// Add the tira-teima classes and functions to the module.
#[allow(clippy::unnecessary_wraps)] // replaced by the real bindings
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
