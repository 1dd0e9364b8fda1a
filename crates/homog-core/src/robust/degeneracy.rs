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
//!
//! Here too: the three eigenvalues of the DLT normal matrix the conditioning reads
//! ([`spectrum`]), and the vectorised line sums over the inliers.

use nalgebra::SymmetricEigen;

use super::inliers::{Inliers, PAD};
use super::isa::Isa;
use super::linalg::{block_solve, dot9, inverse_steps, matvec9, solver_of, unit9, INVERSE_STEPS};
use super::report::Degeneracy;
use crate::error::{Error, Result};
use crate::types::Matrix9;

/// Distance from the dominant line, in thresholds, beyond which an inlier counts as off it.
pub const OFF_LINE_FACTOR: f64 = 1.0;
/// `σ8/σ1` below which the consensus set is declared degenerate.
pub const CONDITIONING_TOLERANCE: f64 = 1e-6;
/// RMS spread (in thresholds) below which the consensus set is too concentrated.
pub const SPREAD_FACTOR: f64 = 2.0;

/// A line fit of the inliers' destination points.
#[derive(Debug, Clone, Copy)]
struct Line {
    /// The points' centroid (on the line).
    centre: [f64; 2],
    /// Unit normal of the line.
    normal: [f64; 2],
    /// The scatter's smallest eigenvalue per point: the mean squared distance to the line.
    lambda_min: f64,
    /// The scatter's largest eigenvalue per point.
    lambda_max: f64,
}

/// The points within `tol` of the line through `centre` with unit normal `normal`.
#[derive(Debug, Clone, Copy)]
struct Band {
    centre: [f64; 2],
    normal: [f64; 2],
    tol: f64,
}

/// The total-least-squares [`Line`] from the sums `(n, Σu, Σv, Σu², Σuv, Σv²)`. The callers'
/// coordinates are Hartley-normalised (centred, unit scale), where raw moments lose nothing.
fn tls_line(s: &[f64; 6]) -> Option<Line> {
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
    Some(Line {
        centre: [cx, cy],
        normal: [-dy, dx],
        lambda_min: (half_tr - r).max(0.0),
        lambda_max: lmax,
    })
}

/// The inliers' total-least-squares line (one pass; the first fit, shared by both checks
/// below).
fn dominant_line(isa: Isa, inl: &Inliers) -> Option<Line> {
    tls_line(&line_sums(isa, inl, None).0)
}

