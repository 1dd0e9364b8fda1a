//! Adaptive termination: the number of minimal-sample **draws** after which an all-inlier
//! sample has been drawn with the requested confidence, `k = ln(1 − p) / ln(1 − acc · w⁴)`, where `w` is the best
//! model's inlier ratio and `acc = 1 − 1/A` the SPRT's acceptance of a good sample. Draws, not
//! scored hypotheses, because an all-inlier sample turns up with probability `w⁴` per draw
//! whatever the sample checks do to the contaminated ones (counting only the hypotheses that
//! pass the checks overestimates the work 2–5×). The bound only ever tightens during a run.
//!
//! With PROSAC the loop also tries the sampler's own stop on a prefix of the ranked data
//! ([`prosac_bound`]).

use super::sampler::prosac_draws_within;

/// Draws needed for confidence `confidence` at inlier ratio `w`.
///
/// ```
/// use homog_core::robust::required_draws;
/// assert_eq!(required_draws(1.0, 0.999, 1.0), 1);
/// let k = required_draws(0.5, 0.999, 1.0);
/// assert!((100..=120).contains(&k)); // ln(0.001) / ln(1 − 1/16) ≈ 107
/// ```
pub fn required_draws(w: f64, confidence: f64, acceptance: f64) -> usize {
    let p = (acceptance * w.powi(4)).clamp(0.0, 1.0);
    if p >= 1.0 - 1e-15 {
        return 1;
    }
    if p <= 0.0 {
        return usize::MAX;
    }
    let k = (1.0 - confidence).ln() / (-p).ln_1p();
    if k.is_finite() && k < 1e18 {
        (k.ceil() as usize).max(1)
    } else {
        usize::MAX
    }
}

/// Standard deviations of the inlier ratio [`consensus_bound`] subtracts: [`W_SD_SMALL`]
/// while the consensus has fewer than [`SMALL_CONSENSUS`] inliers (its ratio is least certain
/// there, and such problems are small, so the extra draws cost little), else this.
const W_SD: f64 = 1.0;
/// See [`W_SD`].
const W_SD_SMALL: f64 = 2.0;
/// See [`W_SD`].
const SMALL_CONSENSUS: usize = 50;

/// Draws needed for the confidence with `inliers` of `n`. The bound assumes the best model's
/// inliers are the true ones; with few of them the ratio is uncertain (ambiguous real pairs
/// such as homogr ExtremeZoom), so use a lower bound, w − k·sd(w) (k from [`W_SD`]), floored
/// at w/2.
pub(crate) fn consensus_bound(inliers: usize, n: usize, confidence: f64, acceptance: f64) -> usize {
    required_draws(ratio_low(inliers, n), confidence, acceptance)
}

/// The lower bound of the inlier ratio [`consensus_bound`] uses for `inliers` of `n`.
fn ratio_low(inliers: usize, n: usize) -> f64 {
    let w = inliers as f64 / n as f64;
    let k = if inliers < SMALL_CONSENSUS {
        W_SD_SMALL
    } else {
        W_SD
    };
    (w - k * (w * (1.0 - w) / n as f64).sqrt()).max(0.5 * w)
}

/// Significance of PROSAC's non-randomness test: a prefix's support counts only if a random
/// model would reach it with probability below this.
pub const PROSAC_NON_RANDOM_PSI: f64 = 0.05;

/// Smallest prefix PROSAC's stop considers: below it a support is too small a sample of the
/// inlier ratio to stop on.
pub const PROSAC_MIN_PREFIX: usize = 20;

/// Step between the prefix sizes PROSAC's stop tries (each 1/32 larger than the last): the
/// bound changes slowly with the size, and the scan runs at every new best, so a few dozen
/// sizes serve where every one would cost a square root each.
const PROSAC_PREFIX_STEP: f64 = 1.0 / 32.0;

/// Whether `inliers` of the `n` best-ranked data are more than a random (wrong) model's
/// support: PROSAC's non-randomness condition, `P(X ≥ inliers − 4) < ψ` for `X ~ Bin(n − 4, β)`,
/// `β` being the probability that a datum is consistent with a wrong model (the 4 data of the
/// model's own sample are inliers by construction). The tail is bounded by Chernoff's
/// `exp(−(n − 4) · KL(x ‖ β))` with `x = (inliers − 4)/(n − 4)`, an upper bound, so the test
/// never accepts a support the exact binomial test would refuse.
///
/// ```
/// use homog_core::robust::prosac_non_random;
/// assert!(prosac_non_random(30, 100, 0.05));   // 26 of 96 where 5 % are expected
/// assert!(!prosac_non_random(9, 100, 0.05));   // 5 of 96: within chance
/// assert!(!prosac_non_random(4, 4, 0.05));     // the sample alone proves nothing
/// ```
pub fn prosac_non_random(inliers: usize, n: usize, beta: f64) -> bool {
    if n <= 4 || inliers <= 4 || !(beta > 0.0 && beta < 1.0) {
        return false;
    }
    let m = (n - 4) as f64;
    let x = ((inliers - 4) as f64 / m).min(1.0);
    if x <= beta {
        return false;
    }
    let kl = x * (x / beta).ln()
        + if x < 1.0 {
            (1.0 - x) * ((1.0 - x) / (1.0 - beta)).ln()
        } else {
            0.0
        };
    m * kl > -PROSAC_NON_RANDOM_PSI.ln()
}

/// The prefix PROSAC's stop rests on: its size and the best model's inliers within it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Prefix {
    pub n: usize,
    pub inliers: usize,
}

