//! `homog demo`'s robot section: render synthetic images of a cylindrical robot at known floor
//! positions (homog-core's renderer), detect its top rim in each, calibrate the camera from two
//! and from four positions, and print the true and recovered height, tilt and pan.

use std::io::Write;
use std::time::Instant;

use anyhow::{bail, Result};
use homog_core::robot::detect::DetectOptions;
use homog_core::robot::from_images::calibrate_from_images;
use homog_core::robot::render::RobotScene;
use homog_core::robot::{CalibrationOptions, CameraPose, Intrinsics};
use image::DynamicImage;

use crate::cmd::demo_section::BUILD;

const RADIUS_MM: f64 = 180.0;
const ROBOT_HEIGHT_MM: f64 = 200.0;
const FOCAL_PX: f64 = 380.0;
/// The robot's positions (mm; position 1 at the origin, position 2 along +X): the seed's
/// square of side 500 mm.
const POSITIONS_MM: [[f64; 2]; 4] = [[0.0, 0.0], [500.0, 0.0], [500.0, 500.0], [0.0, 500.0]];

/// The demo section (writes its report to `w`).
pub fn section(w: &mut dyn Write) -> Result<()> {
    let k = Intrinsics::new(FOCAL_PX, 319.5, 239.5)?;
    // Camera 2 m above the robots' top plates (2.2 m above the floor), tilted 40° from the
    // downward vertical, its optical axis 80° from the square's Y axis, roll 1°.
    let truth = CameraPose::from_angles(
        2000.0,
        40f64.to_radians(),
        80f64.to_radians(),
        1f64.to_radians(),
        [-1400.0, 100.0],
    )?;
    writeln!(
        w,
        "5. Robot camera calibration from images (seed 001): a cylindrical robot (radius {RADIUS_MM} mm, \
         height {ROBOT_HEIGHT_MM} mm) rendered at {} floor positions, 640×480, f = {FOCAL_PX} px",
        POSITIONS_MM.len()
    )?;
    let t0 = Instant::now();
    let images: Vec<DynamicImage> = POSITIONS_MM
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut scene = RobotScene::new(k, truth, RADIUS_MM, ROBOT_HEIGHT_MM, *p);
            scene.seed = 100 + i as u64;
            scene.render().map(|r| DynamicImage::ImageRgb8(r.image))
        })
        .collect::<homog_core::Result<_>>()?;
    let rendered = t0.elapsed();
    let mut opts = CalibrationOptions::new(RADIUS_MM);
    opts.robot_height_mm = ROBOT_HEIGHT_MM;
    opts.displacement_mm = Some(500.0);
    writeln!(
        w,
        "   {:<12} {:>10} {:>9} {:>9} {:>9}",
        "", "height mm", "tilt °", "pan °", "roll °"
    )?;
    let row = |w: &mut dyn Write, name: &str, h: f64, t: f64, p: f64, r: f64| {
        writeln!(w, "   {name:<12} {h:>10.1} {t:>9.3} {p:>9.3} {r:>9.3}")
    };
    row(
        w,
        "true",
        truth.height_mm + ROBOT_HEIGHT_MM,
        truth.tilt_rad.to_degrees(),
        truth.pan_rad.to_degrees(),
        truth.roll_rad.to_degrees(),
    )?;
    let mut timings = [std::time::Duration::ZERO; 2];
    for (n, timing) in [2, 4].into_iter().zip(&mut timings) {
        let Some(subset) = images.get(..n) else {
            bail!("the demo rendered {} images, not {n}", images.len());
        };
        let t = Instant::now();
        let cal = calibrate_from_images(
            subset,
            FOCAL_PX,
            Some([k.cx, k.cy]),
            &opts,
            &DetectOptions::default(),
        )?;
        *timing = t.elapsed();
        let Some(first) = cal.detections.first() else {
            bail!("calibrated from {n} images without a detection");
        };
        let c = &cal.calibration;
        row(
            w,
            &format!("{n} images"),
            c.height_above_floor_mm(),
            c.pose.tilt_rad.to_degrees(),
            c.pose.pan_rad.to_degrees(),
            c.pose.roll_rad.to_degrees(),
        )?;
        writeln!(
            w,
            "   {:<12} {:>+10.1} {:>+9.3} {:>+9.3} {:>+9.3}   (error; {} rim points in image 1, fit residual {:.3} px)",
            "",
            c.height_above_floor_mm() - (truth.height_mm + ROBOT_HEIGHT_MM),
            (c.pose.tilt_rad - truth.tilt_rad).to_degrees(),
            (c.pose.pan_rad - truth.pan_rad).to_degrees(),
            (c.pose.roll_rad - truth.roll_rad).to_degrees(),
            first.num_points(),
            first.ellipse.residual,
        )?;
    }
    writeln!(
        w,
        "   rendering {:.0} ms for {} images; detection + calibration {:.1} ms (2 images), {:.1} ms (4){}",
        rendered.as_secs_f64() * 1e3,
        images.len(),
        timings[0].as_secs_f64() * 1e3,
        timings[1].as_secs_f64() * 1e3,
        BUILD,
    )?;
    Ok(())
}
