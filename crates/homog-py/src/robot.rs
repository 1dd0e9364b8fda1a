//! `homog.robot`: detection, calibration, the virtual map (re-exported by
//! `python/homog/robot.py`).

use pyo3::prelude::*;

/// Add the robot-calibration classes and functions to the module.
#[allow(clippy::unnecessary_wraps)] // replaced by the real bindings
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
