//! The scoring kernel: forward residuals of one hypothesis over structure-of-arrays data,
//! combined with the scorer's cost, the SPRT test and the exact early bail.
//!
//! Portability with speed: the generic kernel is compiled twice — for the baseline target
//! (SSE2 on x86-64) and under `#[target_feature(enable = "avx2,fma")]` — and the AVX2 copy is
//! chosen at run time ([`Isa::detect`]). Wheels and binaries therefore run on any x86-64 and
//! still use 4-lane FMA arithmetic where the CPU has it. Two code-generation rules keep it fast
//! (see `FLOOR.md`): `mul_add` only in the FMA instantiation (elsewhere it is a libm call), and
//! integer inlier counts (mixing float selects made LLVM emit branches).

#![allow(unsafe_code)]

use super::scorer::Scorer;
use super::sprt::Sprt;

/// Points per block: residuals are computed a block at a time (vectorised), then the SPRT and
/// the bail are checked once per block.
pub(crate) const BLOCK: usize = 64;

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
    let isa = if isa == Isa::Avx2Fma && Isa::detect() != Isa::Avx2Fma {
        Isa::Baseline
    } else {
        isa
    };
    match score(
        isa,
        h,
        d,
        super::scorer::MsacScorer { threshold_sq },
        f64::INFINITY,
        None,
    ) {
        Outcome::Scored { cost, inliers } => (cost, inliers),
        _ => (f64::INFINITY, 0),
    }
}

/// Which instantiation of the kernel to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The build's baseline target (SSE2 on x86-64).
    Baseline,
    /// AVX2 + FMA, detected at run time.
    Avx2Fma,
}

impl Isa {
    /// The best kernel this CPU runs. `HOMOG_FORCE_BASELINE=1` in the environment forces the
    /// baseline path (for benchmarks of the portable path).
    ///
    /// ```
    /// let isa = homog_core::robust::Isa::detect();
    /// assert!(matches!(isa, homog_core::robust::Isa::Baseline | homog_core::robust::Isa::Avx2Fma));
    /// ```
    pub fn detect() -> Isa {
        static ISA: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *ISA.get_or_init(|| {
            if std::env::var_os("HOMOG_FORCE_BASELINE").is_some_and(|v| v == "1") {
                return Isa::Baseline;
            }
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    return Isa::Avx2Fma;
                }
            }
            Isa::Baseline
        })
    }
}

/// What scoring one hypothesis gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Outcome {
    /// Fully scored.
    Scored { cost: f64, inliers: usize },
    /// Rejected by SPRT after `evaluated` points (`inliers` among them).
    SprtRejected { evaluated: usize, inliers: usize },
    /// Its running cost passed the best cost: it cannot win.
    Bailed,
}

#[inline(always)]
fn fma<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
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

#[inline(always)]
fn block_cost<S: Scorer>(buf: &[f64], scorer: S, t2: f64) -> (f64, usize) {
    let mut acc = [0.0f64; LANES];
    let mut cnt = [0u64; LANES];
    let chunks = buf.chunks_exact(LANES);
    let tail = chunks.remainder();
    for ch in chunks {
        for l in 0..LANES {
            acc[l] += scorer.cost(ch[l]);
            cnt[l] += u64::from(ch[l] < t2);
        }
    }
    let mut c: f64 = acc.iter().sum();
    let mut k: u64 = cnt.iter().sum();
    for &r2 in tail {
        c += scorer.cost(r2);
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
    sprt: Option<&Sprt>,
) -> Outcome {
    let n = d.len();
    let t2 = scorer.threshold_sq();
    let mut buf = [0.0f64; BLOCK];
    let (mut cost, mut inliers, mut llr) = (0.0f64, 0usize, 0.0f64);
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        let len = end - start;
        residuals_impl::<FMA>(
            h,
            &d.x[start..end],
            &d.y[start..end],
            &d.u[start..end],
            &d.v[start..end],
            &mut buf[..len],
        );
        let (c, k) = block_cost(&buf[..len], scorer, t2);
        cost += c;
        inliers += k;
        if let Some(s) = sprt {
            llr += k as f64 * s.log_in + (len - k) as f64 * s.log_out;
            if llr > s.log_a {
                return Outcome::SprtRejected {
                    evaluated: end,
                    inliers,
                };
            }
        }
        if cost > best_cost {
            return Outcome::Bailed;
        }
        start = end;
    }
    Outcome::Scored { cost, inliers }
}

