//! Writes `docs/robot_detection.png`, the README's picture of a detected rim: a robot rendered
//! by `robot::render`, its detection drawn by `robot::overlay` (ellipse green, rim points red,
//! centre yellow), cropped around the robot and enlarged 3× so the pixels show.
//!
//! cargo run -p homog-core --features synth --example robot_detection_picture [OUT.png]
#![allow(clippy::expect_used, clippy::panic)] // a example may stop on a broken setup
use homog_core::robot::detect::{detect_robot, DetectOptions};
use homog_core::robot::overlay::draw_detection;
use homog_core::robot::render::RobotScene;
use homog_core::robot::{CameraPose, Intrinsics};
use image::{imageops, DynamicImage};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/robot_detection.png".into());
    let k = Intrinsics::new(380.0, 319.5, 239.5)?;
    let pose = CameraPose::from_angles(1600.0, 45f64.to_radians(), 1.5, 0.01, [-1300.0, 50.0])?;
    let scene = RobotScene::new(k, pose, 180.0, 200.0, [0.0, 0.0]);
    let img = DynamicImage::ImageRgb8(scene.render()?.image);
    let det = detect_robot(&img, &DetectOptions::default())?;
    let drawn = draw_detection(&img, &det);
    let c = det.ellipse.center;
    let (w, h) = (150u32, 110u32);
    let x0 = (c.x.round() as u32).saturating_sub(w / 2);
    let y0 = (c.y.round() as u32).saturating_sub(h / 2 - 10);
    let crop = imageops::crop_imm(&drawn, x0, y0, w, h).to_image();
    let big = imageops::resize(&crop, 3 * w, 3 * h, imageops::FilterType::Nearest);
    big.save(&out)?;
    println!(
        "{out}: ellipse centre ({:.2}, {:.2}) px, semi-axes {:.2} × {:.2} px, {} rim points, residual {:.3} px",
        c.x,
        c.y,
        det.ellipse.axes[0],
        det.ellipse.axes[1],
        det.num_points(),
        det.ellipse.residual
    );
    Ok(())
}
