//! Degeneracy of a consensus set (SPEC §2.5): does it fix a homography at all?
//!
//! The eigenvalue ratio of the inliers' scatter is not enough (197 points on a line + 3 off it
//! fix H exactly, yet their ratio is ≈ 0.015). We use two measures together:
//! * the number of inliers **off the dominant line** of the destination inliers (farther than
//!   [`OFF_LINE_FACTOR`]` × threshold`, after one re-fit of the line on its own points): a
//!   homography needs at least two points off any line;
//! * the **conditioning of the normalised DLT**, `σ8/σ1` (and the gap `σ8/σ9`, reported): a
//!   second null direction means the set does not determine H.
//!
//! plus the **spread**: a set whose destination points all sit within a few thresholds of their
//! centroid cannot fix a perspective map away from it.

use super::report::Degeneracy;
use crate::error::{Error, Result};
use crate::types::Point2;

/// Distance from the dominant line, in thresholds, beyond which an inlier counts as off it.
pub const OFF_LINE_FACTOR: f64 = 1.0;
/// `σ8/σ1` below which the consensus set is declared degenerate.
pub const CONDITIONING_TOLERANCE: f64 = 1e-6;
/// RMS spread (in thresholds) below which the consensus set is too concentrated.
pub const SPREAD_FACTOR: f64 = 2.0;

/// Total-least-squares line through the points with weight 1 where `keep` is true:
/// (centroid, unit normal).
fn tls_line(pts: &[Point2], keep: impl Fn(usize) -> bool) -> Option<(Point2, [f64; 2])> {
    let (mut n, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (i, p) in pts.iter().enumerate() {
        if keep(i) {
            n += 1.0;
            cx += p.x;
            cy += p.y;
        }
    }
    if n < 2.0 {
        return None;
    }
    let (cx, cy) = (cx / n, cy / n);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (i, p) in pts.iter().enumerate() {
        if keep(i) {
            let (dx, dy) = (p.x - cx, p.y - cy);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
    }
    // direction of the largest eigenvalue of [[sxx, sxy], [sxy, syy]]
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (dx, dy) = (theta.cos(), theta.sin());
    Some((Point2::new(cx, cy), [-dy, dx]))
}

/// Inliers farther than `tol` from the dominant line of `pts` (after one re-fit on the near
/// points).
pub(crate) fn off_line_count(pts: &[Point2], tol: f64) -> usize {
    let dist =
        |c: Point2, nrm: [f64; 2], p: &Point2| ((p.x - c.x) * nrm[0] + (p.y - c.y) * nrm[1]).abs();
    let Some((c, nrm)) = tls_line(pts, |_| true) else {
        return 0;
    };
    let (c, nrm) = tls_line(pts, |i| dist(c, nrm, &pts[i]) <= tol).unwrap_or((c, nrm));
    pts.iter().filter(|p| dist(c, nrm, p) > tol).count()
}

/// Whether every point lies on one line to within `rel` of the set's extent (exactly
/// collinear input, detected before the loop).
pub(crate) fn all_collinear(pts: &[Point2], rel: f64) -> bool {
    let Some((c, nrm)) = tls_line(pts, |_| true) else {
        return true;
    };
    let extent = pts.iter().map(|p| (p - c).norm()).fold(0.0f64, f64::max);
    pts.iter()
        .all(|p| ((p.x - c.x) * nrm[0] + (p.y - c.y) * nrm[1]).abs() <= rel * extent)
}

/// Assess the destination inliers and the DLT eigenvalues (ascending, σᵢ²) of the consensus set.
pub(crate) fn assess(
    dst_inliers: &[Point2],
    eigenvalues: &[f64; 9],
    threshold: f64,
) -> Result<Degeneracy> {
    let n = dst_inliers.len();
    let off = off_line_count(dst_inliers, OFF_LINE_FACTOR * threshold);
    let c = dst_inliers
        .iter()
        .fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords)
        / n.max(1) as f64;
    let spread = (dst_inliers
        .iter()
        .map(|p| (p.coords - c).norm_squared())
        .sum::<f64>()
        / n.max(1) as f64)
        .sqrt();
    let (s1, s8, s9) = (
        eigenvalues[8].sqrt(),
        eigenvalues[1].sqrt(),
        eigenvalues[0].sqrt(),
    );
    let conditioning = if s1 > 0.0 { s8 / s1 } else { 0.0 };
    let singular_gap = if s9 > 0.0 { s8 / s9 } else { f64::INFINITY };
    let diag = Degeneracy {
        off_line_inliers: off,
        conditioning,
        singular_gap,
        spread,
    };
    if off < 2 {
        return Err(Error::degenerate(format!(
            "the consensus set is (nearly) collinear: {off} of its {n} inliers lie off the dominant line \
             (a homography needs at least 2)"
        )));
    }
    if spread < SPREAD_FACTOR * threshold {
        return Err(Error::degenerate(format!(
            "the consensus set is too concentrated: its {n} inliers lie within {spread:.3} px (RMS) of their centroid"
        )));
    }
    if !(conditioning >= CONDITIONING_TOLERANCE) {
        return Err(Error::degenerate(format!(
            "the consensus set does not determine a homography (DLT conditioning σ8/σ1 = {conditioning:.2e})"
        )));
    }
    Ok(diag)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_collinear_set_has_off_line_points() {
        let mut pts: Vec<Point2> = (0..197)
            .map(|i| Point2::new(5.0 * i as f64, 2.0 * i as f64 + 10.0))
            .collect();
        pts.extend([
            Point2::new(100.0, 300.0),
            Point2::new(600.0, 50.0),
            Point2::new(900.0, 700.0),
        ]);
        assert_eq!(off_line_count(&pts, 9.0), 3);
        assert!(!all_collinear(&pts, 1e-9));
        assert!(all_collinear(&pts[..197], 1e-9));
    }
}
