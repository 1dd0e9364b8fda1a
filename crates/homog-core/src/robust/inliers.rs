//! The compacted inlier set of a model: the inliers' coordinates and weights copied into
//! contiguous arrays (padded with zero-weight entries to a multiple of [`PAD`]), so that every
//! pass after scoring — the LO/polish refits, the degeneracy tests, the LM polish — runs over
//! the inliers only, with unit-stride vectorised loops, instead of over all N points with a mask.

use super::isa::Isa;
use super::kernel::SoaData;
use super::prepare::Scramble;
use super::scorer::Scorer;

/// The arrays are padded with zero-weight entries to a multiple of this.
pub(crate) const PAD: usize = 4;

/// A set of rows as a bitset: bit `i % 64` of word `i / 64` for row `i`, sized for a number
/// of rows (the bits past it are clear).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct RowBits {
    words: Vec<u64>,
}

impl RowBits {
    /// Make it the empty set of `n` rows; its words, for a kernel to fill.
    pub fn clear(&mut self, n: usize) -> &mut [u64] {
        self.words.clear();
        self.words.resize(n.div_ceil(64), 0);
        &mut self.words
    }

    /// Add row `i` when `on` (a set bit stays set).
    #[inline(always)]
    pub fn set(&mut self, i: usize, on: bool) {
        self.words[i / 64] |= u64::from(on) << (i % 64);
    }

    /// The words, bit `i % 64` of word `i / 64` for row `i`.
    pub fn words(&self) -> &[u64] {
        &self.words
    }

    /// Whether row `i` is in the set.
    #[cfg(test)]
    pub fn contains(&self, i: usize) -> bool {
        (self.words[i / 64] >> (i % 64)) & 1 != 0
    }

    /// The rows in the set, in order.
    #[cfg(test)]
    pub fn ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(k, &w)| {
            let mut w = w;
            std::iter::from_fn(move || {
                (w != 0).then(|| {
                    let b = w.trailing_zeros() as usize;
                    w &= w - 1;
                    64 * k + b
                })
            })
        })
    }

    /// The number of rows in the set.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The bytes it holds (its capacity).
    pub fn capacity_bytes(&self) -> usize {
        self.words.capacity() * 8
    }
}

/// Inliers of one model (in the data's normalised frame).
#[derive(Debug, Clone, Default)]
pub(crate) struct Inliers {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// The scorer's weight of each inlier (> 0); 0 in the padding.
    pub w: Vec<f64>,
    /// Which rows of the data are inliers (a bitset rather than compacted row indices: only
    /// the polish's convergence test and the final mask read it).
    pub mask: RowBits,
    /// Number of rows of the data the mask covers.
    pub rows_n: usize,
    /// Number of inliers (the arrays hold `len` rounded up to [`PAD`]).
    pub len: usize,
}

