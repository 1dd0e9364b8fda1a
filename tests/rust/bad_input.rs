//! The bad-input matrix of the Rust API: one row per (entry point, bad input), each asserting
//! the `homog_core::Error` variant and that the message names the problem. Valid-but-extreme
//! rows (coordinates at 10⁷ and 10⁻⁷, an H with h33 ≈ 0) assert a correct answer instead.
//! `docs/errors.md` is the same matrix as a table; `errors_table_lists_every_variant` keeps it
//! complete.
//!
//! Every test collects all its failing rows and reports them together, so that one run shows
//! the whole state of the matrix.

use std::fmt::Debug;

use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
use homog_core::pitch::offside::Attacking;
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::render::{render_broadcast_frame, RenderOptions};
use homog_core::pitch::Pitch;
use homog_core::robot::detect::{detect_robot, DetectOptions};
use homog_core::robot::from_images::calibrate_from_images;
use homog_core::robot::{
    calibrate_camera, fit_ellipse, CalibrationOptions as RobotOptions, Ellipse, Intrinsics,
};
use homog_core::warp::{warp_image, warp_raw};
use homog_core::{
    estimate_homography, homography_4pt, homography_dlt, homography_gauss_jordan,
    refine_homography, Error, Homography, Loss, Point2, RefineOptions, RobustMethod, RobustOptions,
};
use image::{DynamicImage, GrayImage, ImageBuffer, Luma, Rgb, RgbImage, Rgba};
use nalgebra::Matrix3;

/// `|e| matches!(e, Error::Variant { .. })`.
macro_rules! is {
    ($v:ident) => {
        |e: &Error| matches!(e, Error::$v { .. })
    };
}

/// The rows of one test: every failing row is kept and reported at the end.
#[derive(Default)]
struct Rows {
    failures: Vec<String>,
    count: usize,
}

impl Rows {
    /// The row must fail with an error of `kind` whose message contains every needle
    /// (case-insensitive).
    fn err<T: Debug>(
        &mut self,
        row: &str,
        got: homog_core::Result<T>,
        kind: fn(&Error) -> bool,
        needles: &[&str],
    ) {
        self.count += 1;
        match got {
            Ok(v) => {
                let v = format!("{v:?}");
                let v: String = v.chars().take(120).collect();
                self.failures
                    .push(format!("{row}: expected an error, got Ok({v}…)"));
            }
            Err(e) => {
                let msg = e.to_string();
                let low = msg.to_lowercase();
                if !kind(&e) {
                    self.failures.push(format!("{row}: wrong kind: {e:?}"));
                } else if let Some(n) = needles.iter().find(|n| !low.contains(&n.to_lowercase())) {
                    self.failures
                        .push(format!("{row}: message {msg:?} does not name {n:?}"));
                } else if msg.contains('\n') {
                    self.failures
                        .push(format!("{row}: message is not one line: {msg:?}"));
                }
            }
        }
    }

    /// The row must succeed (valid input); returns the value for the caller's own checks.
    fn ok<T>(&mut self, row: &str, got: homog_core::Result<T>) -> Option<T> {
        self.count += 1;
        match got {
            Ok(v) => Some(v),
            Err(e) => {
                self.failures
                    .push(format!("{row}: expected success, got {e:?}"));
                None
            }
        }
    }

    /// A property of a successful row.
    fn check(&mut self, row: &str, holds: bool, what: &str) {
        if !holds {
            self.failures.push(format!("{row}: {what}"));
        }
    }

    fn finish(self) {
        assert!(
            self.failures.is_empty(),
            "{} of {} rows failed:\n{}",
            self.failures.len(),
            self.count,
            self.failures.join("\n")
        );
    }
}

fn p(x: f64, y: f64) -> Point2 {
    Point2::new(x, y)
}

/// A perspective map of a 640 × 480 image.
fn truth() -> Homography {
    Homography::from_rows([[1.1, 0.05, 12.0], [-0.03, 0.95, 7.0], [2e-4, 1e-4, 1.0]]).unwrap()
}

/// Eight points in general position and their exact images.
fn good() -> (Vec<Point2>, Vec<Point2>) {
    let src = vec![
        p(10.0, 20.0),
        p(600.0, 30.0),
        p(620.0, 450.0),
        p(15.0, 470.0),
        p(300.0, 200.0),
        p(120.0, 330.0),
        p(480.0, 140.0),
        p(250.0, 400.0),
    ];
    let dst = src.iter().map(|q| truth().map(*q)).collect();
    (src, dst)
}

/// The correspondence entry points, each as `(name, minimum N, solve)`.
type Solve = fn(&[Point2], &[Point2]) -> homog_core::Result<Homography>;

