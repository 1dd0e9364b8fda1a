//! The robust estimator: accuracy sweep, determinism, degeneracy, PROSAC, errors.

use crate::common::grid_error;
use homog_core::synth::Problem;
use homog_core::{
    estimate_homography, homography_dlt, Error, Homography, Point2, RobustMethod, RobustOptions,
    StopReason,
};

fn oracle(p: &Problem) -> f64 {
    let (s, d): (Vec<Point2>, Vec<Point2>) = (0..p.src.len())
        .filter(|&i| p.is_inlier[i])
        .map(|i| (p.src[i], p.dst[i]))
        .unzip();
    p.error_to_truth(&homography_dlt(&s, &d, None).unwrap())
}

#[test]
fn accuracy_sweep_over_inlier_ratio_and_method() {
    for method in RobustMethod::ALL {
        for (k, outliers) in [0.0, 0.3, 0.5, 0.7].into_iter().enumerate() {
            // LMedS breaks down at half the data being outliers (tested on its own below)
            if method == RobustMethod::Lmeds && outliers >= 0.5 {
                continue;
            }
            let p = Problem::generate(300, outliers, 1.0, 10 + k as u64);
            let opts = RobustOptions {
                method,
                ..Default::default()
            };
            let r = estimate_homography(&p.src, &p.dst, &opts).unwrap();
            let e = p.error_to_truth(&r.h);
            assert!(
                e < 3.0 * oracle(&p) + 0.2,
                "{method} at {outliers}: e_gt {e} vs oracle {}",
                oracle(&p)
            );
            // every mask inlier is within the threshold (LMedS derives its own, see
            // `lmeds_derives_its_threshold_from_the_median`); ≥ 90 % of true inliers recovered
            for i in 0..p.src.len() {
                if r.inliers[i] && method != RobustMethod::Lmeds {
                    assert!(r.h.transfer_error(p.src[i], p.dst[i]) < 3.0 * 1.001);
                }
            }
            let true_in = p.is_inlier.iter().filter(|b| **b).count();
            let found = (0..p.src.len())
                .filter(|&i| r.inliers[i] && p.is_inlier[i])
                .count();
            assert!(
                found as f64 >= 0.9 * true_in as f64,
                "{method} {outliers}: {found}/{true_in}"
            );
            assert_eq!(r.num_inliers, r.inliers.iter().filter(|b| **b).count());
        }
    }
}

#[test]
fn lo_ransac_reaches_oracle_accuracy() {
    // Mean over seeds (the per-seed ratio fluctuates by ±15 %); the bound is 1.05. The
    // final LM fits the points within 2 × threshold, Tukey-weighted, so it also sees most of
    // the ~1 % of true inliers whose noise exceeds the threshold: 1.039 / 1.041 here, where an
    // LM on the hard inliers gave 1.065 / 1.103 (measured 2026-12-13).
    for (n, seeds) in [(1000, 12), (5000, 6)] {
        let (mut ours, mut best) = (0.0, 0.0);
        for seed in 0..seeds {
            let p = Problem::generate(n, 0.5, 1.0, seed);
            let r = estimate_homography(&p.src, &p.dst, &RobustOptions::default()).unwrap();
            ours += p.error_to_truth(&r.h);
            best += oracle(&p);
        }
        assert!(
            ours / best < 1.05,
            "N = {n}: mean e_gt / oracle = {}",
            ours / best
        );
    }
}

#[test]
fn eighty_percent_outliers_do_not_fail() {
    for seed in 0..5 {
        let p = Problem::generate(1000, 0.8, 1.0, 100 + seed);
        let r = estimate_homography(&p.src, &p.dst, &RobustOptions::default()).unwrap();
        assert!(p.error_to_truth(&r.h) < 1.0, "seed {seed}");
    }
}

