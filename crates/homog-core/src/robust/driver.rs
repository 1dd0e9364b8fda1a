//! The one robust loop. Strategies are type parameters (sampler, scorer) or flags (local
//! optimisation); monomorphised per method, so the inner loop has no dynamic dispatch and no
//! allocation: all scratch is sized once per run.

use super::degeneracy::{off_line_count, OFF_LINE_FACTOR};
use super::kernel::{score, Isa, Outcome, SoaData};
use super::local_opt::{refit, LoScratch, LO_MAX_STEPS};
use super::report::StopReason;
use super::sampler::{Rng, Sampler};
use super::scorer::Scorer;
use super::sprt::Sprt;
use super::termination::required_iterations;
use crate::solvers::solve_4pt;

/// Loop settings resolved from the options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LoopConfig {
    pub confidence: f64,
    pub max_iterations: usize,
    pub min_iterations: usize,
    pub max_draws: usize,
    pub local_optimization: bool,
    pub isa: Isa,
}

/// What the loop found (in the data's normalised frame).
#[derive(Debug, Clone)]
pub(crate) struct LoopResult {
    pub h: Option<[f64; 9]>,
    pub iterations: usize,
    pub draws: usize,
    pub lo_runs: usize,
    pub stop: StopReason,
}

/// Samples drawn from the current inliers to estimate how often an all-inlier sample passes.
const PASS_RATE_SAMPLES: usize = 64;

/// Fraction of random 4-subsets of the masked points that pass the minimal solver's checks
/// (at least `1 / PASS_RATE_SAMPLES`, so the bound stays finite).
fn inlier_pass_rate(d: &SoaData, mask: &[bool], idx: &mut Vec<usize>, rng: &mut Rng) -> f64 {
    idx.clear();
    idx.extend(mask.iter().enumerate().filter(|(_, m)| **m).map(|(i, _)| i));
    let m = idx.len();
    if m < 4 {
        return 1.0;
    }
    let mut ok = 0usize;
    for _ in 0..PASS_RATE_SAMPLES {
        let mut k = [0usize; 4];
        let mut j = 0;
        while j < 4 {
            let c = rng.below(m);
            if !k[..j].contains(&c) {
                k[j] = c;
                j += 1;
            }
        }
        let s: [[f64; 2]; 4] = std::array::from_fn(|q| [d.x[idx[k[q]]], d.y[idx[k[q]]]]);
        let t: [[f64; 2]; 4] = std::array::from_fn(|q| [d.u[idx[k[q]]], d.v[idx[k[q]]]]);
        ok += usize::from(solve_4pt(&s, &t).is_ok());
    }
    (ok.max(1) as f64) / PASS_RATE_SAMPLES as f64
}

/// Run the hypothesise-and-verify loop.
pub(crate) fn run<S: Scorer, Smp: Sampler>(
    d: &SoaData,
    scorer: S,
    sampler: &mut Smp,
    cfg: &LoopConfig,
    scratch: &mut LoScratch,
) -> LoopResult {
    let n = d.len();
    let mut sprt = Sprt::new();
    let mut best_h: Option<[f64; 9]> = None;
    let mut best_cost = f64::INFINITY;
    let mut best_inliers = 0usize;
    let (mut iterations, mut draws, mut lo_runs) = (0usize, 0usize, 0usize);
    // Draws needed for the confidence (adaptive); an all-inlier sample is drawn with
    // probability w⁴ per draw, whether or not other samples fail the checks.
    let mut needed_draws = usize::MAX;
    let mut idx = [0usize; 4];
    let mut check_rng = Rng::new(0x0C4E_C4ED);
    let stop = loop {
        if draws >= needed_draws && iterations >= cfg.min_iterations {
            break StopReason::Converged;
        }
        if iterations >= cfg.max_iterations {
            break StopReason::MaxIterations;
        }
        if draws >= cfg.max_draws {
            break StopReason::MaxSampleDraws;
        }
        draws += 1;
        sampler.sample(&mut idx);
        let s: [[f64; 2]; 4] = std::array::from_fn(|k| [d.x[idx[k]], d.y[idx[k]]]);
        let t: [[f64; 2]; 4] = std::array::from_fn(|k| [d.u[idx[k]], d.v[idx[k]]]);
        let Ok(h) = solve_4pt(&s, &t) else {
            continue;
        };
        iterations += 1;
        let verify = if sprt.active() { Some(&sprt) } else { None };
        match score(cfg.isa, &h, d, scorer, best_cost, verify) {
            Outcome::SprtRejected { evaluated, inliers } => {
                sprt.observe_rejected(inliers, evaluated);
            }
            Outcome::Bailed => {}
            Outcome::Scored { cost, inliers } => {
                if cost >= best_cost {
                    continue;
                }
                let previous = (best_h, best_cost, best_inliers);
                best_h = Some(h);
                best_cost = cost;
                best_inliers = inliers;
                if cfg.local_optimization {
                    lo_runs += 1;
                    let mut cur = h;
                    for _ in 0..LO_MAX_STEPS {
                        scratch.eval(cfg.isa, &cur, d);
                        let Some(r) = refit(
                            cfg.isa,
                            d,
                            &scratch.r2,
                            scorer,
                            &mut scratch.mask,
                            &cur,
                            false,
                        ) else {
                            break;
                        };
                        match score(cfg.isa, &r.h, d, scorer, best_cost, None) {
                            Outcome::Scored { cost, inliers } if cost < best_cost => {
                                let same_support = inliers == best_inliers;
                                best_h = Some(r.h);
                                best_cost = cost;
                                best_inliers = inliers;
                                cur = r.h;
                                if same_support {
                                    break; // the inlier set is settled: a refit would repeat it
                                }
                            }
                            _ => break,
                        }
                    }
                }
                // A consensus on one line (the touchline case) must not win nor stop the loop:
                // it fixes no homography. One residual pass per new best, which is rare.
                if let Some(hb) = &best_h {
                    scratch.eval(cfg.isa, hb, d);
                    for (m, r2) in scratch.mask.iter_mut().zip(&scratch.r2) {
                        *m = *r2 < scorer.threshold_sq();
                    }
                    let tol = OFF_LINE_FACTOR * scorer.threshold_sq().sqrt();
                    if off_line_count(&d.u, &d.v, &scratch.mask, tol) < 2 {
                        (best_h, best_cost, best_inliers) = previous;
                        continue;
                    }
                }
                let w = best_inliers as f64 / n as f64;
                sprt.set_epsilon(w);
                // An all-inlier sample is useful only if it passes the sample checks; on clustered
                // or nearly collinear real inlier sets many do not, so estimate that rate.
                let pass =
                    inlier_pass_rate(d, &scratch.mask, &mut scratch.inlier_idx, &mut check_rng);
                // The bound assumes the best model's inliers are the true ones; with few of them
                // the ratio is uncertain (ambiguous real pairs such as homogr ExtremeZoom), so
                // use its lower bound, w − 2·sd(w), floored at w/2.
                let w_low = (w - 2.0 * (w * (1.0 - w) / n as f64).sqrt()).max(0.5 * w);
                let k = required_iterations(w_low, cfg.confidence, sprt.acceptance() * pass);
                needed_draws = needed_draws.min(k);
            }
        }
    };
    LoopResult {
        h: best_h,
        iterations,
        draws,
        lo_runs,
        stop,
    }
}
