//! The small dense linear algebra of the refits and the verdict: the block solver of a DLT
//! normal matrix (two 3×3 inverses and a Schur complement instead of a 9×9 factorisation),
//! inverse iteration with it, and the 3×3 and 9-vector products they are made of.

use super::isa::{fma, isa_dispatch, Isa};
use crate::types::Matrix9;

isa_dispatch! {
    /// `A·x` for a 9×9 `A` as rows: out of line (one copy of the unrolled product), compiled
    /// for AVX2 + FMA where the CPU has them (the spectrum that calls it is baseline code, and
    /// an AVX2 copy of the whole spectrum was twice its code).
    pub(crate) fn matvec9(a: &[[f64; 9]; 9], x: &[f64; 9]) -> [f64; 9] => matvec9_impl;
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
pub(crate) fn dot9(a: &[f64; 9], b: &[f64; 9]) -> f64 {
    let mut acc = [0.0f64; 3];
    for c in 0..9 {
        acc[c % 3] += a[c] * b[c];
    }
    (acc[0] + acc[1]) + acc[2]
}

/// Scale `x` to unit length; `None` if it vanished or overflowed.
pub(crate) fn unit9(x: &mut [f64; 9]) -> Option<()> {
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

/// The block solver of a normal matrix, shifted by `1e-13·trace` so that an exact (rank-8)
/// matrix still factors and inverse iteration converges to its null vector.
pub(crate) fn solver_of(isa: Isa, m: &Matrix9) -> Option<BlockSolver> {
    block_solver(isa, m, 1e-13 * m.trace().max(f64::MIN_POSITIVE))
}

/// Solves per inverse iteration.
pub(crate) const INVERSE_STEPS: usize = 2;

/// `steps` normalised solves `x ← M⁻¹ x` from `x`; `None` if `x` vanishes or overflows.
pub(crate) fn inverse_steps(
    isa: Isa,
    l: &BlockSolver,
    mut x: [f64; 9],
    steps: usize,
) -> Option<[f64; 9]> {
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
pub(crate) struct BlockSolver {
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
    pub(crate) fn block_solver(m: &Matrix9, shift: f64) -> Option<BlockSolver> => block_solver_impl;
}

#[inline(always)]
fn block_solver_impl<const FMA: bool>(m: &Matrix9, shift: f64) -> Option<BlockSolver> {
    BlockSolver::new::<FMA>(m, shift)
}

isa_dispatch! {
    /// [`BlockSolver::solve`], out of line, compiled for AVX2 + FMA where the CPU has them.
    pub(crate) fn block_solve(l: &BlockSolver, b: &[f64; 9]) -> [f64; 9] => block_solve_impl;
}

#[inline(always)]
fn block_solve_impl<const FMA: bool>(l: &BlockSolver, b: &[f64; 9]) -> [f64; 9] {
    l.solve::<FMA>(b)
}

#[cfg(test)]
mod tests {
    use super::super::inliers::Inliers;
    use super::super::local_opt::normal_matrix;
    use super::super::scorer::MsacScorer;
    use super::*;

    type Vec9 = nalgebra::SVector<f64, 9>;

    #[test]
    fn block_solver_solves_like_the_dense_factor() {
        let mut inl = Inliers::default();
        let d = super::super::kernel::test_data(37);
        inl.compact(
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
}
