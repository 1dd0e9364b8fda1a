//! `homog offside SCENE.json` and `homog distance SCENE.json`: the tira-teima on a scene file.
//! Parsing is `scene.rs`, numerics homog-core's `pitch` module; this file formats.

use std::io::Write as _;

use anyhow::{anyhow, bail, Context, Result};
use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::snap::{snap_calibration, SnapOptions};
use image::DynamicImage;
use serde_json::{json, Value};

use crate::cli::offside::{DistanceArgs, OffsideArgs};
use crate::cmd::Status;
use crate::image_files::{load_image, save_image};
use crate::offside_json::{calibrate, calibration_json, distances_json, verdict_json};
use crate::output::{stdout, write_json};
use crate::scene::read_scene;

/// Run `homog offside`.
pub fn run_offside(args: &OffsideArgs) -> Result<Status> {
    let scene = read_scene(&args.scene)?;
    let attacking = scene.attacking.ok_or_else(|| {
        anyhow!(
            "{}: missing key \"attacking\" (\"right\" or \"left\")",
            scene.name
        )
    })?;
    if scene.attackers.is_empty() {
        return Err(anyhow!(
            "{}: missing key \"attacker\" (or \"attackers\")",
            scene.name
        ));
    }
    if scene.defenders.is_empty() {
        return Err(anyhow!(
            "{}: missing key \"defenders\" (at least one)",
            scene.name
        ));
    }
    let needs_frame = args.draw.is_some() || args.snap;
    let frame = match (&scene.frame, needs_frame || args.birds_eye.is_some()) {
        (Some(path), true) => Some(load_image(path)?.to_rgb8()),
        (None, true) if needs_frame => {
            return Err(anyhow!(
                "{}: --draw and --snap need the scene's \"frame\" (the image the clicks are on)",
                scene.name
            ))
        }
        _ => None,
    };
    let mut cal = calibrate(&scene)?;
    let mut snap_json = None;
    if let (true, Some(f)) = (args.snap, &frame) {
        let (snapped, report) = snap_calibration(&cal, f, &SnapOptions::default())
            .with_context(|| format!("{}: line snap", scene.name))?;
        snap_json = Some(json!({
            "before_rms_px": report.before_rms_px,
            "after_rms_px": report.after_rms_px,
            "sigma_px": report.sigma_px,
            "points": report.points,
            "markings": report.markings,
            "passes": report.passes,
        }));
        cal = snapped;
    }
    let results = scene
        .attackers
        .iter()
        .map(|a| {
            cal.offside(*a, &scene.defenders, scene.ball, attacking)
                .with_context(|| format!("{}: offside", scene.name))
        })
        .collect::<Result<Vec<_>>>()?;
    let verdicts: Vec<Value> = scene
        .attackers
        .iter()
        .zip(&results)
        .map(|(a, r)| verdict_json(*a, r))
        .collect();
    if args.draw.is_some() || args.birds_eye.is_some() {
        let mut overlay = Overlay::from_calibration(&cal);
        let Some(first) = results.first() else {
            bail!("{}: --draw and --birds-eye need an attacker", scene.name);
        };
        overlay.add_offside(&cal, first, &scene.defenders, scene.ball)?;
        overlay.free_kick_circle = args.free_kick_circle;
        for a in scene.attackers.iter().skip(1) {
            overlay.attackers.push(cal.image_to_pitch(*a)?);
        }
        if let (Some(out), Some(f)) = (&args.draw, &frame) {
            let mut drawn = f.clone();
            overlay.draw(&mut drawn)?;
            save_image(&DynamicImage::ImageRgb8(drawn), out)?;
        }
        if let Some(out) = &args.birds_eye {
            let view = birds_eye(&overlay, frame.as_ref(), &BirdsEyeOptions::default())?;
            save_image(&DynamicImage::ImageRgb8(view), out)?;
        }
    }
    let mut out_json = json!({
        "calibration": calibration_json(&scene, &cal),
        "attacking": attacking.as_str(),
        "verdicts": verdicts,
        "distances": distances_json(&scene, &cal)?,
    });
    if let Some(sj) = snap_json {
        if let Some(o) = out_json.as_object_mut() {
            o.insert("snap".into(), sj);
        }
    }
    let mut out = stdout();
    write_json(&mut out, &out_json)?;
    out.flush()?;
    Ok(Status::Success)
}

/// Run `homog distance`.
pub fn run_distance(args: &DistanceArgs) -> Result<Status> {
    let scene = read_scene(&args.scene)?;
    if scene.distances.is_empty() {
        return Err(anyhow!(
            "{}: missing key \"distances\" (at least one)",
            scene.name
        ));
    }
    let cal = calibrate(&scene)?;
    let out_json = json!({
        "calibration": calibration_json(&scene, &cal),
        "distances": distances_json(&scene, &cal)?,
    });
    let mut out = stdout();
    write_json(&mut out, &out_json)?;
    out.flush()?;
    Ok(Status::Success)
}
