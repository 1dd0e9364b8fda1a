//! `homog demo`'s tira-teima section: a built-in synthetic broadcast frame (rendered by
//! homog-core, fixed seed), clicks simulated with 1 px noise, calibrated from 4 landmarks and
//! from all visible ones (and the 4-landmark calibration snapped to the painted lines), the
//! three offside verdicts next to the true margin, and the pictures.
//!
//! The pictures go to `homog-demo/` in the system's temporary directory (`$TMPDIR`, else
//! `/tmp`), not the current directory, so that running the demo leaves nothing behind where
//! it was run; the report prints their paths. With the frame it writes a scene file, so
//! `homog offside <dir>/scene.json --draw out.png` reproduces the 4-landmark case.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::render::{render_broadcast_frame, Figure, RenderOptions};
use homog_core::pitch::snap::{snap_calibration, SnapOptions};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::{
    calibrate_pitch, Attacking, CalibrationOptions, Click, OffsideResult, Pitch, PitchCalibration,
};
use homog_core::robust::Rng;
use homog_core::Point2;
use image::Rgb;
use serde_json::json;

use crate::cmd::demo_section::BUILD;

/// The four landmarks clicked in the 4-landmark case: the right penalty area's corners (all
/// visible from the demo's camera).
const FOUR: [&str; 4] = [
    "right_penalty_area_bottom_corner",
    "right_penalty_area_top_corner",
    "right_penalty_area_bottom_goal_line",
    "right_penalty_area_top_goal_line",
];

/// Where the demo writes its pictures.
fn out_dir() -> PathBuf {
    std::env::temp_dir().join("homog-demo")
}

/// A click: the exact image point plus Gaussian noise of 1 px per coordinate (Box–Muller on
/// the core's seeded generator).
fn click(rng: &mut Rng, q: Point2) -> Point2 {
    let mut uniform = || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (a, b) = (uniform(), uniform());
    let r = (-2.0 * a.ln()).sqrt();
    let t = std::f64::consts::TAU * b;
    Point2::new(q.x + r * t.cos(), q.y + r * t.sin())
}

fn verdict_line(w: &mut dyn Write, label: &str, r: &OffsideResult) -> Result<()> {
    let verdict = if r.too_close_to_call {
        "too close to call"
    } else if r.offside {
        "OFFSIDE"
    } else {
        "onside"
    };
    writeln!(
        w,
        "     {label:<27} margin {:+.3} m, 95 % [{:+.3}, {:+.3}] m ({}) → {verdict}",
        r.margin.value,
        r.margin.ci95.0,
        r.margin.ci95.1,
        r.margin.method.as_str()
    )?;
    Ok(())
}

