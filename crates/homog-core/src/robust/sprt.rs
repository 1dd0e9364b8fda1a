//! SPRT verification (Chum & Matas, "Optimal randomized RANSAC", PAMI 2008): score a
//! hypothesis point by point and reject it as soon as the likelihood ratio of "bad model"
//! (a point is an inlier with probability δ) against "good model" (probability ε) exceeds `A`.
//! ε comes from the best model so far, δ is estimated from the bad models (those SPRT rejected
//! and those the kernel stopped scoring because they could not beat the best), and `A` is the
//! optimal threshold for a model that costs `t_M` point evaluations to generate.

/// Cost of generating one model, in point evaluations (sampling + solve + checks).
pub const SPRT_T_M: f64 = 200.0;
/// Initial δ (inlier probability of a bad model).
pub const SPRT_DELTA0: f64 = 0.01;

/// SPRT state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sprt {
    pub epsilon: f64,
    pub delta: f64,
    /// A (the decision threshold).
    pub a: f64,
    /// ln(δ/ε) per inlier, ln((1−δ)/(1−ε)) per outlier, ln A.
    pub log_in: f64,
    pub log_out: f64,
    pub log_a: f64,
    /// Points in the first block the kernel evaluates: the fewest that can reject a model with
    /// no inlier among them (`ln A / ln((1−δ)/(1−ε))`), rounded up to a multiple of 8.
    pub first_block: usize,
    delta_inliers: f64,
    delta_points: f64,
    delta_used: f64,
}

impl Sprt {
    pub fn new() -> Self {
        let mut s = Sprt {
            epsilon: 0.0,
            delta: SPRT_DELTA0,
            a: 1.0,
            log_in: 0.0,
            log_out: 0.0,
            log_a: f64::INFINITY,
            first_block: 16,
            // a prior worth 1000 evaluated points at δ0
            delta_inliers: SPRT_DELTA0 * 1000.0,
            delta_points: 1000.0,
            delta_used: SPRT_DELTA0,
        };
        s.recompute();
        s
    }

    /// Whether the test is active (needs ε clearly above δ).
    pub fn active(&self) -> bool {
        self.log_a.is_finite()
    }

    pub fn set_epsilon(&mut self, eps: f64) {
        self.epsilon = eps.clamp(1e-6, 1.0 - 1e-6);
        self.recompute();
    }

    /// Record a bad model's observed inlier fraction: one SPRT rejected, or one the kernel
    /// stopped scoring because it could not beat the best (`inliers` of the `evaluated`
    /// points).
    pub fn observe_bad_model(&mut self, inliers: usize, evaluated: usize) {
        self.delta_inliers += inliers as f64;
        self.delta_points += evaluated as f64;
        let d = (self.delta_inliers / self.delta_points).clamp(1e-6, 0.5);
        if (d - self.delta_used).abs() > 0.05 * self.delta_used {
            self.delta = d;
            self.delta_used = d;
            self.recompute();
        }
    }

    fn recompute(&mut self) {
        let (e, d) = (self.epsilon, self.delta);
        if !(e > 1.5 * d) {
            self.log_a = f64::INFINITY;
            self.a = f64::INFINITY;
            return;
        }
        self.log_in = (d / e).ln();
        self.log_out = ((1.0 - d) / (1.0 - e)).ln();
        let c = (1.0 - d) * self.log_out + d * self.log_in;
        let k = SPRT_T_M * c;
        // A solves A = K + 1 + ln A (its larger root). Newton on f(A) = A − ln A − (K + 1),
        // convex with f' = 1 − 1/A ≥ 1/2 for A ≥ 2: from the previous A when there is one (the
        // test is recomputed often, with small changes: 1–2 logs), else from 2(K + 1), which
        // lies right of the root (3–5 logs; the fixed-point iteration took up to 20).
        let mut a = if self.a.is_finite() && self.a >= 2.0 {
            self.a
        } else {
            2.0 * (k + 1.0)
        };
        for _ in 0..12 {
            let step = (a - a.ln() - (k + 1.0)) / (1.0 - 1.0 / a);
            a -= step;
            if step.abs() <= 1e-12 * a {
                break;
            }
        }
        self.a = a;
        // ln A = A − K − 1 at the root
        self.log_a = a - (k + 1.0);
        let to_reject = (self.log_a / self.log_out).ceil();
        self.first_block = if to_reject.is_finite() && to_reject < 64.0 {
            (to_reject as usize + 1).next_multiple_of(8).max(8)
        } else {
            64
        };
    }

    /// The factor `(1 − 1/A)` by which SPRT lowers the chance of accepting a good sample.
    pub fn acceptance(&self) -> f64 {
        if self.active() {
            1.0 - 1.0 / self.a
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_grows_with_separation() {
        let mut s = Sprt::new();
        assert!(!s.active());
        s.set_epsilon(0.5);
        assert!(s.active() && s.a > 1.0);
        let a_half = s.a;
        s.set_epsilon(0.2);
        assert!(s.a < a_half);
        assert!(s.log_in < 0.0 && s.log_out > 0.0);
    }

    #[test]
    fn bad_models_switch_the_test_on_at_low_inlier_ratios() {
        // 1 % inliers is below 1.5 × the prior δ: the test starts off, and while it is off
        // no rejection can happen, so only the models the kernel bailed on (the loop feeds
        // them here; the golden outputs of tests/rust/robust_golden.rs pin that) can lower δ
        // and switch it on.
        let mut s = Sprt::new();
        s.set_epsilon(0.01);
        assert!(!s.active());
        for _ in 0..3 {
            s.observe_bad_model(1, 3000);
        }
        assert!(s.active(), "δ = {}", s.delta);
        assert!(s.delta < 0.005);
    }
}
