//! The entry point of robust estimation: validate → Hartley-normalise → robust loop → polish
//! (DLT refits, then LM) → degeneracy verdict → de-normalise.

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::refine::{refine_impl, RefineOptions};
use crate::robust::{
    all_collinear, assess, refit, run, Isa, LoScratch, LoopConfig, MagsacScorer, MsacScorer,
    ProsacSampler, RansacScorer, RobustMethod, RobustOptions, RobustReport, Scorer, SoaData,
    UniformSampler, POLISH_MAX_ROUNDS,
};
use crate::types::{check_per_point, validate_correspondences, Point2};

/// Minimum consensus: a model needs `min(N, MIN_CONSENSUS)` inliers.
pub const MIN_CONSENSUS: usize = 5;
/// LM iterations of the final polish.
const POLISH_LM_ITERATIONS: usize = 3;

/// Robustly estimate `H` with `x_dst ~ H · x_src` from correspondences with outliers.
///
/// Returns the homography (`h33 = 1`), the inlier mask and the loop's statistics. Errors:
/// input errors; [`Error::Degenerate`] when the data (or the consensus set) do not determine
/// a homography — all points on a line, a (nearly) collinear or concentrated consensus, or no
/// minimal sample passing the checks; [`Error::NoConsensus`] when no model has enough support.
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
    validate_correspondences(src, dst, 4)?;
    let n = src.len();
    if let Some(q) = opts.quality {
        check_per_point(q, n, "quality", false)?;
    }
    if all_collinear(src, 1e-9) {
        return Err(Error::degenerate(format!(
            "all {n} source points are collinear"
        )));
    }
    if all_collinear(dst, 1e-9) {
        return Err(Error::degenerate(format!(
            "all {n} destination points are collinear"
        )));
    }
    let ts = Similarity::hartley(src, None)
        .ok_or_else(|| Error::degenerate("all source points coincide"))?;
    let td = Similarity::hartley(dst, None)
        .ok_or_else(|| Error::degenerate("all destination points coincide"))?;

    // PROSAC works on data sorted best first; `order[k]` is the input index of row k.
    let order: Vec<usize> = match opts.quality {
        Some(q) => {
            let mut o: Vec<usize> = (0..n).collect();
            o.sort_by(|&a, &b| q[b].total_cmp(&q[a]).then(a.cmp(&b)));
            o
        }
        None => (0..n).collect(),
    };
    let mut d = SoaData::default();
    for &i in &order {
        let (s, t) = (ts.apply(src[i]), td.apply(dst[i]));
        d.x.push(s.x);
        d.y.push(s.y);
        d.u.push(t.x);
        d.v.push(t.y);
    }
    let t_n = opts.threshold * td.scale;
    let t2 = t_n * t_n;
    let cfg = LoopConfig {
        confidence: opts.confidence,
        max_iterations: opts.max_iterations,
        min_iterations: opts.min_iterations,
        max_draws: opts.draw_cap(),
        local_optimization: matches!(opts.method, RobustMethod::LoRansac | RobustMethod::Magsac),
        isa: Isa::detect(),
    };
    match opts.method {
        RobustMethod::Ransac => finish(
            src,
            dst,
            &d,
            RansacScorer { threshold_sq: t2 },
            &cfg,
            opts,
            &ts,
            &td,
        ),
        RobustMethod::Msac | RobustMethod::LoRansac => finish(
            src,
            dst,
            &d,
            MsacScorer { threshold_sq: t2 },
            &cfg,
            opts,
            &ts,
            &td,
        ),
        RobustMethod::Magsac => finish(
            src,
            dst,
            &d,
            MagsacScorer { threshold_sq: t2 },
            &cfg,
            opts,
            &ts,
            &td,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn finish<S: Scorer>(
    src: &[Point2],
    dst: &[Point2],
    d: &SoaData,
    scorer: S,
    cfg: &LoopConfig,
    opts: &RobustOptions<'_>,
    ts: &Similarity,
    td: &Similarity,
) -> Result<RobustReport> {
    let n = d.len();
    let mut scratch = LoScratch::new(n);
    let res = if opts.quality.is_some() {
        run(
            d,
            scorer,
            &mut ProsacSampler::new(n, opts.seed),
            cfg,
            &mut scratch,
        )
    } else {
        run(
            d,
            scorer,
            &mut UniformSampler::new(n, opts.seed),
            cfg,
            &mut scratch,
        )
    };
    let Some(mut hn) = res.h else {
        return Err(Error::degenerate(format!(
            "no minimal sample passed the collinearity and orientation checks in {} draws: \
             the points are (nearly) collinear or the correspondences fold the plane",
            res.draws
        )));
    };
    let needed = n.min(MIN_CONSENSUS);

    // Polish: weighted DLT refits until the inlier set stops changing.
    for round in 0..POLISH_MAX_ROUNDS {
        scratch.eval(cfg.isa, &hn, d);
        std::mem::swap(&mut scratch.mask, &mut scratch.mask_prev);
        let Some(r) = refit(d, &scratch.r2, scorer, &mut scratch.mask, &hn, false) else {
            break;
        };
        let stable = round > 0 && scratch.mask == scratch.mask_prev;
        hn = r.h;
        if stable {
            break;
        }
    }
    // One full eigen-decomposition on the final inlier set, for the degeneracy verdict.
    scratch.eval(cfg.isa, &hn, d);
    let eigenvalues = refit(d, &scratch.r2, scorer, &mut scratch.mask, &hn, true).map(|r| r.eigenvalues);
    let to_pixels = |h: &[f64; 9]| td.inverse_matrix() * Matrix3::from_row_slice(h) * ts.matrix();
    let mut h = Homography::from_matrix(to_pixels(&hn))
        .map_err(|_| Error::degenerate("the consensus set gives a singular homography"))?;

    // Inliers in input order.
    let inliers_of = |h: &Homography| -> Vec<bool> {
        let t2 = opts.threshold * opts.threshold;
        (0..src.len())
            .map(|i| {
                h.try_map(src[i])
                    .is_some_and(|q| (q - dst[i]).norm_squared() < t2)
            })
            .collect()
    };
    let mut inliers = inliers_of(&h);
    let mut num_inliers = inliers.iter().filter(|b| **b).count();
    if num_inliers < needed {
        return Err(Error::NoConsensus {
            iterations: res.iterations,
            needed,
        });
    }
    let subset = |mask: &[bool]| -> (Vec<Point2>, Vec<Point2>) {
        mask.iter()
            .enumerate()
            .filter(|(_, m)| **m)
            .map(|(i, _)| (src[i], dst[i]))
            .unzip()
    };
    let (si, di) = subset(&inliers);
    let degeneracy = assess(&di, &eigenvalues.unwrap_or([0.0; 9]), opts.threshold)?;

    let mut rms = rms_forward(&h, &si, &di);
    if opts.refine && num_inliers > 4 {
        let ro = RefineOptions {
            max_iterations: POLISH_LM_ITERATIONS,
            residual: std::env::var("HR").map_or(crate::refine::Residual::Forward, |_| {
                crate::refine::Residual::Symmetric
            }),
            loss: std::env::var("HL")
                .ok()
                .and_then(|v| v.parse().ok())
                .map_or(crate::refine::Loss::Squared, crate::refine::Loss::Cauchy),
            ..RefineOptions::default()
        };
        if let Ok(r) = refine_impl(&si, &di, &h, &ro, false) {
            let new_inliers = inliers_of(&r.h);
            let count = new_inliers.iter().filter(|b| **b).count();
            if count >= num_inliers {
                h = r.h;
                inliers = new_inliers;
                num_inliers = count;
                let (si, di) = subset(&inliers);
                rms = rms_forward(&h, &si, &di);
            }
        }
    }
    // Score of the final model (in the normalised frame, as the loop scored).
    let hn_final = td.matrix() * h.matrix() * ts.inverse_matrix();
    let hv: [f64; 9] = std::array::from_fn(|i| hn_final[(i / 3, i % 3)]);
    scratch.eval(cfg.isa, &hv, d);
    let score: f64 = scratch.r2.iter().map(|r2| scorer.cost(*r2)).sum();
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

fn rms_forward(h: &Homography, src: &[Point2], dst: &[Point2]) -> f64 {
    if src.is_empty() {
        return 0.0;
    }
    let ss: f64 = src
        .iter()
        .zip(dst)
        .map(|(s, d)| {
            h.try_map(*s)
                .map_or(f64::INFINITY, |q| (q - d).norm_squared())
        })
        .sum();
    (ss / (2 * src.len()) as f64).sqrt()
}
