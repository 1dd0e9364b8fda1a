//! `homog robot … IMG`: calibration, detection and localisation from image files. The images
//! are rendered at test time by homog-core's robot renderer (a cylinder of radius 180 mm and
//! height 200 mm, camera 2 m above its top plate) into a scratch directory.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use homog_core::robot::render::RobotScene;
use homog_core::robot::{CameraPose, Intrinsics};
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_homog");

fn homog(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn scratch(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("homog-cli-robot-image")
        .join(test);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn truth() -> CameraPose {
    CameraPose::from_angles(
        2000.0,
        40f64.to_radians(),
        80f64.to_radians(),
        0.0,
        [-1400.0, 100.0],
    )
    .unwrap()
}

/// Render the robot at each floor position (mm) into `dir/robot_i.png`.
fn render(dir: &Path, positions: &[[f64; 2]]) -> Vec<String> {
    let k = Intrinsics::new(380.0, 319.5, 239.5).unwrap();
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut sc = RobotScene::new(k, truth(), 180.0, 200.0, *p);
            sc.seed = 40 + i as u64;
            let path = dir.join(format!("robot_{}.png", i + 1));
            sc.render().unwrap().image.save(&path).unwrap();
            path.to_str().unwrap().to_owned()
        })
        .collect()
}

fn json(o: &Output) -> Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn assert_error(o: &Output, code: i32, expected: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert!(o.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "stderr: {err}");
    assert!(err.contains(expected), "expected {expected:?} in: {err}");
}

#[test]
fn robot_calibrate_from_two_pngs_and_draw() {
    let dir = scratch("calibrate");
    let imgs = render(&dir, &[[0.0, 0.0], [500.0, 0.0]]);
    let draw = dir.join("drawn");
    let _ = std::fs::remove_dir_all(&draw);
    let mut args = vec![
        "robot",
        "calibrate",
        "--radius",
        "180",
        "--robot-height",
        "200",
        "--focal",
        "380",
        "--displacement",
        "500",
        "--draw",
        draw.to_str().unwrap(),
    ];
    args.extend(imgs.iter().map(String::as_str));
    let v = json(&homog(&args));
    let t = truth();
    let height = v["height_mm"].as_f64().unwrap();
    assert!((height - 2200.0).abs() < 0.005 * 2200.0, "height {height}");
    let tilt = v["tilt_deg"].as_f64().unwrap();
    assert!((tilt - t.tilt_rad.to_degrees()).abs() < 0.25, "tilt {tilt}");
    let pan = v["pan_deg"].as_f64().unwrap();
    assert!((pan - t.pan_rad.to_degrees()).abs() < 0.25, "pan {pan}");
    // The principal point was taken from the images' centre, and the output says so.
    assert!(v["diagnostics"]["principal_point_source"]
        .as_str()
        .unwrap()
        .contains("image centre"));
    assert_eq!(v["principal_point"][0].as_f64(), Some(319.5));
    let dets = v["detections"].as_array().unwrap();
    assert_eq!(dets.len(), 2);
    assert!(dets[0]["num_points"].as_u64().unwrap() >= 100);
    for name in ["robot_1_detected.png", "robot_2_detected.png"] {
        let img = image::open(draw.join(name)).unwrap();
        assert_eq!((img.width(), img.height()), (640, 480));
    }

    // Locate a third position with that calibration.
    let cal = dir.join("cal.json");
    let mut args = vec![
        "robot",
        "calibrate",
        "--radius",
        "180",
        "--robot-height",
        "200",
        "--focal",
        "380",
        "--displacement",
        "500",
    ];
    args.extend(imgs.iter().map(String::as_str));
    std::fs::write(&cal, homog(&args).stdout).unwrap();
    let third = scratch("calibrate_third");
    let img3 = render(&third, &[[250.0, 400.0]]);
    let v = json(&homog(&[
        "robot",
        "locate",
        "--calibration",
        cal.to_str().unwrap(),
        &img3[0],
    ]));
    let p = &v["positions"][0]["position_mm"];
    let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    assert!(
        (x - 250.0).abs() < 10.0 && (y - 400.0).abs() < 10.0,
        "located at ({x}, {y})"
    );
}

#[test]
fn robot_detect_prints_the_ellipse_and_refuses_an_empty_floor() {
    let dir = scratch("detect");
    let imgs = render(&dir, &[[0.0, 0.0]]);
    let v = json(&homog(&["robot", "detect", &imgs[0]]));
    let d = &v["detections"][0];
    assert!(d["axes"][0].as_f64().unwrap() > 10.0);
    assert!(d["residual_px"].as_f64().unwrap() < 0.3);
    assert!(d["blob_threshold"].as_u64().unwrap() < d["plate_threshold"].as_u64().unwrap());

    let k = Intrinsics::new(380.0, 319.5, 239.5).unwrap();
    let mut empty = RobotScene::new(k, truth(), 180.0, 200.0, [0.0, 0.0]);
    empty.robots_mm.clear();
    let path = dir.join("empty.png");
    empty.render().unwrap().image.save(&path).unwrap();
    assert_error(
        &homog(&["robot", "detect", path.to_str().unwrap()]),
        1,
        "empty.png: ",
    );

    let missing = dir.join("missing.png");
    assert_error(
        &homog(&["robot", "detect", missing.to_str().unwrap()]),
        2,
        "missing.png",
    );
}
