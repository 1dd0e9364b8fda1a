//! σ-consensus++ (Barath, Noskova, Ivashechkin & Matas, "MAGSAC++, a fast, reliable and
//! accurate robust estimator", CVPR 2020): the weight and the quality (loss) of a residual
//! marginalised over the noise scale σ, and the iteratively re-weighted least-squares refit
//! that uses them.
//!
//! **Model.** Under noise σ an inlier's residual `r` follows a χ distribution with ν degrees of
//! freedom, `g(r | σ) = 2·C(ν)·σ^(−ν)·r^(ν−1)·exp(−r²/2σ²)`, `C(ν) = 1/(2^(ν/2)·Γ(ν/2))`,
//! truncated at `r < k·σ` (`k` = √ of the χ²_ν quantile at 0.99); σ is uniform on
//! `(0, σ_max]`. As in the paper for homographies, ν = 4 ([`DOF`]) and `k = 3.64`
//! ([`SIGMA_QUANTILE`]). homog's `threshold` is the largest inlier residual, `t = k·σ_max`: a
//! residual beyond it is an outlier for every σ, as for the other scorers.
//!
//! **Weight** (the paper's IRLS weight, `w(r) = ∫ g(r | σ) f(σ) dσ` over `σ ∈ [r/k, σ_max]`):
//! with `a = (ν − 1)/2 = 3/2`, `x = r²/(2σ_max²)` and `κ = k²/2`, substituting `τ = r²/2σ²`
//! gives `w(r) = C(ν)·2^a/σ_max · (Γ(a, x) − Γ(a, κ))` (Γ the upper incomplete gamma
//! function). [`weight`] returns it scaled to 1 at `r = 0`.
//!
//! **Quality.** The loss whose IRLS weight (its derivative in `r²`) is `w`:
//! `ρ(r²) = ∫₀^{r²} w`, in closed form `∝ γ(a + 1, x) + x·(Γ(a, x) − Γ(a, κ))` (γ the lower
//! incomplete gamma function), constant beyond `t`. The MAGSAC++ score of a model is the sum of
//! the losses (lower is better); [`loss`] returns it scaled to 1 at the threshold, and
//! [`SigmaConsensusScorer`] costs `t²·loss`, so an outlier costs `t²` as with MSAC.
//!
//! **Closed forms, accuracy.** For a = 3/2 both incomplete gamma functions reduce to `erfc`
//! and `exp`: `Γ(3/2, x) = √x·e^(−x) + (√π/2)·erfc(√x)` and
//! `γ(5/2, x) = (3/2)·γ(3/2, x) − x^(3/2)·e^(−x)`, `γ(3/2, x) = √π/2 − Γ(3/2, x)`. `erfc` is
//! the Chebyshev-fitted exponential form of Numerical Recipes (fractional error below 1.2·10⁻⁷
//! for every argument), so [`weight`] and [`loss`] are within ~10⁻⁷ of the exact integrals
//! (tested against numerical integration of the definitions). The scorer's cost, evaluated per
//! point per hypothesis, is read from a table of [`TABLE_STEPS`] + 1 samples of [`loss`] over
//! `r²/t² ∈ [0, 1]` by linear interpolation (error below 10⁻⁵·t², tested), and the weights of
//! the refits from a table over `r/t` (error below 10⁻⁵, tested): a lookup instead of an `exp`
//! and an `erfc` per point.
//!
//! **IRLS** ([`irls`]): weighted DLT refits (`local_opt::refit`, weights = [`weight`]) from the
//! model, each kept only if it lowers the MAGSAC++ score, at most [`IRLS_ROUNDS`]. The final
//! Levenberg–Marquardt step of the polish then minimises the same weighted geometric error.
//!
//! **Where MAGSAC++'s accuracy comes from (homogr_sift, `benches/python/homogr_sift_why.py`).**
//! On the pairs where OpenCV's MAGSAC++ lands closer than the MSAC-scored default (BruggeTower,
//! Brussels, graf), refitting the default's own inlier set — by least squares or by
//! σ-consensus++ IRLS — does not close the gap, and ten times the iterations return the same
//! model: the two methods keep different inlier sets. It is the **score** that picks a better
//! model (the MAGSAC++ quality rewards a tight core over many points near the threshold):
//! with the MAGSAC++ quality in the loop and this module's LO and polish the median error at
//! ratio < 0.85 is 1.16 px, with the MSAC score 1.58 px (OpenCV's MAGSAC++: 1.48 px). In the polish, weights over one threshold
//! (σ_max = t/k, weights falling off within 0.8 px at t = 3 px) do worse than over two
//! (`SIGMA_POLISH_BAND` in `polish.rs`), and the IRLS alone on an MSAC model does not help.