#[test]
fn same_seed_same_report_other_seed_other_samples() {
    let p = Problem::generate(500, 0.6, 1.0, 3);
    let a = estimate_homography(&p.src, &p.dst, &RobustOptions::default()).unwrap();
    let b = estimate_homography(&p.src, &p.dst, &RobustOptions::default()).unwrap();
    assert_eq!(a, b);
    let runs: Vec<_> = (1..6)
        .map(|seed| {
            estimate_homography(
                &p.src,
                &p.dst,
                &RobustOptions {
                    seed,
                    ..Default::default()
                },
            )
            .unwrap()
        })
        .collect();
    assert!(runs
        .iter()
        .any(|r| r.iterations != a.iterations || r.sample_draws != a.sample_draws));
}

fn line_points(n: usize) -> Vec<Point2> {
    (0..n)
        .map(|i| Point2::new(20.0 + 6.0 * i as f64, 700.0 - 1.5 * i as f64))
        .collect()
}

#[test]
fn near_collinear_but_sufficient_gives_the_right_h() {
    // 197 exact points on a line (the touchline) + 3 off it
    let truth = Homography::from_rows([[0.8, -0.2, 300.0], [0.05, 0.3, 100.0], [1e-4, -6e-4, 1.0]])
        .unwrap();
    let mut src = line_points(197);
    src.extend([
        Point2::new(300.0, 100.0),
        Point2::new(900.0, 250.0),
        Point2::new(600.0, 400.0),
    ]);
    let dst: Vec<Point2> = src.iter().map(|p| truth.map(*p)).collect();
    let r = estimate_homography(&src, &dst, &RobustOptions::default()).unwrap();
    assert!(
        grid_error(&r.h, &truth) < 1e-6,
        "grid error {}",
        grid_error(&r.h, &truth)
    );
    assert_eq!(r.num_inliers, 200);
    assert!(r.degeneracy.off_line_inliers >= 2);
}

#[test]
fn all_on_one_line_is_degenerate() {
    let src = line_points(200);
    let dst: Vec<Point2> = src
        .iter()
        .map(|p| Point2::new(p.x * 0.5 + 3.0, p.y * 0.7 - 2.0))
        .collect();
    let e = estimate_homography(&src, &dst, &RobustOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Degenerate { .. }), "{e}");
    // with noise the samples pass the checks, but the consensus set is still one line
    let mut rng = homog_core::robust::Rng::new(4);
    let noisy: Vec<Point2> = dst
        .iter()
        .map(|p| {
            Point2::new(
                p.x + (rng.below(1000) as f64 / 1000.0 - 0.5),
                p.y + (rng.below(1000) as f64 / 1000.0 - 0.5),
            )
        })
        .collect();
    let src_noisy: Vec<Point2> = src
        .iter()
        .enumerate()
        .map(|(i, p)| Point2::new(p.x, p.y + ((i * 7) % 5) as f64 * 0.3))
        .collect();
    let e = estimate_homography(&src_noisy, &noisy, &RobustOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Degenerate { .. }), "{e}");
}

#[test]
fn half_on_a_line_half_spread_gives_the_right_h() {
    let truth =
        Homography::from_rows([[0.9, 0.1, 50.0], [-0.05, 1.1, 20.0], [2e-4, 1e-4, 1.0]]).unwrap();
    let mut src = line_points(100);
    let mut rng = homog_core::robust::Rng::new(8);
    for _ in 0..100 {
        src.push(Point2::new(
            rng.below(1280) as f64 + 0.25,
            rng.below(720) as f64 + 0.5,
        ));
    }
    let dst: Vec<Point2> = src.iter().map(|p| truth.map(*p)).collect();
    let r = estimate_homography(&src, &dst, &RobustOptions::default()).unwrap();
    assert!(grid_error(&r.h, &truth) < 1e-6);
}