/// The demo section (writes its report to `w`).
pub fn section(w: &mut dyn Write) -> Result<()> {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [62.0, -42.0, 24.0],
        Point2::new(86.0, 32.0),
        42.0,
        1920,
        1080,
    )?;
    // Attacking right: the second-last defender at x = 88.0 m, the attacker 0.30 m beyond him,
    // the goalkeeper on his line, the ball behind.
    let attacker = Point2::new(88.3, 27.0);
    let defenders = [
        Point2::new(103.5, 34.0),
        Point2::new(88.0, 41.0),
        Point2::new(80.0, 22.0),
    ];
    let ball = Point2::new(72.0, 30.0);
    let true_margin = attacker.x - defenders[1].x;
    let red = |p| Figure {
        feet: p,
        shirt: Rgb([200, 30, 40]),
        shorts: Rgb([245, 245, 245]),
    };
    let blue = |p| Figure {
        feet: p,
        shirt: Rgb([30, 70, 190]),
        shorts: Rgb([20, 25, 60]),
    };
    let mut figures = vec![red(attacker)];
    figures.extend(defenders.iter().map(|p| blue(*p)));
    let t = Instant::now();
    let frame = render_broadcast_frame(
        &pitch,
        &cam.h,
        cam.width_px,
        cam.height_px,
        &figures,
        Some(ball),
        &RenderOptions {
            noise: 4.0,
            seed: 12,
        },
    )?;
    let render_ms = t.elapsed().as_secs_f64() * 1e3;

    let mut rng = Rng::new(2026);
    let visible = cam.visible_landmarks(&pitch, 12.0);
    let all: Vec<Click> = visible
        .iter()
        .map(|(l, q)| Click::landmark(&pitch, l.name, click(&mut rng, *q)))
        .collect::<homog_core::Result<_>>()?;
    let four: Vec<Click> = all
        .iter()
        .filter(|c| c.name.as_deref().is_some_and(|n| FOUR.contains(&n)))
        .cloned()
        .collect();
    let project = |p: Point2| cam.project(p).context("a demo player is behind the camera");
    let attacker_px = click(&mut rng, project(attacker)?);
    let defenders_px: Vec<Point2> = defenders
        .iter()
        .map(|p| Ok(click(&mut rng, project(*p)?)))
        .collect::<Result<_>>()?;
    let ball_px = click(&mut rng, project(ball)?);
    let opts = CalibrationOptions::default();
    let judge = |cal: &PitchCalibration| {
        cal.offside(attacker_px, &defenders_px, Some(ball_px), Attacking::Right)
    };

    writeln!(
        w,
        "4. Tira-teima on a synthetic broadcast frame ({}×{}, camera {:.0} m high, {:.0} m behind the touchline, {:.0}° field of view; rendered in {render_ms:.0} ms{})",
        cam.width_px,
        cam.height_px,
        cam.centre[2],
        -cam.centre[1],
        cam.hfov_deg,
        BUILD
    )?;
    writeln!(
        w,
        "   attacker at x = {:.2} m, second-last defender at {:.2} m: true margin {true_margin:+.3} m (offside); clicks with σ = 1 px",
        attacker.x, defenders[1].x
    )?;
    let cal4 = calibrate_pitch(&four, &opts)?;
    let cal_all = calibrate_pitch(&all, &opts)?;
    let r4 = judge(&cal4)?;
    let r_all = judge(&cal_all)?;
    verdict_line(w, "4 landmarks:", &r4)?;
    verdict_line(w, &format!("all {} visible landmarks:", all.len()), &r_all)?;
    let t = Instant::now();
    let snapped = snap_calibration(&cal4, &frame, &SnapOptions::default());
    let snap_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut overlay_cal = &cal4;
    let mut overlay_result = &r4;
    let snapped_pair;
    match snapped {
        Ok((cal_s, rep)) => {
            let r_s = judge(&cal_s)?;
            verdict_line(w, "4 landmarks + line snap:", &r_s)?;
            writeln!(
                w,
                "     line snap: {} points on {} markings, {:.2} → {:.2} px from the lines, {snap_ms:.0} ms{}",
                rep.points,
                rep.markings,
                rep.before_rms_px,
                rep.after_rms_px,
                BUILD
            )?;
            snapped_pair = (cal_s, r_s);
            overlay_cal = &snapped_pair.0;
            overlay_result = &snapped_pair.1;
        }
        Err(e) => writeln!(w, "     line snap refused: {e}")?,
    }

    let dir = out_dir();
    std::fs::create_dir_all(&dir).with_context(|| dir.display().to_string())?;
    let mut overlay = Overlay::from_calibration(overlay_cal);
    overlay.add_offside(overlay_cal, overlay_result, &defenders_px, Some(ball_px))?;
    let mut drawn = frame.clone();
    overlay.draw(&mut drawn)?;
    let view = birds_eye(&overlay, Some(&frame), &BirdsEyeOptions::default())?;
    let paths = [
        (dir.join("homog_demo_frame.png"), &frame),
        (dir.join("homog_demo_offside.png"), &drawn),
        (dir.join("homog_demo_birds_eye.png"), &view),
    ];
    for (p, img) in &paths {
        img.save(p).with_context(|| p.display().to_string())?;
    }
    let xy = |p: Point2| json!([p.x, p.y]);
    let scene = json!({
        "frame": "homog_demo_frame.png",
        "clicks": four.iter().map(|c| json!({"landmark": c.name, "px": xy(c.image)})).collect::<Vec<_>>(),
        "sigma_px": 1.0,
        "attacking": "right",
        "attacker": xy(attacker_px),
        "defenders": defenders_px.iter().map(|p| xy(*p)).collect::<Vec<_>>(),
        "ball": xy(ball_px),
    });
    let scene_path = dir.join("scene.json");
    std::fs::write(&scene_path, serde_json::to_string_pretty(&scene)?)
        .with_context(|| scene_path.display().to_string())?;
    writeln!(
        w,
        "   pictures: {} (overlay{}), {} (bird's-eye view), {} (the frame)",
        paths[1].0.display(),
        if std::ptr::eq(overlay_cal, &raw const cal4) {
            ""
        } else {
            " of the snapped calibration"
        },
        paths[2].0.display(),
        paths[0].0.display()
    )?;
    writeln!(
        w,
        "   try: homog offside {} --draw overlay.png --snap",
        scene_path.display()
    )?;
    Ok(())
}