fn solvers() -> Vec<(&'static str, Solve)> {
    fn robust(
        method: RobustMethod,
        src: &[Point2],
        dst: &[Point2],
    ) -> homog_core::Result<Homography> {
        let o = RobustOptions {
            method,
            seed: 1,
            ..Default::default()
        };
        estimate_homography(src, dst, &o).map(|r| r.h)
    }
    vec![
        ("homography_gauss_jordan", |s, d| {
            homography_gauss_jordan(s, d)?.homography()
        }),
        ("homography_4pt", homography_4pt),
        ("homography_dlt", |s, d| homography_dlt(s, d, None)),
        ("refine_homography", |s, d| {
            refine_homography(s, d, &truth(), &RefineOptions::default()).map(|r| r.h)
        }),
        ("estimate_homography(ransac)", |s, d| {
            robust(RobustMethod::Ransac, s, d)
        }),
        ("estimate_homography(msac)", |s, d| {
            robust(RobustMethod::Msac, s, d)
        }),
        ("estimate_homography(magsac)", |s, d| {
            robust(RobustMethod::Magsac, s, d)
        }),
        ("estimate_homography(lo-ransac)", |s, d| {
            robust(RobustMethod::LoRansac, s, d)
        }),
        ("estimate_homography(lmeds)", |s, d| {
            robust(RobustMethod::Lmeds, s, d)
        }),
    ]
}

/// The exact-4 solvers take exactly four pairs; the others take the first `n`.
fn take(name: &str, v: &[Point2]) -> Vec<Point2> {
    if name.contains("gauss_jordan") || name.contains("4pt") {
        v[..4].to_vec()
    } else {
        v.to_vec()
    }
}

