//! The entry point of robust estimation: validate → Hartley-normalise → robust loop → polish
//! (DLT refits, then LM) → degeneracy verdict → de-normalise.

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::robust::{
    assess, cost_of, lm_forward, lmeds_search, load, normal_matrix, refit, run, spectrum, Isa,
    LoScratch, LoopConfig, LoopResult, MagsacScorer, Matrix9, MsacScorer, ProsacSampler,
    RansacScorer, RobustMethod, RobustOptions, RobustReport, Sampler, Scorer, Scramble, SoaData,
    UniformSampler, POLISH_MAX_ROUNDS,
};
// σ-consensus++:
use crate::robust::{sigma_irls, SigmaConsensusScorer};
use crate::types::{check_finite_points, check_lengths, check_per_point, Point2};

/// Minimum consensus: a model needs `min(N, max(MIN_CONSENSUS, 4 + k))` inliers, where `k` is
/// the support chance alone would give it (see `chance_inliers`).
pub const MIN_CONSENSUS: usize = 5;
/// Scatter flatness `λmin/λmax` at or below which the input counts as exactly collinear.
const COLLINEAR_FLATNESS: f64 = 1e-18;
/// The final LM fits the points within `LM_WIDTH × threshold` of the DLT model, weighted by
/// Tukey's biweight `(1 − r²/c²)²` with `c = LM_WIDTH · t` (0.56 at the threshold, 1 at 0),
/// instead of the hard inliers: cutting the residual distribution at the threshold biases the
/// fit toward the model that made the cut (on the synthetic benchmark, LS on the hard inliers
/// was 4–5 % above the least-squares fit to the true inliers at N = 1000–5000; this is within
/// 2.5 %), and on homogr it halves the seeds with a pair above 5 px. Hard inliers within a
/// wider band fix the synthetic ratio but hurt homogr; among Tukey widths of 2, 2.5 and 3
/// thresholds, 2 has the fewest bad seeds on homogr and 3 the best synthetic ratio.
const LM_WIDTH: f64 = 2.0;

/// LM iterations of the final polish: it starts from the converged DLT refit, and a second
/// step changes no homogr pair by more than 0.01 px nor the synthetic e_gt, while costing a
/// pass over the inliers.
const POLISH_LM_ITERATIONS: usize = 1;

// σ-consensus++:
/// The σ-consensus++ polish of [`RobustMethod::Magsac`] (IRLS, then the LM) weighs the points
/// within this many thresholds, i.e. `σ_max = SIGMA_POLISH_BAND · threshold / k`: on
/// homogr_sift the band of 2 thresholds gave the lowest median error among 1, 1.5, 2 and 2.5
/// (a band of 1 makes the weights fall off within 0.8 px and lets the points nearest the model
/// decide it; the loop's scorer keeps the band of 1 so that inliers are still `r < threshold`).
const SIGMA_POLISH_BAND: f64 = 2.0;

/// Robustly estimate `H` with `x_dst ~ H · x_src` from correspondences with outliers.
///
/// Returns the homography (`h33 = 1`), the inlier mask and the loop's statistics. Errors:
/// input errors; [`Error::Degenerate`] when the data (or the consensus set) do not determine
/// a homography — all points on a line, a (nearly) collinear or concentrated consensus, or no
/// minimal sample passing the checks; [`Error::NoConsensus`] when no model has enough support;
/// [`Error::TooFewDistinct`] when fewer than 4 pairs remain once exact repeats count once
/// (copies add no evidence: see [`RobustReport::num_inliers`]).
///
/// ```
/// use homog_core::{estimate_homography, Homography, Point2, RobustOptions};
/// let truth = Homography::from_rows([[1.0, 0.05, 10.0], [-0.03, 0.9, 5.0], [1e-4, 5e-5, 1.0]]).unwrap();
/// let src: Vec<Point2> = (0..100).map(|i| Point2::new((i * 37 % 640) as f64, (i * 91 % 480) as f64)).collect();
/// let mut dst: Vec<Point2> = src.iter().map(|p| truth.map(*p)).collect();
/// for i in (0..100).step_by(4) { dst[i] = Point2::new((i * 13 % 600) as f64, (i * 29 % 400) as f64); }
/// let r = estimate_homography(&src, &dst, &RobustOptions::default()).unwrap();
/// assert!(r.num_inliers >= 75);
/// assert!((r.h.map(src[1]) - dst[1]).norm() < 1e-6);
/// ```
pub fn estimate_homography(
    src: &[Point2],
    dst: &[Point2],
    opts: &RobustOptions<'_>,
) -> Result<RobustReport> {
    opts.validate()?;
    check_lengths(src, dst, 4)?;
    if let Some(q) = opts.quality {
        check_per_point(q, src.len(), "quality", false)?;
    }
    if let Some(dup) = Duplicates::find(src, dst) {
        return dup.estimate(src, dst, opts);
    }
    // Buffers are reused across calls on the same thread: fresh N-sized allocations on every
    // call cost page faults once glibc has returned the heap top to the OS.
    WORKSPACE.with(|cell| match cell.try_borrow_mut() {
        Ok(mut ws) => solve(src, dst, opts, &mut ws),
        Err(_) => solve(src, dst, opts, &mut Workspace::default()),
    })
}

