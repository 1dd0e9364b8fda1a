//! Least median of squares (LMedS, Rousseeuw 1984; OpenCV's `LMEDS`): the model of the
//! minimal samples whose **median** squared residual is smallest. It needs no threshold — the
//! noise scale is estimated from that median — and tolerates up to half the data being
//! outliers (its breakdown point); beyond that the median is an outlier's residual and the
//! method fails.
//!
//! With `m` the smallest median of the squared forward residuals over the samples drawn and
//! `N` the number of correspondences, the robust standard deviation is
//! `σ = 1.4826 · (1 + 5 / (N − 4)) · √m` (1.4826 = 1/Φ⁻¹(0.75) makes the median of absolute
//! residuals a consistent σ for Gaussian noise; `1 + 5/(N − p)` is Rousseeuw & Leroy's
//! small-sample correction for a model of `p = 4` points), and the inliers are the points with
//! `r < 2.5 σ`. That threshold then drives the usual polish (DLT refits, LM), exactly as a
//! user-given threshold does for the other methods.
//!
//! The number of samples is the adaptive bound for an inlier ratio of one half (the breakdown
//! point, the worst case LMedS handles), at the requested confidence, capped by
//! `max_iterations`: `⌈ln(1 − p) / ln(1 − 0.5⁴)⌉`, 108 samples at `p = 0.999`.

use super::driver::{LoopConfig, LoopResult};
use super::kernel::{residuals, SoaData};
use super::report::StopReason;
use super::sampler::Sampler;
use super::termination::required_draws;
use super::workspace::Scratch;
use crate::solvers::solve_4pt;

/// Inlier ratio the sample count is sized for: the breakdown point of the median.
pub const LMEDS_INLIER_RATIO: f64 = 0.5;
/// Consistency factor `1/Φ⁻¹(0.75)` turning a median absolute residual into a Gaussian σ.
pub const LMEDS_SIGMA_FACTOR: f64 = 1.4826;
/// Inliers are the points whose residual is below this many estimated σ.
pub const LMEDS_INLIER_SIGMAS: f64 = 2.5;

/// The LMedS score of a model: the median of its squared residuals (lower is better), and the
/// inlier threshold that median implies (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmedsScorer {
    /// Number of correspondences `N` (the small-sample correction depends on it).
    pub n: usize,
}

impl LmedsScorer {
    /// The median of the squared residuals `r2` — the element of rank `⌊N/2⌋`, the upper
    /// median for even `N`, as OpenCV takes it. NaN counts as `+∞` (an outlier). Reorders
    /// `r2`; `r2` must not be empty.
    ///
    /// ```
    /// use homog_core::robust::LmedsScorer;
    /// let mut r2 = [9.0, f64::NAN, 1.0, 4.0, 0.0];
    /// assert_eq!(LmedsScorer { n: 5 }.median_sq(&mut r2), 4.0);
    /// ```
    pub fn median_sq(&self, r2: &mut [f64]) -> f64 {
        for r in r2.iter_mut() {
            if r.is_nan() {
                *r = f64::INFINITY;
            }
        }
        let k = r2.len() / 2;
        *r2.select_nth_unstable_by(k, f64::total_cmp).1
    }

    /// The robust standard deviation `σ = 1.4826 · (1 + 5 / (N − 4)) · √median_sq`, in the
    /// residuals' unit (`N − 4` is taken as at least 1).
    ///
    /// ```
    /// use homog_core::robust::LmedsScorer;
    /// let s = LmedsScorer { n: 104 }.sigma(4.0);
    /// assert!((s - 1.4826 * 1.05 * 2.0).abs() < 1e-12);
    /// ```
    pub fn sigma(&self, median_sq: f64) -> f64 {
        let dof = self.n.saturating_sub(4).max(1) as f64;
        LMEDS_SIGMA_FACTOR * (1.0 + 5.0 / dof) * median_sq.sqrt()
    }