/// Max image distance of two maps over the points.
fn max_dist(a: &Homography, b: &Homography, pts: &[Point2]) -> f64 {
    pts.iter()
        .map(|q| (a.map(*q) - b.map(*q)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn correspondence_solvers() {
    let mut rows = Rows::default();
    let (src, dst) = good();
    for (name, solve) in solvers() {
        let s = take(name, &src);
        let d = take(name, &dst);
        let n = s.len();
        let row = |what: &str| format!("{name}: {what}");

        rows.err(
            &row("empty input"),
            solve(&[], &[]),
            is!(TooFewPoints),
            &["too few", "got 0"],
        );
        rows.err(
            &row("3 points"),
            solve(&s[..3], &d[..3]),
            is!(TooFewPoints),
            &["too few", "got 3"],
        );
        rows.err(
            &row("N1 != N2"),
            solve(&s, &d[..n - 1]),
            is!(LengthMismatch),
            &["length mismatch", "dst"],
        );
        for (what, v) in [
            ("NaN", f64::NAN),
            ("+inf", f64::INFINITY),
            ("-inf", f64::NEG_INFINITY),
        ] {
            let mut bad = s.clone();
            bad[2].y = v;
            rows.err(
                &row(&format!("{what} in src")),
                solve(&bad, &d),
                is!(NonFinite),
                &["src", "index 2"],
            );
            let mut bad = d.clone();
            bad[3].x = v;
            rows.err(
                &row(&format!("{what} in dst")),
                solve(&s, &bad),
                is!(NonFinite),
                &["dst", "index 3"],
            );
        }
        // 4 pairs, one a copy of another: 3 distinct.
        let mut s4 = s[..4].to_vec();
        let mut d4 = d[..4].to_vec();
        s4[3] = s4[1];
        d4[3] = d4[1];
        rows.err(
            &row("4 points with a duplicate"),
            solve(&s4, &d4),
            |e| matches!(e, Error::TooFewDistinct { .. }),
            &["duplicates", "3 distinct"],
        );
        // Many pairs, only 3 distinct.
        if n > 4 {
            let s3: Vec<Point2> = (0..n).map(|i| s[i % 3]).collect();
            let d3: Vec<Point2> = (0..n).map(|i| d[i % 3]).collect();
            rows.err(
                &row("duplicated points"),
                solve(&s3, &d3),
                is!(TooFewDistinct),
                &["duplicates"],
            );
        }
        let line: Vec<Point2> = (0..n)
            .map(|i| p(3.0 * i as f64 + 1.0, 2.0 * i as f64 - 5.0))
            .collect();
        rows.err(
            &row("all collinear (src)"),
            solve(&line, &d),
            is!(Degenerate),
            &["collinear"],
        );
        rows.err(
            &row("all collinear (dst)"),
            solve(&s, &line),
            is!(Degenerate),
            &["collinear"],
        );
        let same = vec![p(5.0, 5.0); n];
        rows.err(
            &row("all identical"),
            solve(&same, &same),
            is!(TooFewDistinct),
            &["1 distinct", "duplicates"],
        );
        let mut one_src = s.clone();
        one_src.iter_mut().for_each(|q| *q = p(5.0, 5.0));
        rows.err(
            &row("all source points identical"),
            solve(&one_src, &d),
            is!(Degenerate),
            &["source"],
        );
        for (what, v) in [("1e300", 1e300), ("-1e300", -1e300), ("1e200", 1e200)] {
            let mut bad = s.clone();
            bad[1].x = v;
            rows.err(
                &row(&format!("{what} in src")),
                solve(&bad, &d),
                is!(InvalidInput),
                &["src", "index 1", "too large"],
            );
            let mut bad = d.clone();
            bad[0].y = v;
            rows.err(
                &row(&format!("{what} in dst")),
                solve(&s, &bad),
                is!(InvalidInput),
                &["dst", "index 0", "too large"],
            );
        }
        // Valid extremes: UTM-like offsets and tiny units must solve correctly.
        for (what, scale, offset) in [
            ("1e7 offset", 1.0, 1e7),
            ("1e-7 scale", 1e-7, 0.0),
            ("1e7 scale", 1e7, 0.0),
        ] {
            let a = Homography::from_rows([
                [scale, 0.0, offset],
                [0.0, scale, offset],
                [0.0, 0.0, 1.0],
            ])
            .unwrap();
            let t = a.compose(&truth());
            let dd: Vec<Point2> = s.iter().map(|q| t.map(*q)).collect();
            let solved = if name.starts_with("refine") {
                refine_homography(&s, &dd, &t, &RefineOptions::default()).map(|r| r.h)
            } else if let Some(method) = RobustMethod::ALL
                .into_iter()
                .find(|m| name.contains(&format!("({})", m.as_str())))
            {
                // thresholds are in destination units: 3 px of the unscaled problem
                let o = RobustOptions {
                    method,
                    seed: 1,
                    threshold: 3.0 * scale,
                    ..Default::default()
                };
                estimate_homography(&s, &dd, &o).map(|r| r.h)
            } else {
                solve(&s, &dd)
            };
            if let Some(h) = rows.ok(&row(what), solved) {
                // relative to the destination's extent (scale × 640 px)
                let err = max_dist(&h, &t, &s) / (scale * 640.0);
                rows.check(&row(what), err < 1e-8, &format!("relative error {err:e}"));
            }
        }
    }
    rows.finish();
}

#[test]
fn robust_and_refine_options() {
    let mut rows = Rows::default();
    let (src, dst) = good();
    let est = |o: RobustOptions| estimate_homography(&src, &dst, &o);
    for method in RobustMethod::ALL {
        let base = RobustOptions {
            method,
            ..Default::default()
        };
        let m = method.as_str();
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            rows.err(
                &format!("{m}: threshold {t}"),
                est(RobustOptions {
                    threshold: t,
                    ..base
                }),
                is!(InvalidOption),
                &["threshold"],
            );
        }
        for c in [0.0, 1.0, 1.5, -0.1, f64::NAN] {
            rows.err(
                &format!("{m}: confidence {c}"),
                est(RobustOptions {
                    confidence: c,
                    ..base
                }),
                is!(InvalidOption),
                &["confidence", "(0, 1)"],
            );
        }
        rows.err(
            &format!("{m}: max_iterations 0"),
            est(RobustOptions {
                max_iterations: 0,
                ..base
            }),
            is!(InvalidOption),
            &["max_iterations"],
        );
        rows.err(
            &format!("{m}: min_iterations > max_iterations"),
            est(RobustOptions {
                min_iterations: 20,
                max_iterations: 10,
                ..base
            }),
            is!(InvalidOption),
            &["min_iterations"],
        );
        let short = [1.0, 2.0, 3.0];
        rows.err(
            &format!("{m}: quality length"),
            est(RobustOptions {
                quality: Some(&short),
                ..base
            }),
            is!(LengthMismatch),
            &["quality"],
        );
        let nanq = [1.0, 2.0, f64::NAN, 4.0, 5.0, 6.0, 7.0, 8.0];
        rows.err(
            &format!("{m}: NaN quality"),
            est(RobustOptions {
                quality: Some(&nanq),
                ..base
            }),
            is!(NonFinite),
            &["quality", "index 2"],
        );
    }
    // refinement options
    let refine = |o: RefineOptions| refine_homography(&src, &dst, &truth(), &o);
    for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        rows.err(
            &format!("refine: huber scale {k}"),
            refine(RefineOptions {
                loss: Loss::Huber(k),
                ..Default::default()
            }),
            is!(InvalidOption),
            &["loss"],
        );
        rows.err(
            &format!("refine: cauchy scale {k}"),
            refine(RefineOptions {
                loss: Loss::Cauchy(k),
                ..Default::default()
            }),
            is!(InvalidOption),
            &["loss"],
        );
    }
    rows.err(
        "refine: max_iterations 0",
        refine(RefineOptions {
            max_iterations: 0,
            ..Default::default()
        }),
        is!(InvalidOption),
        &["max_iterations"],
    );
    for t in [-1.0, f64::NAN] {
        rows.err(
            &format!("refine: tolerance {t}"),
            refine(RefineOptions {
                tolerance: t,
                ..Default::default()
            }),
            is!(InvalidOption),
            &["tolerance"],
        );
    }
    // DLT weights
    let w_short = [1.0; 3];
    rows.err(
        "dlt: weights length",
        homography_dlt(&src, &dst, Some(&w_short)),
        is!(LengthMismatch),
        &["weights"],
    );
    let mut w = [1.0; 8];
    w[5] = f64::NAN;
    rows.err(
        "dlt: NaN weight",
        homography_dlt(&src, &dst, Some(&w)),
        is!(NonFinite),
        &["weights", "index 5"],
    );
    w[5] = -1.0;
    rows.err(
        "dlt: negative weight",
        homography_dlt(&src, &dst, Some(&w)),
        is!(InvalidOption),
        &["weights", "negative"],
    );
    let zero = [0.0; 8];
    rows.err(
        "dlt: all weights zero",
        homography_dlt(&src, &dst, Some(&zero)),
        is!(InvalidOption),
        &["weight"],
    );
    rows.finish();
}

#[test]
fn homography_type() {
    let mut rows = Rows::default();
    for (what, v) in [("NaN", f64::NAN), ("inf", f64::INFINITY)] {
        rows.err(
            &format!("from_rows: {what}"),
            Homography::from_rows([[1.0, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, 1.0]]),
            is!(NonFinite),
            &["H"],
        );
    }
    rows.err(
        "from_rows: zeros",
        Homography::from_rows([[0.0; 3]; 3]),
        is!(Degenerate),
        &["zero"],
    );
    rows.err(
        "from_rows: rank 2",
        Homography::from_rows([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]),
        is!(Degenerate),
        &["singular"],
    );
    // A valid map at a huge scale (H is scale-free): normalised, not an overflow.
    if let Some(h) = rows.ok(
        "from_rows: 1e300 entries",
        Homography::from_rows([[1e300, 0.0, 0.0], [0.0, 1e300, 0.0], [0.0, 0.0, 1e300]]),
    ) {
        rows.check(
            "from_rows: 1e300 entries",
            *h.matrix() == Matrix3::identity(),
            &format!("{h:?} is not the identity"),
        );
    }
    let exact0 =
        Homography::from_rows([[1.0, 0.2, 3.0], [0.1, 1.0, 2.0], [0.001, 0.002, 0.0]]).unwrap();
    rows.err(
        "h33 = 0 exactly: map the origin (on the vanishing line)",
        exact0.map_points(&[p(1.0, 1.0), p(0.0, 0.0)]),
        is!(AtInfinity),
        &["point 1", "infinity"],
    );
    // h33 ≈ 0 is valid: normalised to unit norm; mapping and inversion stay finite.
    let h = rows.ok(
        "from_rows: h33 = 1e-20",
        Homography::from_rows([[1.0, 0.2, 3.0], [0.1, 1.0, 2.0], [0.001, 0.002, 1e-20]]),
    );
    if let Some(h) = h {
        let pts = [p(10.0, 20.0), p(-5.0, 7.0), p(300.0, 100.0)];
        if let Some(out) = rows.ok("h33 = 0: map_points", h.map_points(&pts)) {
            rows.check(
                "h33 = 0: map_points",
                out.iter().all(|q| q.x.is_finite() && q.y.is_finite()),
                "non-finite point returned",
            );
        }
        match h.inverse() {
            Some(inv) => {
                rows.check(
                    "h33 = 0: inverse",
                    inv.matrix().iter().all(|x| x.is_finite()),
                    "non-finite inverse",
                );
                let back = inv.map(h.map(pts[0]));
                rows.check(
                    "h33 = 0: inverse",
                    (back - pts[0]).norm() < 1e-9,
                    "inverse does not undo H",
                );
            }
            None => rows.check("h33 = 0: inverse", false, "no inverse of a regular H"),
        }
        let c = h.compose(&h);
        rows.check(
            "h33 = 0: compose",
            c.matrix().iter().all(|x| x.is_finite()),
            "non-finite composition",
        );
    }
    rows.err(
        "map_points: NaN",
        Homography::identity().map_points(&[p(0.0, 0.0), p(f64::NAN, 1.0)]),
        is!(NonFinite),
        &["points", "index 1"],
    );
    rows.err(
        "map_points: 1e300 (overflow)",
        truth().map_points(&[p(1e300, 1e300)]),
        is!(InvalidInput),
        &["points", "index 0", "too large"],
    );
    rows.check(
        "map_points: empty",
        truth().map_points(&[]).is_ok_and(|v| v.is_empty()),
        "empty input must give empty output",
    );
    // Two valid maps whose product overflows: compose must not return inf/NaN as a homography.
    // Two valid maps kept at their own (huge) scale: their product overflows, the composition
    // must still be the finite, normalised map.
    let big = Homography::from_matrix_unnormalized(Matrix3::from_diagonal_element(1e200));
    if let Some(big) = rows.ok("from_matrix_unnormalized: 1e200 entries", big) {
        let c = big.compose(&big);
        rows.check(
            "compose: overflowing product",
            *c.matrix() == Matrix3::identity(),
            &format!("composition {c:?} is not the identity"),
        );
    }
    rows.finish();
}

fn pitch_clicks() -> Vec<Click> {
    let pitch = Pitch::default();
    let h =
        Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    [
        "centre_mark",
        "halfway_top",
        "right_penalty_area_top_corner",
        "right_penalty_area_bottom_corner",
        "right_penalty_mark",
    ]
    .iter()
    .map(|n| Click::landmark(&pitch, n, h.map(pitch.landmark(n).unwrap())).unwrap())
    .collect()
}

#[test]
fn pitch_calibration_and_offside() {
    let mut rows = Rows::default();
    let pitch = Pitch::default();
    let opts = CalibrationOptions::default();
    rows.err(
        "landmark: unknown name",
        Click::landmark(&pitch, "centre_mrak", p(1.0, 1.0)),
        is!(UnknownName),
        &["centre_mrak", "did you mean `centre_mark`"],
    );
    rows.err(
        "pitch preset: unknown",
        Pitch::preset("wembly"),
        is!(UnknownName),
        &["wembly"],
    );
    for (l, w) in [
        (f64::NAN, 68.0),
        (105.0, f64::INFINITY),
        (0.0, 68.0),
        (-105.0, 68.0),
        (1e300, 68.0),
    ] {
        rows.err(
            &format!("Pitch::new({l}, {w})"),
            Pitch::new(l, w),
            is!(InvalidInput),
            &["pitch"],
        );
    }
    rows.err(
        "attacking: misspelt",
        Attacking::parse("rigth"),
        is!(UnknownName),
        &["rigth", "right"],
    );
    let clicks = pitch_clicks();
    rows.err(
        "calibrate: no clicks",
        calibrate_pitch(&[], &opts),
        is!(TooFewPoints),
        &["got 0"],
    );
    rows.err(
        "calibrate: 3 clicks",
        calibrate_pitch(&clicks[..3], &opts),
        is!(TooFewPoints),
        &["got 3"],
    );
    let mut nan = clicks.clone();
    nan[2].image.x = f64::NAN;
    rows.err(
        "calibrate: NaN click",
        calibrate_pitch(&nan, &opts),
        is!(NonFinite),
        &["image points", "index 2"],
    );
    let mut inf = clicks.clone();
    inf[1].image.y = f64::INFINITY;
    rows.err(
        "calibrate: inf click",
        calibrate_pitch(&inf, &opts),
        is!(NonFinite),
        &["image points", "index 1"],
    );
    let mut huge = clicks.clone();
    huge[0].image.y = 1e300;
    rows.err(
        "calibrate: 1e300 click",
        calibrate_pitch(&huge, &opts),
        is!(InvalidInput),
        &["image points", "index 0", "too large"],
    );
    let mut dup = clicks[..4].to_vec();
    dup[3] = dup[0].clone();
    rows.err(
        "calibrate: a duplicated landmark",
        calibrate_pitch(&dup, &opts),
        is!(Degenerate),
        &["general position", "centre_mark"],
    );
    let touchline: Vec<Click> = [0.0, 20.0, 50.0, 90.0, 105.0]
        .iter()
        .map(|x| Click::point(p(*x, 0.0), p(10.0 * x, 500.0 + x)))
        .collect();
    rows.err(
        "calibrate: all on one touchline",
        calibrate_pitch(&touchline, &opts),
        is!(Degenerate),
        &["line"],
    );
    let same: Vec<Click> = (0..5).map(|_| clicks[0].clone()).collect();
    rows.err(
        "calibrate: all identical",
        calibrate_pitch(&same, &opts),
        is!(Degenerate),
        &["general position"],
    );
    for s in [0.0, -1.0, f64::NAN] {
        rows.err(
            &format!("calibrate: sigma_px {s}"),
            calibrate_pitch(
                &clicks,
                &CalibrationOptions {
                    sigma_px: s,
                    ..opts
                },
            ),
            is!(InvalidOption),
            &["sigma_px"],
        );
    }
    let Some(cal) = rows.ok("calibrate: valid clicks", calibrate_pitch(&clicks, &opts)) else {
        return rows.finish();
    };
    let a = cal.pitch_to_image(p(90.0, 30.0)).unwrap();
    let d = cal.pitch_to_image(p(88.0, 40.0)).unwrap();
    rows.err(
        "offside: no defenders",
        cal.offside(a, &[], None, Attacking::Right),
        is!(InvalidInput),
        &["defender"],
    );
    let nf = ["image point", "non-finite"];
    rows.err(
        "offside: NaN attacker",
        cal.offside(p(f64::NAN, 1.0), &[d], None, Attacking::Right),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "offside: inf defender",
        cal.offside(a, &[d, p(1.0, f64::INFINITY)], None, Attacking::Right),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "offside: NaN ball",
        cal.offside(a, &[d], Some(p(f64::NAN, 0.0)), Attacking::Right),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "distance: NaN point",
        cal.distance(a, p(f64::NAN, 0.0)),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "position: inf point",
        cal.position(p(f64::INFINITY, 0.0)),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "image_to_pitch: NaN",
        cal.image_to_pitch(p(f64::NAN, 0.0)),
        is!(InvalidInput),
        &nf,
    );
    rows.err(
        "offside: 1e300 attacker",
        cal.offside(p(1e300, 1.0), &[d], None, Attacking::Right),
        is!(InvalidInput),
        &[],
    );
    rows.finish();
}

/// The detection doc-test's disc: a bright robot top on a dark floor.
fn disc(w: u32, h: u32) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| {
        let (u, v) = (f64::from(x) - 80.3, f64::from(y) - 60.7);
        Luma([if u * u + v * v < 900.0 { 220 } else { 40 }])
    })
}

