//! Hartley-normalised direct linear transform for N ≥ 4 correspondences, optionally weighted
//! (Hartley & Zisserman, *Multiple View Geometry*, 2nd ed., Algorithm 4.2).
//!
//! Each correspondence contributes two rows of the 2N×9 design matrix `A`; H is the right
//! singular vector of `A`'s smallest singular value, computed on Hartley-normalised points and
//! de-normalised. Two back ends give the same answer:
//! * **nalgebra** — SVD of the (padded) design matrix, for small N;
//! * **faer** — blocked Householder QR of `A` in row chunks (memory bounded, `O(N)`), then the
//!   SVD of the 9×9 triangular factor, for large N.
//!
//! [`DltBackend::Auto`] switches at [`DLT_FAER_MIN_POINTS`] (chosen from `cargo bench --bench
//! solvers`, see the README). Never squares the condition number (no normal equations).

use nalgebra::{DMatrix, Matrix3, SMatrix};

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::types::{check_per_point, validate_correspondences, Point2};

/// From this many correspondences on, [`DltBackend::Auto`] uses the faer path.
pub const DLT_FAER_MIN_POINTS: usize = 64;

/// Rows per faer QR block in the large-N path.
const FAER_BLOCK_ROWS: usize = 4096;

/// `σ8 / σ1` of the normalised design matrix below which the null space is more than one
/// dimensional: the points do not determine a homography.
pub const DLT_RANK_TOLERANCE: f64 = 1e-8;

/// Which linear-algebra back end the DLT uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DltBackend {
    /// nalgebra below [`DLT_FAER_MIN_POINTS`] correspondences, faer from there on.
    #[default]
    Auto,
    /// Always the nalgebra SVD of the design matrix.
    Nalgebra,
    /// Always the faer blocked QR.
    Faer,
}

/// Normalised DLT (see the module docs). `weights`, when given, are per-correspondence,
/// non-negative, and scale each correspondence's rows by `√w`.
///
/// Errors: input errors, and [`Error::Degenerate`] when the points do not fix a homography
/// (collinear, coincident, fewer than 4 with positive weight).
///
/// ```
/// use homog_core::{homography_dlt, Homography, Point2};
/// let h = Homography::from_rows([[1.1, 0.05, 3.0], [-0.02, 0.95, 7.0], [1e-4, 2e-4, 1.0]]).unwrap();
/// let src: Vec<Point2> = (0..20).map(|i| Point2::new((i * 37 % 100) as f64, (i * 61 % 90) as f64)).collect();
/// let dst: Vec<Point2> = src.iter().map(|p| h.map(*p)).collect();
/// let est = homography_dlt(&src, &dst, None).unwrap();
/// assert!((est.matrix() - h.matrix()).norm() < 1e-9);
/// let line: Vec<Point2> = (0..20).map(|i| Point2::new(i as f64, 2.0 * i as f64)).collect();
/// assert!(homography_dlt(&line, &dst, None).is_err());
/// ```
pub fn homography_dlt(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
) -> Result<Homography> {
    homography_dlt_with(src, dst, weights, DltBackend::Auto)
}

/// [`homography_dlt`] with an explicit back end (for benchmarks and cross-checks).
///
/// ```
/// use homog_core::{homography_dlt_with, DltBackend, Point2};
/// let src = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0), Point2::new(0.5, 0.2)];
/// let dst: Vec<Point2> = src.iter().map(|p| Point2::new(2.0 * p.x + 1.0, p.y - 3.0)).collect();
/// let a = homography_dlt_with(&src, &dst, None, DltBackend::Nalgebra).unwrap();
/// let b = homography_dlt_with(&src, &dst, None, DltBackend::Faer).unwrap();
/// assert!((a.matrix() - b.matrix()).norm() < 1e-12);
/// ```
pub fn homography_dlt_with(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
    backend: DltBackend,
) -> Result<Homography> {
    dlt_diagnostics(src, dst, weights, backend)
        .map(|r| r.0)
        .map_err(|e| crate::well_posed::explain_degenerate(src, dst, 4, e))
}

/// The DLT with its singular values (descending, of the normalised design matrix).
pub(crate) fn dlt_diagnostics(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
    backend: DltBackend,
) -> Result<(Homography, [f64; 9])> {
    validate_correspondences(src, dst, 4)?;
    if let Some(w) = weights {
        check_per_point(w, src.len(), "weights", true)?;
        let positive = w.iter().filter(|v| **v > 0.0).count();
        if positive < 4 {
            return Err(Error::InvalidOption {
                name: "weights",
                reason: format!(
                    "only {positive} of {} weights are positive; at least 4 are needed",
                    w.len()
                ),
            });
        }
    }
    let ts = Similarity::hartley(src, weights)
        .ok_or_else(|| Error::degenerate("all source points coincide"))?;
    let td = Similarity::hartley(dst, weights)
        .ok_or_else(|| Error::degenerate("all destination points coincide"))?;
    let use_faer = match backend {
        DltBackend::Auto => src.len() >= DLT_FAER_MIN_POINTS,
        DltBackend::Nalgebra => false,
        DltBackend::Faer => true,
    };
    let (hn, sv) = if use_faer {
        solve_faer(src, dst, weights, &ts, &td)
    } else {
        solve_nalgebra(src, dst, weights, &ts, &td)
    }?;
    if !(sv[7] > DLT_RANK_TOLERANCE * sv[0]) {
        return Err(Error::degenerate(format!(
            "the points do not determine a homography (nearly collinear or coincident: σ8/σ1 = {:.2e})",
            sv[7] / sv[0]
        )));
    }
    // singularity judged on the normalised H, independent of the data's units and offsets
    crate::homography::check_matrix(&hn)?;
    let h = td.inverse_matrix() * hn * ts.matrix();
    Ok((Homography::from_matrix(h)?, sv))
}

