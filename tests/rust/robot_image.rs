//! Robot detection on rendered images (`homog_core::robot::{render, detect}`): the rim ellipse
//! recovered to a fraction of a pixel, refusals (empty floor, two equal blobs, a robot cut by
//! the border), robustness to the lighting, and the end-to-end calibration from images.

use homog_core::robot::detect::{detect_robot, DetectOptions};
use homog_core::robot::render::RobotScene;
use homog_core::robot::{CameraPose, Ellipse, Intrinsics};
use homog_core::Error;
use image::DynamicImage;

const RADIUS_MM: f64 = 180.0;
const ROBOT_HEIGHT_MM: f64 = 200.0;

fn intrinsics() -> Intrinsics {
    Intrinsics::new(380.0, 320.0, 240.0).unwrap()
}

/// A camera looking along +X (pan_axis 90°) from `(−s, 0, h)` at `tilt_deg`, robot at the origin.
fn scene(s_mm: f64, tilt_deg: f64, seed: u64) -> RobotScene {
    let pan_axis = if tilt_deg >= 0.0 { 90f64 } else { -90f64 }.to_radians();
    let pose = CameraPose::from_angles(
        2000.0,
        tilt_deg.abs().to_radians(),
        pan_axis,
        0.0,
        [-s_mm, 0.0],
    )
    .unwrap();
    let mut sc = RobotScene::new(intrinsics(), pose, RADIUS_MM, ROBOT_HEIGHT_MM, [0.0, 0.0]);
    sc.seed = seed;
    sc
}

fn detect(sc: &RobotScene) -> (homog_core::robot::detect::RobotDetection, Ellipse) {
    let r = sc.render().unwrap();
    let truth = Ellipse::from_conic(&r.rim_conics[0]).unwrap();
    let img = DynamicImage::ImageRgb8(r.image);
    let d = detect_robot(&img, &DetectOptions::default()).unwrap();
    (d, truth)
}

#[test]
fn detection_recovers_the_true_rim_ellipse() {
    for (i, (s, tilt)) in [
        (1000.0, 52.0),
        (900.0, 17.0),
        (-250.0, -14.0),
        (0.0, 0.0),
        (300.0, -5.0),
        (1400.0, 33.0),
    ]
    .into_iter()
    .enumerate()
    {
        let (d, truth) = detect(&scene(s, tilt, i as u64));
        let dc = (d.ellipse.center - truth.center).norm();
        let da = (d.ellipse.axes[0] - truth.axes[0])
            .abs()
            .max((d.ellipse.axes[1] - truth.axes[1]).abs());
        eprintln!("s {s} tilt {tilt}: centre {dc:.4} px, axes {da:.4} px, {} points, residual {:.3}, thresholds {} {}, truth axes {:?}", d.num_points(), d.ellipse.residual, d.blob_threshold, d.plate_threshold, truth.axes);
        assert!(dc < 0.05, "centre off by {dc} px");
        assert!(da < 0.05, "axes off by {da} px");
        assert!(d.num_points() >= 100);
    }
}

/// One end-to-end configuration: the camera's foot at `(−s1, e)` (mm) relative to robot
/// position 1 at the origin, position 2 at `(W, 0)`; tilt (negative: looking along −X), an
/// azimuth offset of the optical axis from the line of motion, roll, principal point.
struct Config {
    case: u32,
    s1: f64,
    tilt_deg: f64,
    side_mm: f64,
    pan_offset_deg: f64,
    roll_deg: f64,
    pp: (f64, f64),
}

const W_MM: f64 = 500.0;
const H_MM: f64 = 2000.0;

