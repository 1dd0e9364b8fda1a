//! Solver behaviour on good and bad input.

use homog_core::{
    homography_4pt, homography_dlt, homography_gauss_jordan, refine_homography, Error, Homography,
    Loss, Point2, RefineOptions, Residual,
};

fn square() -> Vec<Point2> {
    vec![
        Point2::new(0.0, 0.0),
        Point2::new(100.0, 0.0),
        Point2::new(100.0, 80.0),
        Point2::new(0.0, 80.0),
    ]
}

#[test]
fn bad_inputs_are_typed_errors() {
    let s = square();
    let mut nan = s.clone();
    nan[2].y = f64::NAN;
    for f in [
        homography_4pt as fn(&[Point2], &[Point2]) -> homog_core::Result<Homography>,
        |a: &[Point2], b: &[Point2]| homography_dlt(a, b, None),
        |a: &[Point2], b: &[Point2]| homography_gauss_jordan(a, b)?.homography(),
    ] {
        assert_eq!(
            f(&s[..3], &s[..3]),
            Err(Error::TooFewPoints { needed: 4, got: 3 })
        );
        assert!(matches!(f(&s, &s[..3]), Err(Error::LengthMismatch { .. })));
        assert_eq!(
            f(&nan, &s),
            Err(Error::NonFinite {
                what: "src",
                index: 2
            })
        );
        assert_eq!(
            f(&s, &nan),
            Err(Error::NonFinite {
                what: "dst",
                index: 2
            })
        );
        let dup = vec![Point2::new(1.0, 1.0); 4];
        assert!(matches!(f(&dup, &s), Err(Error::Degenerate { .. })));
        let line: Vec<Point2> = (0..4)
            .map(|i| Point2::new(f64::from(i), 2.0 * f64::from(i)))
            .collect();
        assert!(matches!(f(&line, &s), Err(Error::Degenerate { .. })));
    }
}

#[test]
fn four_point_rejects_a_folding_map_but_accepts_a_mirror() {
    let s = square();
    // mirror (y flipped): valid
    let mirror: Vec<Point2> = s.iter().map(|p| Point2::new(p.x, -p.y)).collect();
    let h = homography_4pt(&s, &mirror).unwrap();
    assert!((h.map(s[2]) - mirror[2]).norm() < 1e-9);
    // swap two destination corners: the quadrilateral folds
    let mut folded = s.clone();
    folded.swap(1, 2);
    let e = homography_4pt(&s, &folded).unwrap_err();
    assert!(e.to_string().contains("orientation"), "{e}");
}

#[test]
fn refinement_recovers_noise_level_and_covariance_is_consistent() {
    let truth =
        Homography::from_rows([[1.05, 0.04, 12.0], [-0.02, 0.97, 4.0], [1.5e-4, -5e-5, 1.0]])
            .unwrap();
    let mut rng = homog_core::robust::Rng::new(99);
    let mut uni = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let sigma = 0.7;
    let n = 400;
    let mut src = Vec::new();
    let mut dst = Vec::new();
    for _ in 0..n {
        let p = Point2::new(1280.0 * uni(), 720.0 * uni());
        let q = truth.map(p);
        let (a, b) = (uni().max(1e-300), uni());
        let r = (-2.0 * a.ln()).sqrt() * sigma;
        let t = std::f64::consts::TAU * b;
        src.push(p);
        dst.push(Point2::new(q.x + r * t.cos(), q.y + r * t.sin()));
    }
    // from a start several pixels off (the DLT is already at the optimum to a fraction of a
    // pixel): the refinement must reach the optimum, the one it also reaches from the DLT
    let dlt = homography_dlt(&src, &dst, None).unwrap();
    let start = crate::common::perturbed(&dlt);
    assert!(crate::common::grid_error(&start, &truth) > 5.0);
    let r = refine_homography(&src, &dst, &start, &RefineOptions::default()).unwrap();
    assert!(
        r.converged && r.rms < 0.5 * r.initial_rms,
        "{} vs {}",
        r.rms,
        r.initial_rms
    );
    let from_dlt = refine_homography(&src, &dst, &dlt, &RefineOptions::default()).unwrap();
    let same = crate::common::rel_diff(r.h.matrix(), from_dlt.h.matrix());
    assert!(
        same < 1e-7,
        "optimum from the perturbed start vs from the DLT: {same:e}"
    );
    assert!(
        (r.rms / sigma - 1.0).abs() < 0.1,
        "rms {} for σ {sigma}",
        r.rms
    );
    assert!((r.sigma / sigma - 1.0).abs() < 0.1);
    // covariance: last row/col zero, PSD diagonal, and the truth within a few σ of the estimate
    for i in 0..9 {
        assert_eq!(r.covariance[(8, i)], 0.0);
        assert!(r.covariance[(i, i)] >= 0.0);
    }
    let hv = r.h.to_row_major();
    let tv = truth.to_row_major();
    for i in 0..8 {
        let sd = r.covariance[(i, i)].sqrt();
        assert!(
            (hv[i] - tv[i]).abs() < 5.0 * sd,
            "entry {i}: {} vs {} (sd {sd})",
            hv[i],
            tv[i]
        );
    }
    // symmetric residual and robust losses reach the truth (to 2 px) from the same start
    for opts in [
        RefineOptions {
            residual: Residual::Symmetric,
            ..Default::default()
        },
        RefineOptions {
            loss: Loss::Huber(1.0),
            ..Default::default()
        },
        RefineOptions {
            loss: Loss::Cauchy(1.0),
            ..Default::default()
        },
    ] {
        let r2 = refine_homography(&src, &dst, &start, &opts).unwrap();
        assert!(crate::common::grid_error(&r2.h, &truth) < 2.0, "{opts:?}");
    }
}

#[test]
fn refinement_rejects_bad_options() {
    let s = square();
    let h = Homography::identity();
    let bad = RefineOptions {
        loss: Loss::Huber(-1.0),
        ..Default::default()
    };
    assert!(matches!(
        refine_homography(&s, &s, &h, &bad),
        Err(Error::InvalidOption { .. })
    ));
}

#[test]
fn homography_at_infinity_is_reported() {
    let h = Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.01, 0.0, 1.0]]).unwrap();
    assert_eq!(
        h.map_points(&[Point2::new(0.0, 0.0), Point2::new(-100.0, 5.0)]),
        Err(Error::AtInfinity { index: 1 })
    );
}
