//! Hand-written AVX2 + FMA versions of the per-inlier passes (x86-64 only, chosen at run time
//! like the scoring kernel). LLVM does not vectorise these reductions — 12 to 28 accumulators
//! across points — in any portable formulation tried (the same holds for the DLT normal
//! matrix), so they are spelled out with `std::arch` intrinsics: one 4-lane register
//! per accumulator, unit-stride loads over the compacted inliers. The portable generic
//! versions beside each caller are the baseline path and the reference the tests compare with.
//!
//! Every function here requires AVX2 and FMA; the callers dispatch on [`super::Isa`].

#![allow(unsafe_code)]
#![cfg(target_arch = "x86_64")]

use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_castpd_si256,
    _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_div_pd, _mm256_fmadd_pd, _mm256_loadu_pd,
    _mm256_loadu_si256, _mm256_max_pd, _mm256_min_pd, _mm256_movemask_pd, _mm256_mul_pd,
    _mm256_permute_pd, _mm256_permutevar8x32_epi32, _mm256_set1_pd, _mm256_set_pd,
    _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd, _CMP_LE_OQ, _CMP_LT_OQ,
};

use super::inliers::{Inliers, PAD};
use super::kernel::SoaData;
use super::prepare::Moments;
use crate::types::Point2;

/// Horizontal sum of one register.
#[inline(always)]
fn hsum(v: __m256d) -> f64 {
    let mut a = [0.0f64; 4];
    // SAFETY: `a` holds 4 f64.
    unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
    (a[0] + a[1]) + (a[2] + a[3])
}

/// Load 4 f64 at `a[j..j + 4]` (bounds-checked).
#[inline(always)]
fn load(a: &[f64], j: usize) -> __m256d {
    let s = &a[j..j + 4];
    // SAFETY: `s` holds 4 f64.
    unsafe { _mm256_loadu_pd(s.as_ptr()) }
}

/// The refit's moment sums (`inliers::moments_impl`), two passes of 12 accumulators.
#[target_feature(enable = "avx2,fma")]
pub(super) fn moments(s: &Inliers) -> [[f64; 6]; 4] {
    let n = s.len.div_ceil(PAD) * PAD;
    let (x, y, u, v, w) = (&s.x[..n], &s.y[..n], &s.u[..n], &s.v[..n], &s.w[..n]);
    let mut out = [[0.0f64; 6]; 4];
    for pass in 0..2 {
        let mut a = [_mm256_setzero_pd(); 12];
        let mut j = 0;
        while j < n {
            let (xj, yj, wj) = (load(x, j), load(y, j), load(w, j));
            let (f0, f1) = if pass == 0 {
                (wj, _mm256_mul_pd(wj, load(u, j)))
            } else {
                let (uj, vj) = (load(u, j), load(v, j));
                let r = _mm256_fmadd_pd(uj, uj, _mm256_mul_pd(vj, vj));
                (_mm256_mul_pd(wj, vj), _mm256_mul_pd(wj, r))
            };
            let pp = [
                _mm256_mul_pd(xj, xj),
                _mm256_mul_pd(xj, yj),
                xj,
                _mm256_mul_pd(yj, yj),
                yj,
            ];
            for e in 0..5 {
                a[e] = _mm256_fmadd_pd(pp[e], f0, a[e]);
                a[6 + e] = _mm256_fmadd_pd(pp[e], f1, a[6 + e]);
            }
            a[5] = _mm256_add_pd(a[5], f0);
            a[11] = _mm256_add_pd(a[11], f1);
            j += 4;
        }
        for e in 0..6 {
            out[2 * pass][e] = hsum(a[e]);
            out[2 * pass + 1][e] = hsum(a[6 + e]);
        }
    }
    out
}

