//! Local optimisation and polish: a weighted DLT refit on the current inlier set, through the
//! 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` of the (globally Hartley-normalised) design rows (built from
//! four moment sums by the kernel) and its smallest eigenvector — by inverse iteration from the
//! current model with a block solver of the matrix (nalgebra's `SymmetricEigen` only as the
//! fallback), which also gives the eigenvalues the degeneracy verdict reads. Used on every new
//! best (LO-RANSAC, Chum, Matas & Kittler 2003) and, iterated until the inlier set stops
//! changing, as the final polish.

use nalgebra::{SMatrix, SymmetricEigen};

use super::inliers::{moments, Inliers};
use super::kernel::{fma, isa_dispatch, residuals, Isa, SoaData};
use super::scorer::Scorer;

/// How many refits one LO run may chain while each improves the cost.
pub const LO_MAX_STEPS: usize = 3;

/// A weighted refit: the model and the normal matrix it was solved from.
pub(crate) struct Refit {
    pub h: [f64; 9],
    /// The 9×9 normal matrix `Σ wᵢ aᵢaᵢᵀ` (its eigenvalues are the σᵢ² of the design matrix).
    pub normal: Matrix9,
}

/// 9×9 normal matrix.
pub(crate) type Matrix9 = SMatrix<f64, 9, 9>;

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

isa_dispatch! {
    /// `A·x` for a 9×9 `A` as rows: out of line (one copy of the unrolled product), compiled
    /// for AVX2 + FMA where the CPU has them (the spectrum that calls it is baseline code, and
    /// an AVX2 copy of the whole spectrum was twice its code).
    fn matvec9(a: &[[f64; 9]; 9], x: &[f64; 9]) -> [f64; 9] => matvec9_impl;
}

#[inline(always)]
fn matvec9_impl<const FMA: bool>(a: &[[f64; 9]; 9], x: &[f64; 9]) -> [f64; 9] {
    std::array::from_fn(|r| {
        let mut acc = [0.0f64; 3];
        for c in 0..9 {
            acc[c % 3] = fma::<FMA>(a[r][c], x[c], acc[c % 3]);
        }
        (acc[0] + acc[1]) + acc[2]
    })
}

/// Dot product, three partial sums.
#[inline(always)]
fn dot9(a: &[f64; 9], b: &[f64; 9]) -> f64 {
    let mut acc = [0.0f64; 3];
    for c in 0..9 {
        acc[c % 3] += a[c] * b[c];
    }
    (acc[0] + acc[1]) + acc[2]
}

/// Scale `x` to unit length; `None` if it vanished or overflowed.
fn unit9(x: &mut [f64; 9]) -> Option<()> {
    let nrm = dot9(x, x).sqrt();
    if !(nrm > 0.0 && nrm.is_finite()) {
        return None;
    }
    let inv = 1.0 / nrm;
    for v in x.iter_mut() {
        *v *= inv;
    }
    Some(())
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

/// The block solver of a normal matrix, shifted by `1e-13·trace` so that an exact (rank-8)
/// matrix still factors and inverse iteration converges to its null vector.
fn solver_of(isa: Isa, m: &Matrix9) -> Option<BlockSolver> {
    block_solver(isa, m, 1e-13 * m.trace().max(f64::MIN_POSITIVE))
}

/// Solves per inverse iteration.
const INVERSE_STEPS: usize = 2;

/// `steps` normalised solves `x ← M⁻¹ x` from `x`; `None` if `x` vanishes or overflows.
fn inverse_steps(isa: Isa, l: &BlockSolver, mut x: [f64; 9], steps: usize) -> Option<[f64; 9]> {
    unit9(&mut x)?;
    for _ in 0..steps {
        x = block_solve(isa, l, &x);
        unit9(&mut x)?;
    }
    Some(x)
}

/// The inverse of the symmetric 3×3 `a + shift·I` by its adjugate (no square root, one
/// division: the Cholesky factorisations it replaces were chains of three square roots and
/// divisions); `None` unless it is positive definite (Sylvester's criterion: the leading minors
/// `a00`, `a00·a11 − a01²` and the determinant all positive) and the inverse finite.
#[inline(always)]
pub(crate) fn spd_inverse3(a: &[[f64; 3]; 3], shift: f64) -> Option<[[f64; 3]; 3]> {
    let (a00, a11, a22) = (a[0][0] + shift, a[1][1] + shift, a[2][2] + shift);
    let (a01, a02, a12) = (a[0][1], a[0][2], a[1][2]);
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let c22 = a00 * a11 - a01 * a01;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    if !(a00 > 0.0 && c22 > 0.0 && det > 0.0) {
        return None;
    }
    let r = 1.0 / det;
    let inv = [
        [c00 * r, c01 * r, c02 * r],
        [c01 * r, c11 * r, c12 * r],
        [c02 * r, c12 * r, c22 * r],
    ];
    inv.iter().flatten().all(|v| v.is_finite()).then_some(inv)
}

/// `a·b` for 3×3 matrices.
#[inline(always)]
fn mul3<const FMA: bool>(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            fma::<FMA>(
                a[r][0],
                b[0][c],
                fma::<FMA>(a[r][1], b[1][c], a[r][2] * b[2][c]),
            )
        })
    })
}