#[test]
fn robot_detection_and_calibration() {
    let mut rows = Rows::default();
    let det = DetectOptions::default();
    rows.err(
        "detect: 0×0 image",
        detect_robot(&DynamicImage::new_luma8(0, 0), &det),
        is!(InvalidInput),
        &["image", "empty"],
    );
    rows.err(
        "detect: 0×5 image",
        detect_robot(&DynamicImage::new_luma8(0, 5), &det),
        is!(InvalidInput),
        &["image", "empty"],
    );
    rows.err(
        "detect: 1×1 image",
        detect_robot(&DynamicImage::new_luma8(1, 1), &det),
        is!(NotDetected),
        &[],
    );
    rows.err(
        "detect: uniform image",
        detect_robot(&DynamicImage::new_luma8(64, 48), &det),
        is!(NotDetected),
        &[],
    );
    // 16-bit and RGBA versions of a valid grey image are converted, and find the same robot.
    let grey = disc(160, 120);
    let reference = rows.ok(
        "detect: 8-bit grey",
        detect_robot(&DynamicImage::ImageLuma8(grey.clone()), &det),
    );
    let g16: ImageBuffer<Luma<u16>, Vec<u16>> = ImageBuffer::from_fn(160, 120, |x, y| {
        Luma([u16::from(grey.get_pixel(x, y).0[0]) * 257])
    });
    let rgba: ImageBuffer<Rgba<u8>, Vec<u8>> = ImageBuffer::from_fn(160, 120, |x, y| {
        let g = grey.get_pixel(x, y).0[0];
        Rgba([g, g, g, 255])
    });
    for (what, img) in [
        ("16-bit grey", DynamicImage::ImageLuma16(g16)),
        ("RGBA", DynamicImage::ImageRgba8(rgba)),
    ] {
        if let (Some(d), Some(r)) = (
            rows.ok(&format!("detect: {what}"), detect_robot(&img, &det)),
            &reference,
        ) {
            let moved = (d.ellipse.center - r.ellipse.center).norm();
            rows.check(
                &format!("detect: {what}"),
                moved < 0.05,
                &format!("centre moved {moved} px"),
            );
        }
    }
    for (what, o) in [
        (
            "max_second_blob_ratio NaN",
            DetectOptions {
                max_second_blob_ratio: f64::NAN,
                ..det.clone()
            },
        ),
        (
            "max_second_blob_ratio -1",
            DetectOptions {
                max_second_blob_ratio: -1.0,
                ..det.clone()
            },
        ),
        (
            "min_contrast NaN",
            DetectOptions {
                min_contrast: f64::NAN,
                ..det.clone()
            },
        ),
        (
            "min_contrast 2",
            DetectOptions {
                min_contrast: 2.0,
                ..det.clone()
            },
        ),
    ] {
        let name = what.split(' ').next().unwrap();
        rows.err(
            &format!("detect: {what}"),
            detect_robot(&DynamicImage::ImageLuma8(grey.clone()), &o),
            is!(InvalidOption),
            &[name],
        );
    }
    // Intrinsics and calibration parameters
    for (what, f, cx) in [
        ("focal NaN", f64::NAN, 320.0),
        ("focal 0", 0.0, 320.0),
        ("cx inf", 800.0, f64::INFINITY),
    ] {
        rows.err(
            &format!("intrinsics: {what}"),
            Intrinsics::new(f, cx, 240.0),
            is!(InvalidInput),
            &[],
        );
    }
    let k = Intrinsics::new(800.0, 320.0, 240.0).unwrap();
    let pose = homog_core::robot::CameraPose::from_angles(
        1300.0,
        48f64.to_radians(),
        -0.26,
        0.0,
        [800.0, -1200.0],
    )
    .unwrap();
    let conics: Vec<Matrix3<f64>> = [[0.0, 0.0], [900.0, 0.0]]
        .iter()
        .map(|q| pose.circle_conic(&k, *q, 150.0).unwrap())
        .collect();
    let opts = RobotOptions::new(150.0);
    rows.ok(
        "calibrate_camera: valid",
        calibrate_camera(&conics, &k, &opts),
    );
    rows.err(
        "calibrate_camera: no conics",
        calibrate_camera(&[], &k, &opts),
        is!(TooFewPoints),
        &["got 0"],
    );
    rows.err(
        "calibrate_camera: one conic",
        calibrate_camera(&conics[..1], &k, &opts),
        is!(TooFewPoints),
        &["got 1"],
    );
    let mut nan = conics.clone();
    nan[1][(0, 1)] = f64::NAN;
    rows.err(
        "calibrate_camera: NaN conic",
        calibrate_camera(&nan, &k, &opts),
        is!(NonFinite),
        &["conic"],
    );
    rows.err(
        "calibrate_camera: same position twice",
        calibrate_camera(&[conics[0], conics[0]], &k, &opts),
        is!(Degenerate),
        &[],
    );
    for (what, o) in [
        ("radius NaN", RobotOptions::new(f64::NAN)),
        ("radius 0", RobotOptions::new(0.0)),
        (
            "robot height NaN",
            RobotOptions {
                robot_height_mm: f64::NAN,
                ..opts
            },
        ),
        (
            "displacement -1",
            RobotOptions {
                displacement_mm: Some(-1.0),
                ..opts
            },
        ),
    ] {
        rows.err(
            &format!("calibrate_camera: {what}"),
            calibrate_camera(&conics, &k, &o),
            is!(InvalidInput),
            &[],
        );
    }
    rows.err(
        "calibrate_camera: max_spread_deg NaN",
        calibrate_camera(
            &conics,
            &k,
            &RobotOptions {
                max_spread_deg: f64::NAN,
                ..opts
            },
        ),
        is!(InvalidOption),
        &["max_spread_deg"],
    );
    let k_nan = Intrinsics {
        focal_px: f64::NAN,
        cx: 320.0,
        cy: 240.0,
    };
    rows.err(
        "calibrate_camera: NaN focal",
        calibrate_camera(&conics, &k_nan, &opts),
        is!(InvalidInput),
        &["focal"],
    );
    let img = DynamicImage::ImageLuma8(grey.clone());
    rows.err(
        "calibrate_from_images: one image",
        calibrate_from_images(std::slice::from_ref(&img), 500.0, None, &opts, &det),
        is!(TooFewPoints),
        &["got 1"],
    );
    rows.err(
        "calibrate_from_images: an empty image",
        calibrate_from_images(
            &[img.clone(), DynamicImage::new_luma8(0, 0)],
            500.0,
            None,
            &opts,
            &det,
        ),
        is!(InvalidInput),
        &["image 2", "empty"],
    );
    rows.err(
        "calibrate_from_images: NaN focal",
        calibrate_from_images(&[img.clone(), img.clone()], f64::NAN, None, &opts, &det),
        is!(InvalidInput),
        &["focal"],
    );
    // ellipses
    rows.err(
        "fit_ellipse: 3 points",
        fit_ellipse(&[p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)]),
        is!(TooFewPoints),
        &[],
    );
    let mut ring: Vec<Point2> = (0..12)
        .map(|i| {
            let t = f64::from(i) * 0.5;
            p(10.0 * t.cos(), 5.0 * t.sin())
        })
        .collect();
    ring[4].x = f64::NAN;
    rows.err(
        "fit_ellipse: NaN point",
        fit_ellipse(&ring),
        is!(NonFinite),
        &["index 4"],
    );
    let line: Vec<Point2> = (0..12)
        .map(|i| p(f64::from(i), 2.0 * f64::from(i)))
        .collect();
    rows.err(
        "fit_ellipse: collinear",
        fit_ellipse(&line),
        is!(Degenerate),
        &[],
    );
    rows.err(
        "Ellipse::from_parameters: NaN axis",
        Ellipse::from_parameters(p(1.0, 1.0), [f64::NAN, 1.0], 0.0),
        is!(InvalidInput),
        &[],
    );
    rows.err(
        "Ellipse::from_parameters: zero axis",
        Ellipse::from_parameters(p(1.0, 1.0), [0.0, 1.0], 0.0),
        is!(InvalidInput),
        &[],
    );
    rows.finish();
}