/// PROSAC's own stop (Chum & Matas, "Matching with PROSAC", CVPR 2005, §2.2). A PROSAC sample
/// drawn while the prefix holds the `n` best-ranked data lies within them, so after `k` such
/// draws a better model *within the prefix* would have been found with the confidence the
/// global bound gives for all the data (maximality), and a support that no wrong model reaches
/// ([`prosac_non_random`]) says the prefix's inlier ratio is the model's (non-randomness). With
/// the inliers concentrated among the best matches, as a good quality ranks them, a prefix's
/// ratio is far higher than the global one and so its bound far lower.
///
/// `inlier` says, by rank (best first), whether each datum is an inlier of the best model;
/// the result is the fewest draws after which some prefix of [`PROSAC_MIN_PREFIX`] or more
/// data (tried in steps of 1/32) proves the model, and that prefix — `None` when no prefix can
/// (the sampler outgrows each before its bound). `beta` is SPRT's δ, the inlier rate of wrong
/// models; `acceptance` multiplies `w⁴` as in [`required_draws`]. The bound on a prefix is
/// [`consensus_bound`] over it alone; it counts only if the sampler draws that many samples
/// before outgrowing the prefix.
pub(crate) fn prosac_bound(
    inlier: impl Iterator<Item = bool>,
    n_total: usize,
    beta: f64,
    confidence: f64,
    acceptance: f64,
) -> Option<(usize, Prefix)> {
    let mut best: Option<(usize, Prefix)> = None;
    // the ratio bound of `best`: a prefix with a lower one cannot need fewer draws
    let mut best_ratio = 0.0;
    let mut count = 0usize;
    let mut next_try = PROSAC_MIN_PREFIX;
    // the whole set is the global bound's; stop one short of it
    for (rank, is_inlier) in inlier.enumerate().take(n_total.saturating_sub(1)) {
        count += usize::from(is_inlier);
        let n = rank + 1;
        if n < next_try {
            continue;
        }
        next_try = n + ((n as f64 * PROSAC_PREFIX_STEP).ceil() as usize).max(1);
        let ratio = ratio_low(count, n);
        if ratio <= best_ratio || !prosac_non_random(count, n, beta) {
            continue;
        }
        let prefix = Prefix { n, inliers: count };
        if let Some(k) = prosac_prefix_bound(prefix, n_total, confidence, acceptance) {
            best = Some((k, prefix));
            best_ratio = ratio;
        }
    }
    best
}

/// The draws PROSAC's stop needs on `prefix` ([`consensus_bound`] over it alone); `None` when
/// the sampler outgrows the prefix first. The loop calls it again on the chosen prefix with a
/// lower `acceptance` once it knows how often the inliers' samples pass the checks.
pub(crate) fn prosac_prefix_bound(
    prefix: Prefix,
    n_total: usize,
    confidence: f64,
    acceptance: f64,
) -> Option<usize> {
    let k = consensus_bound(prefix.inliers, prefix.n, confidence, acceptance);
    (k <= prosac_draws_within(prefix.n, n_total)).then_some(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P(X ≥ j)` for `X ~ Bin(n, β)`, summed exactly.
    fn binomial_tail(n: usize, beta: f64, j: usize) -> f64 {
        let mut pmf = (1.0 - beta).powi(n as i32);
        let mut below = 0.0;
        for i in 0..j.min(n + 1) {
            below += pmf;
            pmf *= (n - i) as f64 / (i + 1) as f64 * beta / (1.0 - beta);
        }
        (1.0 - below).max(0.0)
    }

    #[test]
    fn non_randomness_is_never_looser_than_the_exact_binomial_test() {
        for beta in [0.005, 0.01, 0.05, 0.2] {
            for n in 5..400 {
                for inliers in 5..=n {
                    if prosac_non_random(inliers, n, beta) {
                        let tail = binomial_tail(n - 4, beta, inliers - 4);
                        assert!(
                            tail < PROSAC_NON_RANDOM_PSI,
                            "β {beta} n {n} I {inliers}: {tail}"
                        );
                    }
                }
            }
        }
        // and it is not vacuous: a clear majority passes
        assert!(prosac_non_random(60, 100, 0.05));
    }

    #[test]
    fn a_rich_prefix_stops_sooner_than_the_whole_set() {
        // 100 best-ranked data all inliers, then 10 % among the other 900
        let n = 1000;
        let flags: Vec<bool> = (0..n).map(|r| r < 100 || r % 10 == 0).collect();
        let inliers = flags.iter().filter(|&&b| b).count();
        let global = consensus_bound(inliers, n, 0.999, 1.0);
        let (k, prefix) = prosac_bound(flags.iter().copied(), n, 0.01, 0.999, 1.0).unwrap();
        assert!(k * 100 < global, "{k} vs {global}");
        assert!(
            prefix.n >= PROSAC_MIN_PREFIX && prefix.n <= 110,
            "{prefix:?}"
        );
        assert_eq!(prosac_prefix_bound(prefix, n, 0.999, 1.0), Some(k));
        // a lower acceptance needs more draws on the same prefix
        assert!(prosac_prefix_bound(prefix, n, 0.999, 0.5).is_none_or(|k2| k2 > k));
    }

    #[test]
    fn a_poor_prefix_gives_no_stop() {
        // the best-ranked data are outliers: no prefix is non-random until nearly all the
        // data, and none stops sooner than the global bound
        let n = 500;
        let flags: Vec<bool> = (0..n).map(|r| r >= 400).collect();
        let global = consensus_bound(100, n, 0.999, 1.0);
        let stop = prosac_bound(flags.iter().copied(), n, 0.05, 0.999, 1.0);
        assert!(
            stop.is_none_or(|(k, p)| k >= global && p.n > 450),
            "{stop:?} vs {global}"
        );
    }
}