/// Inliers farther than `tol` from their dominant line `first`, after one re-fit of the line
/// on the points near it: two more vectorised passes.
fn off_line_count_from(isa: Isa, inl: &Inliers, first: &Line, tol: f64) -> usize {
    let band = |l: &Line| Band {
        centre: l.centre,
        normal: l.normal,
        tol,
    };
    let refit = tls_line(&line_sums(isa, inl, Some(band(first))).0).unwrap_or(*first);
    line_sums(isa, inl, Some(band(&refit))).1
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
    if first.lambda_min * m > (m - 1.0) * tol * tol + (diameter + tol) * (diameter + tol) {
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
    let spread_n = first.map_or(0.0, |l| (l.lambda_min + l.lambda_max).sqrt());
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

/// The three eigenvalues of a normal matrix the degeneracy verdict reads — the smallest, the
/// second smallest and the largest (σ9², σ8², σ1² of the design matrix), clamped at 0 — from
/// one block solver ([`BlockSolver`]): inverse iteration from `warm` (an estimate
/// of the smallest eigenvector: the model) gives the smallest; inverse iteration kept
/// orthogonal to it, the second smallest; power iteration, interleaved with it (independent
/// chains overlap in the pipeline), the largest. Falls back to nalgebra's full decomposition
/// when the factorisation fails. The smallest is exact to rounding (the model is its
/// eigenvector); the other two are Rayleigh quotients, within ~1 % of the true values even
/// when their neighbours are as close as 80–90 % of them. Compact on purpose (a dense 9×9
/// factor and inverse, unrolled, were 15 KB of code run once per estimate: cold in the
/// instruction cache when another library ran in between).
pub(crate) fn spectrum(isa: Isa, m: &Matrix9, warm: &[f64; 9]) -> [f64; 3] {
    spectrum_by_iteration(isa, m, warm).unwrap_or_else(|| full_spectrum(m))
}

/// Steps of the inverse iteration for the second smallest eigenvalue (solves with the factor)
/// and of the power iteration for the largest (products with the matrix).
const SPECTRUM_STEPS: [usize; 2] = [12, 20];

/// See [`spectrum`]; `None` when a factorisation fails or a vector vanishes.
fn spectrum_by_iteration(isa: Isa, m: &Matrix9, warm: &[f64; 9]) -> Option<[f64; 3]> {
    let rows: [[f64; 9]; 9] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
    let l = solver_of(isa, m)?;
    let h = inverse_steps(isa, &l, *warm, INVERSE_STEPS)?;
    let orthogonal = |x: &mut [f64; 9]| {
        let c = dot9(x, &h);
        for (v, hv) in x.iter_mut().zip(&h) {
            *v -= c * hv;
        }
    };
    let mut x8: [f64; 9] = std::array::from_fn(|i| 1.0 + 0.1 * i as f64);
    let mut x1 = [1.0f64; 9];
    for step in 0..SPECTRUM_STEPS[1] {
        if step < SPECTRUM_STEPS[0] {
            orthogonal(&mut x8);
            x8 = block_solve(isa, &l, &x8);
        }
        x1 = matvec9(isa, &rows, &x1);
        // normalised every 4 steps (no overflow: M's eigenvalues are within 1e±13 of its trace)
        if step % 4 == 3 {
            unit9(&mut x8)?;
            unit9(&mut x1)?;
        }
    }
    orthogonal(&mut x8);
    let rayleigh = |x: &[f64; 9]| (dot9(x, &matvec9(isa, &rows, x)) / dot9(x, x)).max(0.0);
    Some([rayleigh(&h), rayleigh(&x8), rayleigh(&x1)])
}

/// [`spectrum`] by the full decomposition (the fallback: cold, out of line).
#[cold]
#[inline(never)]
fn full_spectrum(m: &Matrix9) -> [f64; 3] {
    let eig = SymmetricEigen::new(*m);
    let mut e: [f64; 9] = std::array::from_fn(|i| eig.eigenvalues[i].max(0.0));
    e.sort_by(f64::total_cmp);
    [e[0], e[1], e[8]]
}

/// Sums `(n, Σu, Σv, Σu², Σuv, Σv²)` over the inliers' destination points — all of them, or,
/// with a `band`, those within it — and the number outside the band. The columns are the
/// padded inlier arrays `u, v, w` (a multiple of `PAD` long; padding has weight 0).
fn line_sums_portable([u, v, w]: [&[f64]; 3], band: Option<Band>) -> ([f64; 6], usize) {
    let (c, nrm, tol) = band.map_or(([0.0; 2], [0.0; 2], f64::INFINITY), |b| {
        (b.centre, b.normal, b.tol)
    });
    let mut acc = [[0.0f64; PAD]; 6];
    let mut far = [0.0f64; PAD];
    for ((uc, vc), wc) in u
        .chunks_exact(PAD)
        .zip(v.chunks_exact(PAD))
        .zip(w.chunks_exact(PAD))
    {
        for l in 0..PAD {
            let (uj, vj) = (uc[l], vc[l]);
            let dist = ((uj - c[0]) * nrm[0] + (vj - c[1]) * nrm[1]).abs();
            // padding rows (weight 0) count nowhere
            let valid = if wc[l] > 0.0 { 1.0 } else { 0.0 };
            let k = if dist <= tol { valid } else { 0.0 };
            far[l] += valid - k;
            let t = [k, k * uj, k * vj, k * uj * uj, k * uj * vj, k * vj * vj];
            for e in 0..6 {
                acc[e][l] += t[e];
            }
        }
    }
    (
        std::array::from_fn(|e| acc[e].iter().sum()),
        far.iter().sum::<f64>() as usize,
    )
}

/// The line sums of the inliers (see [`line_sums_portable`]).
fn line_sums(isa: Isa, s: &Inliers, band: Option<Band>) -> ([f64; 6], usize) {
    let [_, _, u, v, w] = s.padded_columns();
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
        // detecting AVX2 and FMA.
        #[allow(unsafe_code)]
        Isa::Avx2Fma(_) => unsafe { line_sums_avx2([u, v, w], band) },
        _ => line_sums_portable([u, v, w], band),
    }
}

/// [`line_sums_portable`] with AVX2 + FMA intrinsics.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn line_sums_avx2([u, v, w]: [&[f64]; 3], band: Option<Band>) -> ([f64; 6], usize) {
    use super::isa::avx2::{hsum, load};
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_cmp_pd, _mm256_fmadd_pd,
        _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_sub_pd, _CMP_LE_OQ, _CMP_LT_OQ,
    };
    let n = u.len();
    debug_assert!(n.is_multiple_of(PAD) && v.len() == n && w.len() == n);
    // every column `n` long and the loop bound `j + 4 ≤ n`: the loads' bounds checks fold
    let (v, w) = (&v[..n], &w[..n]);
    let (c, nrm, tol) = band.map_or(([0.0; 2], [0.0; 2], f64::INFINITY), |b| {
        (b.centre, b.normal, b.tol)
    });
    let (c0, c1, n0, n1) = (
        _mm256_set1_pd(c[0]),
        _mm256_set1_pd(c[1]),
        _mm256_set1_pd(nrm[0]),
        _mm256_set1_pd(nrm[1]),
    );
    let tolv = _mm256_set1_pd(tol);
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let sign = _mm256_set1_pd(-0.0);
    let mut a = [_mm256_setzero_pd(); 6];
    let mut far = _mm256_setzero_pd();
    let mut j = 0;
    while j + 4 <= n {
        let (uj, vj) = (load(u, j), load(v, j));
        let valid = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(zero, load(w, j)), one);
        let dist = _mm256_fmadd_pd(
            _mm256_sub_pd(uj, c0),
            n0,
            _mm256_mul_pd(_mm256_sub_pd(vj, c1), n1),
        );
        let dist = _mm256_andnot_pd(sign, dist);
        let k = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(dist, tolv), valid);
        far = _mm256_add_pd(far, _mm256_sub_pd(valid, k));
        let ku = _mm256_mul_pd(k, uj);
        let kv = _mm256_mul_pd(k, vj);
        a[0] = _mm256_add_pd(a[0], k);
        a[1] = _mm256_add_pd(a[1], ku);
        a[2] = _mm256_add_pd(a[2], kv);
        a[3] = _mm256_fmadd_pd(ku, uj, a[3]);
        a[4] = _mm256_fmadd_pd(ku, vj, a[4]);
        a[5] = _mm256_fmadd_pd(kv, vj, a[5]);
        j += 4;
    }
    (std::array::from_fn(|e| hsum(a[e])), hsum(far) as usize)
}

