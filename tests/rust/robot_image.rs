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
    let pose = CameraPose::from_angles(2000.0, tilt_deg.abs().to_radians(), pan_axis, 0.0, [-s_mm, 0.0])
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
    if let Ok(dir) = std::env::var("ROBOT_DUMP") {
        homog_core::robot::overlay::draw_detection(&img, &d).save(format!("{dir}/{}.png", sc.seed)).unwrap();
        img.save(format!("{dir}/{}_raw.png", sc.seed)).unwrap();
    }
    (d, truth)
}

#[test]
fn detection_recovers_the_true_rim_ellipse() {
    for (i, (s, tilt)) in [(1000.0, 52.0), (900.0, 17.0), (-250.0, -14.0), (0.0, 0.0), (300.0, -5.0), (1400.0, 33.0)]
        .into_iter()
        .enumerate()
    {
        let (d, truth) = detect(&scene(s, tilt, i as u64));
        let dc = (d.ellipse.center - truth.center).norm();
        let da = (d.ellipse.axes[0] - truth.axes[0]).abs().max((d.ellipse.axes[1] - truth.axes[1]).abs());
        eprintln!("s {s} tilt {tilt}: centre {dc:.4} px, axes {da:.4} px, {} points, residual {:.3}, thresholds {} {}, truth axes {:?}", d.num_points(), d.ellipse.residual, d.blob_threshold, d.plate_threshold, truth.axes);
        let mut bins = [(0.0f64, 0usize); 8];
        for p in &d.rim_points {
            let a = (p.y - truth.center.y).atan2(p.x - truth.center.x);
            let b = (((a + std::f64::consts::PI) / std::f64::consts::TAU * 8.0) as usize).min(7);
            bins[b].0 += truth.sampson_distance(*p);
            bins[b].1 += 1;
        }
        eprintln!("{:?}", bins.iter().map(|(s, n)| format!("{:.3}", s / *n as f64)).collect::<Vec<_>>());
        assert!(dc < 0.05, "centre off by {dc} px");
        assert!(da < 0.05, "axes off by {da} px");
        assert!(d.num_points() >= 100);
    }
}
