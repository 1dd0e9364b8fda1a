//! The Levenberg–Marquardt step of the robust polish (`polish.rs`): weighted least squares on the
//! forward transfer error over compacted points (their weights from the compaction: Tukey's
//! biweight in the robust polish), in the data's normalised frame (a uniform scale of the
//! pixel error, so the minimiser is the pixel one), with `h33 = 1`. Every sum below carries
//! the point's weight.
//!
//! The 8×8 normal equations `JᵀJ δ = −Jᵀr` are accumulated from 28 per-point sums instead of
//! the Jacobian: with `p = (x, y, 1)`, `b = (x, y)`, `w = h₇x + h₈y + 1`, predictions
//! `(û, v̂)` and residuals `(r_u, r_v)`, the rows are `J_u = (p, 0, −û·b)/w` and
//! `J_v = (0, p, −v̂·b)/w`, so `JᵀJ` needs `Σ ppᵀ/w²`, `Σ û·p bᵀ/w²`, `Σ v̂·p bᵀ/w²` and
//! `Σ (û² + v̂²)·bbᵀ/w²`, and `Jᵀr` three more sums.

use super::inliers::{Inliers, PAD};
use super::isa::{fma, Isa};
use super::linalg::spd_inverse3;

/// Number of per-point sums.
const SUMS: usize = 28;

/// The 28 sums of one point (see the module docs), in the order: `s·(xx, xy, x, yy, y, 1)`,
/// `s·û·(xx, xy, yy, x, y)`, `s·v̂·(…)`, `s·(û² + v̂²)·(xx, xy, yy)`, `r_u·p/w`, `r_v·p/w`,
/// `(û r_u + v̂ r_v)·b/w`, `r_u² + r_v²`, where `s = 1/w²`.
#[inline(always)]
fn point_sums<const FMA: bool>(p: &[f64; 8], x: f64, y: f64, u: f64, v: f64) -> [f64; SUMS] {
    let w = fma::<FMA>(p[6], x, fma::<FMA>(p[7], y, 1.0));
    let iw = 1.0 / w;
    let pu = fma::<FMA>(p[0], x, fma::<FMA>(p[1], y, p[2])) * iw;
    let pv = fma::<FMA>(p[3], x, fma::<FMA>(p[4], y, p[5])) * iw;
    let (ru, rv) = (pu - u, pv - v);
    let s = iw * iw;
    let (xx, xy, yy) = (x * x, x * y, y * y);
    let (su, sv) = (s * pu, s * pv);
    let sr = s * fma::<FMA>(pu, pu, pv * pv);
    let (gu, gv) = (ru * iw, rv * iw);
    let gb = fma::<FMA>(pu, ru, pv * rv) * iw;
    [
        s * xx,
        s * xy,
        s * x,
        s * yy,
        s * y,
        s,
        su * xx,
        su * xy,
        su * yy,
        su * x,
        su * y,
        sv * xx,
        sv * xy,
        sv * yy,
        sv * x,
        sv * y,
        sr * xx,
        sr * xy,
        sr * yy,
        gu * x,
        gu * y,
        gu,
        gv * x,
        gv * y,
        gv,
        gb * x,
        gb * y,
        fma::<FMA>(ru, ru, rv * rv),
    ]
}

/// The 28 sums over the inliers (only their cost, the last, with `cost_only`); the
/// columns are the inlier arrays `x, y, u, v, w`, `len` long (no padding).
#[inline(always)]
fn sums_impl<const FMA: bool>(
    [x, y, u, v, w]: [&[f64]; 5],
    p: &[f64; 8],
    cost_only: bool,
) -> [f64; SUMS] {
    let m = x.len();
    let mut out = [0.0f64; SUMS];
    if cost_only {
        let mut acc = [0.0f64; PAD];
        for c in 0..m / PAD {
            for l in 0..PAD {
                let j = c * PAD + l;
                let den = fma::<FMA>(p[6], x[j], fma::<FMA>(p[7], y[j], 1.0));
                let iw = 1.0 / den;
                let ru = fma::<FMA>(p[0], x[j], fma::<FMA>(p[1], y[j], p[2])) * iw - u[j];
                let rv = fma::<FMA>(p[3], x[j], fma::<FMA>(p[4], y[j], p[5])) * iw - v[j];
                acc[l] = fma::<FMA>(w[j], fma::<FMA>(ru, ru, rv * rv), acc[l]);
            }
        }
        out[SUMS - 1] = acc.iter().sum();
        for j in (m / PAD) * PAD..m {
            out[SUMS - 1] += w[j] * point_sums::<FMA>(p, x[j], y[j], u[j], v[j])[SUMS - 1];
        }
        return out;
    }
    let mut acc = [[0.0f64; PAD]; SUMS];
    for c in 0..m / PAD {
        for l in 0..PAD {
            let j = c * PAD + l;
            let t = point_sums::<FMA>(p, x[j], y[j], u[j], v[j]);
            for e in 0..SUMS {
                acc[e][l] = fma::<FMA>(w[j], t[e], acc[e][l]);
            }
        }
    }
    for e in 0..SUMS {
        out[e] = acc[e].iter().sum();
    }
    for j in (m / PAD) * PAD..m {
        let t = point_sums::<FMA>(p, x[j], y[j], u[j], v[j]);
        for e in 0..SUMS {
            out[e] += w[j] * t[e];
        }
    }
    out
}