/// `inliers::line_sums_impl`.
#[target_feature(enable = "avx2,fma")]
pub(super) fn line_sums(s: &Inliers, line: Option<([f64; 2], [f64; 2], f64)>) -> ([f64; 6], usize) {
    let n = s.len.div_ceil(PAD) * PAD;
    let (u, v, w) = (&s.u[..n], &s.v[..n], &s.w[..n]);
    let (c, nrm, tol) = line.unwrap_or(([0.0; 2], [0.0; 2], f64::INFINITY));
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
    while j < n {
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

/// The LM polish's 28 sums (`lm::sums_impl`) over the inliers, or only their cost.
#[target_feature(enable = "avx2,fma")]
pub(super) fn lm_sums(s: &Inliers, p: &[f64; 8], cost_only: bool) -> [f64; 28] {
    let n = s.len.div_ceil(PAD) * PAD;
    let (x, y, u, v, w) = (&s.x[..n], &s.y[..n], &s.u[..n], &s.v[..n], &s.w[..n]);
    let pv: [__m256d; 8] = std::array::from_fn(|i| _mm256_set1_pd(p[i]));
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let mut a = [_mm256_setzero_pd(); 28];
    let mut j = 0;
    while j < n {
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
        if !cost_only {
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

/// For each 4-bit inlier mask, the 32-bit lane permutation that packs the selected f64 lanes
/// first (f64 lane `i` = 32-bit lanes `2i, 2i + 1`).
const PACK64: [[i32; 8]; 16] = {
    let mut t = [[0i32; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let mut k = 0usize;
        let mut i = 0usize;
        while i < 4 {
            if m & (1 << i) != 0 {
                t[m][2 * k] = (2 * i) as i32;
                t[m][2 * k + 1] = (2 * i + 1) as i32;
                k += 1;
            }
            i += 1;
        }
        m += 1;
    }
    t
};

/// The inlier bits of the rows with `r2 < t2` into `mask` (bit `i % 4` of byte `i / 4`, as
/// [`gather`] writes them; `mask` holds `r2.len().div_ceil(4)` bytes); the inlier count.
#[target_feature(enable = "avx2,fma")]
pub(super) fn row_mask(r2: &[f64], t2: f64, mask: &mut [u8]) -> usize {
    let n = r2.len();
    let n4 = n / 4 * 4;
    assert!(mask.len() >= n.div_ceil(4));
    let t2v = _mm256_set1_pd(t2);
    let mut k = 0usize;
    for (b, chunk) in mask[..n4 / 4].iter_mut().zip(r2.chunks_exact(4)) {
        // SAFETY: `chunk` holds 4 entries
        let r = unsafe { _mm256_loadu_pd(chunk.as_ptr()) };
        let m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r, t2v)) as u8;
        *b = m;
        k += m.count_ones() as usize;
    }
    if n4 < n {
        let mut m = 0u8;
        for (i, &r) in r2[n4..].iter().enumerate() {
            m |= u8::from(r < t2) << i;
        }
        mask[n4 / 4] = m;
        k += m.count_ones() as usize;
    }
    k
}

/// Compaction of the rows with `r2 < t2` into `out` (`x, y, u, v` and, in `out.w`, their
/// `r2` — the caller turns it into weights — or, with `HARD`, the weight 1; `out.mask` gets
/// the inlier bits, four rows per byte), 4 rows per step by table-driven permutes. `out`'s
/// arrays must hold `n + PAD` entries and its mask `n.div_ceil(4)`. Returns the number of
/// inliers.
#[target_feature(enable = "avx2,fma")]
pub(super) fn gather<const HARD: bool>(
    d: &SoaData,
    r2: &[f64],
    t2: f64,
    out: &mut Inliers,
) -> usize {
    let n = d.len();
    let n4 = n / 4 * 4;
    let (x, y, u, v, r2) = (&d.x[..n], &d.y[..n], &d.u[..n], &d.v[..n], &r2[..n]);
    assert!(out.x.len() >= n + PAD && out.mask.len() >= n.div_ceil(4));
    let t2v = _mm256_set1_pd(t2);
    let ones = _mm256_set1_pd(1.0);
    let mut k = 0usize;
    let (px, py, pu, pv, pr) = (x.as_ptr(), y.as_ptr(), u.as_ptr(), v.as_ptr(), r2.as_ptr());
    let (ox, oy, ou, ov, ow, om) = (
        out.x.as_mut_ptr(),
        out.y.as_mut_ptr(),
        out.u.as_mut_ptr(),
        out.v.as_mut_ptr(),
        out.w.as_mut_ptr(),
        out.mask.as_mut_ptr(),
    );
    let table = PACK64.as_ptr();
    let mut j = 0;
    while j < n4 {
        // SAFETY: `j + 4 ≤ n4 ≤ n` for the loads; the stores write 4 lanes at `k ≤ j`, inside
        // the `n + PAD` entries of every output array, and one mask byte at `j / 4 <
        // n.div_ceil(4)` (asserted above); the table has 16 rows.
        unsafe {
            let r = _mm256_loadu_pd(pr.add(j));
            let m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r, t2v)) as usize;
            let perm = _mm256_loadu_si256(table.add(m).cast());
            let pack = |a: __m256d| {
                _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(a), perm))
            };
            _mm256_storeu_pd(ox.add(k), pack(_mm256_loadu_pd(px.add(j))));
            _mm256_storeu_pd(oy.add(k), pack(_mm256_loadu_pd(py.add(j))));
            _mm256_storeu_pd(ou.add(k), pack(_mm256_loadu_pd(pu.add(j))));
            _mm256_storeu_pd(ov.add(k), pack(_mm256_loadu_pd(pv.add(j))));
            // lanes past the packed ones are overwritten by the next step or the padding
            _mm256_storeu_pd(ow.add(k), if HARD { ones } else { pack(r) });
            *om.add(j / 4) = m as u8;
            k += m.count_ones() as usize;
        }
        j += 4;
    }
    if n4 < n {
        let mut m = 0u8;
        for i in n4..n {
            out.x[k] = x[i];
            out.y[k] = y[i];
            out.u[k] = u[i];
            out.v[k] = v[i];
            out.w[k] = if HARD { 1.0 } else { r2[i] };
            let ok = r2[i] < t2;
            m |= u8::from(ok) << (i - n4);
            k += usize::from(ok);
        }
        out.mask[n4 / 4] = m;
    }
    k
}

