//! The weighted DLT refit of local optimisation (LO-RANSAC, Chum, Matas & Kittler 2003: on
//! every new best) and of the polish's DLT rounds: the 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` of the
//! (globally Hartley-normalised) design rows, built from four moment sums over the compacted
//! inliers, and its smallest eigenvector — by inverse iteration from the current model with
//! the block solver (`linalg.rs`; nalgebra's `SymmetricEigen` only as the fallback).

use nalgebra::SymmetricEigen;

use super::inliers::{Inliers, PAD};
use super::isa::{fma, Isa};
use super::linalg::{inverse_steps, solver_of, INVERSE_STEPS};
use crate::types::Matrix9;

/// How many refits one LO run may chain while each improves the cost.
pub(crate) const LO_MAX_STEPS: usize = 3;

/// A weighted refit: the model and the normal matrix it was solved from.
pub(crate) struct Refit {
    pub h: [f64; 9],
    /// The 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` (its eigenvalues are the σᵢ² of the design matrix).
    pub normal: Matrix9,
}

/// The normal matrix of the weighted inliers.
pub(crate) fn normal_matrix(isa: Isa, inl: &Inliers) -> Matrix9 {
    // The design rows a = (0, −p, v·p), b = (p, 0, −u·p) with p = (x, y, 1) give a normal
    // matrix built from four weighted 3×3 moment sums of ppᵀ (6 unique entries each):
    // S0 = Σw·ppᵀ, Su = Σw·u·ppᵀ, Sv = Σw·v·ppᵀ, Sr = Σw·(u² + v²)·ppᵀ, so
    // M = [[S0, 0, −Su], [0, S0, −Sv], [−Su, −Sv, Sr]] — 24 accumulators per point instead of
    // the 90 products of the dense outer products.
    let acc = moments(isa, inl);
    let sym = |a: &[f64; 6]| [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]];
    let (s0, su, sv, sr) = (sym(&acc[0]), sym(&acc[1]), sym(&acc[2]), sym(&acc[3]));
    let mut m = Matrix9::zeros();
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
    m
}

/// Weighted DLT refit on the inliers, warm-started at `warm`; `None` with fewer than 4
/// inliers or a non-finite result.
pub(crate) fn refit(isa: Isa, inl: &Inliers, warm: &[f64; 9]) -> Option<Refit> {
    if inl.len < 4 {
        return None;
    }
    let m = normal_matrix(isa, inl);
    let h = match inverse_iteration(isa, &m, warm) {
        Some(h) => h,
        None => smallest_eigenvector(&m)?,
    };
    Some(Refit { h, normal: m })
}

#[cold]
#[inline(never)]
fn smallest_eigenvector(m: &Matrix9) -> Option<[f64; 9]> {
    let eig = SymmetricEigen::new(*m);
    let k = (0..9).min_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]))?;
    let h: [f64; 9] = std::array::from_fn(|i| eig.eigenvectors[(i, k)]);
    h.iter().all(|v| v.is_finite()).then_some(h)
}

/// Smallest eigenvector of a normal matrix from [`normal_matrix`] by inverse iteration
/// warm-started at the current model: 2 solves with the block solver
/// ([`BlockSolver`]), ≈ 8× cheaper than a full eigen-decomposition (3 steps give the same H
/// as the eigen-decomposition to 1e-13; from a warm start, with the DLT's null direction well
/// separated, 2 reach the noise level on the synthetic and homogr data). `None` if the shifted
/// matrix is not positive definite.
fn inverse_iteration(isa: Isa, m: &Matrix9, warm: &[f64; 9]) -> Option<[f64; 9]> {
    inverse_steps(isa, &solver_of(isa, m)?, *warm, INVERSE_STEPS)
}