/// The sums over the inliers (see `sums_impl`).
fn sums(isa: Isa, inl: &Inliers, p: &[f64; 8], cost_only: bool) -> [f64; SUMS] {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
        // detecting AVX2 and FMA.
        #[allow(unsafe_code)]
        Isa::Avx2Fma(_) => unsafe {
            if cost_only {
                sums_avx2::<true>(inl.padded_columns(), p)
            } else {
                sums_avx2::<false>(inl.padded_columns(), p)
            }
        },
        _ => {
            let m = inl.len;
            let [x, y, u, v, w] = inl.padded_columns();
            sums_impl::<false>([&x[..m], &y[..m], &u[..m], &v[..m], &w[..m]], p, cost_only)
        }
    }
}

/// The LM step `δ = −(A + λ·diag A)⁻¹ g` for the normal equations of the sums, `A = JᵀJ`,
/// `g = Jᵀr`, by blocks: `A = [[S, 0, −Su], [0, S, −Sv], [−Suᵀ, −Svᵀ, Sbb]]` (3, 3 and 2
/// parameters; damping keeps the two `S` blocks equal), so with `P = S⁻¹`, `Qk = −P·Sk` and
/// the 2×2 Schur complement `C = Sbb − Suᵀ P Su − Svᵀ P Sv`: `δ3 = C⁻¹ (b3 − Q1ᵀ b1 − Q2ᵀ
/// b2)`, `δk = P bk − Qk δ3` for `b = −g` — one 3×3 and one 2×2 inverse instead of an 8×8
/// Cholesky factorisation. `None` unless the damped matrix is positive definite.
fn lm_step(t: &[f64; SUMS], lambda: f64) -> Option<[f64; 8]> {
    let d = 1.0 + lambda;
    let s = [
        [t[0] * d, t[1], t[2]],
        [t[1], t[3] * d, t[4]],
        [t[2], t[4], t[5] * d],
    ];
    let p = spd_inverse3(&s, 0.0)?;
    // p bᵀ for p = (x, y, 1), b = (x, y): rows (xx, xy), (xy, yy), (x, y)
    let pb = |o: usize| [[t[o], t[o + 1]], [t[o + 1], t[o + 2]], [t[o + 3], t[o + 4]]];
    let (su, sv) = (pb(6), pb(11));
    // Qk = −P·Sk (3×2)
    let q = |sk: &[[f64; 2]; 3]| -> [[f64; 2]; 3] {
        std::array::from_fn(|r| {
            std::array::from_fn(|c| -(0..3).map(|k| p[r][k] * sk[k][c]).sum::<f64>())
        })
    };
    let (q1, q2) = (q(&su), q(&sv));
    // C = Sbb + Suᵀ·Q1 + Svᵀ·Q2 (Qk carry the minus sign)
    let sbb = [[t[16] * d, t[17]], [t[17], t[18] * d]];
    let c: [[f64; 2]; 2] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            sbb[i][j]
                + (0..3)
                    .map(|k| su[k][i] * q1[k][j] + sv[k][i] * q2[k][j])
                    .sum::<f64>()
        })
    });
    let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
    if !(c[0][0] > 0.0 && det > 0.0) {
        return None;
    }
    let b1 = [-t[19], -t[20], -t[21]];
    let b2 = [-t[22], -t[23], -t[24]];
    let b3 = [t[25], t[26]];
    let r3: [f64; 2] = std::array::from_fn(|i| {
        b3[i]
            - (0..3)
                .map(|k| q1[k][i] * b1[k] + q2[k][i] * b2[k])
                .sum::<f64>()
    });
    let x3 = [
        (c[1][1] * r3[0] - c[0][1] * r3[1]) / det,
        (c[0][0] * r3[1] - c[1][0] * r3[0]) / det,
    ];
    let xk = |bk: &[f64; 3], qk: &[[f64; 2]; 3]| -> [f64; 3] {
        std::array::from_fn(|r| {
            (0..3).map(|k| p[r][k] * bk[k]).sum::<f64>() - (qk[r][0] * x3[0] + qk[r][1] * x3[1])
        })
    };
    let (x1, x2) = (xk(&b1, &q1), xk(&b2, &q2));
    let delta = [x1[0], x1[1], x1[2], x2[0], x2[1], x2[2], x3[0], x3[1]];
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}

