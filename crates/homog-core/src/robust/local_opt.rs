//! Local optimisation and polish: a weighted DLT refit on the current inlier set, through the
//! 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` of the (globally Hartley-normalised) design rows and its
//! smallest eigenvector (nalgebra `SymmetricEigen`). Used on every new best (LO-RANSAC, Chum,
//! Matas & Kittler 2003) and, iterated until the inlier set stops changing, as the final polish.

use nalgebra::{SMatrix, SymmetricEigen};

use super::kernel::{residuals, Isa, SoaData};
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
pub(crate) fn refit<S: Scorer>(d: &SoaData, r2: &[f64], scorer: S, mask: &mut [bool]) -> Option<Refit> {
    let mut m = SMatrix::<f64, 9, 9>::zeros();
    let t2 = scorer.threshold_sq();
    let mut count = 0usize;
    for i in 0..d.len() {
        let inl = r2[i] < t2;
        mask[i] = inl;
        if !inl {
            continue;
        }
        let w = scorer.weight(r2[i]);
        if !(w > 0.0) {
            continue;
        }
        count += 1;
        let (x, y, u, v) = (d.x[i], d.y[i], d.u[i], d.v[i]);
        let a = [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v];
        let b = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u];
        for r in 0..9 {
            let (ar, br) = (a[r] * w, b[r] * w);
            for c in r..9 {
                m[(r, c)] += ar * a[c] + br * b[c];
            }
        }
    }
    if count < 4 {
        return None;
    }
    for r in 0..9 {
        for c in 0..r {
            m[(r, c)] = m[(c, r)];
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

/// Scratch buffers of the LO and polish steps, allocated once per run.
pub(crate) struct LoScratch {
    pub r2: Vec<f64>,
    pub mask: Vec<bool>,
    pub mask_prev: Vec<bool>,
}

impl LoScratch {
    pub fn new(n: usize) -> Self {
        LoScratch {
            r2: vec![0.0; n],
            mask: vec![false; n],
            mask_prev: vec![false; n],
        }
    }

    /// Residuals of `h` into `self.r2`.
    pub fn eval(&mut self, isa: Isa, h: &[f64; 9], d: &SoaData) {
        residuals(isa, h, d, &mut self.r2);
    }
}
