//! Point type and input validation shared by every entry point.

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

/// Check that every point is finite; the error names the first bad index.
pub(crate) fn check_finite_points(pts: &[Point2], what: &'static str) -> Result<()> {
    match pts
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        Some(index) => Err(Error::NonFinite { what, index }),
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
