//! Python strings → homog-core enums, for values that come back in (unpickling, options).
//!
//! The strings are the core's own `as_str()` names; only the list of variants lives here
//! (homog-core has `FromStr` for `RobustMethod` but not yet for these two).

use homog_core::{Normalization, StopReason};
use pyo3::prelude::*;

use crate::errors::InvalidOptionError;

fn parse<T: Copy>(what: &str, all: &[T], name: impl Fn(T) -> &'static str, s: &str) -> PyResult<T> {
    all.iter().copied().find(|v| name(*v) == s).ok_or_else(|| {
        let expected: Vec<String> = all.iter().map(|v| format!("'{}'", name(*v))).collect();
        InvalidOptionError::new_err(format!(
            "invalid option `{what}`: expected one of {}, got {s:?}",
            expected.join(", ")
        ))
    })
}

/// `"h33"`, `"unit"`, `"none"`.
pub fn normalization(s: &str) -> PyResult<Normalization> {
    parse(
        "normalization",
        &[
            Normalization::H33,
            Normalization::UnitNorm,
            Normalization::Unnormalized,
        ],
        Normalization::as_str,
        s,
    )
}

/// `"converged"`, `"max_iterations"`, `"max_sample_draws"`.
pub fn stop_reason(s: &str) -> PyResult<StopReason> {
    parse(
        "stop_reason",
        &[
            StopReason::Converged,
            StopReason::MaxIterations,
            StopReason::MaxSampleDraws,
        ],
        StopReason::as_str,
        s,
    )
}
