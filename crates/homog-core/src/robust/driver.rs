//! The one robust loop. Strategies are type parameters (sampler, scorer) or flags (local
//! optimisation); monomorphised per method, so the inner loop has no dynamic dispatch and no
//! allocation: all scratch is sized once per run.

use super::degeneracy::{has_off_line_pair, OFF_LINE_FACTOR};
use super::inliers::Inliers;
use super::isa::{isa_dispatch, Isa};
use super::kernel::{score_into, score_out, Outcome, Residuals, SoaData};
use super::local_opt::{refit, LO_MAX_STEPS};
use super::report::StopReason;
use super::sampler::{draw4, Rng, Sampler};
use super::scorer::Scorer;
use super::sprt::Sprt;
use super::termination::{consensus_bound, prosac_bound, prosac_prefix_bound, Prefix};
use super::workspace::Scratch;
use crate::solvers::minimal::check_sample;
use crate::solvers::solve_4pt;
use crate::types::Matrix9;

/// Loop settings resolved from the options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LoopConfig {
    pub confidence: f64,
    pub max_iterations: usize,
    pub min_iterations: usize,
    pub max_draws: usize,
    pub local_optimization: bool,
    pub isa: Isa,
    /// Diagonal of the destination points' bounding box (the data's frame).
    pub diameter: f64,
}

/// What the loop found (in the data's normalised frame).
#[derive(Debug, Clone)]
pub(crate) struct LoopResult {
    pub h: Option<[f64; 9]>,
    pub iterations: usize,
    pub draws: usize,
    pub lo_runs: usize,
    pub stop: StopReason,
    /// Whether the scratch's inlier set (`Scratch::inl`) is the best model's.
    pub inliers_current: bool,
    /// The normal matrix the best model was refitted from, if LO's last refit used exactly
    /// its inliers (the best is then their DLT fit, and the polish's first round would only
    /// repeat it); `Some` only with `inliers_current`.
    pub normal: Option<Matrix9>,
}

/// Inliers an LO refit uses at most (a multiple of the inlier arrays' padding, so the prefix
/// needs no padding of its own).
const LO_MAX_INLIERS: usize = 256;
const _: () = assert!(LO_MAX_INLIERS.is_multiple_of(super::inliers::PAD));

/// Samples drawn from the current inliers to estimate how often an all-inlier sample passes.
const PASS_RATE_SAMPLES: usize = 32;
/// The first samples: when they all pass, the rate is taken as 1.
const PASS_RATE_FIRST: usize = 8;

/// Fraction of random 4-subsets of the inliers that pass the minimal solver's checks (at least
/// `1 / PASS_RATE_SAMPLES`, so the bound stays finite). Sequential: when the first
/// [`PASS_RATE_FIRST`] samples all pass — the common case of well-spread inliers — the rate is
/// 1 and no more are drawn; otherwise all [`PASS_RATE_SAMPLES`] are. (A set whose true rate is
/// 0.9 passes the first 8 with probability 0.43 and its bound is then 10 % short; the homogr
/// seed sweep measured no change against 16 first samples.)
#[inline(always)]
fn inlier_pass_rate(inl: &Inliers, rng: &mut Rng) -> f64 {
    let m = inl.len;
    if m < 4 {
        return 1.0;
    }
    let mut ok = 0usize;
    for drawn in 0..PASS_RATE_SAMPLES {
        if drawn == PASS_RATE_FIRST && ok == drawn {
            return 1.0;
        }
        let k = draw4(rng, m);
        let s: [[f64; 2]; 4] = std::array::from_fn(|q| [inl.x[k[q]], inl.y[k[q]]]);
        let t: [[f64; 2]; 4] = std::array::from_fn(|q| [inl.u[k[q]], inl.v[k[q]]]);
        ok += usize::from(check_sample(&s, &t).is_ok());
    }
    (ok.max(1) as f64) / PASS_RATE_SAMPLES as f64
}

/// The best model so far and what termination knows of it.
struct Best {
    h: [f64; 9],
    cost: f64,
    inliers: usize,
    /// Pass rate of minimal samples of its inliers, once computed (lazily, at the first stop
    /// check: most bests are superseded before the loop could stop on them).
    pass: Option<f64>,
    /// The normal matrix of its inliers when it is their refit (see [`LoopResult::normal`]).
    normal: Option<Matrix9>,
    /// With a progressive sampler, the prefix of the ranked data PROSAC's stop rests on.
    prefix: Option<Prefix>,
}