#[test]
fn prosac_solves_five_percent_inliers() {
    let p = Problem::generate(2000, 0.95, 1.0, 21);
    let mut rng = homog_core::robust::Rng::new(5);
    // quality correlated with being an inlier, as a ratio test gives
    let quality: Vec<f64> = p
        .is_inlier
        .iter()
        .map(|&inl| rng.below(1000) as f64 / 1000.0 + if inl { 0.5 } else { 0.0 })
        .collect();
    let opts = RobustOptions {
        quality: Some(&quality),
        ..Default::default()
    };
    let r = estimate_homography(&p.src, &p.dst, &opts).unwrap();
    assert!(
        p.error_to_truth(&r.h) < 1.5,
        "e_gt {}",
        p.error_to_truth(&r.h)
    );
    // without the quality order, 10 000 hypotheses are not enough at 5 %
    // (it either runs out of iterations or finds no consensus; anything else fails)
    match estimate_homography(&p.src, &p.dst, &RobustOptions::default()) {
        Ok(r) => assert_eq!(r.stop_reason, StopReason::MaxIterations),
        Err(e) => assert!(matches!(e, homog_core::Error::NoConsensus { .. }), "{e}"),
    }
}

/// A ratio-test-like quality: inliers score higher on average, with overlap.
fn informative_quality(p: &Problem, seed: u64) -> Vec<f64> {
    let mut rng = homog_core::robust::Rng::new(seed);
    p.is_inlier
        .iter()
        .map(|&inl| rng.below(1000) as f64 / 1000.0 + if inl { 0.5 } else { 0.0 })
        .collect()
}

#[test]
fn prosac_stops_on_its_best_ranked_matches() {
    // PROSAC's own stop: when the best-ranked matches are mostly inliers, a prefix of them
    // proves the model long before the global bound (for 30 % inliers) allows, and the answer
    // is as good as the uniform search's.
    for seed in 0..5u64 {
        let p = Problem::generate(1000, 0.7, 1.0, 40 + seed);
        let quality = informative_quality(&p, seed);
        let prosac = RobustOptions {
            quality: Some(&quality),
            seed,
            ..Default::default()
        };
        let uniform = RobustOptions {
            seed,
            ..Default::default()
        };
        let a = estimate_homography(&p.src, &p.dst, &prosac).unwrap();
        let b = estimate_homography(&p.src, &p.dst, &uniform).unwrap();
        assert_eq!(a.stop_reason, StopReason::Converged, "seed {seed}");
        assert!(
            a.sample_draws * 10 < b.sample_draws,
            "seed {seed}: PROSAC {} draws, uniform {}",
            a.sample_draws,
            b.sample_draws
        );
        let (ea, eb) = (p.error_to_truth(&a.h), p.error_to_truth(&b.h));
        assert!(
            ea < 1.0 && ea < 1.2 * eb + 0.05,
            "seed {seed}: e_gt {ea} vs {eb}"
        );
        assert!(a.num_inliers + 5 >= b.num_inliers, "seed {seed}");
    }
}

#[test]
fn prosac_does_not_stop_on_a_misleading_ranking() {
    // The best-ranked matches are all outliers, or the ranking says nothing: no prefix passes
    // the non-randomness test early, so the search goes on to the true model.
    let p = Problem::generate(600, 0.5, 1.0, 47);
    let mut rng = homog_core::robust::Rng::new(3);
    let misleading: Vec<f64> = p
        .is_inlier
        .iter()
        .map(|&inl| if inl { 0.0 } else { 1.0 })
        .collect();
    let random: Vec<f64> = (0..p.src.len()).map(|_| rng.below(1000) as f64).collect();
    for quality in [misleading, random] {
        let opts = RobustOptions {
            quality: Some(&quality),
            ..Default::default()
        };
        let r = estimate_homography(&p.src, &p.dst, &opts).unwrap();
        assert!(
            p.error_to_truth(&r.h) < 1.0,
            "e_gt {}",
            p.error_to_truth(&r.h)
        );
        let true_inliers = p.is_inlier.iter().filter(|&&b| b).count();
        assert!(
            r.num_inliers + 10 >= true_inliers,
            "{} of {true_inliers}",
            r.num_inliers
        );
    }
}