fn end_to_end(c: &Config) -> (f64, f64, f64) {
    use homog_core::robot::{calibrate_camera, CalibrationOptions};
    let base = if c.tilt_deg >= 0.0 { 90.0 } else { -90.0 };
    let pan_axis = (base + c.pan_offset_deg).to_radians();
    let pose = CameraPose::from_angles(
        H_MM,
        c.tilt_deg.abs().to_radians(),
        pan_axis,
        c.roll_deg.to_radians(),
        [-c.s1, c.side_mm],
    )
    .unwrap();
    // 960×720 (focal 570 px, the field of view of 380 px at 640×480): the near-frontal cases
    // (tilt 5–8°) need the larger rims to keep the tilt within 0.25°.
    let k = Intrinsics::new(570.0, c.pp.0, c.pp.1).unwrap();
    let conics: Vec<_> = [[0.0, 0.0], [W_MM, 0.0]]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut sc = RobotScene::new(k, pose, RADIUS_MM, ROBOT_HEIGHT_MM, *p);
            (sc.width, sc.height) = (960, 720);
            sc.seed = u64::from(c.case) * 10 + i as u64;
            let img = DynamicImage::ImageRgb8(sc.render().unwrap().image);
            detect_robot(&img, &DetectOptions::default())
                .unwrap_or_else(|e| panic!("case {}: position {}: {e}", c.case, i + 1))
                .ellipse
                .conic
        })
        .collect();
    let mut opts = CalibrationOptions::new(RADIUS_MM);
    opts.robot_height_mm = ROBOT_HEIGHT_MM;
    opts.displacement_mm = Some(W_MM);
    let cal =
        calibrate_camera(&conics, &k, &opts).unwrap_or_else(|e| panic!("case {}: {e}", c.case));
    let dh = (cal.height_above_floor_mm() - (H_MM + ROBOT_HEIGHT_MM)) / (H_MM + ROBOT_HEIGHT_MM);
    let dt = (cal.pose.tilt_rad - pose.tilt_rad).to_degrees();
    let mut dp = (cal.pose.pan_rad - pose.pan_rad).to_degrees();
    dp -= 360.0 * (dp / 360.0).round();
    (dh, dt, dp)
}

#[test]
fn calibration_from_rendered_images_over_the_twelve_cases() {
    // The seed's 12 optical-axis cases (in-plane: the line of motion through the camera's foot,
    // s the signed distance of a position from the foot along the axis' azimuth):
    // 1–4 positions ahead of the foot, the axis beyond both / before both / between them / on
    // the far side of the vertical; 5–8 positions straddling the foot, the axis left of both /
    // right of both / between, left of the foot / between, right of it; 9–12 mirror 2, 1, 3, 4.
    let cases = [
        (1, 1000.0, 52.0),
        (2, 900.0, 17.0),
        (3, 900.0, 33.0),
        (4, 300.0, -5.0),
        (5, -250.0, -14.0),
        (6, -250.0, 14.0),
        (7, -300.0, -7.0),
        (8, -200.0, 8.0),
        (9, -1400.0, -17.0),
        (10, -1500.0, -52.0),
        (11, -1400.0, -33.0),
        (12, -800.0, 5.0),
    ];
    let mut configs: Vec<Config> = cases
        .iter()
        .enumerate()
        .map(|(i, &(case, s1, tilt_deg))| Config {
            case,
            s1,
            tilt_deg,
            side_mm: 0.0,
            pan_offset_deg: 0.0,
            // Roll up to ±2° and principal points off the image centre on alternate cases.
            roll_deg: [0.0, 2.0, -2.0, 1.0][i % 4],
            pp: [(480.0, 360.0), (458.0, 378.0), (501.0, 347.0)][i % 3],
        })
        .collect();
    // Off-plane: the optical axis panned off the line of motion, the line offset sideways.
    for (case, s1, tilt, side, pan) in [
        (13, 900.0, 33.0, 250.0, 10.0),
        (14, 1000.0, 45.0, -300.0, -12.0),
        (15, -250.0, 14.0, 200.0, 25.0),
        (16, 300.0, 20.0, -150.0, -30.0),
    ] {
        configs.push(Config {
            case,
            s1,
            tilt_deg: tilt,
            side_mm: side,
            pan_offset_deg: pan,
            roll_deg: -1.5,
            pp: (468.0, 370.0),
        });
    }
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    let mut sq = (0.0f64, 0.0f64, 0.0f64);
    for c in &configs {
        let (dh, dt, dp) = end_to_end(c);
        eprintln!(
            "case {:2}: height {:+.3} %, tilt {:+.4}°, pan {:+.4}°",
            c.case,
            100.0 * dh,
            dt,
            dp
        );
        sq = (sq.0 + dh * dh, sq.1 + dt * dt, sq.2 + dp * dp);
        worst = (
            worst.0.max(dh.abs()),
            worst.1.max(dt.abs()),
            worst.2.max(dp.abs()),
        );
    }
    eprintln!(
        "worst: height {:.3} %, tilt {:.4}°, pan {:.4}°",
        100.0 * worst.0,
        worst.1,
        worst.2
    );
    let n = configs.len() as f64;
    let rms = ((sq.0 / n).sqrt(), (sq.1 / n).sqrt(), (sq.2 / n).sqrt());
    eprintln!(
        "rms: height {:.3} %, tilt {:.4}°, pan {:.4}°",
        100.0 * rms.0,
        rms.1,
        rms.2
    );
    // Sub-pixel rims: about 0.2 % of height and 0.08° of tilt (a pixel-level contour costs
    // about 0.3° of tilt).
    assert!(rms.0 < 0.002 && rms.1 < 0.1, "rms {rms:?}");
    assert!(worst.0 < 0.005, "height error {} %", 100.0 * worst.0);
    assert!(worst.1 < 0.25, "tilt error {}°", worst.1);
    assert!(worst.2 < 0.25, "pan error {}°", worst.2);
}