impl Inliers {
    /// Compact the points where the scorer's weight at `r2` is positive (exactly the inliers,
    /// `r² < t²`) into these arrays, their weights beside them, and mark their rows: one
    /// branch-free pass (every row is written, the cursor advances on inliers). The count.
    pub fn compact<S: Scorer>(&mut self, isa: Isa, d: &SoaData, r2: &[f64], scorer: S) -> usize {
        let n = d.len();
        for a in self.columns() {
            a.resize(n + PAD, 0.0);
        }
        self.rows_n = n;
        let cols = [&d.x[..n], &d.y[..n], &d.u[..n], &d.v[..n]];
        let Inliers {
            x,
            y,
            u,
            v,
            w,
            mask,
            ..
        } = self;
        let out = [&mut x[..], &mut y[..], &mut u[..], &mut v[..], &mut w[..]];
        #[cfg(target_arch = "x86_64")]
        if let Isa::Avx2Fma(_) = isa {
            let mask = mask.clear(n);
            // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
            // detecting AVX2, FMA and POPCNT.
            #[allow(unsafe_code)]
            let k = unsafe {
                if S::HARD {
                    compact_avx2::<true>(cols, &r2[..n], scorer.threshold_sq(), out, mask)
                } else {
                    compact_avx2::<false>(cols, &r2[..n], scorer.threshold_sq(), out, mask)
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
        mask.clear(n);
        let k = compact_portable(cols, &r2[..n], scorer, out, mask);
        self.finish(k)
    }

    /// Only the rows of the inliers (`r2 < t2`, the scorer's support) and their count, not
    /// their coordinates, which keep whatever they held: for a last pass whose inliers are
    /// read only as rows and counted (one compare per row instead of a compaction).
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
        self.mask.ones()
    }

    /// The inlier mask in input order, where row `k` holds input `order`'s k-th (branch-free:
    /// one store per row, 64 rows per mask word).
    pub fn input_mask(&self, order: Scramble) -> Vec<bool> {
        let n = self.rows_n;
        let mut out = vec![false; n];
        let mut walk = order.walk();
        for (k, &w) in self.mask.words().iter().enumerate() {
            for b in 0..(n - 64 * k).min(64) {
                out[walk.step()] = (w >> b) & 1 != 0;
            }
        }
        out
    }

    /// Whether these are exactly the rows with `r2 < t2` (the support of the residuals `r2`
    /// over the same data), by one [`row_mask`] pass into the scratch `mask` — no compaction.
    pub fn is_support_of(&self, isa: Isa, r2: &[f64], t2: f64, mask: &mut RowBits) -> bool {
        let k = row_mask(isa, r2, t2, mask);
        k == self.len && r2.len() == self.rows_n && self.mask == *mask
    }

    /// Whether both hold the same rows.
    pub fn same_rows(&self, other: &Inliers) -> bool {
        self.rows_n == other.rows_n && self.mask == other.mask
    }

    /// The arrays up to the padding.
    pub fn padded(&self) -> usize {
        self.len.div_ceil(PAD) * PAD
    }

    /// The columns `x, y, u, v, w` up to the padding (what the kernels over the inliers read).
    #[inline]
    pub fn padded_columns(&self) -> [&[f64]; 5] {
        let n = self.padded();
        [
            &self.x[..n],
            &self.y[..n],
            &self.u[..n],
            &self.v[..n],
            &self.w[..n],
        ]
    }
}

/// The rows with `r2 < t2` into `mask` (made a set of `r2.len()` rows); their count.
pub(crate) fn row_mask(isa: Isa, r2: &[f64], t2: f64, mask: &mut RowBits) -> usize {
    #[cfg(target_arch = "x86_64")]
    if let Isa::Avx2Fma(_) = isa {
        let words = mask.clear(r2.len());
        // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
        // detecting AVX2 and FMA.
        #[allow(unsafe_code)]
        unsafe {
            row_mask_avx2(r2, t2, words);
        }
        return mask.count();
    }
    let _ = isa;
    mask.clear(r2.len());
    for (i, &r) in r2.iter().enumerate() {
        mask.set(i, r < t2);
    }
    mask.count()
}

/// [`Inliers::compact`] in plain Rust: `cols` are the data's `x, y, u, v`, `out` the inlier
/// arrays `x, y, u, v, w` (each at least `n + PAD` long), `mask` the (empty) row set.
fn compact_portable<S: Scorer>(
    [x, y, u, v]: [&[f64]; 4],
    r2: &[f64],
    scorer: S,
    [ox, oy, ou, ov, ow]: [&mut [f64]; 5],
    mask: &mut RowBits,
) -> usize {
    let mut k = 0usize;
    for (i, &r) in r2.iter().enumerate() {
        let w = scorer.weight(r);
        ox[k] = x[i];
        oy[k] = y[i];
        ou[k] = u[i];
        ov[k] = v[i];
        ow[k] = w;
        let ok = w > 0.0;
        mask.set(i, ok);
        k += usize::from(ok);
    }
    k
}

/// For each 4-bit inlier mask, the 32-bit lane permutation that packs the selected f64 lanes
/// first (f64 lane `i` = 32-bit lanes `2i, 2i + 1`).
#[cfg(target_arch = "x86_64")]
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

/// The bits of the rows with `r2 < t2` into `words` (a [`RowBits`]'s, one per 64 rows, each
/// overwritten): each 4-row compare's movemask ORed in at bit `j % 64`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(unsafe_code)]
fn row_mask_avx2(r2: &[f64], t2: f64, words: &mut [u64]) {
    use std::arch::x86_64::{
        _mm256_cmp_pd, _mm256_loadu_pd, _mm256_movemask_pd, _mm256_set1_pd, _CMP_LT_OQ,
    };
    let t2v = _mm256_set1_pd(t2);
    for (word, rows) in words.iter_mut().zip(r2.chunks(64)) {
        let mut m = 0u64;
        let steps = rows.chunks_exact(4);
        let tail = steps.remainder();
        for (s, chunk) in steps.enumerate() {
            // SAFETY: `chunk` holds 4 entries
            let r = unsafe { _mm256_loadu_pd(chunk.as_ptr()) };
            let bits = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r, t2v)) as u64;
            m |= bits << (4 * s);
        }
        let done = rows.len() - tail.len();
        for (i, &r) in tail.iter().enumerate() {
            m |= u64::from(r < t2) << (done + i);
        }
        *word = m;
    }
}

