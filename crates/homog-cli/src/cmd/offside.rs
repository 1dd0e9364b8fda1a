//! `homog offside SCENE.json` and `homog distance SCENE.json`: the tira-teima on a scene file.
//! Parsing is `scene.rs`, numerics homog-core's `pitch` module; this file formats.

use std::io::Write as _;

use anyhow::{anyhow, bail, Context, Result};
use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::snap::{snap_calibration, SnapOptions};
use homog_core::pitch::{calibrate_pitch, Measurement, OffsideResult, PitchCalibration};
use homog_core::Point2;
use image::DynamicImage;
use serde_json::{json, Value};

use crate::cli::offside::{DistanceArgs, OffsideArgs};
use crate::cmd::Status;
use crate::image_files::{load_image, save_image};
use crate::output::{stdout, write_json};
use crate::scene::{read_scene, Scene};

fn measurement(m: &Measurement) -> Value {
    json!({"value": m.value, "std": m.std, "ci95": [m.ci95.0, m.ci95.1], "method": m.method.as_str()})
}

fn xy(p: Point2) -> Value {
    json!([p.x, p.y])
}

pub(crate) fn calibrate(scene: &Scene) -> Result<PitchCalibration> {
    calibrate_pitch(&scene.clicks, &scene.options)
        .with_context(|| format!("{}: calibration", scene.name))
}

pub(crate) fn calibration_json(scene: &Scene, cal: &PitchCalibration) -> Value {
    let clicks: Vec<Value> = cal
        .clicks
        .iter()
        .zip(&cal.residuals_px)
        .zip(&cal.inliers)
        .map(|((c, r), inl)| {
            json!({"landmark": c.name, "pitch": xy(c.pitch), "px": xy(c.image),
                   "residual_px": r, "inlier": inl})
        })
        .collect();
    let n = cal.inliers.iter().filter(|i| **i).count();
    let method = match (scene.options.method, n) {
        (homog_core::pitch::CalibrationMethod::Robust, _) => "robust",
        (_, 4) => "exact",
        _ => "least_squares",
    };
    json!({
        "H": cal.h.to_rows(),
        "normalization": cal.h.normalization().as_str(),
        "method": method,
        "num_clicks": cal.clicks.len(),
        "rms_px": cal.rms_px,
        "sigma_px": scene.options.sigma_px,
        "player_sigma_px": cal.player_sigma_px(),
        "uncertainty": cal.uncertainty.as_str(),
        "clicks": clicks,
    })
}

pub(crate) fn verdict_json(px: Point2, r: &OffsideResult) -> Value {
    let defender = match r.defined_by {
        homog_core::pitch::LineDefinedBy::Defender(i) => Some(i),
        _ => None,
    };
    json!({
        "attacker_px": xy(px),
        "attacker": xy(r.attacker),
        "offside": r.offside,
        "margin": measurement(&r.margin),
        "too_close_to_call": r.too_close_to_call,
        "defined_by": r.defined_by.label(),
        "defining_defender": defender,
        "line_x": r.line_x,
        "line_image": [xy(r.line_image[0]), xy(r.line_image[1])],
    })
}

pub(crate) fn distances_json(scene: &Scene, cal: &PitchCalibration) -> Result<Vec<Value>> {
    scene
        .distances
        .iter()
        .map(|d| {
            let m = cal
                .distance(d.from, d.to)
                .with_context(|| format!("{}: distance \"{}\"", scene.name, d.name))?;
            let mut v = measurement(&m);
            if let Some(o) = v.as_object_mut() {
                o.insert("name".into(), json!(d.name));
            }
            Ok(v)
        })
        .collect()
}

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
