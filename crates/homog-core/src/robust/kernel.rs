//! The scoring kernel: forward residuals of one hypothesis over structure-of-arrays data,
//! combined with the scorer's cost, the SPRT test and the exact early bail.
//!
//! Portability with speed: the generic kernel is compiled twice by `isa_dispatch!` — for the
//! baseline target and for AVX2 + FMA, chosen at run time (`isa.rs`). Two code-generation
//! rules keep it fast: `mul_add` only in the FMA instantiation (elsewhere it is a libm call),
//! and integer inlier counts (mixing float selects made LLVM emit branches).

use super::isa::{fma, isa_dispatch, Isa};
use super::scorer::Scorer;
use super::sprt::Sprt;

/// Points per block (at most): residuals are computed a block at a time (vectorised), then
/// the SPRT and the bail are checked once per block.
pub(crate) const BLOCK: usize = 256;

/// The scoring kernel's residual buffer, owned by the caller so that it is not zeroed on
/// every hypothesis (at 80 % outliers that memset was 5 % of the instructions).
pub(crate) type Block = [f64; BLOCK];

/// Where the scoring kernel writes a hypothesis's squared residuals.
pub(crate) enum Residuals<'a> {
    /// Into the caller's per-point array, kept (complete when the outcome is
    /// [`Outcome::Scored`], as far as it got otherwise).
    Keep(&'a mut [f64]),
    /// Into a block-sized buffer reused block after block: discarded.
    Discard(&'a mut Block),
}

/// Correspondences as structure of arrays (the loop keeps them Hartley-normalised).
#[derive(Debug, Clone, Default)]
pub struct SoaData {
    /// Source x.
    pub x: Vec<f64>,
    /// Source y.
    pub y: Vec<f64>,
    /// Destination x.
    pub u: Vec<f64>,
    /// Destination y.
    pub v: Vec<f64>,
}

impl SoaData {
    /// Copy correspondences into structure-of-arrays form (no normalisation).
    ///
    /// ```
    /// use homog_core::{robust::SoaData, Point2};
    /// let d = SoaData::from_points(&[Point2::new(1.0, 2.0)], &[Point2::new(3.0, 4.0)]);
    /// assert_eq!((d.x[0], d.v[0], d.len()), (1.0, 4.0, 1));
    /// ```
    pub fn from_points(src: &[crate::Point2], dst: &[crate::Point2]) -> Self {
        SoaData {
            x: src.iter().map(|p| p.x).collect(),
            y: src.iter().map(|p| p.y).collect(),
            u: dst.iter().map(|p| p.x).collect(),
            v: dst.iter().map(|p| p.y).collect(),
        }
    }

    /// Number of correspondences.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Full MSAC score of one hypothesis (row-major H, no SPRT, no bail): `(cost, inliers)` on
/// the chosen kernel. The robust loop's inner kernel, exposed for benchmarks and tests.
///
/// ```
/// use homog_core::{robust::{msac_score, Isa, SoaData}, Point2};
/// let d = SoaData::from_points(&[Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)], &[Point2::new(0.0, 0.0), Point2::new(5.0, 1.0)]);
/// let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
/// assert_eq!(msac_score(Isa::Baseline, &id, &d, 9.0), (9.0, 1));
/// ```
pub fn msac_score(isa: Isa, h: &[f64; 9], d: &SoaData, threshold_sq: f64) -> (f64, usize) {
    thread_local! {
        static BUF: std::cell::RefCell<Block> = const { std::cell::RefCell::new([0.0; BLOCK]) };
    }
    let scorer = super::scorer::MsacScorer { threshold_sq };
    let run = |buf: &mut Block| {
        score_out(
            isa,
            h,
            d,
            scorer,
            f64::INFINITY,
            usize::MAX,
            None,
            Residuals::Discard(buf),
        )
    };
    let outcome = BUF.with(|b| match b.try_borrow_mut() {
        Ok(mut buf) => run(&mut buf),
        Err(_) => run(&mut [0.0; BLOCK]),
    });
    match outcome {
        Outcome::Scored { cost, inliers } => (cost, inliers),
        _ => (f64::INFINITY, 0),
    }
}

/// What scoring one hypothesis gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Outcome {
    /// Fully scored.
    Scored { cost: f64, inliers: usize },
    /// Rejected by SPRT after `evaluated` points (`inliers` among them).
    SprtRejected { evaluated: usize, inliers: usize },
    /// Its running cost passed the best cost (and it cannot reach the best's inlier count):
    /// it cannot win. After `evaluated` points, `inliers` among them.
    Bailed { evaluated: usize, inliers: usize },
}

#[inline(always)]
fn residuals_impl<const FMA: bool>(
    h: &[f64; 9],
    x: &[f64],
    y: &[f64],
    u: &[f64],
    v: &[f64],
    out: &mut [f64],
) {
    let n = out.len();
    let (x, y, u, v) = (&x[..n], &y[..n], &u[..n], &v[..n]);
    for j in 0..n {
        let w = fma::<FMA>(h[6], x[j], fma::<FMA>(h[7], y[j], h[8]));
        let iw = 1.0 / w;
        let a = fma::<FMA>(h[0], x[j], fma::<FMA>(h[1], y[j], h[2])) * iw - u[j];
        let b = fma::<FMA>(h[3], x[j], fma::<FMA>(h[4], y[j], h[5])) * iw - v[j];
        out[j] = fma::<FMA>(a, a, b * b);
    }
}

/// Lanes of the partial sums: a single running float sum is a serial dependency chain that
/// LLVM may not reorder, so the block is summed in `LANES` independent accumulators.
const LANES: usize = 8;

/// The cost and the inlier count of a block of squared residuals. On the baseline path the
/// count is kept in f64 lanes (exact below 2⁵³): integer lanes from a float compare were
/// extracted to eight scalar adds there (SSE2 has no 64-bit lane compare), which is slower;
/// on the AVX2 path integer lanes are the faster choice.
/// With `BOUND`, the sum is of [`Scorer::cost_bound`] instead of [`Scorer::cost`].
#[inline(always)]
fn block_cost<S: Scorer, const FMA: bool, const BOUND: bool>(
    buf: &[f64],
    scorer: S,
    t2: f64,
) -> (f64, usize) {
    let cost = |r2: f64| {
        if BOUND {
            scorer.cost_bound(r2)
        } else {
            scorer.cost(r2)
        }
    };
    let mut acc = [0.0f64; LANES];
    let mut cnt = [0u64; LANES];
    let mut cnt_f = [0.0f64; LANES];
    let chunks = buf.chunks_exact(LANES);
    let tail = chunks.remainder();
    for ch in chunks {
        for l in 0..LANES {
            acc[l] += cost(ch[l]);
            if FMA {
                cnt[l] += u64::from(ch[l] < t2);
            } else {
                cnt_f[l] += if ch[l] < t2 { 1.0 } else { 0.0 };
            }
        }
    }
    let mut c: f64 = acc.iter().sum();
    let mut k = if FMA {
        cnt.iter().sum::<u64>()
    } else {
        cnt_f.iter().sum::<f64>() as u64
    };
    for &r2 in tail {
        c += cost(r2);
        k += u64::from(r2 < t2);
    }
    (c, k as usize)
}

#[inline(always)]
fn score_impl<S: Scorer, const FMA: bool>(
    h: &[f64; 9],
    d: &SoaData,
    scorer: S,
    best_cost: f64,
    best_inliers: usize,
    sprt: Option<&Sprt>,
    mut out: Residuals<'_>,
) -> Outcome {
    let n = d.len();
    let t2 = scorer.threshold_sq();
    let (mut cost, mut inliers, mut llr) = (0.0f64, 0usize, 0.0f64);
    let mut start = 0;
    // Blocks grow from SPRT's first block (the fewest points that can reject a model) to
    // BLOCK: a bad model is usually rejected within the first, and the per-block checks are
    // cheap beside the residuals.
    let mut len = sprt.map_or(BLOCK, |s| s.first_block.min(BLOCK));
    // A bounded scorer's exact cost is summed once at the end, over the kept residuals; the
    // running cost (for the bail) is then its lower bound.
    let bounded = S::BOUNDED && matches!(out, Residuals::Keep(_));
    while start < n {
        let end = (start + len).min(n);
        let len_now = end - start;
        let dst = match &mut out {
            Residuals::Keep(o) => &mut o[start..end],
            Residuals::Discard(b) => &mut b[..len_now],
        };
        residuals_impl::<FMA>(
            h,
            &d.x[start..end],
            &d.y[start..end],
            &d.u[start..end],
            &d.v[start..end],
            dst,
        );
        let (c, k) = if bounded {
            block_cost::<S, FMA, true>(dst, scorer, t2)
        } else {
            block_cost::<S, FMA, false>(dst, scorer, t2)
        };
        cost += c;
        inliers += k;
        if let Some(s) = sprt {
            llr += k as f64 * s.log_in + (len_now - k) as f64 * s.log_out;
            if llr > s.log_a {
                return Outcome::SprtRejected {
                    evaluated: end,
                    inliers,
                };
            }
        }
        // it can neither win on cost nor reach more inliers than the best
        if cost > best_cost && inliers + (n - end) <= best_inliers {
            return Outcome::Bailed {
                evaluated: end,
                inliers,
            };
        }
        start = end;
        len = (2 * len).min(BLOCK);
    }
    if let (true, Residuals::Keep(o)) = (bounded, &out) {
        cost = cost_of(&o[..n], scorer).0;
    }
    Outcome::Scored { cost, inliers }
}

isa_dispatch! {
    /// Score one hypothesis (row-major H in the data's frame), its squared residuals written
    /// to `out`. It bails out once it can neither cost less than `best` nor have more inliers
    /// than `best_inliers`, or when `sprt` rejects it.
    pub(crate) fn score_out<S: Scorer>(h: &[f64; 9], d: &SoaData, scorer: S, best: f64, best_inliers: usize, sprt: Option<&Sprt>, out: Residuals<'_>) -> Outcome
        => score_impl;
}

/// Score one hypothesis without SPRT, keeping its squared residuals in `out` (complete when
/// the outcome is [`Outcome::Scored`]); it bails out as soon as it costs more than `best`.
pub(crate) fn score_into<S: Scorer>(
    isa: Isa,
    h: &[f64; 9],
    d: &SoaData,
    scorer: S,
    best: f64,
    out: &mut [f64],
) -> Outcome {
    score_out(
        isa,
        h,
        d,
        scorer,
        best,
        usize::MAX,
        None,
        Residuals::Keep(out),
    )
}

#[inline(always)]
fn residuals_all<const FMA: bool>(h: &[f64; 9], d: &SoaData, out: &mut [f64]) {
    residuals_impl::<FMA>(h, &d.x, &d.y, &d.u, &d.v, out);
}

isa_dispatch! {
    /// Squared forward residuals of every point.
    pub(crate) fn residuals(h: &[f64; 9], d: &SoaData, out: &mut [f64]) -> () => residuals_all;
}

/// `(Σ cost, Σ r² over inliers, inliers)` of squared residuals under the scorer, in independent
/// lanes (vectorised).
pub(crate) fn cost_of<S: Scorer>(r2: &[f64], scorer: S) -> (f64, f64, usize) {
    let t2 = scorer.threshold_sq();
    let mut acc = [0.0f64; LANES];
    let mut ss = [0.0f64; LANES];
    let mut cnt = [0u64; LANES];
    let chunks = r2.chunks_exact(LANES);
    let tail = chunks.remainder();
    for ch in chunks {
        for l in 0..LANES {
            acc[l] += scorer.cost(ch[l]);
            ss[l] += if ch[l] < t2 { ch[l] } else { 0.0 };
            cnt[l] += u64::from(ch[l] < t2);
        }
    }
    let (mut c, mut s, mut k): (f64, f64, u64) =
        (acc.iter().sum(), ss.iter().sum(), cnt.iter().sum());
    for &r in tail {
        c += scorer.cost(r);
        s += if r < t2 { r } else { 0.0 };
        k += u64::from(r < t2);
    }
    (c, s, k as usize)
}

/// Score `h` over `d` to the end (no SPRT, no bail) on `isa`, keeping the squared residuals in
/// `kept` or discarding them: `(cost, inliers)`. For the kernels' tests.
#[cfg(test)]
pub(crate) fn score_fully<S: Scorer>(
    isa: Isa,
    h: &[f64; 9],
    d: &SoaData,
    scorer: S,
    kept: Option<&mut [f64]>,
) -> (f64, usize) {
    let mut buf = [0.0; BLOCK];
    let out = match kept {
        Some(k) => Residuals::Keep(k),
        None => Residuals::Discard(&mut buf),
    };
    match score_out(isa, h, d, scorer, f64::INFINITY, usize::MAX, None, out) {
        Outcome::Scored { cost, inliers } => (cost, inliers),
        other => panic!("{other:?}"),
    }
}

/// `n` deterministic, well-spread correspondences for the kernels' tests.
#[cfg(test)]
pub(crate) fn test_data(n: u32) -> SoaData {
    SoaData {
        x: (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect(),
        y: (0..n).map(|i| (f64::from(i) * 0.11).cos()).collect(),
        u: (0..n).map(|i| (f64::from(i) * 0.23).sin() * 1.1).collect(),
        v: (0..n).map(|i| (f64::from(i) * 0.05).cos() * 0.9).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn both_isas_agree() {
        let d = test_data(1000);
        let h = [1.0, 0.1, 0.02, -0.05, 0.95, 0.01, 0.01, 0.02, 1.0];
        let s = MsacScorer { threshold_sq: 0.01 };
        let (ca, ia) = score_fully(Isa::Baseline, &h, &d, s, None);
        let kept = &mut vec![0.0; 1000];
        let (cb, ib) = score_fully(Isa::detect(), &h, &d, s, Some(kept));
        // the kept residuals are the squared residuals of every point
        let mut all = vec![0.0; 1000];
        residuals(Isa::detect(), &h, &d, &mut all);
        assert_eq!(*kept, all);
        assert_eq!(ia, ib);
        assert!((ca - cb).abs() < 1e-9 * ca.max(1.0));
    }
}
