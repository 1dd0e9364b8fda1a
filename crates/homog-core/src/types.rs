//! Point type and input validation shared by every entry point.
#![deny(clippy::indexing_slicing)] // validates user points

use crate::error::{Error, Result};

/// A 2D point in `f64` (pixels in an image, metres on a pitch).
pub type Point2 = nalgebra::Point2<f64>;

/// A 9×9 matrix over the nine entries of H, row-major: a covariance of H, or the normal
/// matrix `AᵀA` of a DLT design matrix.
pub type Matrix9 = nalgebra::SMatrix<f64, 9, 9>;

/// Check a correspondence set: equal lengths, at least `needed` pairs, all coordinates finite.
///
/// ```
/// use homog_core::{validate_correspondences, Point2, Error};
/// let a = vec![Point2::new(0.0, 0.0); 4];
/// assert!(validate_correspondences(&a, &a, 4).is_ok());
/// assert!(matches!(validate_correspondences(&a[..3], &a[..3], 4), Err(Error::TooFewPoints { .. })));
/// ```
pub fn validate_correspondences(src: &[Point2], dst: &[Point2], needed: usize) -> Result<()> {
    check_lengths(src, dst, needed)?;
    check_finite_points(src, "src")?;
    check_finite_points(dst, "dst")
}

/// The length checks of [`validate_correspondences`] alone (equal lengths, at least `needed`).
pub(crate) fn check_lengths(src: &[Point2], dst: &[Point2], needed: usize) -> Result<()> {
    if src.len() != dst.len() {
        return Err(Error::LengthMismatch {
            what: "dst",
            expected: src.len(),
            got: dst.len(),
        });
    }
    if src.len() < needed {
        return Err(Error::TooFewPoints {
            needed,
            got: src.len(),
        });
    }
    Ok(())
}

/// Largest coordinate magnitude accepted in a point: beyond it the solvers' sums of squares and
/// products of three coordinates can overflow `f64` (a value of 1e300 is a unit error, not a
/// position). Real data (pixels, metres, UTM offsets of 10⁷) are far below it.
pub const MAX_COORDINATE: f64 = 1e100;

/// Check that every point is finite and at most [`MAX_COORDINATE`] in magnitude; the error
/// names the input and the first bad index ([`Error::NonFinite`] / [`Error::InvalidInput`]).
pub(crate) fn check_finite_points(pts: &[Point2], what: &'static str) -> Result<()> {
    let bad = |v: f64| !(v.abs() <= MAX_COORDINATE);
    match pts.iter().enumerate().find(|(_, p)| bad(p.x) || bad(p.y)) {
        Some((index, p)) if p.x.is_finite() && p.y.is_finite() => {
            let v = if bad(p.x) { p.x } else { p.y };
            Err(Error::InvalidInput {
                what,
                reason: format!(
                    "coordinate {v:e} at index {index} is too large (|value| > 1e100 overflows \
                     in the solvers; rescale the points, e.g. to pixels)"
                ),
            })
        }
        Some((index, _)) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// Check a per-point array of scalars (weights, quality): length `n`, finite, and (when
/// `non_negative`) ≥ 0.
pub(crate) fn check_per_point(
    values: &[f64],
    n: usize,
    what: &'static str,
    non_negative: bool,
) -> Result<()> {
    if values.len() != n {
        return Err(Error::LengthMismatch {
            what,
            expected: n,
            got: values.len(),
        });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite { what, index });
    }
    if non_negative {
        if let Some(index) = values.iter().position(|v| *v < 0.0) {
            return Err(Error::InvalidOption {
                name: what,
                reason: format!("negative value at index {index}"),
            });
        }
    }
    Ok(())
}