/// Weighted moment sums of the refit's normal matrix (see `local_opt.rs`), branch-free:
/// `acc[e][k] = Σᵢ wᵢ·fₖ(uᵢ, vᵢ)·ppᵀ[e]` with `f = (1, u, v, u² + v²)` and the six unique
/// entries of `ppᵀ`, `p = (x, y, 1)`; outliers get weight 0 instead of a mispredicted branch.
/// Writes the inlier mask and returns the number of positive weights.
#[inline(always)]
fn moments_impl<S: Scorer, const FMA: bool>(
    d: &SoaData,
    r2: &[f64],
    scorer: S,
    mask: &mut [bool],
) -> ([[f64; 4]; 6], usize) {
    let n = d.len();
    let (x, y, u, v, r2, mask) = (
        &d.x[..n],
        &d.y[..n],
        &d.u[..n],
        &d.v[..n],
        &r2[..n],
        &mut mask[..n],
    );
    let t2 = scorer.threshold_sq();
    let mut acc = [[0.0f64; 4]; 6];
    let mut count = 0usize;
    for i in 0..n {
        mask[i] = r2[i] < t2;
        let w = scorer.weight(r2[i]);
        count += usize::from(w > 0.0);
        let (xi, yi, ui, vi) = (x[i], y[i], u[i], v[i]);
        let f = [w, w * ui, w * vi, w * fma::<FMA>(ui, ui, vi * vi)];
        let pp = [xi * xi, xi * yi, xi, yi * yi, yi, 1.0];
        for e in 0..6 {
            for k in 0..4 {
                acc[e][k] = fma::<FMA>(pp[e], f[k], acc[e][k]);
            }
        }
    }
    (acc, count)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn moments_avx2<S: Scorer>(
    d: &SoaData,
    r2: &[f64],
    scorer: S,
    mask: &mut [bool],
) -> ([[f64; 4]; 6], usize) {
    moments_impl::<S, true>(d, r2, scorer, mask)
}

/// The refit's moment sums on the chosen kernel (see `moments_impl`).
pub(crate) fn moments<S: Scorer>(
    isa: Isa,
    d: &SoaData,
    r2: &[f64],
    scorer: S,
    mask: &mut [bool],
) -> ([[f64; 4]; 6], usize) {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `score`.
        Isa::Avx2Fma => unsafe { moments_avx2(d, r2, scorer, mask) },
        _ => moments_impl::<S, false>(d, r2, scorer, mask),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn score_avx2<S: Scorer>(
    h: &[f64; 9],
    d: &SoaData,
    scorer: S,
    best: f64,
    sprt: Option<&Sprt>,
) -> Outcome {
    score_impl::<S, true>(h, d, scorer, best, sprt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn residuals_avx2(h: &[f64; 9], d: &SoaData, out: &mut [f64]) {
    residuals_impl::<true>(h, &d.x, &d.y, &d.u, &d.v, out);
}

/// Score one hypothesis (row-major H in the data's frame).
#[inline]
pub(crate) fn score<S: Scorer>(
    isa: Isa,
    h: &[f64; 9],
    d: &SoaData,
    scorer: S,
    best: f64,
    sprt: Option<&Sprt>,
) -> Outcome {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::Avx2Fma` is only produced after run-time detection of AVX2 and FMA.
        Isa::Avx2Fma => unsafe { score_avx2(h, d, scorer, best, sprt) },
        _ => score_impl::<S, false>(h, d, scorer, best, sprt),
    }
}

/// Squared forward residuals of every point.
pub(crate) fn residuals(isa: Isa, h: &[f64; 9], d: &SoaData, out: &mut [f64]) {
    debug_assert_eq!(out.len(), d.len());
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `score`.
        Isa::Avx2Fma => unsafe { residuals_avx2(h, d, out) },
        _ => residuals_impl::<false>(h, &d.x, &d.y, &d.u, &d.v, out),
    }
}

#[cfg(test)]
mod tests {
    use super::super::scorer::MsacScorer;
    use super::*;

    #[test]
    fn both_isas_agree() {
        let n = 1000;
        let d = SoaData {
            x: (0..n).map(|i| (f64::from(i) * 0.37).sin()).collect(),
            y: (0..n).map(|i| (f64::from(i) * 0.11).cos()).collect(),
            u: (0..n).map(|i| (f64::from(i) * 0.23).sin() * 1.1).collect(),
            v: (0..n).map(|i| (f64::from(i) * 0.05).cos() * 0.9).collect(),
        };
        let h = [1.0, 0.1, 0.02, -0.05, 0.95, 0.01, 0.01, 0.02, 1.0];
        let s = MsacScorer { threshold_sq: 0.01 };
        let a = score_impl::<MsacScorer, false>(&h, &d, s, f64::INFINITY, None);
        let b = score(Isa::detect(), &h, &d, s, f64::INFINITY, None);
        match (a, b) {
            (
                Outcome::Scored {
                    cost: ca,
                    inliers: ia,
                },
                Outcome::Scored {
                    cost: cb,
                    inliers: ib,
                },
            ) => {
                assert_eq!(ia, ib);
                assert!((ca - cb).abs() < 1e-9 * ca.max(1.0));
            }
            other => panic!("{other:?}"),
        }
    }
}