#[test]
fn warp_and_drawing() {
    let mut rows = Rows::default();
    let img = DynamicImage::ImageLuma8(disc(32, 24));
    let h = Homography::identity();
    rows.err(
        "warp_image: 0×10 output",
        warp_image(&img, &h, 0, 10),
        is!(InvalidOption),
        &["size"],
    );
    rows.err(
        "warp_image: 10×0 output",
        warp_image(&img, &h, 10, 0),
        is!(InvalidOption),
        &["size"],
    );
    if let Some(out) = rows.ok(
        "warp_image: 0×0 input",
        warp_image(&DynamicImage::new_luma8(0, 0), &h, 4, 4),
    ) {
        rows.check(
            "warp_image: 0×0 input",
            out.as_bytes().iter().all(|b| *b == 0),
            "an empty input warps to black",
        );
    }
    // h33 ≈ 0 (valid): the output is defined, no NaN leaks into the pixels.
    let h0 =
        Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.01, 0.01, 1e-20]]).unwrap();
    let f = DynamicImage::ImageRgb32F(ImageBuffer::from_pixel(8, 8, Rgb([0.5f32, 0.5, 0.5])));
    if let Some(out) = rows.ok("warp_image: h33 = 0", warp_image(&f, &h0, 8, 8)) {
        let ok = out
            .as_rgb32f()
            .is_some_and(|b| b.as_raw().iter().all(|v| v.is_finite()));
        rows.check("warp_image: h33 = 0", ok, "NaN pixels");
    }
    let mut dst = [0u8; 6];
    rows.err(
        "warp_raw: src length",
        warp_raw(&[0u8; 5], 3, 2, 1, &h, &mut dst, 3, 2),
        is!(LengthMismatch),
        &["src"],
    );
    rows.err(
        "warp_raw: dst length",
        warp_raw(&[0u8; 6], 3, 2, 1, &h, &mut dst[..5], 3, 2),
        is!(LengthMismatch),
        &["dst"],
    );
    rows.err(
        "warp_raw: 5 channels",
        warp_raw(&[0u8; 30], 3, 2, 5, &h, &mut [0u8; 30], 3, 2),
        is!(InvalidOption),
        &["channels"],
    );
    rows.err(
        "warp_raw: width × height overflows",
        warp_raw(&[0u8; 6], usize::MAX, 2, 1, &h, &mut dst, 3, 2),
        is!(LengthMismatch),
        &["src"],
    );
    // pitch pictures
    let pitch = Pitch::default();
    let ph =
        Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
    let ro = RenderOptions::default();
    rows.err(
        "render_broadcast_frame: 0×720",
        render_broadcast_frame(&pitch, &ph, 0, 720, &[], None, &ro),
        is!(InvalidInput),
        &["frame size"],
    );
    rows.err(
        "render_broadcast_frame: NaN ball",
        render_broadcast_frame(&pitch, &ph, 64, 48, &[], Some(p(f64::NAN, 1.0)), &ro),
        is!(InvalidInput),
        &["ball"],
    );
    rows.err(
        "render_broadcast_frame: NaN noise",
        render_broadcast_frame(
            &pitch,
            &ph,
            64,
            48,
            &[],
            None,
            &RenderOptions {
                noise: f64::NAN,
                ..ro
            },
        ),
        is!(InvalidInput),
        &["noise"],
    );
    let overlay = Overlay::new(pitch, ph);
    let mut empty = RgbImage::new(0, 0);
    rows.err(
        "overlay draw: 0×0 frame",
        overlay.draw(&mut empty),
        is!(InvalidInput),
        &["empty"],
    );
    let mut one = RgbImage::new(1, 1);
    rows.ok("overlay draw: 1×1 frame", overlay.draw(&mut one));
    for (what, o) in [
        (
            "scale 0",
            BirdsEyeOptions {
                scale_px_per_m: 0.0,
                ..Default::default()
            },
        ),
        (
            "scale NaN",
            BirdsEyeOptions {
                scale_px_per_m: f64::NAN,
                ..Default::default()
            },
        ),
        (
            "scale 1e6",
            BirdsEyeOptions {
                scale_px_per_m: 1e6,
                ..Default::default()
            },
        ),
        (
            "margin NaN",
            BirdsEyeOptions {
                margin_m: f64::NAN,
                ..Default::default()
            },
        ),
    ] {
        rows.err(
            &format!("birds_eye: {what}"),
            birds_eye(&overlay, None, &o),
            is!(InvalidInput),
            &[],
        );
    }
    // the drawing primitives clip: NaN, infinite and huge coordinates or widths draw nothing
    // (or the visible part) and never panic, on a small and on an empty image
    let odd = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        3.0,
    ];
    for (w, h) in [(8, 8), (0, 0), (1, 1)] {
        let mut img = RgbImage::new(w, h);
        let c = Rgb([255, 0, 0]);
        for &x in &odd {
            for &r in &odd {
                use homog_core::pitch::draw;
                draw::draw_segment(&mut img, p(x, 2.0), p(5.0, x), c, r);
                draw::draw_polyline(&mut img, &[p(x, 1.0), p(2.0, 2.0), p(4.0, x)], c, r);
                draw::draw_ellipse(&mut img, p(x, 3.0), r, 2.0, c);
                draw::draw_disc(&mut img, p(3.0, 3.0), r, c);
                draw::draw_ring(&mut img, p(3.0, x), r, c, 1.0);
                draw::draw_cross(&mut img, p(x, x), r, c, r);
            }
        }
        rows.count += 1;
    }
    rows.err(
        "birds_eye: 0×0 frame",
        birds_eye(
            &overlay,
            Some(&RgbImage::new(0, 0)),
            &BirdsEyeOptions::default(),
        ),
        is!(InvalidInput),
        &["empty"],
    );
    rows.finish();
}

/// Every variant of `homog_core::Error` has a row in `docs/errors.md` (the table cannot fall
/// behind the enum): the variants are read from the source of the enum.
#[test]
fn errors_table_lists_every_variant() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("crates/homog-core/src/error.rs")).unwrap();
    let body = &src[src.find("pub enum Error {").unwrap()..];
    let body = &body[..body.find("\n}\n").unwrap()];
    let variants: Vec<&str> = body
        .lines()
        .filter_map(|l| {
            let l = l.strip_prefix("    ")?;
            let first = l.chars().next()?;
            first
                .is_ascii_uppercase()
                .then(|| l.split([' ', '{', '(', ',']).next().unwrap_or(""))
        })
        .collect();
    assert!(variants.len() >= 10, "variants parsed: {variants:?}");
    let table = std::fs::read_to_string(root.join("docs/errors.md")).unwrap();
    let missing: Vec<&&str> = variants
        .iter()
        .filter(|v| !table.contains(&format!("`{v}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/errors.md does not list {missing:?}"
    );
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(
        readme.contains("docs/errors.md"),
        "README does not link the errors table"
    );
}