/// `JᵀJ` (8×8) and `Jᵀr` from the sums, as dense matrices (the tests' reference).
#[cfg(test)]
fn normal_equations(t: &[f64; SUMS]) -> (nalgebra::SMatrix<f64, 8, 8>, nalgebra::SVector<f64, 8>) {
    let s_pp = [[t[0], t[1], t[2]], [t[1], t[3], t[4]], [t[2], t[4], t[5]]];
    // p bᵀ for p = (x, y, 1), b = (x, y): rows (xx, xy), (xy, yy), (x, y)
    let pb = |o: usize| [[t[o], t[o + 1]], [t[o + 1], t[o + 2]], [t[o + 3], t[o + 4]]];
    let (s_u, s_v) = (pb(6), pb(11));
    let s_bb = [[t[16], t[17]], [t[17], t[18]]];
    let mut a = nalgebra::SMatrix::<f64, 8, 8>::zeros();
    for r in 0..3 {
        for c in 0..3 {
            a[(r, c)] = s_pp[r][c];
            a[(3 + r, 3 + c)] = s_pp[r][c];
        }
        for c in 0..2 {
            a[(r, 6 + c)] = -s_u[r][c];
            a[(6 + c, r)] = -s_u[r][c];
            a[(3 + r, 6 + c)] = -s_v[r][c];
            a[(6 + c, 3 + r)] = -s_v[r][c];
        }
    }
    for r in 0..2 {
        for c in 0..2 {
            a[(6 + r, 6 + c)] = s_bb[r][c];
        }
    }
    let g = nalgebra::SVector::<f64, 8>::from_column_slice(&[
        t[19], t[20], t[21], t[22], t[23], t[24], -t[25], -t[26],
    ]);
    (a, g)
}

/// Polish `h` (normalised frame, any scale) by `iterations` LM steps on the points' weighted
/// forward error. Returns `h` with `h33 = 1`, or `None` when `h33` is (near) zero, the inliers are
/// fewer than 5 or no step lowered the cost. Every step, the last included, is accepted only
/// if it lowers the weighted cost (a step that raises it is retried with more damping, or
/// dropped).
pub(crate) fn lm_forward(
    isa: Isa,
    inl: &Inliers,
    h: &[f64; 9],
    iterations: usize,
) -> Option<[f64; 9]> {
    let scale = h.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if inl.len < 5 || !(h[8].abs() > 1e-8 * scale) {
        return None;
    }
    let mut p: [f64; 8] = std::array::from_fn(|i| h[i] / h[8]);
    let mut t = sums(isa, inl, &p, false);
    let mut cost = t[SUMS - 1];
    let mut lambda = 1e-4;
    let mut improved = false;
    for it in 0..iterations {
        let last = it + 1 == iterations;
        let Some(delta) = lm_step(&t, lambda) else {
            lambda *= 10.0;
            continue;
        };
        let cand: [f64; 8] = std::array::from_fn(|i| p[i] + delta[i]);
        if cand.iter().any(|v| !v.is_finite()) {
            lambda *= 10.0;
            continue;
        }
        let tc = sums(isa, inl, &cand, last);
        let cost_c = tc[SUMS - 1];
        if cost_c < cost {
            p = cand;
            cost = cost_c;
            improved = true;
            lambda = (lambda * 0.1).max(1e-12);
            if !last {
                t = tc;
            }
        } else {
            lambda *= 10.0;
        }
    }
    improved.then(|| std::array::from_fn(|i| if i == 8 { 1.0 } else { p[i] }))
}