/// [`compact_portable`] with AVX2: the rows with `r2 < t2` into `out` (`x, y, u, v` and, in
/// `w`, their `r2` — the caller turns it into weights — or, with `HARD`, the weight 1; `mask`,
/// a [`RowBits`]'s words, all clear, gets the inlier bits: each step's 4-bit movemask ORed
/// into a register at bit `j % 64`, stored once per word), 4 rows per step by table-driven
/// permutes. The number of inliers.
///
/// Its memory safety does not depend on the caller: the stores go through raw pointers (a
/// bounds-checked store per lane would cost the compaction its speed), so the lengths they
/// rely on are checked here with `assert!` — real asserts, not `debug_assert!`, since a
/// release build relies on them, and cheap: once per call, not per row — and every store is
/// within them (see the SAFETY comment in the loop).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
#[allow(unsafe_code)]
fn compact_avx2<const HARD: bool>(
    [x, y, u, v]: [&[f64]; 4],
    r2: &[f64],
    t2: f64,
    [ox, oy, ou, ov, ow]: [&mut [f64]; 5],
    mask: &mut [u64],
) -> usize {
    use std::arch::x86_64::{
        __m256d, _mm256_castpd_si256, _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_loadu_pd,
        _mm256_loadu_si256, _mm256_movemask_pd, _mm256_permutevar8x32_epi32, _mm256_set1_pd,
        _mm256_storeu_pd, _CMP_LT_OQ,
    };
    let n = r2.len();
    let n4 = n / 4 * 4;
    // the loads read 4 entries at j < n4 ≤ n of every input
    assert!([x.len(), y.len(), u.len(), v.len()] == [n; 4]);
    // the stores write 4 lanes at k ≤ j < n, so every output needs n + PAD entries (PAD = 4)
    assert!([ox.len(), oy.len(), ou.len(), ov.len(), ow.len()]
        .iter()
        .all(|&l| l >= n + PAD));
    // one mask word per 64 rows
    assert!(mask.len() >= n.div_ceil(64));
    let t2v = _mm256_set1_pd(t2);
    let ones = _mm256_set1_pd(1.0);
    let mut k = 0usize;
    let (px, py, pu, pv, pr) = (x.as_ptr(), y.as_ptr(), u.as_ptr(), v.as_ptr(), r2.as_ptr());
    let (qx, qy, qu, qv, qw) = (
        ox.as_mut_ptr(),
        oy.as_mut_ptr(),
        ou.as_mut_ptr(),
        ov.as_mut_ptr(),
        ow.as_mut_ptr(),
    );
    let table = PACK64.as_ptr();
    let mut j = 0;
    // one mask word per 64 rows, built in a register and stored once
    for word in mask.iter_mut() {
        let end = n4.min(j + 64);
        if j == end {
            break;
        }
        let mut bits = 0u64;
        while j < end {
            // SAFETY: `j + 4 ≤ n4 ≤ n` for the loads; the stores write 4 lanes at `k ≤ j`,
            // inside the `n + PAD` entries of every output array (asserted above); `m < 16`,
            // the table's rows.
            unsafe {
                let r = _mm256_loadu_pd(pr.add(j));
                let m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r, t2v)) as u32;
                let perm = _mm256_loadu_si256(table.add(m as usize).cast());
                let pack = |a: __m256d| {
                    _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(a), perm))
                };
                _mm256_storeu_pd(qx.add(k), pack(_mm256_loadu_pd(px.add(j))));
                _mm256_storeu_pd(qy.add(k), pack(_mm256_loadu_pd(py.add(j))));
                _mm256_storeu_pd(qu.add(k), pack(_mm256_loadu_pd(pu.add(j))));
                _mm256_storeu_pd(qv.add(k), pack(_mm256_loadu_pd(pv.add(j))));
                // lanes past the packed ones are overwritten by the next step or the padding
                _mm256_storeu_pd(qw.add(k), if HARD { ones } else { pack(r) });
                bits |= u64::from(m) << (j % 64);
                k += m.count_ones() as usize;
            }
            j += 4;
        }
        *word = bits;
    }
    // the last rows
    for i in n4..n {
        ox[k] = x[i];
        oy[k] = y[i];
        ou[k] = u[i];
        ov[k] = v[i];
        ow[k] = if HARD { 1.0 } else { r2[i] };
        let ok = r2[i] < t2;
        mask[i / 64] |= u64::from(ok) << (i % 64);
        k += usize::from(ok);
    }
    k
}