/// Weighted moment sums of the refit's normal matrix (see `local_opt.rs`):
/// `acc[k][e] = Σᵢ wᵢ·fₖ(uᵢ, vᵢ)·ppᵀ[e]` with `f = (1, u, v, u² + v²)` and the six unique
/// entries of `ppᵀ` (`xx, xy, x, yy, y, 1`), `p = (x, y, 1)`. Two passes of twelve
/// accumulators in `PAD` independent lanes, which LLVM keeps in vector registers.
/// The columns are the padded inlier arrays `x, y, u, v, w` (a multiple of `PAD` long).
#[inline(always)]
fn moments_impl<const FMA: bool>([x, y, u, v, w]: [&[f64]; 5]) -> [[f64; 6]; 4] {
    let mut out = [[0.0f64; 6]; 4];
    for pass in 0..2 {
        let mut acc = [[[0.0f64; PAD]; 6]; 2];
        let chunks = x
            .chunks_exact(PAD)
            .zip(y.chunks_exact(PAD))
            .zip(u.chunks_exact(PAD).zip(v.chunks_exact(PAD)))
            .zip(w.chunks_exact(PAD));
        for (((xc, yc), (uc, vc)), wc) in chunks {
            for l in 0..PAD {
                let (xj, yj, wj) = (xc[l], yc[l], wc[l]);
                let f = if pass == 0 {
                    [wj, wj * uc[l]]
                } else {
                    [wj * vc[l], wj * fma::<FMA>(uc[l], uc[l], vc[l] * vc[l])]
                };
                let pp = [xj * xj, xj * yj, xj, yj * yj, yj, 1.0];
                for k in 0..2 {
                    for e in 0..6 {
                        acc[k][e][l] = fma::<FMA>(pp[e], f[k], acc[k][e][l]);
                    }
                }
            }
        }
        for k in 0..2 {
            for e in 0..6 {
                out[2 * pass + k][e] = acc[k][e].iter().sum();
            }
        }
    }
    out
}

/// The refit's moment sums over the inliers (see `moments_impl`).
pub(crate) fn moments(isa: Isa, s: &Inliers) -> [[f64; 6]; 4] {
    let cols = s.padded_columns();
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
        // detecting AVX2 and FMA.
        #[allow(unsafe_code)]
        Isa::Avx2Fma(_) => unsafe { moments_avx2(cols) },
        _ => moments_impl::<false>(cols),
    }
}

/// [`moments_impl`] with AVX2 + FMA intrinsics: two passes of 12 accumulators, one 4-lane
/// register each (LLVM does not vectorise this reduction in any portable formulation tried).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn moments_avx2(cols: [&[f64]; 5]) -> [[f64; 6]; 4] {
    let [a, b] = moments_pass_avx2::<false>(cols);
    let [c, d] = moments_pass_avx2::<true>(cols);
    [a, b, c, d]
}

/// One pass of [`moments_avx2`]: the sums for `f = (1, u)`, or with `SECOND` for
/// `f = (v, u² + v²)`. The twelve accumulators, `w·f`, and one coordinate with one product
/// at a time fill the 16 registers exactly: each product is used by both of its sums before
/// the next is formed (forming all of `ppᵀ` first spills).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn moments_pass_avx2<const SECOND: bool>([x, y, u, v, w]: [&[f64]; 5]) -> [[f64; 6]; 2] {
    use super::isa::avx2::{hsum, load};
    use std::arch::x86_64::{_mm256_add_pd, _mm256_fmadd_pd, _mm256_mul_pd, _mm256_setzero_pd};
    let n = x.len();
    debug_assert!(n.is_multiple_of(PAD));
    // every column `n` long and the loop bound `j + 4 ≤ n`: the loads' bounds checks fold
    let (y, u, v, w) = (&y[..n], &u[..n], &v[..n], &w[..n]);
    let mut a = [_mm256_setzero_pd(); 12];
    let mut j = 0;
    while j + 4 <= n {
        let wj = load(w, j);
        let (f0, f1) = if SECOND {
            let (uj, vj) = (load(u, j), load(v, j));
            let r = _mm256_fmadd_pd(uj, uj, _mm256_mul_pd(vj, vj));
            (_mm256_mul_pd(wj, vj), _mm256_mul_pd(wj, r))
        } else {
            (wj, _mm256_mul_pd(wj, load(u, j)))
        };
        // `acc += q·f` for both f, for one entry `q` of ppᵀ at slot `e`
        let mut add = |e: usize, q| {
            a[e] = _mm256_fmadd_pd(q, f0, a[e]);
            a[6 + e] = _mm256_fmadd_pd(q, f1, a[6 + e]);
        };
        let xj = load(x, j);
        add(0, _mm256_mul_pd(xj, xj));
        add(2, xj);
        add(1, _mm256_mul_pd(xj, load(y, j)));
        let yj = load(y, j);
        add(3, _mm256_mul_pd(yj, yj));
        add(4, yj);
        a[5] = _mm256_add_pd(a[5], f0);
        a[11] = _mm256_add_pd(a[11], f1);
        j += 4;
    }
    [
        std::array::from_fn(|e| hsum(a[e])),
        std::array::from_fn(|e| hsum(a[6 + e])),
    ]
}