/// [`sums_impl`] with AVX2 + FMA intrinsics, one register per sum (LLVM does not vectorise
/// this 28-accumulator reduction), over the padded columns (padding has weight 0). With
/// `COST_ONLY`, only the cost: a parameter of the type rather than of the call, so that the
/// cost's loop is compiled on its own (a run-time flag left the branch in the loop, with the
/// 27 other accumulators saved and restored around it on every step).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sums_avx2<const COST_ONLY: bool>([x, y, u, v, w]: [&[f64]; 5], p: &[f64; 8]) -> [f64; SUMS] {
    use super::isa::avx2::{hsum, load};
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_cmp_pd, _mm256_div_pd, _mm256_fmadd_pd,
        _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_sub_pd, _CMP_LT_OQ,
    };
    let n = x.len();
    debug_assert!(n.is_multiple_of(PAD));
    // every column `n` long and the loop bound `j + 4 ≤ n`: the loads' bounds checks fold
    let (y, u, v, w) = (&y[..n], &u[..n], &v[..n], &w[..n]);
    let pv: [__m256d; 8] = std::array::from_fn(|i| _mm256_set1_pd(p[i]));
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let mut a = [_mm256_setzero_pd(); 28];
    let mut j = 0;
    while j + 4 <= n {
        let (xj, yj) = (load(x, j), load(y, j));
        // padding rows: weight 0 → mask 0 (their residuals are finite: w = 1 at the origin)
        let valid = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(zero, load(w, j)), one);
        let den = _mm256_fmadd_pd(pv[6], xj, _mm256_fmadd_pd(pv[7], yj, one));
        let iw = _mm256_div_pd(valid, den);
        let pu = _mm256_mul_pd(
            _mm256_fmadd_pd(pv[0], xj, _mm256_fmadd_pd(pv[1], yj, pv[2])),
            iw,
        );
        let pw = _mm256_mul_pd(
            _mm256_fmadd_pd(pv[3], xj, _mm256_fmadd_pd(pv[4], yj, pv[5])),
            iw,
        );
        // iw is 0 on padding, so pu = pw = 0 there, and so are the padded u, v
        let ru = _mm256_sub_pd(pu, load(u, j));
        let rv = _mm256_sub_pd(pw, load(v, j));
        // every sum carries the point's weight (0 on padding)
        let wt = load(w, j);
        let r2 = _mm256_fmadd_pd(ru, ru, _mm256_mul_pd(rv, rv));
        a[27] = _mm256_fmadd_pd(wt, r2, a[27]);
        if !COST_ONLY {
            let sw = _mm256_mul_pd(wt, _mm256_mul_pd(iw, iw));
            let (xx, xy, yy) = (
                _mm256_mul_pd(xj, xj),
                _mm256_mul_pd(xj, yj),
                _mm256_mul_pd(yj, yj),
            );
            let q = [xx, xy, xj, yy, yj];
            for e in 0..5 {
                a[e] = _mm256_fmadd_pd(sw, q[e], a[e]);
            }
            a[5] = _mm256_add_pd(a[5], sw);
            let su = _mm256_mul_pd(sw, pu);
            let sv = _mm256_mul_pd(sw, pw);
            let r = [xx, xy, yy, xj, yj];
            for e in 0..5 {
                a[6 + e] = _mm256_fmadd_pd(su, r[e], a[6 + e]);
                a[11 + e] = _mm256_fmadd_pd(sv, r[e], a[11 + e]);
            }
            let sr = _mm256_mul_pd(sw, _mm256_fmadd_pd(pu, pu, _mm256_mul_pd(pw, pw)));
            a[16] = _mm256_fmadd_pd(sr, xx, a[16]);
            a[17] = _mm256_fmadd_pd(sr, xy, a[17]);
            a[18] = _mm256_fmadd_pd(sr, yy, a[18]);
            let wiw = _mm256_mul_pd(wt, iw);
            let gu = _mm256_mul_pd(ru, wiw);
            let gv = _mm256_mul_pd(rv, wiw);
            let gb = _mm256_mul_pd(_mm256_fmadd_pd(pu, ru, _mm256_mul_pd(pw, rv)), wiw);
            a[19] = _mm256_fmadd_pd(gu, xj, a[19]);
            a[20] = _mm256_fmadd_pd(gu, yj, a[20]);
            a[21] = _mm256_add_pd(a[21], gu);
            a[22] = _mm256_fmadd_pd(gv, xj, a[22]);
            a[23] = _mm256_fmadd_pd(gv, yj, a[23]);
            a[24] = _mm256_add_pd(a[24], gv);
            a[25] = _mm256_fmadd_pd(gb, xj, a[25]);
            a[26] = _mm256_fmadd_pd(gb, yj, a[26]);
        }
        j += 4;
    }
    std::array::from_fn(|e| hsum(a[e]))
}