/// `prepare::moments` two points per register (`[x0, y0, x1, y1]`), two chains per sum.
#[target_feature(enable = "avx2,fma")]
pub(super) fn point_moments(p: &[Point2]) -> Moments {
    let n = p.len();
    // SAFETY: a `Point2` is 2 contiguous f64, so `p` is 2n of them.
    let flat: &[f64] = unsafe { std::slice::from_raw_parts(p.as_ptr().cast::<f64>(), 2 * n) };
    let p0 = [flat[0], flat[1]];
    let o = _mm256_set_pd(p0[1], p0[0], p0[1], p0[0]);
    let zero = _mm256_setzero_pd();
    let (mut s, mut q, mut c) = ([zero; 2], [zero; 2], [zero; 2]);
    let (mut lo, mut hi) = ([o; 2], [o; 2]);
    let body = 2 * (n - n % 4);
    let mut j = 0;
    while j < body {
        for l in 0..2 {
            let v = load(flat, j + 4 * l);
            let d = _mm256_sub_pd(v, o);
            s[l] = _mm256_add_pd(s[l], d);
            q[l] = _mm256_fmadd_pd(d, d, q[l]);
            c[l] = _mm256_fmadd_pd(d, _mm256_permute_pd::<0b0101>(d), c[l]);
            lo[l] = _mm256_min_pd(lo[l], v);
            hi[l] = _mm256_max_pd(hi[l], v);
        }
        j += 8;
    }
    let lanes = |a: __m256d| {
        let mut o = [0.0f64; 4];
        // SAFETY: `o` holds 4 f64.
        unsafe { _mm256_storeu_pd(o.as_mut_ptr(), a) };
        o
    };
    let pair = |a: [f64; 4]| [a[0] + a[2], a[1] + a[3]];
    let (sv, qv, cv) = (
        pair(lanes(_mm256_add_pd(s[0], s[1]))),
        pair(lanes(_mm256_add_pd(q[0], q[1]))),
        pair(lanes(_mm256_add_pd(c[0], c[1]))),
    );
    let (l4, h4) = (
        lanes(_mm256_min_pd(lo[0], lo[1])),
        lanes(_mm256_max_pd(hi[0], hi[1])),
    );
    let mut m = Moments {
        p0,
        s: sv,
        q: [qv[0], cv[0], qv[1]],
        lo: [l4[0].min(l4[2]), l4[1].min(l4[3])],
        hi: [h4[0].max(h4[2]), h4[1].max(h4[3])],
    };
    for a in &p[body / 2..] {
        m.add(a);
    }
    m
}