use std::sync::LazyLock;

use super::isa::Isa;
use super::kernel::{score_into, Outcome, SoaData};
use super::local_opt::refit;
use super::scorer::{MsacScorer, Scorer};
use super::workspace::Scratch;

/// Degrees of freedom ν of the residual's χ distribution (MAGSAC++'s choice for homographies).
pub const DOF: f64 = 4.0;
/// `k`: √ of the 0.99 quantile of χ²₄ (13.2767); the threshold is `k·σ_max`.
pub const SIGMA_QUANTILE: f64 = 3.643_721_193_503_644;
/// `κ = k²/2`, the upper limit of `x = r²/(2σ_max²)`.
const KAPPA: f64 = SIGMA_QUANTILE * SIGMA_QUANTILE / 2.0;
/// √π / 2 = Γ(3/2).
const HALF_SQRT_PI: f64 = 0.886_226_925_452_758;
/// Intervals of the scorer's loss table.
pub const TABLE_STEPS: usize = 1024;
/// Rounds of the σ-consensus++ IRLS at most.
pub const IRLS_ROUNDS: usize = 4;

/// The complementary error function, Numerical Recipes' Chebyshev-fitted form (fractional
/// error below 1.2·10⁻⁷ everywhere), for `z ≥ 0`.
fn erfc(z: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * poly.exp()
}

/// Upper incomplete gamma function `Γ(3/2, x)`, `x ≥ 0`.
fn upper_gamma_3_2(x: f64) -> f64 {
    let s = x.sqrt();
    s * (-x).exp() + HALF_SQRT_PI * erfc(s)
}

/// Lower incomplete gamma function `γ(5/2, x)`, `x ≥ 0`.
fn lower_gamma_5_2(x: f64) -> f64 {
    let lower_3_2 = HALF_SQRT_PI - upper_gamma_3_2(x);
    1.5 * lower_3_2 - x * x.sqrt() * (-x).exp()
}

/// `Γ(3/2, κ)`: the weight integral's lower end (σ = r/k) at the threshold.
fn gamma_at_threshold() -> f64 {
    upper_gamma_3_2(KAPPA)
}

/// The σ-consensus++ weight of a residual with `s = r²/t²` (t = the threshold), scaled to 1 at
/// `s = 0`; 0 for `s ≥ 1` and NaN.
///
/// ```
/// use homog_core::robust::sigma_weight;
/// assert_eq!(sigma_weight(0.0), 1.0);
/// assert!(sigma_weight(0.25) > sigma_weight(0.5));
/// assert_eq!(sigma_weight(1.0), 0.0);
/// ```
pub fn weight(s: f64) -> f64 {
    if !(s < 1.0) {
        return 0.0;
    }
    let g = gamma_at_threshold();
    let s = s.max(0.0);
    ((upper_gamma_3_2(KAPPA * s) - g) / (HALF_SQRT_PI - g)).clamp(0.0, 1.0)
}

/// The MAGSAC++ loss of a residual with `s = r²/t²`, scaled to 1 at the threshold (and beyond,
/// NaN included): `∫₀ˢ weight / ∫₀¹ weight`.
///
/// ```
/// use homog_core::robust::sigma_loss;
/// assert_eq!(sigma_loss(0.0), 0.0);
/// assert!(sigma_loss(0.3) < sigma_loss(0.6));
/// assert_eq!(sigma_loss(2.0), 1.0);
/// ```
pub fn loss(s: f64) -> f64 {
    if !(s < 1.0) {
        return 1.0;
    }
    // relative to the value at 0 (0 exactly, up to the erfc approximation's error)
    let zero = loss_unscaled(0.0);
    let s = s.max(0.0);
    ((loss_unscaled(KAPPA * s) - zero) / (loss_unscaled(KAPPA) - zero)).clamp(0.0, 1.0)
}

