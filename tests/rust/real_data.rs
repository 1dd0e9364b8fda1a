//! Real data: the homogr pairs in tests/data/homogr (see its README for the source).

use crate::common::{load_homogr, load_homogr_sift, perturbed};
use homog_core::{
    estimate_homography, homography_dlt, refine_homography, Point2, RefineOptions, RobustMethod,
    RobustOptions,
};

#[test]
fn homogr_dlt_plus_refinement_on_true_inliers() {
    let pairs = load_homogr();
    let mut errs = Vec::new();
    for p in &pairs {
        let (s, d): (Vec<Point2>, Vec<Point2>) = (0..p.x1.len())
            .filter(|&i| p.sym_err(i) < 3.0)
            .map(|i| (p.x1[i], p.x2[i]))
            .unzip();
        if s.len() < 8 {
            continue;
        }
        // started several pixels off the DLT, which alone is already close to the bar
        let start = perturbed(&homography_dlt(&s, &d, None).unwrap());
        let r = refine_homography(&s, &d, &start, &RefineOptions::default()).unwrap();
        assert!(
            r.rms < r.initial_rms,
            "{}: {} ≥ {}",
            p.name,
            r.rms,
            r.initial_rms
        );
        errs.push(p.validation_error(&r.h));
    }
    assert!(errs.len() >= 15, "{} pairs with ≥ 8 inliers", errs.len());
    errs.sort_by(f64::total_cmp);
    let median = errs[errs.len() / 2];
    eprintln!(
        "homogr DLT+LM on true inliers: median validation error {median:.3} px over {} pairs",
        errs.len()
    );
    assert!(median <= 1.0, "median {median}");
}