#[cfg(test)]
mod tests {
    use super::super::kernel::SoaData;
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn lm_recovers_a_perturbed_model_and_the_gradient_matches_finite_differences() {
        let truth = [1.1, 0.05, 0.02, -0.03, 0.95, -0.01, 0.04, -0.02, 1.0];
        let n = 37;
        let x: Vec<f64> = (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect();
        let y: Vec<f64> = (0..n).map(|i| (f64::from(i) * 0.71).cos()).collect();
        let map = |h: &[f64; 9], x: f64, y: f64| {
            let w = h[6] * x + h[7] * y + h[8];
            (
                (h[0] * x + h[1] * y + h[2]) / w,
                (h[3] * x + h[4] * y + h[5]) / w,
            )
        };
        let (u, v): (Vec<f64>, Vec<f64>) = (0..n as usize).map(|i| map(&truth, x[i], y[i])).unzip();
        let d = SoaData { x, y, u, v };
        let mut inl = Inliers::default();
        inl.compact(
            Isa::detect(),
            &d,
            &vec![0.0; n as usize],
            MsacScorer { threshold_sq: 1.0 },
        );
        let start = [1.12, 0.04, 0.025, -0.02, 0.94, -0.012, 0.045, -0.018, 1.0];
        // unit weights (hard inliers), then uneven ones (the Tukey-weighted polish): every sum
        // carries the weight, so the gradient still matches the cost's differences
        let mut weighted = inl.clone();
        for (i, w) in weighted.w[..n as usize].iter_mut().enumerate() {
            *w = 0.2 + 0.8 * ((i * 7 % 11) as f64 / 10.0);
        }
        let p0: [f64; 8] = std::array::from_fn(|i| start[i]);
        let (a, b) = (
            sums(Isa::Baseline, &weighted, &p0, false),
            sums(Isa::detect(), &weighted, &p0, false),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "{a:?} vs {b:?}");
        }
        let unit = sums(Isa::Baseline, &inl, &p0, false);
        assert!((unit[SUMS - 1] - a[SUMS - 1]).abs() > 1e-3 * unit[SUMS - 1]);
        for (isa, inl) in [Isa::Baseline, Isa::detect()]
            .into_iter()
            .flat_map(|isa| [(isa, &inl), (isa, &weighted)])
        {
            // gradient = Jᵀr: compare with central differences of cost/2
            let p: [f64; 8] = std::array::from_fn(|i| start[i]);
            let (_, g) = normal_equations(&sums(isa, inl, &p, false));
            for k in 0..8 {
                let e = 1e-6;
                let (mut a, mut b) = (p, p);
                a[k] += e;
                b[k] -= e;
                let fd = (sums(isa, inl, &a, true)[SUMS - 1] - sums(isa, inl, &b, true)[SUMS - 1])
                    / (4.0 * e);
                assert!(
                    (fd - g[k]).abs() < 1e-6 * (1.0 + g[k].abs()),
                    "{k}: {fd} vs {}",
                    g[k]
                );
            }
            // the block step equals the dense damped solve
            let t = sums(isa, inl, &p, false);
            for lambda in [1e-4, 0.1, 10.0] {
                let (mut a, g) = normal_equations(&t);
                for k in 0..8 {
                    a[(k, k)] *= 1.0 + lambda;
                }
                let dense = a.cholesky().unwrap().solve(&(-g));
                let block = lm_step(&t, lambda).unwrap();
                let scale = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (x, y) in dense.iter().zip(&block) {
                    assert!((x - y).abs() <= 1e-9 * scale, "{dense:?} vs {block:?}");
                }
            }
            let h = lm_forward(isa, inl, &start, 6).unwrap();
            for (a, b) in h.iter().zip(&truth) {
                assert!((a - b).abs() < 1e-7, "{h:?}");
            }
        }
    }
}
