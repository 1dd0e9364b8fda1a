//! The one robust loop. Strategies are type parameters (sampler, scorer) or flags (local
//! optimisation); monomorphised per method, so the inner loop has no dynamic dispatch and no
//! allocation: all scratch is sized once per run.

use super::kernel::{score, Isa, Outcome, SoaData};
use super::local_opt::{refit, LoScratch, LO_MAX_STEPS};
use super::report::StopReason;
use super::sampler::Sampler;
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
    let mut best_inliers;
    let (mut iterations, mut draws, mut lo_runs) = (0usize, 0usize, 0usize);
    let mut cap = cfg.max_iterations;
    let mut idx = [0usize; 4];
    let stop = loop {
        if iterations >= cap && iterations >= cfg.min_iterations {
            break if cap < cfg.max_iterations {
                StopReason::Converged
            } else {
                StopReason::MaxIterations
            };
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
                best_h = Some(h);
                best_cost = cost;
                best_inliers = inliers;
                if cfg.local_optimization {
                    lo_runs += 1;
                    let mut cur = h;
                    for _ in 0..LO_MAX_STEPS {
                        scratch.eval(cfg.isa, &cur, d);
                        let Some(r) = refit(d, &scratch.r2, scorer, &mut scratch.mask, &cur, false) else {
                            break;
                        };
                        match score(cfg.isa, &r.h, d, scorer, best_cost, None) {
                            Outcome::Scored { cost, inliers } if cost < best_cost => {
                                best_h = Some(r.h);
                                best_cost = cost;
                                best_inliers = inliers;
                                cur = r.h;
                            }
                            _ => break,
                        }
                    }
                }
                let w = best_inliers as f64 / n as f64;
                sprt.set_epsilon(w);
                cap = cap.min(required_iterations(w, cfg.confidence, sprt.acceptance()));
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
