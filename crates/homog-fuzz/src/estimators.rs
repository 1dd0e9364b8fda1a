//! Target `estimators`: the solvers, the robust estimator and the refinement fed arbitrary
//! floats and options — `homography_4pt`, `solve_4pt`, `homography_gauss_jordan`,
//! `homography_dlt(_with)`, `estimate_homography` (every method, every option including
//! invalid ones, with and without quality), `refine_homography` (both residuals, every loss),
//! and the `Homography` operations on each result.

use homog_core::{
    estimate_homography, homography_4pt, homography_dlt, homography_dlt_with,
    homography_gauss_jordan, refine_homography, solve_4pt, DltBackend, Homography, Loss, Point2,
    RefineOptions, Residual, RobustMethod, RobustOptions,
};

use crate::check;
use crate::gen::Gen;

/// Most correspondences per input: enough for every code path below faer's size, small enough
/// for thousands of executions per second.
const MAX_POINTS: usize = 48;

/// Coordinates up to which `solve_4pt` cannot overflow (see `solvers`).
const SOLVE_4PT_RANGE: f64 = 1e30;

/// Run every estimator on one problem decoded from `data`.
pub fn estimators(data: &[u8]) {
    let mut g = Gen::new(data);
    let n = g.upto(MAX_POINTS);
    let src = g.points(n);
    let dst = destinations(&mut g, &src);
    let (src, dst) = mismatch(&mut g, src, dst);

    solvers(&src, &dst, &mut g);
    let robust = robust(&src, &dst, &mut g);
    let start = match robust {
        Some(h) if g.flag() => h,
        _ => Homography::from_rows(g.matrix_rows()).unwrap_or_else(|_| Homography::identity()),
    };
    refine(&src, &dst, &start, &mut g);
}

/// The destinations: arbitrary, or the sources mapped by an H plus noise with some outliers.
fn destinations(g: &mut Gen<'_>, src: &[Point2]) -> Vec<Point2> {
    if !g.flag() {
        return g.points(src.len());
    }
    let Ok(truth) = Homography::from_rows(g.matrix_rows()) else {
        return g.points(src.len());
    };
    let outlier_every = 2 + g.upto(8);
    src.iter()
        .enumerate()
        .map(|(i, &p)| {
            if i % outlier_every == 0 {
                g.point()
            } else {
                let q = truth.map(p);
                let noise = g.small() / 64.0;
                Point2::new(q.x + noise, q.y - noise)
            }
        })
        .collect()
}

/// Now and then drop or add a destination (N₁ ≠ N₂).
fn mismatch(g: &mut Gen<'_>, src: Vec<Point2>, mut dst: Vec<Point2>) -> (Vec<Point2>, Vec<Point2>) {
    match g.byte() % 32 {
        0 => {
            dst.pop();
        }
        1 => dst.push(Point2::new(1.0, 2.0)),
        _ => {}
    }
    (src, dst)
}

fn solvers(src: &[Point2], dst: &[Point2], g: &mut Gen<'_>) {
    let take = src.len().min(dst.len()).min(4);
    let (s4, d4) = if g.flag() {
        (&src[..take], &dst[..take])
    } else {
        (src, dst)
    };
    match homography_4pt(s4, d4) {
        Ok(h) => check::homography(&h),
        Err(e) => check::error(&e),
    }
    if let (Ok(s), Ok(d)) = (<&[Point2; 4]>::try_from(s4), <&[Point2; 4]>::try_from(d4)) {
        let arr = |p: &[Point2; 4]| p.map(|q| [q.x, q.y]);
        // The raw kernel of the robust loop takes the coordinates as given (the loop feeds it
        // Hartley-normalised ones): its entries are degree-9 products of them and overflow
        // beyond |x| ≈ 1e30, which `homography_4pt` (normalising first) is for.
        let in_range = s4
            .iter()
            .chain(d4)
            .all(|p| p.x.abs() <= SOLVE_4PT_RANGE && p.y.abs() <= SOLVE_4PT_RANGE);
        if let Ok(h) = solve_4pt(&arr(s), &arr(d)) {
            assert!(
                h.iter().all(|x| x.is_finite()) || !in_range,
                "solve_4pt: non-finite H {h:?}"
            );
        }
    }
    match homography_gauss_jordan(s4, d4) {
        Ok(sol) => {
            assert!(
                sol.h.iter().all(|x| x.is_finite()),
                "gauss_jordan: non-finite H {}",
                sol.h
            );
            assert!(
                sol.scales.iter().all(|x| x.is_finite()),
                "gauss_jordan: scales {:?}",
                sol.scales
            );
            match sol.homography() {
                Ok(h) => check::homography(&h),
                Err(e) => check::error(&e),
            }
        }
        Err(e) => check::error(&e),
    }
    let weights: Option<Vec<f64>> = g
        .flag()
        .then(|| (0..src.len()).map(|_| g.option(1.0)).collect());
    let backend =
        [DltBackend::Auto, DltBackend::Nalgebra, DltBackend::Faer][usize::from(g.byte() % 3)];
    for result in [
        homography_dlt(src, dst, weights.as_deref()),
        homography_dlt_with(src, dst, weights.as_deref(), backend),
    ] {
        match result {
            Ok(h) => check::homography_ops(&h, &src[..src.len().min(8)]),
            Err(e) => check::error(&e),
        }
    }
}