/// `a·x` for a 3×3 matrix.
#[inline(always)]
fn mv3<const FMA: bool>(a: &[[f64; 3]; 3], x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| fma::<FMA>(a[r][0], x[0], fma::<FMA>(a[r][1], x[1], a[r][2] * x[2])))
}

/// `aᵀ·x` for a 3×3 matrix.
#[inline(always)]
fn mtv3<const FMA: bool>(a: &[[f64; 3]; 3], x: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|c| fma::<FMA>(a[0][c], x[0], fma::<FMA>(a[1][c], x[1], a[2][c] * x[2])))
}

/// The solver of a DLT normal matrix `M = [[S0, 0, A31ᵀ], [0, S0, A32ᵀ], [A31, A32, Sr]]`
/// (plus `shift·I`; `normal_matrix` builds them so) by blocks. With `Qk = S0⁻¹·A3kᵀ` and the
/// Schur complement `C = Sr − A31·Q1 − A32·Q2`, `M x = b` is
/// `x3 = C⁻¹ (b3 − Q1ᵀ b1 − Q2ᵀ b2)`, `xk = S0⁻¹ bk − Qk x3`: two 3×3 inverses (one serves
/// both leading blocks; they also decide positive definiteness) instead of a 9×9
/// factorisation, and solves that are a few independent 3×3 products (≈ 40 cycles of
/// latency) instead of six chained triangular substitutions (≈ 120) — inverse iteration runs
/// a dozen per estimate.
struct BlockSolver {
    p11: [[f64; 3]; 3],
    q1: [[f64; 3]; 3],
    q2: [[f64; 3]; 3],
    p33: [[f64; 3]; 3],
}

impl BlockSolver {
    #[inline(always)]
    fn new<const FMA: bool>(m: &Matrix9, shift: f64) -> Option<Self> {
        debug_assert!((0..3).all(|r| (3..6).all(|c| m[(r, c)] == 0.0)));
        let block = |r0: usize, c0: usize| -> [[f64; 3]; 3] {
            std::array::from_fn(|r| std::array::from_fn(|c| m[(r0 + r, c0 + c)]))
        };
        let p11 = spd_inverse3(&block(0, 0), shift)?;
        // Qk = S0⁻¹·A3kᵀ = P11·(block (k, 3) of M), the upper-right blocks being A3kᵀ
        let (q1, q2) = (
            mul3::<FMA>(&p11, &block(0, 6)),
            mul3::<FMA>(&p11, &block(3, 6)),
        );
        let (a31, a32, sr) = (block(6, 0), block(6, 3), block(6, 6));
        let (c1, c2) = (mul3::<FMA>(&a31, &q1), mul3::<FMA>(&a32, &q2));
        let schur: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| sr[i][j] - (c1[i][j] + c2[i][j])));
        Some(BlockSolver {
            p11,
            q1,
            q2,
            p33: spd_inverse3(&schur, shift)?,
        })
    }

    /// Solve `M x = b`.
    #[inline(always)]
    fn solve<const FMA: bool>(&self, b: &[f64; 9]) -> [f64; 9] {
        let (b1, b2) = ([b[0], b[1], b[2]], [b[3], b[4], b[5]]);
        let (t1, t2) = (mtv3::<FMA>(&self.q1, &b1), mtv3::<FMA>(&self.q2, &b2));
        let r3: [f64; 3] = std::array::from_fn(|i| b[6 + i] - (t1[i] + t2[i]));
        let x3 = mv3::<FMA>(&self.p33, &r3);
        let (y1, y2) = (mv3::<FMA>(&self.p11, &b1), mv3::<FMA>(&self.p11, &b2));
        let (z1, z2) = (mv3::<FMA>(&self.q1, &x3), mv3::<FMA>(&self.q2, &x3));
        [
            y1[0] - z1[0],
            y1[1] - z1[1],
            y1[2] - z1[2],
            y2[0] - z2[0],
            y2[1] - z2[1],
            y2[2] - z2[2],
            x3[0],
            x3[1],
            x3[2],
        ]
    }
}

isa_dispatch! {
    /// [`BlockSolver::new`] for `m + shift·I`, out of line, compiled for AVX2 + FMA where the
    /// CPU has them; `None` unless positive definite.
    fn block_solver(m: &Matrix9, shift: f64) -> Option<BlockSolver> => block_solver_impl;
}