/// `γ(5/2, x) + x·(Γ(3/2, x) − Γ(3/2, κ))`.
fn loss_unscaled(x: f64) -> f64 {
    lower_gamma_5_2(x) + x * (upper_gamma_3_2(x) - gamma_at_threshold())
}

/// [`loss`] sampled at `s = i / TABLE_STEPS`, plus one entry past the end for the
/// interpolation at `s` just below 1.
static LOSS_TABLE: LazyLock<Box<[f64]>> = LazyLock::new(|| {
    (0..=TABLE_STEPS + 1)
        .map(|i| loss(i as f64 / TABLE_STEPS as f64))
        .collect()
});

/// [`weight`] sampled at `r/t = √s = i / TABLE_STEPS` (in `r/t`, where the weight is smooth:
/// in `s` it has a `s^(3/2)` cusp at 0), plus one entry past the end.
static WEIGHT_TABLE: LazyLock<Box<[f64]>> = LazyLock::new(|| {
    (0..=TABLE_STEPS + 1)
        .map(|i| weight((i as f64 / TABLE_STEPS as f64).powi(2)))
        .collect()
});

/// Linear interpolation of a table over `[0, 1]` with [`TABLE_STEPS`] intervals at `p ∈ [0, 1)`.
#[inline(always)]
fn interpolate(table: &[f64], p: f64) -> f64 {
    let p = p * TABLE_STEPS as f64;
    let i = (p as usize).min(TABLE_STEPS);
    let f = p - i as f64;
    let (a, b) = (table[i], table[i + 1]);
    a + f * (b - a)
}

/// The MAGSAC++ quality as a [`Scorer`]: `cost = t²·loss(r²/t²)` (see the module docs), the
/// σ-consensus++ [`weight`] in the refits. An outlier (`r ≥ t`, NaN) costs `t²`.
#[derive(Debug, Clone, Copy)]
pub struct SigmaConsensusScorer {
    threshold_sq: f64,
    inv_threshold_sq: f64,
    loss: &'static [f64],
    weight: &'static [f64],
}

impl SigmaConsensusScorer {
    /// The scorer for the squared threshold `t²`: cost 0 at `r = 0`, `t²` from the threshold
    /// on, and steeper than MSAC's `r²` inside it.
    pub fn new(threshold_sq: f64) -> Self {
        SigmaConsensusScorer {
            threshold_sq,
            inv_threshold_sq: 1.0 / threshold_sq,
            loss: &LOSS_TABLE,
            weight: &WEIGHT_TABLE,
        }
    }
}

impl PartialEq for SigmaConsensusScorer {
    fn eq(&self, other: &Self) -> bool {
        self.threshold_sq == other.threshold_sq
    }
}