/// Repeated correspondences (the same source and destination coordinates, bit for bit, ±0
/// alike). A copy adds no evidence, so support, the termination's inlier ratio and the
/// consensus verdict must count each pair once: the estimate runs on the distinct pairs (a
/// copy's PROSAC quality is the best of its copies'), and every copy of an inlier is marked in
/// the mask while `num_inliers` counts it once.
struct Duplicates {
    /// For each input, the index of its pair among the distinct ones.
    slot: Vec<usize>,
    /// The input index of each distinct pair's first occurrence.
    first: Vec<usize>,
}

impl Duplicates {
    /// `None` when every pair is distinct — decided by one 64-bit hash a pair in an
    /// open-addressing table (the common case costs that pass, once per call: a few ns a
    /// pair, no sort); on a repeated hash, the exact grouping.
    fn find(src: &[Point2], dst: &[Point2]) -> Option<Duplicates> {
        let key = |i: usize| -> [u64; 4] {
            // + 0.0 maps −0.0 to +0.0 (equal values, different bits)
            [src[i].x, src[i].y, dst[i].x, dst[i].y].map(|v| (v + 0.0).to_bits())
        };
        let hash = |k: [u64; 4]| {
            let h = k.iter().fold(0x243F_6A88_85A3_08D3u64, |h, &v| {
                (h ^ v).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29)
            });
            h.max(1) // 0 marks an empty slot
        };
        let repeated = HASHES.with(|cell| {
            let mut table = cell.borrow_mut();
            let size = (2 * src.len()).next_power_of_two().max(16);
            table.clear();
            table.resize(size, 0);
            let mask = size - 1;
            (0..src.len()).any(|i| {
                let h = hash(key(i));
                // the high bits pick the slot (the low ones went through fewer mixes)
                let mut slot = (h >> 32) as usize & mask;
                loop {
                    match table[slot] {
                        0 => {
                            table[slot] = h;
                            return false;
                        }
                        v if v == h => return true,
                        _ => slot = (slot + 1) & mask,
                    }
                }
            })
        });
        if !repeated {
            return None;
        }
        let mut seen = std::collections::HashMap::with_capacity(src.len());
        let mut first = Vec::new();
        let slot = (0..src.len())
            .map(|i| {
                *seen.entry(key(i)).or_insert_with(|| {
                    first.push(i);
                    first.len() - 1
                })
            })
            .collect();
        (first.len() < src.len()).then_some(Duplicates { slot, first })
    }

    /// [`estimate_homography`] on the distinct pairs, the mask expanded to every input.
    fn estimate(
        &self,
        src: &[Point2],
        dst: &[Point2],
        opts: &RobustOptions<'_>,
    ) -> Result<RobustReport> {
        if self.first.len() < 4 {
            return Err(Error::TooFewDistinct {
                needed: 4,
                distinct: self.first.len(),
                given: src.len(),
            });
        }
        let s: Vec<Point2> = self.first.iter().map(|&i| src[i]).collect();
        let d: Vec<Point2> = self.first.iter().map(|&i| dst[i]).collect();
        let quality: Option<Vec<f64>> = opts.quality.map(|q| {
            let mut best = vec![f64::NEG_INFINITY; self.first.len()];
            for (&k, &v) in self.slot.iter().zip(q) {
                best[k] = best[k].max(v);
            }
            best
        });
        let o = RobustOptions {
            quality: quality.as_deref(),
            ..*opts
        };
        let mut r = estimate_homography(&s, &d, &o)?;
        r.inliers = self.slot.iter().map(|&k| r.inliers[k]).collect();
        Ok(r)
    }
}

