//! The polish: from the loop's model to the final one, in the data's normalised frame, in the
//! order it runs —
//! 1. **DLT rounds**: weighted DLT refits on the model's inliers until the inlier set stops
//!    changing (at most [`POLISH_MAX_ROUNDS`]; none when the loop's model already is the DLT
//!    fit of its own support, `LoopResult::normal`);
//! 2. **consensus**: enough inliers beyond what chance alone gives ([`MIN_CONSENSUS`],
//!    `chance_inliers`), else [`Error::NoConsensus`];
//! 3. **degeneracy verdict** (`degeneracy.rs`) of the refitted consensus, falling back to the
//!    loop's model (checked not to be degenerate) when the rounds slid onto a degenerate set;
//! 4. **LM** (`lm.rs`) on the points within [`LM_WIDTH`] thresholds, Tukey-weighted, kept
//!    unless it loses more than 1 % of the inliers;
//! 5. **the final mask** and the numbers of the report, still normalised: `estimate.rs`
//!    de-normalises them.

use super::degeneracy::assess;
use super::degeneracy::spectrum;
use super::driver::LoopResult;
use super::inliers::Inliers;
use super::isa::Isa;
use super::kernel::{cost_of, SoaData};
use super::lm::lm_forward;
use super::local_opt::{normal_matrix, refit};
use super::prepare::Scramble;
use super::report::{Degeneracy, StopReason};
use super::scorer::{Scorer, TukeyScorer};
use super::sigma_consensus::{irls as sigma_irls, SigmaConsensusScorer};
use super::workspace::Scratch;
use crate::error::{Error, Result};
use crate::types::Matrix9;

/// Minimum consensus: a model needs `min(N, max(MIN_CONSENSUS, 4 + k))` inliers, where `k` is
/// the support chance alone would give it (see `chance_inliers`).
pub const MIN_CONSENSUS: usize = 5;

/// Rounds of the DLT polish (refit until the inlier set is unchanged, at most this many).
pub const POLISH_MAX_ROUNDS: usize = 4;

/// The final LM fits the points within `LM_WIDTH × threshold` of the DLT model, weighted by
/// Tukey's biweight `(1 − r²/c²)²` with `c = LM_WIDTH · t` (0.56 at the threshold, 1 at 0),
/// instead of the hard inliers: cutting the residual distribution at the threshold biases the
/// fit toward the model that made the cut (on the synthetic benchmark, LS on the hard inliers
/// was 4–5 % above the least-squares fit to the true inliers at N = 1000–5000; this is within
/// 2.5 %), and on homogr it halves the seeds with a pair above 5 px. Hard inliers within a
/// wider band fix the synthetic ratio but hurt homogr; among Tukey widths of 2, 2.5 and 3
/// thresholds, 2 has the fewest bad seeds on homogr and 3 the best synthetic ratio.
pub(crate) const LM_WIDTH: f64 = 2.0;

/// LM iterations of the final polish: it starts from the converged DLT refit, and a second
/// step changes no homogr pair by more than 0.01 px nor the synthetic e_gt, while costing a
/// pass over the inliers.
const POLISH_LM_ITERATIONS: usize = 1;

/// The σ-consensus++ polish of the `magsac` method (IRLS, then the LM) weighs the points
/// within this many thresholds, i.e. `σ_max = SIGMA_POLISH_BAND · threshold / k`: on
/// homogr_sift the band of 2 thresholds gave the lowest median error among 1, 1.5, 2 and 2.5
/// (a band of 1 makes the weights fall off within 0.8 px and lets the points nearest the model
/// decide it; the loop's scorer keeps the band of 1 so that inliers are still `r < threshold`).
const SIGMA_POLISH_BAND: f64 = 2.0;

/// What the polish needs of the problem besides the loop's result.
pub(crate) struct PolishSetup<'a> {
    /// The loop's data (normalised rows).
    pub d: &'a SoaData,
    /// The rows' order (for the mask in input order).
    pub order: Scramble,
    pub isa: Isa,
    /// The inlier threshold in pixels (the scorer's, de-normalised).
    pub threshold_px: f64,
    /// The destination's scale: one pixel is `1 / dst_scale` in the normalised frame.
    pub dst_scale: f64,
    /// Bounding-box area of the destination points, pixels².
    pub area: f64,
    /// Whether to run the LM (`RobustOptions::refine`).
    pub refine: bool,
    /// The `magsac` method's polish: σ-consensus++ IRLS instead of the DLT rounds, and
    /// σ-consensus++ weights in the LM, over [`SIGMA_POLISH_BAND`] thresholds.
    pub sigma_consensus: bool,
}