#[inline]
fn rows(s: Point2, d: Point2, sw: f64) -> [[f64; 9]; 2] {
    let (x, y, u, v) = (s.x, s.y, d.x, d.y);
    [
        [
            0.0,
            0.0,
            0.0,
            -x * sw,
            -y * sw,
            -sw,
            v * x * sw,
            v * y * sw,
            v * sw,
        ],
        [
            x * sw,
            y * sw,
            sw,
            0.0,
            0.0,
            0.0,
            -u * x * sw,
            -u * y * sw,
            -u * sw,
        ],
    ]
}

fn fill_rows(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
    ts: &Similarity,
    td: &Similarity,
    range: std::ops::Range<usize>,
    mut put: impl FnMut(usize, &[f64; 9]),
) {
    for (k, i) in range.enumerate() {
        let sw = weights.map_or(1.0, |w| w[i].sqrt());
        let r = rows(ts.apply(src[i]), td.apply(dst[i]), sw);
        put(2 * k, &r[0]);
        put(2 * k + 1, &r[1]);
    }
}

/// Smallest right singular vector and the singular values (descending) of a matrix with 9
/// columns, via nalgebra's SVD.
fn null_vector(a: DMatrix<f64>) -> Result<(Matrix3<f64>, [f64; 9])> {
    let svd = a
        .try_svd(false, true, f64::EPSILON, 0)
        .ok_or(Error::Numerical { stage: "DLT SVD" })?;
    let vt = svd.v_t.ok_or(Error::Numerical { stage: "DLT SVD" })?;
    let mut idx: Vec<usize> = (0..svd.singular_values.len()).collect();
    idx.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let mut sv = [0.0; 9];
    for (k, &i) in idx.iter().take(9).enumerate() {
        sv[k] = svd.singular_values[i];
    }
    let last = idx[8];
    let h = Matrix3::from_fn(|r, c| vt[(last, 3 * r + c)]);
    if h.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical { stage: "DLT SVD" });
    }
    Ok((h, sv))
}

fn solve_nalgebra(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
    ts: &Similarity,
    td: &Similarity,
) -> Result<(Matrix3<f64>, [f64; 9])> {
    let n = src.len();
    // Pad to at least 9 rows so the SVD returns the full right basis.
    let mut a = DMatrix::<f64>::zeros((2 * n).max(9), 9);
    fill_rows(src, dst, weights, ts, td, 0..n, |r, row| {
        for (c, v) in row.iter().enumerate() {
            a[(r, c)] = *v;
        }
    });
    null_vector(a)
}

fn solve_faer(
    src: &[Point2],
    dst: &[Point2],
    weights: Option<&[f64]>,
    ts: &Similarity,
    td: &Similarity,
) -> Result<(Matrix3<f64>, [f64; 9])> {
    let n = src.len();
    let block = FAER_BLOCK_ROWS / 2;
    // R accumulated so far (9×9, upper triangular), stacked on top of each new block.
    let mut r = SMatrix::<f64, 9, 9>::zeros();
    let mut start = 0;
    while start < n {
        let end = (start + block).min(n);
        let m = 9 + 2 * (end - start);
        let mut a = faer::Mat::<f64>::zeros(m, 9);
        for i in 0..9 {
            for j in i..9 {
                a[(i, j)] = r[(i, j)];
            }
        }
        fill_rows(src, dst, weights, ts, td, start..end, |row, vals| {
            for (c, v) in vals.iter().enumerate() {
                a[(9 + row, c)] = *v;
            }
        });
        let qr = a.qr();
        let rr = qr.thin_R();
        r = SMatrix::<f64, 9, 9>::from_fn(|i, j| if j >= i { rr[(i, j)] } else { 0.0 });
        start = end;
    }
    null_vector(DMatrix::from_fn(9, 9, |i, j| r[(i, j)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> (Vec<Point2>, Vec<Point2>) {
        let h = Homography::from_rows([[0.9, 0.1, 20.0], [-0.05, 1.1, 5.0], [2e-4, -1e-4, 1.0]])
            .unwrap();
        let src: Vec<Point2> = (0..n)
            .map(|i| {
                Point2::new(
                    (i * 7919 % 1280) as f64,
                    ((i * i * 31 + 7 * i + 3) % 720) as f64,
                )
            })
            .collect();
        let dst = src.iter().map(|p| h.map(*p)).collect();
        (src, dst)
    }

    #[test]
    fn backends_agree_across_block_boundaries() {
        for n in [4, 5, 9, 63, 64, 2047, 2048, 2049, 5000] {
            let (s, d) = grid(n);
            let a = homography_dlt_with(&s, &d, None, DltBackend::Nalgebra).unwrap();
            let b = homography_dlt_with(&s, &d, None, DltBackend::Faer).unwrap();
            assert!((a.matrix() - b.matrix()).norm() < 1e-9, "n = {n}");
        }
    }

    #[test]
    fn zero_weights_leave_too_few() {
        let (s, d) = grid(6);
        let w = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
        assert_eq!(
            homography_dlt(&s, &d, Some(&w)),
            Err(Error::InvalidOption {
                name: "weights",
                reason: "only 3 of 6 weights are positive; at least 4 are needed".into()
            })
        );
    }
}