fn not_detected(sc: &RobotScene) -> String {
    let img = DynamicImage::ImageRgb8(sc.render().unwrap().image);
    match detect_robot(&img, &DetectOptions::default()) {
        Err(Error::NotDetected { reason }) => reason,
        other => panic!("expected NotDetected, got {other:?}"),
    }
}

#[test]
fn detection_refuses_an_empty_floor() {
    let mut sc = scene(900.0, 30.0, 3);
    sc.robots_mm.clear();
    let reason = not_detected(&sc);
    assert!(!reason.is_empty());
}

#[test]
fn detection_refuses_two_blobs_of_equal_size() {
    let mut sc = scene(900.0, 30.0, 4);
    sc.robots_mm = vec![[0.0, -300.0], [0.0, 300.0]];
    let reason = not_detected(&sc);
    assert!(reason.contains("near-equal size"), "{reason}");
    // With one of them much smaller (a distant second object) the larger one is accepted.
    sc.robots_mm = vec![[0.0, 0.0]];
    assert!(detect_robot(
        &DynamicImage::ImageRgb8(sc.render().unwrap().image),
        &DetectOptions::default()
    )
    .is_ok());
}

#[test]
fn detection_refuses_a_robot_cut_by_the_border() {
    let mut sc = scene(900.0, 30.0, 5);
    // Move the principal point so the robot's image straddles the left border.
    sc.intrinsics = Intrinsics::new(380.0, 10.0, 240.0).unwrap();
    let reason = not_detected(&sc);
    assert!(reason.contains("border"), "{reason}");
}

#[test]
fn varying_lighting_does_not_break_the_threshold() {
    let mut levels = Vec::new();
    for (i, (exposure, gradient)) in [
        (0.5, [0.5, -0.45]),
        (1.0, [0.35, 0.2]),
        (0.75, [-0.5, 0.45]),
    ]
    .into_iter()
    .enumerate()
    {
        let mut sc = scene(900.0, 33.0, 20 + i as u64);
        sc.exposure = exposure;
        sc.light_gradient = gradient;
        let (d, truth) = detect(&sc);
        let dc = (d.ellipse.center - truth.center).norm();
        let da = (d.ellipse.axes[0] - truth.axes[0])
            .abs()
            .max((d.ellipse.axes[1] - truth.axes[1]).abs());
        assert!(
            dc < 0.05 && da < 0.05,
            "exposure {exposure}: centre {dc} px, axes {da} px"
        );
        levels.push(d.blob_threshold);
    }
    // No fixed threshold serves both the first and the last image: the first one's plate at
    // its darkest corner (0.9 × 0.5 × 0.525 of full scale ≈ 60) is darker than the last one's
    // bright floor squares at its brightest (0.24 × 0.75 × 1.475 ≈ 68). The automatic levels
    // follow the lighting.
    assert!(levels[2] > levels[0] + 20, "{levels:?}");
}