/// The polished model and its numbers, in the data's normalised frame.
pub(crate) struct Polished {
    /// The model (any scale).
    pub h: [f64; 9],
    /// Inlier mask, input order.
    pub inliers: Vec<bool>,
    pub num_inliers: usize,
    /// The scorer's cost over all points (normalised units²; a count for RANSAC).
    pub score: f64,
    /// Σ r² over the inliers (normalised units²).
    pub inlier_ss: f64,
    pub degeneracy: Degeneracy,
    /// The loop's statistics ([`LoopResult`]'s).
    pub iterations: usize,
    pub draws: usize,
    pub lo_runs: usize,
    pub stop: StopReason,
}

/// The polish of the loop's model (module docs). On return `scratch.r2` holds the residuals
/// of the final model and `scratch.inl` its inlier rows.
pub(crate) fn polish<S: Scorer>(
    res: &LoopResult,
    scorer: S,
    setup: &PolishSetup<'_>,
    scratch: &mut Scratch,
) -> Result<Polished> {
    let PolishSetup { d, order, isa, .. } = *setup;
    let n = d.len();
    let Some(mut hn) = res.h else {
        return Err(Error::degenerate(format!(
            "no minimal sample passed the collinearity and orientation checks in {} draws: \
             the points are (nearly) collinear or the correspondences fold the plane",
            res.draws
        )));
    };
    let needed = n.min(
        MIN_CONSENSUS.max(4 + chance_inliers(n, setup.area, setup.threshold_px, res.iterations)),
    );

    // 1. DLT rounds: weighted refits until the inlier set stops changing. `scratch.inl`
    // holds the inliers of `hn` (and `scratch.r2` its residuals) after every round.
    let hn_loop = hn;
    if !res.inliers_current {
        scratch.eval_inliers(isa, &hn, d, scorer);
    }
    // the normal matrix of the final inlier set, when the last refit was fitted on it
    let mut normal = None;
    let mut rounds = POLISH_MAX_ROUNDS;
    // the loop's model is already the DLT fit of its own support (its LO's last refit used
    // exactly those inliers): a round would refit the same set into the same model
    if let Some(m) = res.normal {
        normal = Some(m);
        rounds = 0;
    }
    // MAGSAC++'s polish is the σ-consensus++ IRLS from the loop's model, over the wider band
    // of SIGMA_POLISH_BAND thresholds, instead of the DLT rounds
    let sigma_band = setup
        .sigma_consensus
        .then(|| SigmaConsensusScorer::new(scorer.threshold_sq() * SIGMA_POLISH_BAND.powi(2)));
    if let Some(sigma_band) = sigma_band {
        scratch.eval(isa, &hn, d);
        let (cost, _, k) = cost_of(&scratch.r2, sigma_band);
        let (h, _, _) = sigma_irls(isa, d, sigma_band, scratch, hn, cost, k);
        hn = h;
        scratch.inl.compact(isa, d, &scratch.r2, scorer);
        normal = None;
        rounds = 0;
    }
    for _ in 0..rounds {
        let Some(r) = refit(isa, &scratch.inl, &hn) else {
            break;
        };
        hn = r.h;
        scratch.eval(isa, &hn, d);
        // Unchanged rows mean the same compacted set (a hard scorer's weights are all 1):
        // test with the row mask alone, compact only a changed set.
        let t2 = scorer.threshold_sq();
        let same = S::HARD
            && scratch
                .inl
                .is_support_of(isa, &scratch.r2, t2, &mut scratch.mask);
        if same {
            normal = Some(r.normal);
            break; // refitting the same set would give the same model
        }
        std::mem::swap(&mut scratch.inl, &mut scratch.inl_alt);
        scratch.inl.compact(isa, d, &scratch.r2, scorer);
        if scratch.inl.same_rows(&scratch.inl_alt) {
            normal = Some(r.normal);
            break;
        }
    }

    // 2. consensus
    if scratch.inl.len < needed {
        return Err(Error::NoConsensus {
            iterations: res.iterations,
            needed,
        });
    }

    // 3. the degeneracy verdict, with the fallback to the loop's model
    let t_n = scorer.threshold_sq().sqrt();
    let verdict = |inl: &Inliers, normal: Option<Matrix9>, h: &[f64; 9]| {
        let m = normal.unwrap_or_else(|| normal_matrix(isa, inl));
        assess(isa, inl, &spectrum(isa, &m, h), t_n, setup.dst_scale)
    };
    let mut degeneracy = verdict(&scratch.inl, normal, &hn);
    if degeneracy.is_err() && hn != hn_loop {
        // The polish slid onto a degenerate consensus (the loop's model was checked not to be
        // one): fall back to the loop's model.
        hn = hn_loop;
        scratch.eval_inliers(isa, &hn, d, scorer);
        degeneracy = verdict(&scratch.inl, None, &hn);
    }
    let degeneracy = degeneracy?;

    // 4. LM
    if setup.refine {
        // LM on the points within LM_WIDTH·t, Tukey-weighted (see LM_WIDTH), into `inl_alt`
        let tukey = TukeyScorer {
            threshold_sq: LM_WIDTH * LM_WIDTH * scorer.threshold_sq(),
        };
        // MAGSAC++'s LM weighs the points by their σ-consensus++ weights
        if let Some(sigma_band) = sigma_band {
            scratch.inl_alt.compact(isa, d, &scratch.r2, sigma_band);
        } else {
            scratch.inl_alt.compact(isa, d, &scratch.r2, tukey);
        }
        if let Some(hl) = lm_forward(isa, &scratch.inl_alt, &hn, POLISH_LM_ITERATIONS) {
            // keep the polished model unless it loses more than 1 % of the inliers (points
            // at the threshold come and go)
            let count = scratch.inl.len;
            scratch.swap_alt();
            scratch.eval(isa, &hl, d);
            // from here on the inliers are read only as rows: no compaction
            let t2 = scorer.threshold_sq();
            if scratch.inl.mark_rows(isa, &scratch.r2, t2) >= count - count / 100 {
                hn = hl;
            } else {
                scratch.swap_alt(); // back to the DLT model's residuals and inliers
            }
        }
    }

    // 5. the final mask (input order), score and inlier sum of squares of the final model,
    // whose residuals are in `scratch.r2`
    let (score, inlier_ss, _) = cost_of(&scratch.r2, scorer);
    Ok(Polished {
        h: hn,
        inliers: scratch.inl.input_mask(order),
        num_inliers: scratch.inl.len,
        score,
        inlier_ss,
        degeneracy,
        iterations: res.iterations,
        draws: res.draws,
        lo_runs: res.lo_runs,
        stop: res.stop,
    })
}

/// How many inliers beyond the 4 of its sample a model can collect by chance: the smallest
/// `k` with `P(Poisson(λ) ≥ k) ≤ 0.01 / iterations` (Bonferroni over the hypotheses tried),
/// where `λ = (N − 4)·p` and `p = π t² / A` is the chance that a uniformly placed destination
/// point (bounding box area `A`) lands within the threshold of a model's prediction. A model
/// with no more support than this is no consensus (the non-randomness idea of PROSAC, Chum &
/// Matas 2005). `area` is `A` in pixels², `n` the number of correspondences.
fn chance_inliers(n: usize, area: f64, threshold: f64, iterations: usize) -> usize {
    let area = area.max(f64::MIN_POSITIVE);
    let p = (std::f64::consts::PI * threshold * threshold / area).min(1.0);
    let lambda = n.saturating_sub(4) as f64 * p;
    let alpha = 0.01 / iterations.max(1) as f64;
    // P(X ≥ k) = 1 − Σ_{j<k} e^{−λ} λ^j / j!
    let mut term = (-lambda).exp();
    let mut cdf = term;
    let mut k = 1usize;
    while 1.0 - cdf > alpha && k < n {
        term *= lambda / k as f64;
        cdf += term;
        k += 1;
    }
    k
}
