//! Degeneracy of a consensus set: does it fix a homography at all?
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

use super::inliers::{line_sums, Inliers};
use super::kernel::Isa;
use super::report::Degeneracy;
use crate::error::{Error, Result};

/// Distance from the dominant line, in thresholds, beyond which an inlier counts as off it.
pub const OFF_LINE_FACTOR: f64 = 1.0;
/// `σ8/σ1` below which the consensus set is declared degenerate.
pub const CONDITIONING_TOLERANCE: f64 = 1e-6;
/// RMS spread (in thresholds) below which the consensus set is too concentrated.
pub const SPREAD_FACTOR: f64 = 2.0;

/// Centroid, unit normal of the total-least-squares line, and the scatter's eigenvalues
/// `(λmin, λmax)` (per point) from the sums `(n, Σu, Σv, Σu², Σuv, Σv²)`. The callers'
/// coordinates are Hartley-normalised (centred, unit scale), where raw moments lose nothing.
fn tls_line(s: &[f64; 6]) -> Option<([f64; 2], [f64; 2], f64, f64)> {
    let n = s[0];
    if n < 2.0 {
        return None;
    }
    let (cx, cy) = (s[1] / n, s[2] / n);
    let (cxx, cxy, cyy) = (s[3] / n - cx * cx, s[4] / n - cx * cy, s[5] / n - cy * cy);
    // direction of the largest eigenvalue of [[cxx, cxy], [cxy, cyy]]
    let half_tr = 0.5 * (cxx + cyy);
    let r = (0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy).sqrt();
    let lmax = half_tr + r;
    // The line's direction is the eigenvector of λmax, from the better-conditioned of the two
    // rows of (C − λmax·I) (no trigonometry); any direction when the scatter is isotropic.
    let (dx, dy) = if cxx >= cyy {
        (lmax - cyy, cxy)
    } else {
        (cxy, lmax - cxx)
    };
    let len = (dx * dx + dy * dy).sqrt(); // no overflow: normalised coordinates
    let (dx, dy) = if len > 0.0 {
        (dx / len, dy / len)
    } else {
        (1.0, 0.0)
    };
    Some(([cx, cy], [-dy, dx], (half_tr - r).max(0.0), lmax))
}

/// A line fit of the inliers' destination points: centroid, unit normal, and the scatter's
/// eigenvalues (λmin, λmax) per point. The first fit is one pass, shared by both checks below.
type Line = ([f64; 2], [f64; 2], f64, f64);

/// The inliers' total-least-squares line (one pass).
fn dominant_line(isa: Isa, inl: &Inliers) -> Option<Line> {
    tls_line(&line_sums(isa, inl, None).0)
}

/// Inliers farther than `tol` from their dominant line `first`, after one re-fit of the line
/// on the points near it: two more vectorised passes.
fn off_line_count_from(isa: Isa, inl: &Inliers, first: &Line, tol: f64) -> usize {
    let (c, nrm) = (first.0, first.1);
    let (c, nrm) =
        tls_line(&line_sums(isa, inl, Some((c, nrm, tol))).0).map_or((c, nrm), |(c, n, ..)| (c, n));
    line_sums(isa, inl, Some((c, nrm, tol))).1
}

/// Inliers farther than `tol` from their dominant line (after one re-fit of the line on the
/// near points). Three vectorised passes over the inliers.
#[cfg(test)]
fn off_line_count(isa: Isa, inl: &Inliers, tol: f64) -> usize {
    dominant_line(isa, inl).map_or(0, |l| off_line_count_from(isa, inl, &l, tol))
}

/// Whether at least two inliers lie farther than `tol` from the dominant line — the loop's
/// test of every new best. One pass decides most sets: if at most one point were beyond `tol`
/// of some line, the scatter's mean squared distance to that line, hence its `λmin`, would be
/// at most `((m − 1)·tol² + (diameter + tol)²) / m` (`diameter` bounds every point's distance
/// from a line passing within `tol` of the others). Only flatter sets pay the exact count.
pub(crate) fn has_off_line_pair(isa: Isa, inl: &Inliers, tol: f64, diameter: f64) -> bool {
    let m = inl.len as f64;
    let Some(first) = dominant_line(isa, inl) else {
        return false;
    };
    if first.2 * m > (m - 1.0) * tol * tol + (diameter + tol) * (diameter + tol) {
        return true;
    }
    off_line_count_from(isa, inl, &first, tol) >= 2
}

/// Assess the consensus set: its inliers' destination points, in a frame where the threshold
/// is `threshold` and one pixel is `1/scale`, and the set's DLT eigenvalues σ9², σ8², σ1².
pub(crate) fn assess(
    isa: Isa,
    inl: &Inliers,
    spectrum: &[f64; 3],
    threshold: f64,
    scale: f64,
) -> Result<Degeneracy> {
    let n = inl.len;
    let first = dominant_line(isa, inl);
    let off = first.as_ref().map_or(0, |l| {
        off_line_count_from(isa, inl, l, OFF_LINE_FACTOR * threshold)
    });
    // RMS distance to the centroid: √(trace of the scatter)
    let spread_n = first.map_or(0.0, |(_, _, lmin, lmax)| (lmin + lmax).sqrt());
    let (s1, s8, s9) = (spectrum[2].sqrt(), spectrum[1].sqrt(), spectrum[0].sqrt());
    let conditioning = if s1 > 0.0 { s8 / s1 } else { 0.0 };
    let singular_gap = if s9 > 0.0 { s8 / s9 } else { f64::INFINITY };
    let diag = Degeneracy {
        off_line_inliers: off,
        conditioning,
        singular_gap,
        spread: spread_n / scale,
    };
    if off < 2 {
        return Err(Error::degenerate(format!(
            "the consensus set is (nearly) collinear: {off} of its {n} inliers lie off the dominant line \
             (a homography needs at least 2)"
        )));
    }
    if spread_n < SPREAD_FACTOR * threshold {
        return Err(Error::degenerate(format!(
            "the consensus set is too concentrated: its {n} inliers lie within {:.3} px (RMS) of their centroid",
            diag.spread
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
    use super::super::kernel::SoaData;
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn near_collinear_set_has_off_line_points() {
        let mut u: Vec<f64> = (0..197).map(|i| 5.0 * f64::from(i)).collect();
        let mut v: Vec<f64> = (0..197).map(|i| 2.0 * f64::from(i) + 10.0).collect();
        u.extend([100.0, 600.0, 900.0]);
        v.extend([300.0, 50.0, 700.0]);
        let d = SoaData {
            x: u.clone(),
            y: v.clone(),
            u,
            v,
        };
        let s = MsacScorer { threshold_sq: 1.0 };
        let mut inl = Inliers::default();
        let isa = Isa::detect();
        inl.gather(isa, &d, &vec![0.0; 200], s);
        assert_eq!(off_line_count(isa, &inl, 9.0), 3);
        assert!(has_off_line_pair(isa, &inl, 9.0, 2000.0));
        let line_only: Vec<f64> = (0..200).map(|i| if i < 197 { 0.0 } else { 2.0 }).collect();
        inl.gather(isa, &d, &line_only, s);
        assert_eq!(off_line_count(isa, &inl, 9.0), 0);
        assert!(!has_off_line_pair(isa, &inl, 9.0, 2000.0));
        // one point off the line is not enough, however far
        let one_off: Vec<f64> = (0..200).map(|i| if i < 198 { 0.0 } else { 2.0 }).collect();
        inl.gather(isa, &d, &one_off, s);
        assert!(!has_off_line_pair(isa, &inl, 9.0, 2000.0));
    }
}