#[cfg(test)]
mod tests {
    use super::super::local_opt::moments;
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn compaction_keeps_the_inliers_in_order_and_pads_with_zero_weight() {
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
            s.compact(Isa::detect(), &d, &r2, MsacScorer { threshold_sq: 1.0 }),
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
        }
    }

    #[test]
    fn row_bits_set_test_iterate_count_and_compare() {
        let mut a = RowBits::default();
        assert_eq!(a.clear(130).len(), 3);
        for i in [0, 5, 63, 64, 127, 129] {
            a.set(i, true);
        }
        a.set(7, false);
        assert!(a.contains(63) && a.contains(64) && !a.contains(7) && !a.contains(128));
        assert_eq!(a.ones().collect::<Vec<_>>(), [0, 5, 63, 64, 127, 129]);
        assert_eq!(a.count(), 6);
        let mut b = a.clone();
        assert_eq!(a, b);
        b.set(1, true);
        assert_ne!(a, b);
        // clearing empties the set, and sets of different sizes differ
        b.clear(130);
        assert_eq!((b.count(), b.ones().next()), (0, None));
        let mut c = RowBits::default();
        c.clear(200);
        assert_ne!(b, c);
    }

    #[test]
    fn both_kernels_compact_and_sum_the_same() {
        // every 4-bit inlier pattern appears, plus a tail of 3; and sizes at and just past
        // whole mask words
        for n in [16 * 4 * 3 + 3, 128, 130, 67, 3] {
            both_kernels_agree_at(n);
        }
    }

    fn both_kernels_agree_at(n: u32) {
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
            let sc = super::super::scorer::TukeyScorer {
                threshold_sq: scorer_t2,
            };
            let want: Vec<usize> = (0..n as usize).filter(|&i| r2[i] < scorer_t2).collect();
            let (mut a, mut b) = (Inliers::default(), Inliers::default());
            let ka = a.compact(Isa::Baseline, &d, &r2, sc);
            let kb = b.compact(Isa::detect(), &d, &r2, sc);
            assert_eq!((ka, kb), (want.len(), want.len()), "n = {n}");
            assert_eq!(a.rows().collect::<Vec<_>>(), want, "n = {n}");
            assert_eq!(b.rows().collect::<Vec<_>>(), want, "n = {n}");
            assert!(a.same_rows(&b));
            for isa in [Isa::Baseline, Isa::detect()] {
                let mut c = Inliers::default();
                assert_eq!(c.mark_rows(isa, &r2, scorer_t2), ka, "{isa:?}, n = {n}");
                assert!(c.same_rows(&a), "{isa:?}, n = {n}");
                // the support test agrees, and tells a changed set
                let mut scratch = RowBits::default();
                assert!(a.is_support_of(isa, &r2, scorer_t2, &mut scratch));
                let mut moved = r2.clone();
                moved[n as usize / 2] = if moved[n as usize / 2] < scorer_t2 {
                    4.0
                } else {
                    0.25
                };
                assert!(!a.is_support_of(isa, &moved, scorer_t2, &mut scratch));
            }
            let p = a.padded();
            assert_eq!(&a.w[..p], &b.w[..p]);
            assert_eq!(&a.u[..p], &b.u[..p]);
            let (ma, mb) = (moments(Isa::Baseline, &a), moments(Isa::detect(), &b));
            for k in 0..4 {
                for e in 0..6 {
                    assert!((ma[k][e] - mb[k][e]).abs() < 1e-12 * (1.0 + ma[k][e].abs()));
                }
            }
        }
    }
}