/// `estimate_homography` with options drawn from `g`; the H it returns, if any.
fn robust(src: &[Point2], dst: &[Point2], g: &mut Gen<'_>) -> Option<Homography> {
    let method = RobustMethod::ALL[usize::from(g.byte()) % RobustMethod::ALL.len()];
    let quality: Option<Vec<f64>> = match g.byte() % 4 {
        0 => Some((0..src.len()).map(|_| g.coord()).collect()),
        1 if g.flag() => Some((0..=src.len()).map(|_| g.coord()).collect()),
        _ => None,
    };
    let max_iterations = g.upto(300);
    let opts = RobustOptions {
        method,
        threshold: g.option(3.0),
        confidence: match g.byte() % 4 {
            0 => g.option(0.99),
            _ => 0.5 + f64::from(g.byte()) / 512.0,
        },
        max_iterations,
        min_iterations: g.upto(max_iterations + 2),
        max_sample_draws: g.upto(3000),
        seed: g.u64(),
        quality: quality.as_deref(),
        refine: g.flag(),
    };
    match estimate_homography(src, dst, &opts) {
        Ok(r) => {
            check::homography_ops(&r.h, &src[..src.len().min(8)]);
            assert_eq!(r.inliers.len(), src.len(), "inlier mask length");
            let marked = r.inliers.iter().filter(|b| **b).count();
            assert!(
                r.num_inliers <= marked && r.num_inliers >= 4,
                "num_inliers {} with {marked} marked",
                r.num_inliers
            );
            assert!(r.rms.is_finite() && r.rms >= 0.0, "rms {}", r.rms);
            assert!(!r.score.is_nan() && r.score >= 0.0, "score {}", r.score);
            assert!(
                r.iterations <= opts.max_iterations,
                "iterations {} > cap",
                r.iterations
            );
            if method != RobustMethod::Lmeds {
                for (i, _) in r.inliers.iter().enumerate().filter(|(_, b)| **b) {
                    let e = r.h.transfer_error(src[i], dst[i]);
                    assert!(
                        e <= opts.threshold * (1.0 + 1e-9),
                        "{method:?}: inlier {i} has forward error {e} > threshold {}",
                        opts.threshold
                    );
                }
            }
            Some(r.h)
        }
        Err(e) => {
            check::error(&e);
            None
        }
    }
}

fn refine(src: &[Point2], dst: &[Point2], start: &Homography, g: &mut Gen<'_>) {
    let loss = match g.byte() % 3 {
        0 => Loss::Squared,
        1 => Loss::Huber(g.option(2.0)),
        _ => Loss::Cauchy(g.option(2.0)),
    };
    let opts = RefineOptions {
        residual: if g.flag() {
            Residual::Symmetric
        } else {
            Residual::Forward
        },
        loss,
        max_iterations: g.upto(60),
        tolerance: if g.flag() { g.option(1e-12) } else { 1e-12 },
    };
    match refine_homography(src, dst, start, &opts) {
        Ok(r) => {
            check::homography_ops(&r.h, &src[..src.len().min(8)]);
            assert!(r.rms.is_finite() && r.rms >= 0.0, "refine: rms {}", r.rms);
            assert!(!r.initial_rms.is_nan(), "refine: initial rms NaN");
            assert!(
                r.sigma.is_finite() && r.sigma >= 0.0,
                "refine: sigma {}",
                r.sigma
            );
            assert!(
                r.covariance.iter().all(|x| x.is_finite()),
                "refine: covariance not finite"
            );
            if opts.residual == Residual::Forward
                && opts.loss == Loss::Squared
                && r.initial_rms.is_finite()
            {
                assert!(
                    r.rms <= r.initial_rms * (1.0 + 1e-9) + 1e-300,
                    "refine: least squares raised the rms from {} to {}",
                    r.initial_rms,
                    r.rms
                );
            }
        }
        Err(e) => check::error(&e),
    }
}