#[inline(always)]
fn block_solver_impl<const FMA: bool>(m: &Matrix9, shift: f64) -> Option<BlockSolver> {
    BlockSolver::new::<FMA>(m, shift)
}

isa_dispatch! {
    /// [`BlockSolver::solve`], out of line, compiled for AVX2 + FMA where the CPU has them.
    fn block_solve(l: &BlockSolver, b: &[f64; 9]) -> [f64; 9] => block_solve_impl;
}

#[inline(always)]
fn block_solve_impl<const FMA: bool>(l: &BlockSolver, b: &[f64; 9]) -> [f64; 9] {
    l.solve::<FMA>(b)
}

/// Scratch buffers of the loop, the LO and the polish, allocated once per thread.
#[derive(Default)]
pub(crate) struct LoScratch {
    /// The data's rows `(x, y, u, v)` side by side, for the minimal samples' random reads
    /// (a sample touches 4 cache lines instead of 16).
    pub rows: Vec<[f64; 4]>,
    /// Squared residuals of the current model.
    pub r2: Vec<f64>,
    /// Squared residuals of a candidate.
    pub r2_alt: Vec<f64>,
    /// The current model's inliers.
    pub inl: Inliers,
    /// A second inlier set (the LM's band, the previous polish round's).
    pub inl_alt: Inliers,
    /// A row mask (the polish's convergence test).
    pub mask: Vec<u8>,
}

impl LoScratch {
    /// Size every buffer for the data `d` (whose [`rows`](Self::rows) `prepare::load` wrote),
    /// reusing the allocations of an earlier run.
    pub fn resize(&mut self, d: &SoaData) {
        let n = d.len();
        debug_assert_eq!(self.rows.len(), n);
        // every entry is written before it is read: no need to clear
        for r in [&mut self.r2, &mut self.r2_alt] {
            r.resize(n, 0.0);
        }
        self.inl.len = 0;
        self.inl_alt.len = 0;
    }

    /// Residuals of `h` into `self.r2`.
    pub fn eval(&mut self, isa: Isa, h: &[f64; 9], d: &SoaData) {
        residuals(isa, h, d, &mut self.r2);
    }

    /// Exchange the current residuals and inliers with the alternate ones.
    pub fn swap_alt(&mut self) {
        std::mem::swap(&mut self.r2, &mut self.r2_alt);
        std::mem::swap(&mut self.inl, &mut self.inl_alt);
    }

    /// Residuals of `h` into `self.r2` and its inliers into `self.inl`; the inlier count.
    pub fn eval_inliers<S: Scorer>(
        &mut self,
        isa: Isa,
        h: &[f64; 9],
        d: &SoaData,
        scorer: S,
    ) -> usize {
        residuals(isa, h, d, &mut self.r2);
        self.inl.gather(isa, d, &self.r2, scorer)
    }
}

#[cfg(test)]
mod tests {
    use super::super::scorer::MsacScorer;
    use super::*;

    type Vec9 = nalgebra::SVector<f64, 9>;

    #[test]
    fn block_solver_solves_like_the_dense_factor() {
        let mut inl = Inliers::default();
        let d = super::super::kernel::test_data(37);
        inl.gather(
            Isa::Baseline,
            &d,
            &[0.0; 37],
            MsacScorer { threshold_sq: 1.0 },
        );
        let m = normal_matrix(Isa::Baseline, &inl);
        let b: [f64; 9] = std::array::from_fn(|i| 1.0 - 0.3 * i as f64);
        let shift = 1e-9;
        let dense = (m + Matrix9::identity() * shift)
            .cholesky()
            .unwrap()
            .solve(&Vec9::from_column_slice(&b));
        let l = block_solver(Isa::Baseline, &m, shift).unwrap();
        let l_isa = block_solver(Isa::detect(), &m, shift).unwrap();
        let scale = dense.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for block in [
            block_solve(Isa::Baseline, &l, &b),
            block_solve(Isa::detect(), &l_isa, &b),
        ] {
            for (p, q) in dense.iter().zip(&block) {
                assert!((p - q).abs() <= 1e-9 * scale, "{dense:?} vs {block:?}");
            }
        }
        // the 3×3 inverse inverts (its leading block), and refuses an indefinite matrix
        let a: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        let inv = spd_inverse3(&a, shift).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                let p: f64 = (0..3)
                    .map(|k| (a[r][k] + if r == k { shift } else { 0.0 }) * inv[k][c])
                    .sum();
                assert!(
                    (p - f64::from(u8::from(r == c))).abs() < 1e-10,
                    "{r},{c}: {p}"
                );
            }
        }
        let indefinite = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(spd_inverse3(&indefinite, 0.0).is_none());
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
        inl.gather(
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
}
