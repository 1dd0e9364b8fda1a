//! Local optimisation and polish: a weighted DLT refit on the current inlier set, through the
//! 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` of the (globally Hartley-normalised) design rows (built from
//! four moment sums by the kernel) and its smallest eigenvector — by inverse iteration from the
//! current model, or nalgebra's `SymmetricEigen` when the eigenvalues are wanted (the degeneracy
//! verdict). Used on every new best (LO-RANSAC, Chum, Matas & Kittler 2003) and, iterated until
//! the inlier set stops changing, as the final polish.

use nalgebra::{SMatrix, SymmetricEigen};

use super::kernel::{moments, residuals, Isa, SoaData};
use super::scorer::Scorer;

/// How many refits one LO run may chain while each improves the cost.
pub const LO_MAX_STEPS: usize = 3;
/// Rounds of the final polish (refit until the inlier set is unchanged, at most this many).
pub const POLISH_MAX_ROUNDS: usize = 4;

/// A weighted refit and its eigenvalues (ascending), or `None` with fewer than 4 weighted
/// points or a non-finite result.
pub(crate) struct Refit {
    pub h: [f64; 9],
    /// Eigenvalues of the normal matrix, ascending (σᵢ² of the design matrix).
    pub eigenvalues: [f64; 9],
}

/// Refit on the points whose weight (from the scorer, at squared residual `r2[i]`) is positive.
/// Returns the refit and the inlier mask it was fitted on is written to `mask`.
pub(crate) fn refit<S: Scorer>(
    isa: Isa,
    d: &SoaData,
    r2: &[f64],
    scorer: S,
    mask: &mut [bool],
    warm: &[f64; 9],
    want_eigenvalues: bool,
) -> Option<Refit> {
    // The design rows a = (0, −p, v·p), b = (p, 0, −u·p) with p = (x, y, 1) give a normal
    // matrix built from four weighted 3×3 moment sums of ppᵀ (6 unique entries each):
    // S0 = Σw·ppᵀ, Su = Σw·u·ppᵀ, Sv = Σw·v·ppᵀ, Sr = Σw·(u² + v²)·ppᵀ, so
    // M = [[S0, 0, −Su], [0, S0, −Sv], [−Su, −Sv, Sr]] — 24 accumulators per point instead of
    // the 90 products of the dense outer products.
    let (m4, count) = moments(isa, d, r2, scorer, mask);
    if count < 4 {
        return None;
    }
    let acc: [[f64; 6]; 4] = std::array::from_fn(|k| std::array::from_fn(|e| m4[e][k]));
    let sym = |a: &[f64; 6]| [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]];
    let (s0, su, sv, sr) = (sym(&acc[0]), sym(&acc[1]), sym(&acc[2]), sym(&acc[3]));
    let mut m = SMatrix::<f64, 9, 9>::zeros();
    for r in 0..3 {
        for c in 0..3 {
            m[(r, c)] = s0[r][c];
            m[(3 + r, 3 + c)] = s0[r][c];
            m[(r, 6 + c)] = -su[r][c];
            m[(6 + c, r)] = -su[r][c];
            m[(3 + r, 6 + c)] = -sv[r][c];
            m[(6 + c, 3 + r)] = -sv[r][c];
            m[(6 + r, 6 + c)] = sr[r][c];
        }
    }
    if !want_eigenvalues {
        if let Some(h) = inverse_iteration(&m, warm) {
            return Some(Refit {
                h,
                eigenvalues: [0.0; 9],
            });
        }
    }
    let eig = SymmetricEigen::new(m);
    let mut order: [usize; 9] = std::array::from_fn(|i| i);
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let k = order[0];
    let h: [f64; 9] = std::array::from_fn(|i| eig.eigenvectors[(i, k)]);
    if h.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(Refit {
        h,
        eigenvalues: std::array::from_fn(|i| eig.eigenvalues[order[i]].max(0.0)),
    })
}

/// Smallest eigenvector of the PSD normal matrix by inverse iteration warm-started at the
/// current model (3 Cholesky solves, ≈ 6× cheaper than a full eigen-decomposition; FLOOR.md
/// measured the same H to 1e-13). `None` if the shifted matrix is not positive definite.
fn inverse_iteration(m: &SMatrix<f64, 9, 9>, warm: &[f64; 9]) -> Option<[f64; 9]> {
    let shift = 1e-13 * m.trace().max(f64::MIN_POSITIVE);
    let shifted = m + SMatrix::<f64, 9, 9>::identity() * shift;
    let chol = shifted.cholesky()?;
    let mut x = nalgebra::SVector::<f64, 9>::from_column_slice(warm);
    let nrm = x.norm();
    if !(nrm > 0.0) {
        return None;
    }
    x /= nrm;
    for _ in 0..3 {
        x = chol.solve(&x);
        let nrm = x.norm();
        if !(nrm > 0.0 && nrm.is_finite()) {
            return None;
        }
        x /= nrm;
    }
    Some(std::array::from_fn(|i| x[i]))
}

/// Scratch buffers of the LO and polish steps, allocated once per run.
#[derive(Default)]
pub(crate) struct LoScratch {
    pub r2: Vec<f64>,
    pub mask: Vec<bool>,
    pub mask_prev: Vec<bool>,
    /// Indices of the current inliers (the pass-rate estimate).
    pub inlier_idx: Vec<usize>,
}

impl LoScratch {
    /// Size every buffer for `n` data, reusing the allocations of an earlier run.
    pub fn resize(&mut self, n: usize) {
        self.r2.clear();
        self.r2.resize(n, 0.0);
        self.mask.clear();
        self.mask.resize(n, false);
        self.mask_prev.clear();
        self.mask_prev.resize(n, false);
        self.inlier_idx.clear();
        self.inlier_idx.reserve(n);
    }

    /// Residuals of `h` into `self.r2`.
    pub fn eval(&mut self, isa: Isa, h: &[f64; 9], d: &SoaData) {
        residuals(isa, h, d, &mut self.r2);
    }
}