#[cfg(test)]
mod tests {
    use super::super::kernel::SoaData;
    use super::super::local_opt::{normal_matrix, refit};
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
        inl.compact(isa, &d, &vec![0.0; 200], s);
        assert_eq!(off_line_count(isa, &inl, 9.0), 3);
        assert!(has_off_line_pair(isa, &inl, 9.0, 2000.0));
        let line_only: Vec<f64> = (0..200).map(|i| if i < 197 { 0.0 } else { 2.0 }).collect();
        inl.compact(isa, &d, &line_only, s);
        assert_eq!(off_line_count(isa, &inl, 9.0), 0);
        assert!(!has_off_line_pair(isa, &inl, 9.0, 2000.0));
        // one point off the line is not enough, however far
        let one_off: Vec<f64> = (0..200).map(|i| if i < 198 { 0.0 } else { 2.0 }).collect();
        inl.compact(isa, &d, &one_off, s);
        assert!(!has_off_line_pair(isa, &inl, 9.0, 2000.0));
    }

    #[test]
    fn spectrum_matches_the_full_decomposition() {
        let n = 300;
        let d = SoaData {
            x: (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect(),
            y: (0..n).map(|i| (f64::from(i) * 0.11).cos()).collect(),
            u: (0..n)
                .map(|i| (f64::from(i) * 0.37).sin() * 1.1 + 0.01 * (f64::from(i)).sin())
                .collect(),
            v: (0..n).map(|i| (f64::from(i) * 0.11).cos() * 0.9).collect(),
        };
        let mut inl = Inliers::default();
        let isa = Isa::detect();
        inl.compact(
            isa,
            &d,
            &vec![0.0; n as usize],
            MsacScorer { threshold_sq: 1.0 },
        );
        let m = normal_matrix(isa, &inl);
        let r = refit(isa, &inl, &[1.1, 0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]).unwrap();
        let eig = SymmetricEigen::new(m);
        let mut e: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        for isa in [Isa::Baseline, isa] {
            let s = spectrum(isa, &m, &r.h);
            assert!(
                (s[0] - e[0]).abs() <= 1e-9 * e[0],
                "{isa:?}: {s:?} vs {e:?}"
            );
            for (got, want) in s[1..].iter().zip([e[1], e[8]]) {
                assert!((got - want).abs() <= 0.01 * want, "{isa:?}: {s:?} vs {e:?}");
            }
        }
    }

    #[test]
    fn both_line_sum_kernels_agree() {
        let n = 16 * 4 * 3 + 3;
        let d = SoaData {
            x: (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect(),
            y: (0..n).map(|i| (f64::from(i) * 0.11).cos()).collect(),
            u: (0..n).map(|i| (f64::from(i) * 0.23).sin() * 1.1).collect(),
            v: (0..n).map(|i| (f64::from(i) * 0.05).cos() * 0.9).collect(),
        };
        let r2: Vec<f64> = (0..n as usize)
            .map(|i| {
                if (i / 4 / 3) & (1 << (i % 4)) != 0 {
                    0.25
                } else {
                    4.0
                }
            })
            .collect();
        let mut inl = Inliers::default();
        inl.compact(Isa::detect(), &d, &r2, MsacScorer { threshold_sq: 1.0 });
        // all points: the count and Σu over the inliers
        let (all, far) = line_sums(Isa::Baseline, &inl, None);
        assert_eq!((all[0], far), (inl.len as f64, 0));
        let su: f64 = inl.u[..inl.len].iter().sum();
        assert!((all[1] - su).abs() < 1e-12 * su.abs().max(1.0));
        let band = Some(Band {
            centre: [0.1, 0.2],
            normal: [0.6, 0.8],
            tol: 0.3,
        });
        let (la, fa) = line_sums(Isa::Baseline, &inl, band);
        let (lb, fb) = line_sums(Isa::detect(), &inl, band);
        assert_eq!(fa, fb);
        assert!(fa > 0 && la[0] > 0.0, "the band splits the set");
        for e in 0..6 {
            assert!((la[e] - lb[e]).abs() < 1e-12 * (1.0 + la[e].abs()));
        }
    }
}