    /// The squared inlier threshold `(2.5 σ)²` implied by `median_sq`.
    ///
    /// ```
    /// use homog_core::robust::LmedsScorer;
    /// let s = LmedsScorer { n: 104 };
    /// assert!((s.threshold_sq(4.0) - (2.5 * s.sigma(4.0)).powi(2)).abs() < 1e-12);
    /// ```
    pub fn threshold_sq(&self, median_sq: f64) -> f64 {
        let t = LMEDS_INLIER_SIGMAS * self.sigma(median_sq);
        t * t
    }
}

/// The LMedS search: the sampled model with the smallest median squared residual, and its
/// squared inlier threshold (`(2.5 σ)²`, at least `min_threshold_sq`), both in the data's
/// normalised frame. `scratch` must be sized for `d`; its alternate residuals are overwritten.
pub(crate) fn search<Smp: Sampler>(
    d: &SoaData,
    sampler: &mut Smp,
    cfg: &LoopConfig,
    scratch: &mut Scratch,
    min_threshold_sq: f64,
) -> (LoopResult, f64) {
    let scorer = LmedsScorer { n: d.len() };
    let required = required_draws(LMEDS_INLIER_RATIO, cfg.confidence, 1.0).max(cfg.min_iterations);
    let target = required.min(cfg.max_iterations);
    let (mut iterations, mut draws) = (0usize, 0usize);
    let mut best: Option<([f64; 9], f64)> = None;
    let mut idx = [0usize; 4];
    let stop = loop {
        if iterations >= target {
            break if target < required {
                StopReason::MaxIterations
            } else {
                StopReason::Converged
            };
        }
        if draws >= cfg.max_draws {
            break StopReason::MaxSampleDraws;
        }
        draws += 1;
        sampler.sample(&mut idx);
        let rows: [[f64; 4]; 4] = std::array::from_fn(|k| scratch.rows[idx[k]]);
        let s: [[f64; 2]; 4] = std::array::from_fn(|k| [rows[k][0], rows[k][1]]);
        let t: [[f64; 2]; 4] = std::array::from_fn(|k| [rows[k][2], rows[k][3]]);
        let Ok(h) = solve_4pt(&s, &t) else {
            continue;
        };
        iterations += 1;
        residuals(cfg.isa, &h, d, &mut scratch.r2_alt);
        let median = scorer.median_sq(&mut scratch.r2_alt);
        if best.is_none_or(|(_, m)| median < m) {
            best = Some((h, median));
        }
    };
    let threshold_sq = best.map_or(min_threshold_sq, |(_, m)| {
        scorer.threshold_sq(m).max(min_threshold_sq)
    });
    let result = LoopResult {
        h: best.map(|(h, _)| h),
        iterations,
        draws,
        lo_runs: 0,
        stop,
        inliers_current: false,
        normal: None,
    };
    (result, threshold_sq)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_is_the_upper_median_and_nan_is_an_outlier() {
        let s = LmedsScorer { n: 4 };
        assert_eq!(s.median_sq(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(s.median_sq(&mut [f64::NAN, f64::NAN, 0.0]), f64::INFINITY);
        assert_eq!(s.median_sq(&mut [-0.0, 0.0, 7.0]), 0.0);
    }

    #[test]
    fn sigma_is_consistent_for_one_dimensional_gaussian_residuals() {
        // |N(0, 1)| has median Φ⁻¹(0.75) = 0.67449: σ comes back as 1 (up to the correction)
        let q = 0.674_489_750_196_081_7_f64;
        let s = LmedsScorer { n: 1_000_004 };
        assert!((s.sigma(q * q) - 1.0).abs() < 1e-4);
        // N = 4 has no residual degree of freedom: the correction is capped at 6, not ∞
        assert!((LmedsScorer { n: 4 }.sigma(1.0) - 6.0 * LMEDS_SIGMA_FACTOR).abs() < 1e-12);
    }
}
