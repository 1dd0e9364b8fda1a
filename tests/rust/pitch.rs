//! Tira-teima integration tests (pitch model, calibration, offside, uncertainty).

use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationMethod, CalibrationOptions, Click};
use homog_core::pitch::offside::{Attacking, LineDefinedBy};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::{Pitch, PitchCalibration, UncertaintyMethod};
use homog_core::robust::Rng;
use homog_core::{Error, Point2};

/// Uniform and Gaussian deviates from the crate's seeded generator.
struct Noise(Rng);

impl Noise {
    fn new(seed: u64) -> Self {
        Noise(Rng::new(seed))
    }
    fn uni(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * ((self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn gauss(&mut self) -> f64 {
        let a = self.uni(f64::MIN_POSITIVE, 1.0);
        let b = self.uni(0.0, 1.0);
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
    fn jitter(&mut self, q: Point2, sigma: f64) -> Point2 {
        Point2::new(q.x + sigma * self.gauss(), q.y + sigma * self.gauss())
    }
}

/// A random ground point of `pitch` (x in `[x0, x1]`) that `cam` sees inside its frame.
fn visible_point(
    cam: &BroadcastCamera,
    pitch: &Pitch,
    rng: &mut Noise,
    x0: f64,
    x1: f64,
) -> Option<Point2> {
    for _ in 0..200 {
        let p = Point2::new(rng.uni(x0, x1), rng.uni(0.0, pitch.width()));
        if let Some(q) = cam.project(p) {
            if cam.in_image(q, 10.0) {
                return Some(p);
            }
        }
    }
    None
}

/// Noisy clicks on the visible landmarks of `cam`: all of them, or 4 chosen at random that
/// calibrate (general position).
fn calibrate_noisy(
    cam: &BroadcastCamera,
    pitch: &Pitch,
    rng: &mut Noise,
    four: bool,
    sigma: f64,
) -> Option<PitchCalibration> {
    let vis = cam.visible_landmarks(pitch, 10.0);
    if vis.len() < 6 {
        return None;
    }
    let opts = CalibrationOptions {
        pitch: *pitch,
        sigma_px: sigma,
        seed: rng.0.next_u64(),
        ..CalibrationOptions::default()
    };
    let clicks: Vec<Click> = vis
        .iter()
        .map(|(l, q)| Click::landmark(pitch, l.name, rng.jitter(*q, sigma)).unwrap())
        .collect();
    if !four {
        return calibrate_pitch(&clicks, &opts).ok();
    }
    for _ in 0..30 {
        let mut idx: Vec<usize> = (0..clicks.len()).collect();
        for i in 0..4 {
            let j = i + (rng.uni(0.0, 1.0) * (idx.len() - i) as f64) as usize;
            let last = idx.len() - 1;
            idx.swap(i, j.min(last));
        }
        let sub: Vec<Click> = idx[..4].iter().map(|&i| clicks[i].clone()).collect();
        if let Ok(c) = calibrate_pitch(&sub, &opts) {
            return Some(c);
        }
    }
    None
}

#[test]
fn pitch_broadcast_cameras_see_the_pitch_upright_and_in_range() {
    let pitch = Pitch::default();
    for seed in 0..200 {
        let cam = BroadcastCamera::random(&pitch, seed);
        let [x, y, z] = cam.centre;
        assert!(
            (26.25..=78.75).contains(&x)
                && (-60.0..=-30.0).contains(&y)
                && (15.0..=40.0).contains(&z)
        );
        assert!((20.0..=60.0).contains(&cam.hfov_deg));
        assert!(matches!(
            (cam.width_px, cam.height_px),
            (1280, 720) | (1920, 1080)
        ));
        // The look-at point is at the image centre; x grows to the right; the far touchline
        // is above the near one (smaller v).
        let c = cam.project(cam.look_at).unwrap();
        assert!((c.x - (f64::from(cam.width_px) - 1.0) / 2.0).abs() < 1e-6);
        let a = cam
            .project(Point2::new(cam.look_at.x, cam.look_at.y + 1.0))
            .unwrap();
        let b = cam
            .project(Point2::new(cam.look_at.x + 1.0, cam.look_at.y))
            .unwrap();
        assert!(a.y < c.y && b.x > c.x, "seed {seed}");
        assert!(cam.visible_landmarks(&pitch, 0.0).len() >= 6);
    }
}

/// Monte Carlo over random broadcast cameras: the 95 % intervals of a distance and of an
/// offside margin between random visible ground points must cover the truth 93–97 % of the
/// time, from 4 landmarks and from all visible ones; every verdict whose interval excludes 0
/// and covers the truth must be right (and the others wrong at most as often as an interval
/// misses on one side).
#[test]
fn pitch_interval_coverage_over_random_broadcast_cameras() {
    let pitch = Pitch::default();
    // 1200 trials × 2 quantities: the coverage estimate's standard error is ≈ 0.45 %, so the
    // 93–97 % band is ±4.5 standard errors around 95 %.
    let trials = 1200;
    for four in [true, false] {
        let mut rng = Noise::new(if four { 4 } else { 99 });
        let (mut covered, mut total, mut refused) = (0usize, 0usize, 0usize);
        let (mut decided, mut wrong) = (0usize, 0usize);
        let mut sampled = 0usize;
        let mut seed = 0u64;
        while total < 2 * trials {
            seed += 1;
            let cam = BroadcastCamera::random(&pitch, seed + if four { 10_000 } else { 50_000 });
            let Some(cal) = calibrate_noisy(&cam, &pitch, &mut rng, four, 1.0) else {
                refused += 1;
                continue;
            };
            let x_lo = 0.0;
            let (Some(a), Some(b)) = (
                visible_point(&cam, &pitch, &mut rng, x_lo, pitch.length()),
                visible_point(&cam, &pitch, &mut rng, x_lo, pitch.length()),
            ) else {
                continue;
            };
            let qa = rng.jitter(cam.project(a).unwrap(), 1.0);
            let qb = rng.jitter(cam.project(b).unwrap(), 1.0);
            let Ok(d) = cal.distance(qa, qb) else {
                continue;
            };
            let Ok(r) = cal.offside(qa, &[qb], None, Attacking::Right) else {
                continue;
            };
            if d.method == UncertaintyMethod::Sampled {
                sampled += 1;
            }
            let true_d = (a - b).norm();
            covered += usize::from(d.ci95.0 <= true_d && true_d <= d.ci95.1);
            let true_line = b.x.max(pitch.length() / 2.0);
            let true_m = a.x - true_line;
            covered += usize::from(r.margin.ci95.0 <= true_m && true_m <= r.margin.ci95.1);
            total += 2;
            let m_covered = r.margin.ci95.0 <= true_m && true_m <= r.margin.ci95.1;
            if !r.too_close_to_call {
                decided += 1;
                let right = r.offside == (true_m > 0.0);
                wrong += usize::from(!right);
                // An interval that excludes 0 and covers the truth must give the right verdict.
                assert!(right || !m_covered, "seed {seed}: {r:?} vs {true_m}");
            }
        }
        let cov = covered as f64 / total as f64;
        println!(
            "coverage with {} landmarks: {:.2} % of {total} intervals ({refused} cameras refused, \
             {sampled} distances sampled); {decided} decided verdicts, {wrong} wrong",
            if four { "4" } else { "all visible" },
            100.0 * cov
        );
        assert!((0.93..=0.97).contains(&cov), "coverage {cov}");
        // Wrong decided verdicts need the truth outside the interval: at most ≈ 2.5 %.
        assert!(
            (wrong as f64) < 0.03 * decided as f64,
            "{wrong} of {decided}"
        );
        assert!(decided > trials / 2);
    }
}

/// The seed's Tables 5–6 distances on a camera looking at the right penalty area: goal area
/// 5.5 m, penalty mark 11 m, arc 9.15 m, recovered within their intervals from noisy clicks.
#[test]
fn pitch_known_markings_are_recovered_within_their_intervals() {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [78.0, -38.0, 22.0],
        Point2::new(94.0, 34.0),
        36.0,
        1920,
        1080,
    )
    .unwrap();
    let lm = |n: &str| pitch.landmark(n).unwrap();
    let pairs = [
        (
            "right_goal_area_bottom_goal_line",
            lm("right_goal_area_bottom_goal_line"),
            lm("right_goal_area_bottom_corner"),
            5.5,
        ),
        (
            "right_penalty_mark",
            lm("right_penalty_mark"),
            Point2::new(105.0, 34.0),
            11.0,
        ),
        (
            "right_penalty_arc_top",
            lm("right_penalty_mark"),
            lm("right_penalty_arc_top"),
            9.15,
        ),
    ];
    let names = [
        "right_penalty_area_bottom_corner",
        "right_penalty_area_top_corner",
        "right_goal_area_top_goal_line",
        "right_goal_area_bottom_goal_line",
        "right_penalty_area_bottom_goal_line",
        "right_penalty_area_top_goal_line",
        "right_goal_area_top_corner",
        "right_penalty_arc_bottom",
    ];
    let mut rng = Noise::new(2003);
    let (mut inside, mut n) = (0, 0);
    for four in [true, false] {
        for _ in 0..100 {
            let used = if four { &names[..4] } else { &names[..] };
            let clicks: Vec<Click> = used
                .iter()
                .map(|nm| {
                    Click::landmark(&pitch, nm, rng.jitter(cam.project(lm(nm)).unwrap(), 1.0))
                        .unwrap()
                })
                .collect();
            let cal = calibrate_pitch(
                &clicks,
                &CalibrationOptions {
                    seed: rng.0.next_u64(),
                    ..CalibrationOptions::default()
                },
            )
            .unwrap();
            for (what, a, b, truth) in &pairs {
                let qa = rng.jitter(cam.project(*a).unwrap(), 1.0);
                let qb = rng.jitter(cam.project(*b).unwrap(), 1.0);
                let d = cal.distance(qa, qb).unwrap();
                assert!(d.std > 0.005 && d.std < 0.5, "{what}: std {}", d.std);
                assert!(
                    (d.value - truth).abs() < 6.0 * d.std,
                    "{what}: {} vs {truth}",
                    d.value
                );
                inside += usize::from(d.ci95.0 <= *truth && *truth <= d.ci95.1);
                n += 1;
            }
        }
    }
    let frac = inside as f64 / n as f64;
    println!("known markings inside their 95 % intervals: {inside} of {n}");
    assert!(frac > 0.92, "{frac}");
}

fn exact_calibration(cam: &BroadcastCamera, pitch: &Pitch) -> PitchCalibration {
    let clicks: Vec<Click> = cam
        .visible_landmarks(pitch, 0.0)
        .iter()
        .map(|(l, q)| Click::landmark(pitch, l.name, *q).unwrap())
        .collect();
    calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap()
}

#[test]
fn pitch_law_11_cases() {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [70.0, -40.0, 25.0],
        Point2::new(80.0, 34.0),
        55.0,
        1920,
        1080,
    )
    .unwrap();
    let cal = exact_calibration(&cam, &pitch);
    let px = |x: f64, y: f64| cam.project(Point2::new(x, y)).unwrap();
    let right = Attacking::Right;
    // Two defenders, the goalkeeper not the last: the line is the second-last by position.
    let r = cal
        .offside(
            px(90.0, 30.0),
            &[px(92.0, 20.0), px(88.5, 40.0)],
            None,
            right,
        )
        .unwrap();
    assert!(r.offside && (r.margin.value - 1.5).abs() < 1e-6);
    assert_eq!(r.defined_by, LineDefinedBy::Defender(1));
    assert!((r.line_x - 88.5).abs() < 1e-6);
    let r = cal
        .offside(
            px(90.0, 30.0),
            &[px(102.0, 34.0), px(95.0, 50.0), px(89.0, 10.0)],
            None,
            right,
        )
        .unwrap();
    assert!(!r.offside && (r.margin.value + 5.0).abs() < 1e-6);
    assert_eq!(r.defined_by, LineDefinedBy::Defender(1));
    // One defender: that one (seed 000's two-player case).
    let r = cal
        .offside(px(80.0, 30.0), &[px(79.0, 20.0)], None, right)
        .unwrap();
    assert!(r.offside && r.defined_by == LineDefinedBy::Defender(0));
    // The ball ahead of the second-last defender defines the line.
    let r = cal
        .offside(
            px(84.0, 30.0),
            &[px(100.0, 34.0), px(80.0, 20.0)],
            Some(px(86.0, 25.0)),
            right,
        )
        .unwrap();
    assert!(
        !r.offside && r.defined_by == LineDefinedBy::Ball && (r.margin.value + 2.0).abs() < 1e-6
    );
    // Level is onside.
    let r = cal
        .offside(
            px(85.0, 30.0),
            &[px(100.0, 34.0), px(85.0, 12.0)],
            None,
            right,
        )
        .unwrap();
    assert!(!r.offside && r.margin.value.abs() < 1e-6 && r.too_close_to_call);
    // In his own half he cannot be offside, even behind every defender.
    let r = cal
        .offside(
            px(50.0, 30.0),
            &[px(45.0, 34.0), px(40.0, 12.0)],
            None,
            right,
        )
        .unwrap();
    assert!(
        !r.offside
            && r.defined_by == LineDefinedBy::HalfwayLine
            && (r.margin.value + 2.5).abs() < 1e-6
    );
    // Attacking to the left mirrors it: the second-last defender by nearness to x = 0.
    let r = cal
        .offside(
            px(60.0, 30.0),
            &[px(62.0, 34.0), px(90.0, 12.0)],
            None,
            Attacking::Left,
        )
        .unwrap();
    assert!(!r.offside && r.defined_by == LineDefinedBy::HalfwayLine);
    let r = cal
        .offside(
            px(44.0, 30.0),
            &[px(42.0, 34.0), px(45.0, 12.0), px(38.0, 5.0)],
            None,
            Attacking::Left,
        )
        .unwrap();
    assert!(
        !r.offside
            && r.defined_by == LineDefinedBy::Defender(0)
            && (r.margin.value + 2.0).abs() < 1e-6
    );
    // The offside line's image is the image of x = line_x across the pitch.
    let [a, b] = r.line_image;
    assert!((a - px(42.0, 0.0)).norm() < 1e-6 && (b - px(42.0, 68.0)).norm() < 1e-6);
}

#[test]
fn pitch_collinear_landmark_sets_are_refused_naming_the_line() {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [52.5, -45.0, 30.0],
        Point2::new(52.5, 30.0),
        60.0,
        1920,
        1080,
    )
    .unwrap();
    let click = |n: &str| {
        Click::landmark(&pitch, n, cam.project(pitch.landmark(n).unwrap()).unwrap()).unwrap()
    };
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "left_bottom_corner",
                "halfway_bottom",
                "right_bottom_corner",
                "left_penalty_area_bottom_goal_line",
            ],
            "line",
        ),
        (
            &[
                "halfway_bottom",
                "centre_mark",
                "halfway_top",
                "left_penalty_mark",
            ],
            "halfway line",
        ),
        (
            &[
                "halfway_bottom",
                "centre_circle_bottom",
                "centre_mark",
                "centre_circle_top",
                "right_penalty_mark",
            ],
            "halfway line",
        ),
    ];
    for (names, line) in cases {
        let clicks: Vec<Click> = names.iter().map(|n| click(n)).collect();
        match calibrate_pitch(&clicks, &CalibrationOptions::default()) {
            Err(Error::Degenerate { reason }) => assert!(reason.contains(line), "{reason}"),
            other => panic!("{names:?} should be refused, got {other:?}"),
        }
    }
    // Four on the bottom touchline (the corners, the halfway line's end and one more point).
    let mut clicks: Vec<Click> = [
        "left_bottom_corner",
        "halfway_bottom",
        "right_bottom_corner",
    ]
    .iter()
    .map(|n| click(n))
    .collect();
    clicks.push(Click::point(
        Point2::new(30.0, 0.0),
        cam.project(Point2::new(30.0, 0.0)).unwrap(),
    ));
    let err = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap_err();
    assert!(err.to_string().contains("bottom touchline"), "{err}");
}

