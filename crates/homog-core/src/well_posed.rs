//! Whether correspondences can determine a homography at all: enough distinct pairs and
//! neither side on one line. The solvers call [`check_well_posed`] up front where their own
//! cost is larger, and otherwise [`explain_degenerate`] only to name the cause of a degenerate
//! result.

use crate::error::{Error, Result};
use crate::normalize::Similarity;
use crate::types::Point2;

/// Scatter flatness `λmin/λmax` at or below which a point set counts as exactly collinear
/// (here and in the robust estimator's input check).
pub(crate) const COLLINEAR_FLATNESS: f64 = 1e-18;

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
    Similarity::rms_with_flatness(pts.len(), [cx, cy], m)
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