#[test]
fn homogr_robust_estimate_within_5px() {
    let pairs = load_homogr();
    let mut errs = Vec::new();
    for p in &pairs {
        let r = estimate_homography(&p.x1, &p.x2, &RobustOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let e = p.validation_error(&r.h);
        eprintln!(
            "{:>16}: {:4} matches, {:4} inliers, {:6} iterations, {:.3} px",
            p.name,
            p.x1.len(),
            r.num_inliers,
            r.iterations,
            e
        );
        errs.push(e);
    }
    errs.sort_by(f64::total_cmp);
    let worst = errs.last().copied().unwrap_or(0.0);
    assert!(worst < 5.0, "worst {worst}");
    let k = errs.len();
    let median = if k % 2 == 0 {
        0.5 * (errs[k / 2 - 1] + errs[k / 2])
    } else {
        errs[k / 2]
    };
    eprintln!(
        "homogr robust: median validation error {median:.3} px over {k} pairs, worst {worst:.3}"
    );
    // Measured 1.33 px (USAC_MAGSAC: 1.49 px, LSQ on the true inliers: 0.94 px); the issue's
    // aim of ≤ 1.2 px is not reached yet, so this guards the current level.
    assert!(median <= 1.37, "median {median}");
}

/// Seed sensitivity per pair: over 24 seeds, every pair's median error is within 5 px (most
/// seeds succeed, not only the default one). Prints each pair's median, worst and failures;
/// `HOMOG_SWEEP_METHOD=msac` sweeps another method, `HOMOG_SWEEP_VERBOSE=1` prints every run:
/// `cargo test --release -p homog-tests -- homogr_seed_sweep --nocapture`
#[test]
fn homogr_seed_sweep() {
    let pairs = load_homogr();
    let method = std::env::var("HOMOG_SWEEP_METHOD")
        .ok()
        .map_or(RobustMethod::default(), |m| m.parse().expect("method name"));
    let verbose = std::env::var_os("HOMOG_SWEEP_VERBOSE").is_some();
    let mut over = Vec::new();
    let mut total_bad = 0;
    for p in &pairs {
        let mut errs: Vec<f64> = (0..24)
            .map(|seed| {
                let o = RobustOptions {
                    seed,
                    method,
                    ..Default::default()
                };
                estimate_homography(&p.x1, &p.x2, &o).map_or(f64::INFINITY, |r| {
                    let e = p.validation_error(&r.h);
                    if verbose {
                        eprintln!(
                            "  {} seed {seed}: {} inliers, score {:.4e}, rms {:.3}, {e:.3} px",
                            p.name, r.num_inliers, r.score, r.rms
                        );
                    }
                    e
                })
            })
            .collect();
        errs.sort_by(f64::total_cmp);
        let bad = errs.iter().filter(|e| **e > 5.0).count();
        total_bad += bad;
        eprintln!(
            "{:>16}: median {:.3} worst {:.3} bad {bad}/24",
            p.name, errs[12], errs[23]
        );
        if errs[12] >= 5.0 {
            over.push(p.name.clone());
        }
    }
    assert!(over.is_empty(), "median over 24 seeds above 5 px: {over:?}");
    eprintln!("runs above 5 px: {total_bad} of {}", 24 * pairs.len());
    // Measured 9 of 384 with the default method, all BruggeTower: 16 of its 78 matches repeat
    // another exactly and count once (they weighed 2–3× in the fit and the support before,
    // which gave 4 of 384).
    if method == RobustMethod::default() {
        assert!(total_bad <= 10, "{total_bad} runs above 5 px");
    }
}

/// The hard case: homogr_sift (OpenCV SIFT, ratio test, 1–52 % inliers) at ratio < 0.85 and
/// < 0.95, uniform sampling and PROSAC (quality = 1 − ratio). Prints a table
/// (`cargo test --release -p homog-tests -- homogr_sift --nocapture`) and returns, per setting,
/// the pairs within 5 px and the 9th smallest of the 16 errors (the upper median: LePoint2 and
/// LePoint3 have almost no true matches, so the errors include failures).
fn homogr_sift_levels(method: RobustMethod) -> Vec<(f64, bool, usize, f64)> {
    let pairs = load_homogr_sift();
    let mut out = Vec::new();
    for (max_ratio, prosac) in [(0.85, false), (0.85, true), (0.95, false), (0.95, true)] {
        let mut errs = Vec::new();
        for p in &pairs {
            let (s, d, q) = p.below(max_ratio);
            let opts = RobustOptions {
                method,
                quality: prosac.then_some(q.as_slice()),
                ..Default::default()
            };
            let e = estimate_homography(&s, &d, &opts)
                .map_or(f64::INFINITY, |r| p.truth.validation_error(&r.h));
            eprintln!(
                "  {method} ratio < {max_ratio} {:>7} {:>14}: {:5} matches, {e:8.3} px",
                if prosac { "prosac" } else { "uniform" },
                p.name,
                s.len()
            );
            errs.push(e);
        }
        let within = errs.iter().filter(|e| **e <= 5.0).count();
        errs.sort_by(f64::total_cmp);
        eprintln!(
            "homogr_sift {method} ratio < {max_ratio} {}: {within}/16 within 5 px, upper median {:.3} px",
            if prosac { "prosac" } else { "uniform" },
            errs[8]
        );
        out.push((max_ratio, prosac, within, errs[8]));
    }
    out
}

/// Check `levels` against `(pairs within 5 px, upper-median bound)` per setting.
fn assert_levels(levels: &[(f64, bool, usize, f64)], bounds: [(usize, f64); 4]) {
    for (&(ratio, prosac, within, median), (at_least, max_median)) in levels.iter().zip(bounds) {
        assert!(
            within >= at_least && median <= max_median,
            "ratio < {ratio} prosac {prosac}: {within}/16 within 5 px (want ≥ {at_least}), \
             upper median {median:.3} px (want ≤ {max_median})"
        );
    }
}

/// The default method on homogr_sift, guarding the measured level (pairs within 5 px /
/// upper median: 13 / 1.84, 14 / 1.82, 13 / 1.36, 12 / 1.78 px at < 0.85 uniform, PROSAC,
/// < 0.95 uniform, PROSAC). OpenCV's USAC_MAGSAC (opencv-python 5.1) solves 12/16 at < 0.85 and
/// 11/16 at < 0.95 on these files (`benches/python/real_data.py`).
#[test]
fn homogr_sift_pairs_within_5px() {
    let levels = homogr_sift_levels(RobustMethod::default());
    assert_levels(&levels, [(13, 1.90), (14, 1.87), (13, 1.40), (12, 1.83)]);
}

/// MAGSAC++ ([`RobustMethod::Magsac`]: σ-consensus++ quality, LO and polish) on homogr_sift,
/// guarding its measured level: 14 / 1.40, 14 / 1.40, 12 / 1.97, 12 / 1.38 px.
#[test]
fn homogr_sift_magsac_pairs_within_5px() {
    let levels = homogr_sift_levels(RobustMethod::Magsac);
    assert_levels(&levels, [(14, 1.45), (14, 1.45), (12, 2.03), (12, 1.43)]);
}