/// The loop's data (`d` and `rows` ← scrambled, normalised rows), the two similarities and
/// the destination's bounding box (normalised frame), or the input error: a non-finite
/// coordinate (by index), a side whose points all coincide, or exactly collinear points (every
/// point within ~1e-9 of the spread from one line — rejected here, before the loop draws
/// samples that can never pass the checks).
fn prepare(
    src: &[Point2],
    dst: &[Point2],
    order: Scramble,
    d: &mut SoaData,
    rows: &mut Vec<[f64; 4]>,
) -> Result<(Similarity, Similarity, [f64; 2])> {
    let Some(loaded) = load(Isa::detect(), src, dst, order, d, rows) else {
        check_finite_points(src, "src")?;
        check_finite_points(dst, "dst")?;
        return Err(Error::InvalidInput {
            what: "coordinates",
            reason: "too large: their sums overflow f64 (rescale the points, e.g. to pixels)"
                .into(),
        });
    };
    let n = src.len();
    let check = |side: Option<(Similarity, f64)>, name: &str| -> Result<Similarity> {
        let (t, flat) =
            side.ok_or_else(|| Error::degenerate(format!("all {name} points coincide")))?;
        if flat <= COLLINEAR_FLATNESS {
            return Err(Error::degenerate(format!(
                "all {n} {name} points are collinear"
            )));
        }
        Ok(t)
    };
    let [s, t] = loaded.sides;
    Ok((check(s, "source")?, check(t, "destination")?, loaded.extent))
}

/// Per-thread buffers of [`estimate_homography`].
#[derive(Default)]
struct Workspace {
    d: SoaData,
    row_of: Vec<usize>,
    ranked: Vec<usize>,
    scratch: LoScratch,
}

/// A sampler over ranks, mapped to rows.
struct Ranked<'a, S> {
    inner: S,
    rows: &'a [usize],
}

impl<S: Sampler> Sampler for Ranked<'_, S> {
    #[inline]
    fn sample(&mut self, out: &mut [usize; 4]) {
        self.inner.sample(out);
        for i in out.iter_mut() {
            *i = self.rows[*i];
        }
    }
}

thread_local! {
    /// The hash table of [`Duplicates::find`], reused across calls.
    static HASHES: std::cell::RefCell<Vec<u64>> = const { std::cell::RefCell::new(Vec::new()) };
    static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::new(Workspace::default());
}

fn solve(
    src: &[Point2],
    dst: &[Point2],
    opts: &RobustOptions<'_>,
    ws: &mut Workspace,
) -> Result<RobustReport> {
    let n = src.len();
    let Workspace {
        d,
        row_of,
        ranked,
        scratch,
    } = ws;
    // The rows are the input in a fixed scrambled order (see `Scramble`).
    let order = Scramble::new(n);
    let (ts, td, [width, height]) = prepare(src, dst, order, d, &mut scratch.rows)?;
    let (ts, td) = (&ts, &td);
    if let Some(q) = opts.quality {
        // PROSAC draws by rank (best first): `ranked[r]` is the row of the match of rank r —
        // the rows sorted by their match's quality, ties by input index.
        row_of.clear();
        row_of.resize(n, 0);
        for (k, i) in order.inputs().enumerate() {
            row_of[i] = k;
        }
        // input indices by quality, then their rows
        ranked.clear();
        ranked.extend(0..n);
        ranked.sort_by(|&i, &j| q[j].total_cmp(&q[i]).then(i.cmp(&j)));
        for r in ranked.iter_mut() {
            *r = row_of[*r];
        }
    }
    scratch.resize(d);
    let t_n = opts.threshold * td.scale;
    let t2 = t_n * t_n;
    let cfg = LoopConfig {
        confidence: opts.confidence,
        max_iterations: opts.max_iterations,
        min_iterations: opts.min_iterations,
        max_draws: opts.draw_cap(),
        local_optimization: matches!(opts.method, RobustMethod::LoRansac | RobustMethod::Magsac),
        isa: Isa::detect(),
        diameter: width.hypot(height),
    };
    let run = Run {
        d,
        order,
        ranked,
        cfg: &cfg,
        opts,
        ts,
        td,
        area: width * height / (td.scale * td.scale),
    };
    match opts.method {
        RobustMethod::Ransac => run.finish(RansacScorer { threshold_sq: t2 }, scratch),
        RobustMethod::Msac | RobustMethod::LoRansac => {
            run.finish(MsacScorer { threshold_sq: t2 }, scratch)
        }
        // σ-consensus++: MAGSAC++ quality in the loop, σ-weighted IRLS in LO and polish
        RobustMethod::Magsac => run.finish(SigmaConsensusScorer::new(t2), scratch),
        RobustMethod::Lmeds => run.finish_lmeds(scratch),
    }
}

