//! Scorers: the cost of one correspondence given its squared forward residual `r²`.
//! Lower is better; an outlier costs the scorer's maximum. A point is an inlier when `r² < t²`.
//!
//! * `RansacScorer` — 0 for an inlier, 1 for an outlier (the classic inlier count).
//! * `MsacScorer` — `min(r², t²)` (Torr & Zisserman 2000, truncated quadratic).
//! * `TukeyScorer` — with `ρ = r / t`, `cost = t² · (2ρ − ρ²)` for `ρ < 1`, `t²` beyond, and
//!   Tukey's biweight `(1 − ρ²)²` as the weight of a point: the weights of the default
//!   polish's LM (over a band of 2 thresholds). The `magsac` method's MAGSAC++ quality and
//!   weights are `sigma_consensus.rs`'s `SigmaConsensusScorer`.

/// Per-correspondence cost of a squared residual.
pub(crate) trait Scorer: Copy + Send + Sync {
    /// Cost of one correspondence with squared residual `r2` (NaN counts as an outlier).
    fn cost(&self, r2: f64) -> f64;
    /// The squared inlier threshold `t²`.
    fn threshold_sq(&self) -> f64;
    /// Whether [`Scorer::weight`] is 1 for every inlier (as the default `weight` is): the
    /// compaction then stores 1 instead of computing each weight. No default, so that a
    /// scorer with its own weights cannot inherit `true` by accident.
    const HARD: bool;
    /// Whether the loop may stop on PROSAC's own criterion. It certifies the largest hard
    /// support within a prefix of the ranking, which is what a hard-threshold score ranks
    /// models by. A soft score (σ-consensus++) ranks them by a quality that further hypotheses
    /// keep improving once that support is found, so it keeps the global bound alone. No
    /// default, as for [`Scorer::HARD`].
    const PROSAC_STOP: bool;
    /// Whether [`Scorer::cost_bound`] is cheaper than [`Scorer::cost`]: the scoring kernel
    /// then sums the bound block by block (for its early bail) and the exact cost once, over
    /// the kept residuals of a model it scored to the end.
    const BOUNDED: bool = false;
    /// A lower bound of [`Scorer::cost`] (`cost` itself unless [`Scorer::BOUNDED`]): the
    /// kernel's early bail on the running cost stays exact with it.
    #[inline(always)]
    fn cost_bound(&self, r2: f64) -> f64 {
        self.cost(r2)
    }
    /// Weight of an inlier in the weighted polish (1 for hard scorers).
    #[inline(always)]
    fn weight(&self, r2: f64) -> f64 {
        if r2 < self.threshold_sq() {
            1.0
        } else {
            0.0
        }
    }
}

/// Classic RANSAC: count outliers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RansacScorer {
    /// `t²`.
    pub(crate) threshold_sq: f64,
}

impl Scorer for RansacScorer {
    const HARD: bool = true;
    const PROSAC_STOP: bool = true;
    #[inline(always)]
    fn cost(&self, r2: f64) -> f64 {
        if r2 < self.threshold_sq {
            0.0
        } else {
            1.0
        }
    }
    #[inline(always)]
    fn threshold_sq(&self) -> f64 {
        self.threshold_sq
    }
}

/// MSAC truncated quadratic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MsacScorer {
    /// `t²`.
    pub(crate) threshold_sq: f64,
}

impl Scorer for MsacScorer {
    const HARD: bool = true;
    const PROSAC_STOP: bool = true;
    #[inline(always)]
    fn cost(&self, r2: f64) -> f64 {
        // a plain select (one `vminpd`); NaN fails the comparison and costs t².
        if r2 < self.threshold_sq {
            r2
        } else {
            self.threshold_sq
        }
    }
    #[inline(always)]
    fn threshold_sq(&self) -> f64 {
        self.threshold_sq
    }
}

/// Soft cost with Tukey-biweight weights, see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TukeyScorer {
    /// `t²` (the band's edge: weight and cost reach 0 and t² there).
    pub(crate) threshold_sq: f64,
}

impl Scorer for TukeyScorer {
    const HARD: bool = false;
    const PROSAC_STOP: bool = false;
    #[inline(always)]
    fn cost(&self, r2: f64) -> f64 {
        if r2 < self.threshold_sq {
            let rho = (r2 / self.threshold_sq).sqrt();
            self.threshold_sq * (2.0 * rho - rho * rho)
        } else {
            self.threshold_sq
        }
    }
    #[inline(always)]
    fn threshold_sq(&self) -> f64 {
        self.threshold_sq
    }
    #[inline(always)]
    fn weight(&self, r2: f64) -> f64 {
        if r2 < self.threshold_sq {
            let q = 1.0 - r2 / self.threshold_sq;
            q * q
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn costs_are_continuous_at_the_threshold_and_nan_is_an_outlier() {
        let t2 = 9.0;
        let m = MsacScorer { threshold_sq: t2 };
        let g = TukeyScorer { threshold_sq: t2 };
        assert!((g.cost(t2 * (1.0 - 1e-12)) - t2).abs() < 1e-5);
        assert_eq!(m.cost(f64::NAN), t2);
        assert_eq!(g.cost(f64::NAN), t2);
        assert_eq!(RansacScorer { threshold_sq: t2 }.cost(f64::NAN), 1.0);
        assert!(g.cost(1.0) > m.cost(1.0)); // σ-marginalised penalises moderate residuals more
    }
}