/// The draws the confidence needs for the best model with `inliers` of `n` (`r2` its squared
/// residuals by row): the global bound, or PROSAC's own when the sampler
/// ranks the data, the scorer allows it ([`Scorer::PROSAC_STOP`]) and some prefix of the
/// best-ranked data proves the model sooner.
fn draws_needed<S: Scorer, Smp: Sampler>(
    sampler: &Smp,
    scorer: S,
    r2: &[f64],
    inliers: usize,
    sprt: &Sprt,
    confidence: f64,
) -> (usize, Option<Prefix>) {
    let n = r2.len();
    let acceptance = sprt.acceptance();
    let global = consensus_bound(inliers, n, confidence, acceptance);
    let Some(ranked) = sampler.ranked().filter(|_| S::PROSAC_STOP) else {
        return (global, None);
    };
    let t2 = scorer.threshold_sq();
    let flags = ranked.iter().map(|&row| r2[row] < t2);
    match prosac_bound(flags, n, sprt.delta, confidence, acceptance) {
        Some((k, prefix)) if k < global => (k, Some(prefix)),
        _ => (global, None),
    }
}

isa_dispatch! {
    /// Run the hypothesise-and-verify loop — compiled twice like the kernels, so that on AVX2
    /// machines the sampling and the minimal solver use the VEX encoding too.
    pub(crate) fn hypothesise_and_verify<S: Scorer, Smp: Sampler>(d: &SoaData, scorer: S, sampler: &mut Smp, cfg: &LoopConfig, scratch: &mut Scratch) -> LoopResult
        => run_impl;
}

/// The loop's body; `FMA` only selects the instantiation (its code is the same; the AVX2 one
/// is compiled with those features).
#[inline(always)]
fn run_impl<S: Scorer, Smp: Sampler, const FMA: bool>(
    d: &SoaData,
    scorer: S,
    sampler: &mut Smp,
    cfg: &LoopConfig,
    scratch: &mut Scratch,
) -> LoopResult {
    let n = d.len();
    let isa = cfg.isa;
    let mut sprt = Sprt::new();
    let mut best: Option<Best> = None;
    let (mut iterations, mut draws, mut lo_runs) = (0usize, 0usize, 0usize);
    // Draws needed for the confidence (adaptive); an all-inlier sample is drawn with
    // probability w⁴ per draw, whether or not other samples fail the checks.
    let mut needed_draws = usize::MAX;
    let mut idx = [0usize; 4];
    let mut check_rng = Rng::new(0x0C4E_C4ED);
    let tol = OFF_LINE_FACTOR * scorer.threshold_sq().sqrt();
    let diameter = cfg.diameter;
    // whether `scratch.inl` holds the best model's inliers
    let mut inl_is_best = false;
    let stop = loop {
        // `needed_draws` is finite only once there is a best model, so `best` is `Some` here.
        if let (true, Some(b)) = (
            draws >= needed_draws && iterations >= cfg.min_iterations,
            best.as_mut(),
        ) {
            if b.pass.is_some() {
                break StopReason::Converged;
            }
            // An all-inlier sample is useful only if it passes the sample checks; on clustered
            // or nearly collinear real inlier sets many do not, so estimate that rate.
            if !inl_is_best {
                scratch.eval_inliers(isa, &b.h, d, scorer);
                inl_is_best = true;
            }
            let pass = inlier_pass_rate(&scratch.inl, &mut check_rng);
            b.pass = Some(pass);
            let acceptance = sprt.acceptance() * pass;
            let prosac = b
                .prefix
                .and_then(|p| prosac_prefix_bound(p, n, cfg.confidence, acceptance));
            needed_draws = consensus_bound(b.inliers, n, cfg.confidence, acceptance)
                .min(prosac.unwrap_or(usize::MAX));
            continue;
        }
        if iterations >= cfg.max_iterations {
            break StopReason::MaxIterations;
        }
        if draws >= cfg.max_draws {
            break StopReason::MaxSampleDraws;
        }
        draws += 1;
        sampler.sample(&mut idx);
        // one row (half a cache line) per point instead of four columns
        let rows: [[f64; 4]; 4] = std::array::from_fn(|k| scratch.rows[idx[k]]);
        let s: [[f64; 2]; 4] = std::array::from_fn(|k| [rows[k][0], rows[k][1]]);
        let t: [[f64; 2]; 4] = std::array::from_fn(|k| [rows[k][2], rows[k][3]]);
        let Ok(h) = solve_4pt(&s, &t) else {
            continue;
        };
        iterations += 1;
        let best_cost = best.as_ref().map_or(f64::INFINITY, |b| b.cost);
        let best_inliers = best.as_ref().map_or(0, |b| b.inliers);
        let verify = if sprt.active() { Some(&sprt) } else { None };
        // With LO, a model with more inliers than the best but a higher cost (noisy inliers:
        // a minimal sample fits them loosely) is refitted too — it may beat the best once
        // refitted. Without LO only a lower cost counts, so bail out on cost alone.
        let inlier_bar = if cfg.local_optimization {
            best_inliers
        } else {
            usize::MAX
        };
        // The residuals go to `r2_alt` (the best's stay in `r2`): a model that makes it to LO
        // or becomes the best has them at hand.
        match score_out(
            isa,
            &h,
            d,
            scorer,
            best_cost,
            inlier_bar,
            verify,
            Residuals::Keep(&mut scratch.r2_alt),
        ) {
            // Both are bad models: their inlier fractions estimate SPRT's δ. The bailed ones
            // matter most while the test is off — at low inlier ratios the prior δ can keep it
            // off (ε ≤ 1.5 δ) until a rejection updated δ, which only bailed models can give.
            Outcome::SprtRejected { evaluated, inliers }
            | Outcome::Bailed { evaluated, inliers } => {
                sprt.observe_bad_model(inliers, evaluated);
            }
            Outcome::Scored { cost, inliers } => {
                let contender = cost >= best_cost;
                if contender && !(cfg.local_optimization && inliers > best_inliers) {
                    continue;
                }
                let mut cand = Best {
                    h,
                    cost,
                    inliers,
                    pass: None,
                    normal: None,
                    prefix: None,
                };
                // `scratch.r2` holds the candidate's residuals from here on.
                std::mem::swap(&mut scratch.r2, &mut scratch.r2_alt);
                let mut compacted = false;
                if cfg.local_optimization {
                    lo_runs += 1;
                    compacted = local_optimization(isa, d, scorer, scratch, &mut cand);
                }
                if !(cand.cost < best_cost) {
                    // a contender that stayed behind the best (its LO overwrote `scratch.inl`)
                    inl_is_best = false;
                    continue;
                }
                if !compacted {
                    scratch.inl.compact(isa, d, &scratch.r2, scorer);
                }
                // A consensus on one line (the touchline case) must not win nor stop the loop:
                // it fixes no homography. One pass over its inliers decides most sets.
                inl_is_best = has_off_line_pair(isa, &scratch.inl, tol, diameter);
                if !inl_is_best {
                    continue;
                }
                let w = cand.inliers as f64 / n as f64;
                sprt.set_epsilon(w);
                (needed_draws, cand.prefix) = draws_needed(
                    sampler,
                    scorer,
                    &scratch.r2[..n],
                    cand.inliers,
                    &sprt,
                    cfg.confidence,
                );
                best = Some(cand);
            }
        }
    };
    let normal = best.as_ref().and_then(|b| b.normal).filter(|_| inl_is_best);
    LoopResult {
        h: best.map(|b| b.h),
        iterations,
        draws,
        lo_runs,
        stop,
        inliers_current: inl_is_best,
        normal,
    }
}

