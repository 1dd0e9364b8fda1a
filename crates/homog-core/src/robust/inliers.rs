//! The compacted inlier set of a model: the inliers' coordinates and weights copied into
//! contiguous arrays (padded with zero-weight entries to a multiple of [`PAD`]), so that every
//! pass after scoring — the LO/polish refits, the degeneracy tests, the LM polish — runs over
//! the inliers only, with unit-stride vectorised loops, instead of over all N points with a mask.

use super::kernel::{fma, Isa, SoaData};
use super::prepare::Scramble;
use super::scorer::Scorer;
#[cfg(target_arch = "x86_64")]
use super::simd;

/// The arrays are padded with zero-weight entries to a multiple of this.
pub(crate) const PAD: usize = 4;

/// Inliers of one model (in the data's normalised frame).
#[derive(Debug, Clone, Default)]
pub(crate) struct Inliers {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// The scorer's weight of each inlier (> 0); 0 in the padding.
    pub w: Vec<f64>,
    /// Which rows of the data are inliers: bit `i % 4` of byte `i / 4` for row `i` (one byte
    /// per 4 rows, as the compaction's 4-row steps produce them, instead of compacted row
    /// indices — a 16-byte shuffle and store per step, for what only the polish's convergence
    /// test and the final mask read).
    pub mask: Vec<u8>,
    /// Number of rows of the data the mask covers.
    pub rows_n: usize,
    /// Number of inliers (the arrays hold `len` rounded up to [`PAD`]).
    pub len: usize,
}

impl Inliers {
    /// The points where the scorer's weight at `r2` is positive (exactly the inliers,
    /// `r² < t²`): one branch-free pass (every row is written, the cursor advances on inliers).
    pub fn gather<S: Scorer>(&mut self, isa: Isa, d: &SoaData, r2: &[f64], scorer: S) -> usize {
        let n = d.len();
        for a in self.columns() {
            a.resize(n + PAD, 0.0);
        }
        self.mask.resize(n.div_ceil(4), 0);
        self.rows_n = n;
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2Fma {
            // SAFETY: `Isa::Avx2Fma` is only produced after run-time detection.
            #[allow(unsafe_code)]
            let k = unsafe {
                if S::HARD {
                    simd::gather::<true>(d, r2, scorer.threshold_sq(), self)
                } else {
                    simd::gather::<false>(d, r2, scorer.threshold_sq(), self)
                }
            };
            if !S::HARD {
                for w in &mut self.w[..k] {
                    *w = scorer.weight(*w); // the kernel left r² there
                }
            }
            return self.finish(k);
        }
        let _ = isa;
        let (x, y, u, v, r2) = (&d.x[..n], &d.y[..n], &d.u[..n], &d.v[..n], &r2[..n]);
        let (ox, oy, ou, ov, ow) = (
            &mut self.x[..n + PAD],
            &mut self.y[..n + PAD],
            &mut self.u[..n + PAD],
            &mut self.v[..n + PAD],
            &mut self.w[..n + PAD],
        );
        let mut k = 0usize;
        for (b, byte) in self.mask.iter_mut().enumerate() {
            let mut m = 0u8;
            for i in 4 * b..(4 * b + 4).min(n) {
                let w = scorer.weight(r2[i]);
                ox[k] = x[i];
                oy[k] = y[i];
                ou[k] = u[i];
                ov[k] = v[i];
                ow[k] = w;
                let ok = w > 0.0;
                m |= u8::from(ok) << (i - 4 * b);
                k += usize::from(ok);
            }
            *byte = m;
        }
        self.finish(k)
    }

    /// Only the rows of the inliers (`r2 < t2`, the scorer's support) and their count, not
    /// their coordinates, which keep whatever they held: for a last pass whose inliers are
    /// read only as rows and counted (one compare per 4 rows instead of a compaction).
    pub fn mark_rows(&mut self, isa: Isa, r2: &[f64], t2: f64) -> usize {
        let n = r2.len();
        self.len = row_mask(isa, r2, t2, &mut self.mask);
        self.rows_n = n;
        self.len
    }

