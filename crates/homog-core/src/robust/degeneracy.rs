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

/// Distance from the dominant line, in thresholds, beyond which an inlier counts as off it.
pub const OFF_LINE_FACTOR: f64 = 1.0;
/// `σ8/σ1` below which the consensus set is declared degenerate.
pub const CONDITIONING_TOLERANCE: f64 = 1e-6;
/// RMS spread (in thresholds) below which the consensus set is too concentrated.
pub const SPREAD_FACTOR: f64 = 2.0;

/// Total-least-squares line through the points where `keep(i)`: (centroid, unit normal). One
/// branch-free pass of raw moments — the callers' coordinates are Hartley-normalised (centred,
/// unit scale), where raw moments lose nothing.
fn tls_line(u: &[f64], v: &[f64], keep: impl Fn(usize) -> bool) -> Option<([f64; 2], [f64; 2])> {
    let (mut n, mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..u.len() {
        let w = if keep(i) { 1.0 } else { 0.0 };
        let (x, y) = (u[i], v[i]);
        n += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
        syy += w * y * y;
    }
    if n < 2.0 {
        return None;
    }
    let (cx, cy) = (sx / n, sy / n);
    let (cxx, cxy, cyy) = (sxx / n - cx * cx, sxy / n - cx * cy, syy / n - cy * cy);
    // direction of the largest eigenvalue of [[cxx, cxy], [cxy, cyy]]
    let theta = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
    let (dx, dy) = (theta.cos(), theta.sin());
    Some(([cx, cy], [-dy, dx]))
}

/// Masked points farther than `tol` from their dominant line (after one re-fit of the line on
/// the near points).
pub(crate) fn off_line_count(u: &[f64], v: &[f64], mask: &[bool], tol: f64) -> usize {
    let dist = |c: [f64; 2], nrm: [f64; 2], i: usize| {
        ((u[i] - c[0]) * nrm[0] + (v[i] - c[1]) * nrm[1]).abs()
    };
    let Some((c, nrm)) = tls_line(u, v, |i| mask[i]) else {
        return 0;
    };
    let (c, nrm) = tls_line(u, v, |i| mask[i] && dist(c, nrm, i) <= tol).unwrap_or((c, nrm));
    (0..u.len())
        .filter(|&i| mask[i] && dist(c, nrm, i) > tol)
        .count()
}

/// Assess the consensus set: destination points `(u, v)` where `mask` holds, in a frame where
/// the threshold is `threshold` and one pixel is `1/scale`, and the DLT eigenvalues (ascending,
/// σᵢ²) of the set.
pub(crate) fn assess(
    u: &[f64],
    v: &[f64],
    mask: &[bool],
    eigenvalues: &[f64; 9],
    threshold: f64,
    scale: f64,
) -> Result<Degeneracy> {
    let n = mask.iter().filter(|m| **m).count();
    let off = off_line_count(u, v, mask, OFF_LINE_FACTOR * threshold);
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..u.len() {
        if mask[i] {
            cx += u[i];
            cy += v[i];
        }
    }
    let k = n.max(1) as f64;
    let (cx, cy) = (cx / k, cy / k);
    let mut ss = 0.0;
    for i in 0..u.len() {
        if mask[i] {
            ss += (u[i] - cx) * (u[i] - cx) + (v[i] - cy) * (v[i] - cy);
        }
    }
    let spread_n = (ss / k).sqrt();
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
    use super::*;

    #[test]
    fn near_collinear_set_has_off_line_points() {
        let mut u: Vec<f64> = (0..197).map(|i| 5.0 * f64::from(i)).collect();
        let mut v: Vec<f64> = (0..197).map(|i| 2.0 * f64::from(i) + 10.0).collect();
        u.extend([100.0, 600.0, 900.0]);
        v.extend([300.0, 50.0, 700.0]);
        let all = vec![true; 200];
        assert_eq!(off_line_count(&u, &v, &all, 9.0), 3);
        let line_only: Vec<bool> = (0..200).map(|i| i < 197).collect();
        assert_eq!(off_line_count(&u, &v, &line_only, 9.0), 0);
    }
}
