//! The JSON of a tira-teima result, shared by `homog offside`/`homog distance`
//! (`cmd/offside.rs`) and the API of `homog serve` (`serve/api.rs`): the calibration of a
//! scene, its offside verdicts and its distances.

use anyhow::{Context, Result};
use homog_core::pitch::{calibrate_pitch, Measurement, OffsideResult, PitchCalibration};
use homog_core::Point2;
use serde_json::{json, Value};

use crate::scene::Scene;

/// A measurement on the pitch: value, std, ci95 and how its uncertainty was computed.
fn measurement(m: &Measurement) -> Value {
    json!({"value": m.value, "std": m.std, "ci95": [m.ci95.0, m.ci95.1], "method": m.method.as_str()})
}

/// A point as `[x, y]`.
fn xy(p: Point2) -> Value {
    json!([p.x, p.y])
}

/// Calibrate the scene's clicks (the error names the scene).
pub(crate) fn calibrate(scene: &Scene) -> Result<PitchCalibration> {
    calibrate_pitch(&scene.clicks, &scene.options)
        .with_context(|| format!("{}: calibration", scene.name))
}

/// The "calibration" object: H, method, residuals of every click, rms and uncertainty.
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

/// One attacker's offside verdict (`px` is the attacker's clicked pixel).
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

/// The scene's "distances", each a measurement with its name.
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