    /// The five f64 columns.
    fn columns(&mut self) -> [&mut Vec<f64>; 5] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.u,
            &mut self.v,
            &mut self.w,
        ]
    }

    /// Zero the padding after `k` inliers.
    fn finish(&mut self, k: usize) -> usize {
        let padded = k.div_ceil(PAD) * PAD;
        for a in self.columns() {
            a[k..padded].fill(0.0);
        }
        self.len = k;
        k
    }

    /// Rows of the inliers (in the sorted data), in order.
    #[cfg(test)]
    pub fn rows(&self) -> impl Iterator<Item = usize> + '_ {
        let bytes = &self.mask[..self.rows_n.div_ceil(4)];
        bytes.iter().enumerate().flat_map(|(b, &m)| {
            (0..4)
                .filter(move |i| m & (1 << i) != 0)
                .map(move |i| 4 * b + i)
        })
    }

    /// The inlier mask in input order, where row `k` holds input `order`'s k-th (branch-free:
    /// one store per row, four rows per mask byte).
    pub fn input_mask(&self, order: Scramble) -> Vec<bool> {
        let n = self.rows_n;
        let mut out = vec![false; n];
        let mut inputs = order.inputs();
        for &m in &self.mask[..n.div_ceil(4)] {
            for (b, i) in (0..4).zip(inputs.by_ref()) {
                out[i] = (m >> b) & 1 != 0;
            }
        }
        out
    }

    /// Whether these are exactly the rows with `r2 < t2` (the support of the residuals `r2`
    /// over the same data), by one [`row_mask`] pass into the scratch `mask` — no compaction.
    pub fn is_support_of(&self, isa: Isa, r2: &[f64], t2: f64, mask: &mut Vec<u8>) -> bool {
        let k = row_mask(isa, r2, t2, mask);
        let nb = self.rows_n.div_ceil(4);
        k == self.len && mask.len() == nb && self.mask[..nb] == mask[..]
    }

    /// Whether both hold the same rows.
    pub fn same_rows(&self, other: &Inliers) -> bool {
        let nb = self.rows_n.div_ceil(4);
        self.rows_n == other.rows_n && self.mask[..nb] == other.mask[..nb]
    }

    /// The arrays up to the padding.
    pub fn padded(&self) -> usize {
        self.len.div_ceil(PAD) * PAD
    }
}

/// The inlier bits of the rows with `r2 < t2` into `mask` (resized to `r2.len().div_ceil(4)`
/// bytes, bit `i % 4` of byte `i / 4` for row `i`, as the compaction writes them); the count.
pub(crate) fn row_mask(isa: Isa, r2: &[f64], t2: f64, mask: &mut Vec<u8>) -> usize {
    let n = r2.len();
    mask.resize(n.div_ceil(4), 0);
    #[cfg(target_arch = "x86_64")]
    if isa == Isa::Avx2Fma {
        // SAFETY: `Isa::Avx2Fma` is only produced after run-time detection.
        #[allow(unsafe_code)]
        return unsafe { simd::row_mask(r2, t2, mask) };
    }
    let _ = isa;
    let mut k = 0usize;
    for (b, chunk) in mask.iter_mut().zip(r2.chunks(4)) {
        let mut m = 0u8;
        for (i, &r) in chunk.iter().enumerate() {
            m |= u8::from(r < t2) << i;
        }
        *b = m;
        k += m.count_ones() as usize;
    }
    k
}

/// Weighted moment sums of the refit's normal matrix (see `local_opt.rs`):
/// `acc[k][e] = Σᵢ wᵢ·fₖ(uᵢ, vᵢ)·ppᵀ[e]` with `f = (1, u, v, u² + v²)` and the six unique
/// entries of `ppᵀ` (`xx, xy, x, yy, y, 1`), `p = (x, y, 1)`. Two passes of twelve
/// accumulators in `PAD` independent lanes, which LLVM keeps in vector registers.
#[inline(always)]
fn moments_impl<const FMA: bool>(s: &Inliers) -> [[f64; 6]; 4] {
    let n = s.padded();
    let (x, y, u, v, w) = (&s.x[..n], &s.y[..n], &s.u[..n], &s.v[..n], &s.w[..n]);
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
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::Avx2Fma` is only produced after run-time detection.
        #[allow(unsafe_code)]
        Isa::Avx2Fma => unsafe { simd::moments(s) },
        _ => moments_impl::<false>(s),
    }
}

/// Sums `(n, Σu, Σv, Σu², Σuv, Σv²)` over the inliers' destination points — all of them, or,
/// with `line = Some((c, n, tol))`, those within `tol` of the line through `c` with unit
/// normal `n` — and the number farther than `tol` from that line.
#[inline(always)]
fn line_sums_impl<const FMA: bool>(
    s: &Inliers,
    line: Option<([f64; 2], [f64; 2], f64)>,
) -> ([f64; 6], usize) {
    let n = s.padded();
    let (u, v, w) = (&s.u[..n], &s.v[..n], &s.w[..n]);
    let (c, nrm, tol) = line.unwrap_or(([0.0; 2], [0.0; 2], f64::INFINITY));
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

/// See `line_sums_impl`.
pub(crate) fn line_sums(
    isa: Isa,
    s: &Inliers,
    line: Option<([f64; 2], [f64; 2], f64)>,
) -> ([f64; 6], usize) {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::Avx2Fma` is only produced after run-time detection.
        #[allow(unsafe_code)]
        Isa::Avx2Fma => unsafe { simd::line_sums(s, line) },
        _ => line_sums_impl::<false>(s, line),
    }
}