impl Scorer for SigmaConsensusScorer {
    const HARD: bool = false;
    // with PROSAC's stop, magsac ended graf's search (homogr_sift) on the forward-cost model
    // its σ-consensus++ quality would have replaced, 0.93 → 1.84 px
    const PROSAC_STOP: bool = false;
    const BOUNDED: bool = true;
    /// MSAC's `min(r², t²)`: the loss is concave in `s = r²/t²` (its derivative, the weight,
    /// falls), with `loss(0) = 0` and `loss(1) = 1`, so `loss(s) ≥ s` — and so is the table's
    /// piecewise-linear interpolation through points of it.
    #[inline(always)]
    fn cost_bound(&self, r2: f64) -> f64 {
        MsacScorer {
            threshold_sq: self.threshold_sq,
        }
        .cost(r2)
    }
    #[inline(always)]
    fn cost(&self, r2: f64) -> f64 {
        // NaN fails the comparison and costs t²
        if r2 < self.threshold_sq {
            self.threshold_sq * interpolate(self.loss, r2.max(0.0) * self.inv_threshold_sq)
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
        // NaN fails the comparison and weighs 0
        if r2 < self.threshold_sq {
            interpolate(self.weight, (r2.max(0.0) * self.inv_threshold_sq).sqrt())
        } else {
            0.0
        }
    }
}

/// σ-consensus++ IRLS from `h` (its MAGSAC++ score `cost`; `scratch.r2` holds its residuals):
/// weighted DLT refits on the σ-consensus++-weighted inliers, each kept only if it lowers the
/// score, at most [`IRLS_ROUNDS`]. Returns the model, its score and inlier count; on return
/// `scratch.r2` holds its residuals and `scratch.inl` its weighted inliers.
pub(crate) fn irls(
    isa: Isa,
    d: &SoaData,
    scorer: SigmaConsensusScorer,
    scratch: &mut Scratch,
    h: [f64; 9],
    cost: f64,
    inliers: usize,
) -> ([f64; 9], f64, usize) {
    let (mut h, mut cost, mut inliers) = (h, cost, inliers);
    scratch.inl.compact(isa, d, &scratch.r2, scorer);
    for _ in 0..IRLS_ROUNDS {
        let Some(r) = refit(isa, &scratch.inl, &h) else {
            break;
        };
        let Outcome::Scored {
            cost: c,
            inliers: k,
        } = score_into(isa, &r.h, d, scorer, cost, &mut scratch.r2_alt)
        else {
            break;
        };
        if !(c < cost) {
            break;
        }
        std::mem::swap(&mut scratch.r2, &mut scratch.r2_alt);
        let converged = c > cost * (1.0 - 1e-6);
        h = r.h;
        cost = c;
        inliers = k;
        scratch.inl.compact(isa, d, &scratch.r2, scorer);
        if converged {
            break;
        }
    }
    (h, cost, inliers)
}

#[cfg(test)]
mod tests {
    use super::super::inliers::Inliers;
    use super::*;

    #[test]
    fn the_scorer_costs_zero_at_zero_and_t2_at_the_threshold() {
        let s = SigmaConsensusScorer::new(9.0);
        assert_eq!(s.cost(0.0), 0.0);
        assert_eq!(s.cost(9.0), 9.0);
        assert!(s.cost(1.0) > 1.0); // steeper than MSAC's r² inside the threshold
    }

    #[test]
    fn the_kernels_bound_is_below_the_cost_and_the_kept_score_is_exact() {
        use super::super::kernel::{score_fully, test_data};
        let s = SigmaConsensusScorer::new(0.04);
        for i in 0..=20_000 {
            let r2 = 0.05 * f64::from(i) / 20_000.0;
            assert!(s.cost_bound(r2) <= s.cost(r2), "r² = {r2}");
        }
        // kept residuals (bound while scoring, exact sum at the end) against the exact sum
        // block by block (discarded residuals)
        let d = test_data(1000);
        let h = [1.0, 0.1, 0.02, -0.05, 0.95, 0.01, 0.01, 0.02, 1.0];
        let (ca, ia) = score_fully(Isa::detect(), &h, &d, s, None);
        let (cb, ib) = score_fully(Isa::detect(), &h, &d, s, Some(&mut vec![0.0; 1000]));
        assert!(ia > 0, "no inliers: the exact cost is not exercised");
        assert_eq!(ia, ib);
        assert!((ca - cb).abs() <= 1e-12 * ca, "{ca} {cb}");
    }

    /// Simpson's rule on `[a, b]` with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    /// The weight straight from its definition: `∫ g(r | σ) dσ / σ_max` over `[r/k, σ_max]`
    /// with the χ₄ density `g(r | σ) = 2·C(4)·σ⁻⁴·r³·exp(−r²/2σ²)`, `C(4) = 1/4`.
    fn weight_by_integration(r: f64, sigma_max: f64) -> f64 {
        let g = |s: f64| 0.5 * r.powi(3) * s.powi(-4) * (-r * r / (2.0 * s * s)).exp();
        simpson(g, r / SIGMA_QUANTILE, sigma_max, 4000) / sigma_max
    }

