//! The entry point of robust estimation: validation, the per-thread workspace, method
//! dispatch and de-normalisation. The estimation itself runs in `robust/`: prepare (scrambled,
//! Hartley-normalised rows) → the loop (sample, solve, score, verify, LO, terminate) → the
//! polish (DLT rounds, consensus, degeneracy verdict, LM, final mask); this file turns its
//! normalised result into the [`RobustReport`].

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::robust::{
    hypothesise_and_verify, lmeds_search, load, polish, rank_by_quality, Isa, LoopConfig,
    MsacScorer, PolishSetup, Polished, ProsacSampler, RansacScorer, RobustMethod, RobustOptions,
    RobustReport, Sampler, Scorer, Scramble, Scratch, SigmaConsensusScorer, SoaData,
    UniformSampler, Workspace, KEEP_ROWS,
};
use crate::types::{check_finite_points, check_lengths, check_per_point, Point2};
use crate::well_posed::COLLINEAR_FLATNESS;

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
    // call cost page faults once glibc has returned the heap top to the OS. A call above
    // `KEEP_ROWS` releases them afterwards (see `Workspace::trim`).
    let r = WORKSPACE.with(|cell| match cell.try_borrow_mut() {
        Ok(mut ws) => {
            let r = solve(src, dst, opts, &mut ws);
            ws.trim();
            r
        }
        Err(_) => solve(src, dst, opts, &mut Workspace::default()),
    });
    HASHES.with(|cell| {
        if let Ok(mut table) = cell.try_borrow_mut() {
            if table.capacity() > 2 * KEEP_ROWS {
                *table = Vec::new();
            }
        }
    });
    r
}

/// The bytes this thread's estimator buffers hold (their capacity): the workspace and the
/// duplicate hash table. For tests of the memory a thread keeps between calls (at most about
/// `KEEP_ROWS` rows' worth after any call).
#[doc(hidden)]
pub fn thread_workspace_bytes() -> usize {
    let ws = WORKSPACE.with(|cell| cell.try_borrow().map_or(0, |ws| ws.capacity_bytes()));
    let table = HASHES.with(|cell| cell.try_borrow().map_or(0, |t| t.capacity() * 8));
    ws + table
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
        // Two independent multiplies, not a serial fold: a collision of distinct pairs only
        // sends the call to the exact grouping below, so the hash needs to be cheap more than
        // strong (the rotations put each coordinate's exponent and mantissa into both halves).
        let hash = |[a, b, c, d]: [u64; 4]| {
            let h = (a ^ b.rotate_left(32)).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ (c ^ d.rotate_left(32)).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
            (h ^ (h >> 29)).max(1) // 0 marks an empty slot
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

    /// The row of each rank (the ranks are what the inner sampler draws).
    fn ranked(&self) -> Option<&[usize]> {
        Some(self.rows)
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
        keys,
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
        rank_by_quality(q, ranked, keys);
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
    let setup = Setup {
        d,
        ranked,
        cfg: &cfg,
        opts,
        polish: PolishSetup {
            d,
            order,
            isa: cfg.isa,
            threshold_px: opts.threshold,
            dst_scale: td.scale,
            area: width * height / (td.scale * td.scale),
            refine: opts.refine,
            sigma_consensus: opts.method == RobustMethod::Magsac,
        },
    };
    let polished = match opts.method {
        RobustMethod::Ransac => setup.consensus(RansacScorer { threshold_sq: t2 }, scratch),
        RobustMethod::Msac | RobustMethod::LoRansac => {
            setup.consensus(MsacScorer { threshold_sq: t2 }, scratch)
        }
        RobustMethod::Magsac => setup.consensus(SigmaConsensusScorer::new(t2), scratch),
        RobustMethod::Lmeds => setup.lmeds(scratch),
    }?;
    denormalise(polished, ts, td, opts.method)
}

/// The floor of the threshold LMedS derives from its median, in the normalised destination
/// frame (RMS distance √2 from the centroid): exact data have a median of 0, and a zero
/// threshold would make every point an outlier. Relative to the data's spread, so that it
/// means the same in any units: 1e-3 px on points spread like a 1280×720 image.
const LMEDS_MIN_THRESHOLD_NORMALISED: f64 = 2.4e-6;

/// Everything the loop and the polish need, resolved once.
struct Setup<'a> {
    d: &'a SoaData,
    ranked: &'a [usize],
    cfg: &'a LoopConfig,
    opts: &'a RobustOptions<'a>,
    polish: PolishSetup<'a>,
}

impl Setup<'_> {
    /// The PROSAC sampler by rank, mapped to rows (when a quality is given).
    fn prosac(&self) -> Ranked<'_, ProsacSampler> {
        Ranked {
            inner: ProsacSampler::new(self.d.len(), self.opts.seed),
            rows: self.ranked,
        }
    }

    /// The robust loop with `scorer` and the options' sampler, then the polish.
    fn consensus<S: Scorer>(&self, scorer: S, scratch: &mut Scratch) -> Result<Polished> {
        let Setup { d, cfg, opts, .. } = *self;
        let res = if opts.quality.is_some() {
            hypothesise_and_verify(cfg.isa, d, scorer, &mut self.prosac(), cfg, scratch)
        } else {
            let mut sampler = UniformSampler::new(d.len(), opts.seed);
            hypothesise_and_verify(cfg.isa, d, scorer, &mut sampler, cfg, scratch)
        };
        polish(&res, scorer, &self.polish, scratch)
    }

    /// LMedS: the median search ([`crate::robust::LmedsScorer`]), then the polish with the
    /// threshold derived from the median (an MSAC scorer at it).
    fn lmeds(&self, scratch: &mut Scratch) -> Result<Polished> {
        let Setup { d, cfg, opts, .. } = *self;
        let floor = LMEDS_MIN_THRESHOLD_NORMALISED.powi(2);
        let (res, t2) = if opts.quality.is_some() {
            lmeds_search(d, &mut self.prosac(), cfg, scratch, floor)
        } else {
            let mut sampler = UniformSampler::new(d.len(), opts.seed);
            lmeds_search(d, &mut sampler, cfg, scratch, floor)
        };
        let setup = PolishSetup {
            threshold_px: t2.sqrt() / self.polish.dst_scale,
            ..self.polish
        };
        polish(&res, MsacScorer { threshold_sq: t2 }, &setup, scratch)
    }
}

/// The report in pixels from the polish's normalised result: `H = Td⁻¹ · Hn · Ts`, and the
/// score and RMS converted once — the loop scores in the normalised frame, where a squared
/// residual is `td.scale²` times the one in destination units.
fn denormalise(
    p: Polished,
    ts: &Similarity,
    td: &Similarity,
    method: RobustMethod,
) -> Result<RobustReport> {
    let h =
        Homography::from_matrix(td.inverse_matrix() * Matrix3::from_row_slice(&p.h) * ts.matrix())
            .map_err(|_| Error::degenerate("the consensus set gives a singular homography"))?;
    let score = if method == RobustMethod::Ransac {
        p.score // a count of outliers: no unit
    } else {
        p.score / (td.scale * td.scale)
    };
    let rms = (p.inlier_ss / (2 * p.num_inliers.max(1)) as f64).sqrt() / td.scale;
    Ok(RobustReport {
        h,
        inliers: p.inliers,
        num_inliers: p.num_inliers,
        iterations: p.iterations,
        sample_draws: p.draws,
        score,
        lo_runs: p.lo_runs,
        rms,
        stop_reason: p.stop,
        degeneracy: p.degeneracy,
    })
}