#[cfg(test)]
mod tests {
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn gather_keeps_the_inliers_in_order_and_pads_with_zero_weight() {
        let n = 11;
        let d = SoaData {
            x: (0..n).map(f64::from).collect(),
            y: (0..n).map(|i| f64::from(i) * 2.0).collect(),
            u: (0..n).map(|i| f64::from(i) * 3.0).collect(),
            v: (0..n).map(|i| f64::from(i) * 4.0).collect(),
        };
        let r2: Vec<f64> = (0..n).map(|i| if i % 3 == 0 { 0.5 } else { 2.0 }).collect();
        let mut s = Inliers::default();
        assert_eq!(
            s.gather(Isa::detect(), &d, &r2, MsacScorer { threshold_sq: 1.0 }),
            4
        );
        assert_eq!(s.rows().collect::<Vec<_>>(), [0, 3, 6, 9]);
        // the mask-only pass marks the same rows, on both kernels
        for isa in [Isa::Baseline, Isa::detect()] {
            let mut m = Inliers::default();
            assert_eq!(m.mark_rows(isa, &r2, 1.0), 4);
            assert!(m.same_rows(&s), "{isa:?}");
        }
        // rows 0, 3, 6, 9 are inliers; row k holds input `order`'s k-th
        let order = Scramble::new(n as usize);
        let mut want = vec![false; n as usize];
        for (k, i) in order.inputs().enumerate() {
            want[i] = k % 3 == 0;
        }
        assert_eq!(s.input_mask(order), want);
        assert_eq!(&s.u[..4], &[0.0, 9.0, 18.0, 27.0]);
        // moments equal the direct sums, on both kernels
        for isa in [Isa::Baseline, Isa::detect()] {
            let m = moments(isa, &s);
            let direct: f64 = [0.0f64, 3.0, 6.0, 9.0]
                .iter()
                .map(|x| x * x * 3.0 * x)
                .sum();
            assert!((m[1][0] - direct).abs() < 1e-9 * direct, "{isa:?}");
            assert_eq!(m[0][5], 4.0);
            let (sums, far) = line_sums(isa, &s, None);
            assert_eq!((sums[0], far), (4.0, 0));
            assert_eq!(sums[1], 54.0);
        }
    }

    #[test]
    fn both_kernels_gather_and_sum_the_same() {
        // every 4-bit inlier pattern appears, plus a tail of 3
        let n = 16 * 4 * 3 + 3;
        let d = SoaData {
            x: (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect(),
            y: (0..n).map(|i| (f64::from(i) * 0.11).cos()).collect(),
            u: (0..n).map(|i| (f64::from(i) * 0.23).sin() * 1.1).collect(),
            v: (0..n).map(|i| (f64::from(i) * 0.05).cos() * 0.9).collect(),
        };
        let r2: Vec<f64> = (0..n as usize)
            .map(|i| {
                if (i / 4 / 3) & (1 << (i % 4)) != 0 || i >= n as usize - 2 {
                    0.25
                } else {
                    4.0
                }
            })
            .collect();
        for scorer_t2 in [1.0, 0.5] {
            let sc = super::super::scorer::MagsacScorer {
                threshold_sq: scorer_t2,
            };
            let (mut a, mut b) = (Inliers::default(), Inliers::default());
            let ka = a.gather(Isa::Baseline, &d, &r2, sc);
            let kb = b.gather(Isa::detect(), &d, &r2, sc);
            assert_eq!(ka, kb);
            assert_eq!(a.rows().collect::<Vec<_>>(), b.rows().collect::<Vec<_>>());
            assert!(a.same_rows(&b));
            let mut c = Inliers::default();
            assert_eq!(c.mark_rows(Isa::detect(), &r2, scorer_t2), ka);
            assert!(c.same_rows(&a));
            let p = a.padded();
            assert_eq!(&a.w[..p], &b.w[..p]);
            assert_eq!(&a.u[..p], &b.u[..p]);
            let (ma, mb) = (moments(Isa::Baseline, &a), moments(Isa::detect(), &b));
            for k in 0..4 {
                for e in 0..6 {
                    assert!((ma[k][e] - mb[k][e]).abs() < 1e-12 * (1.0 + ma[k][e].abs()));
                }
            }
            let line = Some(([0.1, 0.2], [0.6, 0.8], 0.3));
            let (la, fa) = line_sums(Isa::Baseline, &a, line);
            let (lb, fb) = line_sums(Isa::detect(), &b, line);
            assert_eq!(fa, fb);
            for e in 0..6 {
                assert!((la[e] - lb[e]).abs() < 1e-12 * (1.0 + la[e].abs()));
            }
        }
    }
}