    #[test]
    fn erfc_matches_reference_values() {
        // erfc at 0, 0.5, 1, 2, 2.6 (to 16 digits, from the series of erf)
        for (z, want) in [
            (0.0, 1.0),
            (0.5, 0.479_500_122_186_953_5),
            (1.0, 0.157_299_207_050_285_1),
            (2.0, 0.004_677_734_981_047_266),
            (2.6, 0.000_236_034_416_528_516_4),
        ] {
            let got = erfc(z);
            assert!(
                (got - want).abs() <= 1.2e-7 * want,
                "erfc({z}) = {got} vs {want}"
            );
        }
    }

    #[test]
    fn weight_is_the_sigma_marginal_of_the_chi_density() {
        // the closed form's constant C(4)·2^(3/2)/σ_max times (Γ(3/2, x) − Γ(3/2, κ))
        let sigma_max = 3.0 / SIGMA_QUANTILE;
        let scale = 0.25 * 2f64.powf(1.5) / sigma_max * (HALF_SQRT_PI - gamma_at_threshold());
        for r in [0.05, 0.3, 0.8, 1.5, 2.2, 2.9] {
            let s = (r / 3.0f64).powi(2);
            let want = weight_by_integration(r, sigma_max);
            let got = scale * weight(s);
            assert!(
                (got - want).abs() <= 1e-6 * scale,
                "r = {r}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn loss_is_the_integral_of_the_weight_and_the_table_matches_it() {
        let total = simpson(weight, 0.0, 1.0, 20_000);
        for s in [0.01, 0.1, 0.37, 0.5, 0.8, 0.99] {
            let want = simpson(weight, 0.0, s, 20_000) / total;
            assert!(
                (loss(s) - want).abs() < 1e-6,
                "s = {s}: {} vs {want}",
                loss(s)
            );
        }
        assert!((loss(1.0 - 1e-12) - 1.0).abs() < 1e-9);
        let t2 = 4.0;
        let sc = SigmaConsensusScorer::new(t2);
        let mut worst = 0.0f64;
        for i in 0..=5000 {
            let s = f64::from(i) / 5000.0 * (1.0 - 1e-12);
            worst = worst.max((sc.cost(s * t2) - t2 * loss(s)).abs() / t2);
        }
        assert!(worst < 1e-5, "loss table error {worst}");
        let mut worst = 0.0f64;
        for i in 0..=5000 {
            let s = f64::from(i) / 5000.0 * (1.0 - 1e-12);
            worst = worst.max((sc.weight(s * t2) - weight(s)).abs());
        }
        assert!(worst < 1e-5, "weight table error {worst}");
        assert_eq!(sc.cost(f64::NAN), t2);
        assert_eq!(sc.cost(t2), t2);
        assert_eq!(sc.weight(t2), 0.0);
        assert_eq!(sc.weight(f64::NAN), 0.0);
        // the weight is the derivative of the loss in s (IRLS of the same objective)
        for s in [0.05, 0.4, 0.9] {
            let e = 1e-5;
            let d = (loss(s + e) - loss(s - e)) / (2.0 * e) * total;
            assert!(
                (d - weight(s)).abs() < 1e-5,
                "s = {s}: {d} vs {}",
                weight(s)
            );
        }
    }

    #[test]
    fn irls_weights_are_the_sigma_weights() {
        let d = super::super::kernel::test_data(40);
        let t2 = 0.01;
        let sc = SigmaConsensusScorer::new(t2);
        let r2: Vec<f64> = (0..40).map(|i| f64::from(i) * 0.0003).collect();
        let mut inl = Inliers::default();
        inl.compact(Isa::Baseline, &d, &r2, sc);
        let want: Vec<f64> = r2
            .iter()
            .filter(|&&r| r < t2)
            .map(|&r| weight(r / t2))
            .collect();
        assert_eq!(inl.len, want.len());
        for (got, want) in inl.w[..inl.len].iter().zip(&want) {
            assert!((got - want).abs() <= 1e-5, "{got} vs {want}");
        }
    }
}
