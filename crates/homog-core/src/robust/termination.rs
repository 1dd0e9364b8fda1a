//! Adaptive termination: the number of minimal-sample **draws** after which an all-inlier
//! sample has been drawn with the requested confidence, `k = ln(1 − p) / ln(1 − acc · w⁴)`, where `w` is the best
//! model's inlier ratio and `acc = 1 − 1/A` the SPRT's acceptance of a good sample. Draws, not
//! scored hypotheses, because an all-inlier sample turns up with probability `w⁴` per draw
//! whatever the sample checks do to the contaminated ones (counting only the hypotheses that
//! pass the checks overestimates the work 2–5×). The bound only ever tightens during a run.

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