#[test]
fn grouped_input_order_does_not_fool_the_verification() {
    // Matches often arrive grouped; here every outlier comes first. SPRT reads points front to
    // back, so without scrambling the rows it rejected every good model on such input.
    for (seed, method) in [(31u64, RobustMethod::Msac), (32, RobustMethod::LoRansac)] {
        let p = Problem::generate(500, 0.3, 1.0, seed);
        let mut idx: Vec<usize> = (0..500).collect();
        idx.sort_by_key(|&i| p.is_inlier[i]);
        let src: Vec<Point2> = idx.iter().map(|&i| p.src[i]).collect();
        let dst: Vec<Point2> = idx.iter().map(|&i| p.dst[i]).collect();
        for s in 0..6 {
            let opts = RobustOptions {
                method,
                seed: s,
                ..Default::default()
            };
            let r = estimate_homography(&src, &dst, &opts).unwrap();
            assert_eq!(r.stop_reason, StopReason::Converged, "seed {s}");
            assert!(r.num_inliers >= 330, "seed {s}: {} inliers", r.num_inliers);
            assert!(p.error_to_truth(&r.h) < 1.0);
            // the mask is in input order
            assert!(r.inliers[..150].iter().filter(|m| **m).count() < 10);
        }
    }
}

#[test]
fn pure_noise_has_no_consensus() {
    let mut rng = homog_core::robust::Rng::new(77);
    let mut pt = || {
        Point2::new(
            rng.below(1_000_000) as f64 / 781.0,
            rng.below(1_000_000) as f64 / 1389.0,
        )
    };
    let src: Vec<Point2> = (0..300).map(|_| pt()).collect();
    let dst: Vec<Point2> = (0..300).map(|_| pt()).collect();
    let e = estimate_homography(
        &src,
        &dst,
        &RobustOptions {
            threshold: 0.5,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.is_no_model(), "{e}");
}

#[test]
fn random_points_at_the_default_threshold_have_no_consensus() {
    for seed in 0..5 {
        let mut rng = homog_core::robust::Rng::new(1000 + seed);
        let mut pt = || {
            Point2::new(
                rng.below(1_000_000) as f64 / 1000.0,
                rng.below(1_000_000) as f64 / 1000.0,
            )
        };
        let src: Vec<Point2> = (0..100).map(|_| pt()).collect();
        let dst: Vec<Point2> = (0..100).map(|_| pt()).collect();
        let e = estimate_homography(&src, &dst, &RobustOptions::default()).unwrap_err();
        assert!(e.is_no_model(), "seed {seed}: {e}");
    }
}

#[test]
fn invalid_options_and_inputs_are_errors() {
    let p = Problem::generate(50, 0.2, 1.0, 1);
    let bad = [
        RobustOptions {
            threshold: 0.0,
            ..Default::default()
        },
        RobustOptions {
            threshold: f64::NAN,
            ..Default::default()
        },
        RobustOptions {
            confidence: 1.0,
            ..Default::default()
        },
        RobustOptions {
            max_iterations: 0,
            ..Default::default()
        },
    ];
    for o in bad {
        assert!(matches!(
            estimate_homography(&p.src, &p.dst, &o),
            Err(Error::InvalidOption { .. })
        ));
    }
    let q = vec![1.0; 10];
    let o = RobustOptions {
        quality: Some(&q),
        ..Default::default()
    };
    assert!(matches!(
        estimate_homography(&p.src, &p.dst, &o),
        Err(Error::LengthMismatch {
            what: "quality",
            ..
        })
    ));
    let mut dst = p.dst.clone();
    dst[7].x = f64::INFINITY;
    assert_eq!(
        estimate_homography(&p.src, &dst, &RobustOptions::default()),
        Err(Error::NonFinite {
            what: "dst",
            index: 7
        })
    );
    assert!(matches!(
        estimate_homography(&p.src[..3], &p.dst[..3], &RobustOptions::default()),
        Err(Error::TooFewPoints { .. })
    ));
}

/// The LMedS threshold `2.5 · 1.4826 · (1 + 5/(N − 4)) · √median` of a model's residuals.
fn lmeds_threshold(h: &Homography, p: &Problem) -> f64 {
    let mut r2: Vec<f64> = (0..p.src.len())
        .map(|i| h.transfer_error(p.src[i], p.dst[i]).powi(2))
        .collect();
    let k = r2.len() / 2;
    let median = *r2.select_nth_unstable_by(k, f64::total_cmp).1;
    2.5 * 1.4826 * (1.0 + 5.0 / (p.src.len() - 4) as f64) * median.sqrt()
}

#[test]
fn lmeds_derives_its_threshold_from_the_median() {
    let opts = |threshold| RobustOptions {
        method: RobustMethod::Lmeds,
        threshold,
        ..Default::default()
    };
    for (seed, outliers) in [(41u64, 0.2), (42, 0.4), (43, 0.45)] {
        let p = Problem::generate(400, outliers, 1.0, seed);
        let r = estimate_homography(&p.src, &p.dst, &opts(3.0)).unwrap();
        assert!(
            p.error_to_truth(&r.h) < 3.0 * oracle(&p) + 0.2,
            "{outliers}: e_gt {} vs oracle {}",
            p.error_to_truth(&r.h),
            oracle(&p)
        );
        // the mask is exactly the points within the threshold the final model's median implies
        // (the polish converged: its inliers are those of its own median, within a few
        // points at the boundary)
        let t = lmeds_threshold(&r.h, &p);
        let within = (0..p.src.len())
            .filter(|&i| r.h.transfer_error(p.src[i], p.dst[i]) < t)
            .count();
        assert!(
            within.abs_diff(r.num_inliers) <= 4,
            "{outliers}: {within} within {t} px, {} in the mask",
            r.num_inliers
        );
        // no gross outlier is in the mask, ≥ 95 % of the true inliers are
        let true_in = p.is_inlier.iter().filter(|b| **b).count();
        let found = (0..p.src.len())
            .filter(|&i| r.inliers[i] && p.is_inlier[i])
            .count();
        assert!(found as f64 >= 0.95 * true_in as f64, "{found}/{true_in}");
        for i in 0..p.src.len() {
            if r.inliers[i] {
                assert!(r.h.transfer_error(p.src[i], p.dst[i]) < 3.0 * t);
            }
        }
        // `threshold` plays no part
        let other = estimate_homography(&p.src, &p.dst, &opts(0.5)).unwrap();
        assert_eq!(other.h, r.h);
        assert_eq!(other.inliers, r.inliers);
        assert_eq!(r.lo_runs, 0);
    }
}

#[test]
fn lmeds_on_exact_data_keeps_every_point() {
    // a zero median: the threshold floor (1e-3 px) keeps the exact points inliers
    let p = Problem::generate(50, 0.0, 0.0, 5);
    let opts = RobustOptions {
        method: RobustMethod::Lmeds,
        ..Default::default()
    };
    let r = estimate_homography(&p.src, &p.dst, &opts).unwrap();
    assert_eq!(r.num_inliers, 50);
    assert!(p.error_to_truth(&r.h) < 1e-6);
    assert_eq!(r.stop_reason, StopReason::Converged);
    // ⌈ln(0.001) / ln(1 − 0.5⁴)⌉ = 108 samples at the default confidence, or max_iterations
    assert_eq!(r.iterations, 108);
    let capped = RobustOptions {
        max_iterations: 20,
        ..opts
    };
    let r = estimate_homography(&p.src, &p.dst, &capped).unwrap();
    assert_eq!(
        (r.iterations, r.stop_reason),
        (20, StopReason::MaxIterations)
    );
}