/// LO on a new best or a contender `best` (`scratch.r2` holds its residuals): weighted DLT
/// refits on its inliers while each lowers its cost, at most [`LO_MAX_STEPS`]; on return
/// `scratch.r2` holds the residuals of the (possibly improved) model, and the return value
/// says whether `scratch.inl` holds its inliers. A refit that keeps the inlier count ends
/// the run; when that refit used every inlier and they are exactly the refitted model's
/// support (a hard scorer), `best.normal` keeps its normal matrix for the polish.
fn local_optimization<S: Scorer>(
    isa: Isa,
    d: &SoaData,
    scorer: S,
    scratch: &mut Scratch,
    best: &mut Best,
) -> bool {
    let mut current = false;
    for _ in 0..LO_MAX_STEPS {
        scratch.inl.compact(isa, d, &scratch.r2, scorer);
        current = true;
        // Refit on at most LO_MAX_INLIERS of them: the rows are scrambled, so the first ones
        // are a random subset, and a refit from a few hundred inliers is within the noise of
        // the full one for LO's purpose (a better model to score); the polish uses them all.
        let all = scratch.inl.len;
        scratch.inl.len = all.min(LO_MAX_INLIERS);
        let r = refit(isa, &scratch.inl, &best.h);
        scratch.inl.len = all;
        let Some(r) = r else {
            break;
        };
        let Outcome::Scored { cost, inliers } =
            score_into(isa, &r.h, d, scorer, best.cost, &mut scratch.r2_alt)
        else {
            break;
        };
        if !(cost < best.cost) {
            break;
        }
        std::mem::swap(&mut scratch.r2, &mut scratch.r2_alt);
        current = false;
        let same_support = inliers == best.inliers;
        best.h = r.h;
        best.cost = cost;
        best.inliers = inliers;
        if same_support {
            // the refit's rows are the new model's support: `scratch.inl` is current and the
            // new model is their DLT fit
            if S::HARD
                && all <= LO_MAX_INLIERS
                && scratch.inl.is_support_of(
                    isa,
                    &scratch.r2,
                    scorer.threshold_sq(),
                    &mut scratch.mask,
                )
            {
                best.normal = Some(r.normal);
                current = true;
            }
            break;
        }
    }
    current
}