#[test]
fn pitch_robust_calibration_flags_a_wrong_click() {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [52.5, -45.0, 30.0],
        Point2::new(52.5, 30.0),
        60.0,
        1920,
        1080,
    )
    .unwrap();
    let mut rng = Noise::new(5);
    let mut clicks: Vec<Click> = cam
        .visible_landmarks(&pitch, 0.0)
        .iter()
        .map(|(l, q)| Click::landmark(&pitch, l.name, rng.jitter(*q, 0.5)).unwrap())
        .collect();
    assert!(clicks.len() >= 8);
    clicks[2].image.x += 60.0;
    let plain = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    let worst = (0..clicks.len())
        .max_by(|a, b| plain.residuals_px[*a].total_cmp(&plain.residuals_px[*b]))
        .unwrap();
    assert_eq!(worst, 2, "the wrong click shows in the residuals");
    let robust = calibrate_pitch(
        &clicks,
        &CalibrationOptions {
            method: CalibrationMethod::Robust,
            ..CalibrationOptions::default()
        },
    )
    .unwrap();
    assert!(
        !robust.inliers[2] && robust.inliers.iter().filter(|i| **i).count() == clicks.len() - 1
    );
    assert!(robust.residuals_px[2] > 50.0 && robust.rms_px < 1.0);
}

#[test]
fn pitch_points_above_the_horizon_are_not_ground() {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [52.5, -45.0, 20.0],
        Point2::new(52.5, 30.0),
        60.0,
        1920,
        1080,
    )
    .unwrap();
    let cal = exact_calibration(&cam, &pitch);
    // The vanishing line: far along +y; an image point well above it is the sky.
    let far = cam.project(Point2::new(52.5, 1e6)).unwrap();
    let sky = Point2::new(far.x, far.y - 50.0);
    assert!(matches!(
        cal.image_to_pitch(sky),
        Err(Error::InvalidInput { .. })
    ));
    assert!(cal
        .distance(sky, cam.project(Point2::new(50.0, 10.0)).unwrap())
        .is_err());
    assert!(cal.pitch_to_image(Point2::new(52.5, -60.0)).is_err());
}
