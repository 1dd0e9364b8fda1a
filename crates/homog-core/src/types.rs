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

/// Scatter flatness `λmin/λmax` at or below which a point set counts as exactly collinear
/// (the robust estimator's input check uses the same value).
const COLLINEAR_FLATNESS: f64 = 1e-18;

/// The number of distinct correspondences (pairs equal in all four coordinates count once).
pub(crate) fn count_distinct(src: &[Point2], dst: &[Point2]) -> usize {
    let mut keys: Vec<[u64; 4]> = src
        .iter()
        .zip(dst)
        .map(|(s, d)| [s.x, s.y, d.x, d.y].map(|v| (v + 0.0).to_bits()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

/// Whether the points lie on one line (or coincide): the flatness of their centred scatter.
fn collinear(pts: &[Point2]) -> bool {
    let n = pts.len() as f64;
    let (cx, cy) = pts
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.x / n, y + p.y / n));
    let m = pts.iter().fold([0.0; 3], |[a, b, c], p| {
        let (dx, dy) = (p.x - cx, p.y - cy);
        [a + dx * dx, b + dx * dy, c + dy * dy]
    });
    crate::normalize::Similarity::rms_with_flatness(pts.len(), [cx, cy], m)
        .is_none_or(|(_, flat)| flat <= COLLINEAR_FLATNESS)
}

/// Check that valid correspondences can determine a homography at all: at least `needed`
/// distinct pairs ([`Error::TooFewDistinct`]) and neither side all on one line
/// ([`Error::Degenerate`] naming the side). O(N log N); the solvers call it up front where
/// their own cost is larger ([`crate::refine_homography`]) and otherwise only to explain a
/// degenerate result ([`explain_degenerate`]).
pub(crate) fn check_well_posed(src: &[Point2], dst: &[Point2], needed: usize) -> Result<()> {
    let distinct = count_distinct(src, dst);
    if distinct < needed {
        return Err(Error::TooFewDistinct {
            needed,
            distinct,
            given: src.len(),
        });
    }
    for (pts, name) in [(src, "source"), (dst, "destination")] {
        if collinear(pts) {
            return Err(Error::degenerate(format!(
                "all {} {name} points are collinear",
                pts.len()
            )));
        }
    }
    Ok(())
}

/// A solver's [`Error::Degenerate`] replaced by the more specific reason of
/// [`check_well_posed`] (duplicates, a collinear side) when there is one; other errors as
/// they are.
#[cold]
pub(crate) fn explain_degenerate(src: &[Point2], dst: &[Point2], needed: usize, e: Error) -> Error {
    match e {
        Error::Degenerate { .. } => check_well_posed(src, dst, needed).err().unwrap_or(e),
        other => other,
    }
}