/// The floor of the threshold LMedS derives from its median, in the normalised destination
/// frame (RMS distance √2 from the centroid): exact data have a median of 0, and a zero
/// threshold would make every point an outlier. Relative to the data's spread, so that it
/// means the same in any units: 1e-3 px on points spread like a 1280×720 image.
const LMEDS_MIN_THRESHOLD_NORMALISED: f64 = 2.4e-6;

/// Everything the loop and the polish need, resolved once.
struct Run<'a> {
    d: &'a SoaData,
    order: Scramble,
    ranked: &'a [usize],
    cfg: &'a LoopConfig,
    opts: &'a RobustOptions<'a>,
    ts: &'a Similarity,
    td: &'a Similarity,
    /// Bounding-box area of the destination points, pixels².
    area: f64,
}

impl Run<'_> {
    /// The robust loop with `scorer`, then [`Run::polish`].
    fn finish<S: Scorer>(&self, scorer: S, scratch: &mut LoScratch) -> Result<RobustReport> {
        let Run {
            d,
            ranked,
            cfg,
            opts,
            ..
        } = *self;
        let n = d.len();
        let res = if opts.quality.is_some() {
            let mut sampler = Ranked {
                inner: ProsacSampler::new(n, opts.seed),
                rows: ranked,
            };
            run(cfg.isa, d, scorer, &mut sampler, cfg, scratch)
        } else {
            run(
                cfg.isa,
                d,
                scorer,
                &mut UniformSampler::new(n, opts.seed),
                cfg,
                scratch,
            )
        };
        self.polish(&res, scorer, opts.threshold, scratch)
    }

    /// LMedS: the median search ([`crate::robust::LmedsScorer`]), then the polish of
    /// [`Run::polish`] with the threshold derived from the median (an MSAC scorer at it).
    fn finish_lmeds(&self, scratch: &mut LoScratch) -> Result<RobustReport> {
        let Run {
            d,
            ranked,
            cfg,
            opts,
            td,
            ..
        } = *self;
        let n = d.len();
        let floor = LMEDS_MIN_THRESHOLD_NORMALISED.powi(2);
        let (res, t2) = if opts.quality.is_some() {
            let mut sampler = Ranked {
                inner: ProsacSampler::new(n, opts.seed),
                rows: ranked,
            };
            lmeds_search(d, &mut sampler, cfg, scratch, floor)
        } else {
            let mut sampler = UniformSampler::new(n, opts.seed);
            lmeds_search(d, &mut sampler, cfg, scratch, floor)
        };
        let threshold_px = t2.sqrt() / td.scale;
        self.polish(&res, MsacScorer { threshold_sq: t2 }, threshold_px, scratch)
    }

    /// From the loop's model to the report: DLT refits until the inlier set is stable, the
    /// consensus and degeneracy checks, the LM, de-normalisation. `threshold_px` is the inlier
    /// threshold in pixels (the scorer's, de-normalised).
    fn polish<S: Scorer>(
        &self,
        res: &LoopResult,
        scorer: S,
        threshold_px: f64,
        scratch: &mut LoScratch,
    ) -> Result<RobustReport> {
        let Run {
            d,
            order,
            cfg,
            opts,
            ts,
            td,
            area,
            ..
        } = *self;
        let n = d.len();
        let Some(mut hn) = res.h else {
            return Err(Error::degenerate(format!(
                "no minimal sample passed the collinearity and orientation checks in {} draws: \
             the points are (nearly) collinear or the correspondences fold the plane",
                res.draws
            )));
        };
        let needed =
            n.min(MIN_CONSENSUS.max(4 + chance_inliers(n, area, threshold_px, res.iterations)));
        let isa = cfg.isa;

        // Polish: weighted DLT refits until the inlier set stops changing. `scratch.inl` holds
        // the inliers of `hn` (and `scratch.r2` its residuals) after every round.
        let hn_loop = hn;
        if !res.inliers_current {
            scratch.eval_inliers(isa, &hn, d, scorer);
        }
        // the normal matrix of the final inlier set, when the last refit was fitted on it
        let mut normal = res.settled;
        // a model the LO settled is the refit of its own inliers already: no polish round
        let mut rounds = if normal.is_some() {
            0
        } else {
            POLISH_MAX_ROUNDS
        };
        // σ-consensus++: MAGSAC++'s polish is the σ-consensus++ IRLS from the loop's model, over
        // the wider band of SIGMA_POLISH_BAND thresholds, instead of the DLT rounds
        let magsac = opts.method == RobustMethod::Magsac;
        if magsac {
            let sc = SigmaConsensusScorer::new(scorer.threshold_sq() * SIGMA_POLISH_BAND.powi(2));
            scratch.eval(isa, &hn, d);
            let (cost, _, k) = cost_of(&scratch.r2, sc);
            let (h2, _, _) = sigma_irls(isa, d, sc, scratch, hn, cost, k);
            hn = h2;
            scratch.inl.gather(isa, d, &scratch.r2, scorer);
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
            scratch.inl.gather(isa, d, &scratch.r2, scorer);
            if scratch.inl.same_rows(&scratch.inl_alt) {
                normal = Some(r.normal);
                break;
            }
        }
        if scratch.inl.len < needed {
            return Err(Error::NoConsensus {
                iterations: res.iterations,
                needed,
            });
        }
        // The degeneracy verdict of the model whose inliers are in `scratch.inl`, with the
        // eigenvalues of their DLT normal matrix.
        let t_n = scorer.threshold_sq().sqrt();
        let verdict = |scratch: &LoScratch, normal: Option<Matrix9>, h: &[f64; 9]| {
            let m = normal.unwrap_or_else(|| normal_matrix(isa, &scratch.inl));
            assess(isa, &scratch.inl, &spectrum(isa, &m, h), t_n, td.scale)
        };
        let mut degeneracy = verdict(scratch, normal, &hn);
        if degeneracy.is_err() && hn != hn_loop {
            // The polish slid onto a degenerate consensus (the loop's model was checked not to be
            // one): fall back to the loop's model.
            hn = hn_loop;
            scratch.eval_inliers(isa, &hn, d, scorer);
            degeneracy = verdict(scratch, None, &hn);
        }
        let degeneracy = degeneracy?;

        if opts.refine {
            // LM on the points within LM_WIDTH·t, Tukey-weighted (see LM_WIDTH), into `inl_alt`
            let tukey = MagsacScorer {
                threshold_sq: LM_WIDTH * LM_WIDTH * scorer.threshold_sq(),
            };
            // σ-consensus++: MAGSAC++'s LM weighs the points by their σ-consensus++ weights
            if magsac {
                let sc =
                    SigmaConsensusScorer::new(scorer.threshold_sq() * SIGMA_POLISH_BAND.powi(2));
                scratch.inl_alt.gather(isa, d, &scratch.r2, sc);
            } else {
                scratch.inl_alt.gather(isa, d, &scratch.r2, tukey);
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
        let h = Homography::from_matrix(
            td.inverse_matrix() * Matrix3::from_row_slice(&hn) * ts.matrix(),
        )
        .map_err(|_| Error::degenerate("the consensus set gives a singular homography"))?;
        // Inlier mask (input order), score and RMS of the final model, whose residuals are in
        // `scratch.r2`: the loop scores in the normalised frame, where a squared residual is
        // `td.scale²` times the one in destination units — converted here, once.
        let inliers = scratch.inl.input_mask(order);
        let num_inliers = scratch.inl.len;
        let (score_n, ss, _) = cost_of(&scratch.r2, scorer);
        let score = if opts.method == RobustMethod::Ransac {
            score_n // a count of outliers: no unit
        } else {
            score_n / (td.scale * td.scale)
        };
        let rms = (ss / (2 * num_inliers.max(1)) as f64).sqrt() / td.scale;
        Ok(RobustReport {
            h,
            inliers,
            num_inliers,
            iterations: res.iterations,
            sample_draws: res.draws,
            score,
            lo_runs: res.lo_runs,
            rms,
            stop_reason: res.stop,
            degeneracy,
        })
    }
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
