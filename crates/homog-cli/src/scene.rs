//! The tira-teima scene file (`homog offside SCENE.json`, `homog distance SCENE.json`): parsing
//! and validation only; the numerics are homog-core's `pitch` module.
//!
//! ```json
//! {"pitch": {"length": 105, "width": 68} | "seed000" | "standard",   (optional, default 105 × 68)
//!  "frame": "frame.png",                                              (optional, for pictures)
//!  "clicks": [{"landmark": "centre_mark", "px": [u, v]}, {"pitch": [x, y], "px": [u, v]}, …],
//!  "sigma_px": 1.0, "player_sigma_px": null, "method": "auto" | "robust",
//!  "attacking": "right" | "left", "attacker": [u, v] (or "attackers": [[u, v], …]),
//!  "defenders": [[u, v], …], "ball": [u, v],
//!  "distances": [{"name": "wall", "from": [u, v], "to": [u, v]}]}
//! ```

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use homog_core::pitch::model::nearest_name;
use homog_core::pitch::{Attacking, CalibrationMethod, CalibrationOptions, Click, Pitch};
use homog_core::Point2;
use serde_json::{Map, Value};

use crate::input::json_error;

/// The keys a scene file may hold.
const KEYS: [&str; 13] = [
    "pitch",
    "frame",
    "clicks",
    "sigma_px",
    "player_sigma_px",
    "method",
    "attacking",
    "attacker",
    "attackers",
    "defenders",
    "ball",
    "distances",
    "uncertainty",
];

/// A distance to measure between two clicked ground points.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceRequest {
    /// Its name (for the report).
    pub name: String,
    /// One end (px).
    pub from: Point2,
    /// The other end (px).
    pub to: Point2,
}

/// A parsed scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The file name (for messages).
    pub name: String,
    /// The frame image, resolved against the scene file's directory.
    pub frame: Option<PathBuf>,
    /// The landmark clicks (names resolved to pitch points).
    pub clicks: Vec<Click>,
    /// Calibration options (pitch, method, σ).
    pub options: CalibrationOptions,
    /// The attacking direction, if given.
    pub attacking: Option<Attacking>,
    /// The attackers' feet (px).
    pub attackers: Vec<Point2>,
    /// The defenders' feet (px).
    pub defenders: Vec<Point2>,
    /// The ball (px).
    pub ball: Option<Point2>,
    /// Distances to measure.
    pub distances: Vec<DistanceRequest>,
}

/// A finite `[x, y]` pair.
fn pair(v: &Value, what: &str) -> Result<Point2, String> {
    match v.as_array().map(Vec::as_slice) {
        Some([x, y]) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Ok(Point2::new(x, y)),
            _ => Err(format!("{what}: expected [x, y] with two finite numbers")),
        },
        _ => Err(format!("{what}: expected [x, y] with two finite numbers")),
    }
}

/// A list of `[x, y]` pairs.
fn pairs(v: &Value, what: &str) -> Result<Vec<Point2>, String> {
    v.as_array()
        .ok_or_else(|| format!("{what}: expected an array of [x, y] pairs"))?
        .iter()
        .enumerate()
        .map(|(i, p)| pair(p, &format!("{what}[{i}]")))
        .collect()
}

/// A positive finite number.
fn positive(v: &Value, what: &str) -> Result<f64, String> {
    match v.as_f64() {
        Some(x) if x > 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!(
            "\"{what}\": expected a positive finite number (px), got {v}"
        )),
    }
}

fn string<'a>(v: &'a Value, what: &str) -> Result<&'a str, String> {
    v.as_str()
        .ok_or_else(|| format!("\"{what}\": expected a string, got {v}"))
}

fn parse_pitch(v: Option<&Value>) -> Result<Pitch> {
    match v {
        None | Some(Value::Null) => Ok(Pitch::default()),
        Some(Value::String(s)) => Ok(Pitch::preset(s)?),
        Some(Value::Object(o)) => {
            let num = |k: &str| {
                o.get(k).and_then(Value::as_f64).ok_or_else(|| {
                    anyhow!("\"pitch\": expected {{\"length\": L, \"width\": W}} in metres")
                })
            };
            Ok(Pitch::new(num("length")?, num("width")?)?)
        }
        Some(other) => Err(anyhow!(
            "\"pitch\": expected {{\"length\": L, \"width\": W}} or a preset name, got {other}"
        )),
    }
}

fn parse_clicks(obj: &Map<String, Value>, pitch: &Pitch) -> Result<Vec<Click>> {
    let arr = obj
        .get("clicks")
        .ok_or_else(|| anyhow!("missing key \"clicks\" (the landmark clicks: at least 4)"))?
        .as_array()
        .ok_or_else(|| {
            anyhow!("\"clicks\": expected an array of {{\"landmark\" | \"pitch\", \"px\"}}")
        })?;
    arr.iter()
        .enumerate()
        .map(|(i, c)| {
            let what = format!("clicks[{i}]");
            let c = c.as_object().ok_or_else(|| {
                anyhow!("{what}: expected {{\"landmark\": name, \"px\": [u, v]}}")
            })?;
            let px = pair(
                c.get("px")
                    .ok_or_else(|| anyhow!("{what}: missing key \"px\""))?,
                &format!("{what}.px"),
            )
            .map_err(|e| anyhow!(e))?;
            match (c.get("landmark"), c.get("pitch")) {
                (Some(name), None) => {
                    let name = string(name, &format!("{what}.landmark")).map_err(|e| anyhow!(e))?;
                    Ok(Click::landmark(pitch, name, px).with_context(|| what.clone())?)
                }
                (None, Some(p)) => Ok(Click::point(
                    pair(p, &format!("{what}.pitch")).map_err(|e| anyhow!(e))?,
                    px,
                )),
                _ => Err(anyhow!(
                    "{what}: give exactly one of \"landmark\" and \"pitch\""
                )),
            }
        })
        .collect()
}

/// Read and validate a scene file. Errors name the file (and the entry).
pub fn read_scene(path: &Path) -> Result<Scene> {
    let name = path.display().to_string();
    // a scene is a few kB; the limit bounds what a wrong file (or 100 MB of blanks) costs
    let text = crate::input::InputPath::File(path.to_path_buf())
        .read_to_string_limited(16 << 20, "a scene file")
        .map_err(|e| anyhow!("cannot read scene: {e:#}"))?;
    let value: Value = serde_json::from_str(&text).map_err(|e| json_error(&name, &e, 0))?;
    parse_scene(&name, path.parent(), &value).with_context(|| name.clone())
}

/// Validate a scene given as JSON (`name` for messages, relative frame paths against `dir`).
pub fn parse_scene(name: &str, dir: Option<&Path>, value: &Value) -> Result<Scene> {
    let obj = value
        .as_object()
        .ok_or_else(|| anyhow!("a scene file is a JSON object"))?;
    for k in obj.keys() {
        if !KEYS.contains(&k.as_str()) {
            let near = nearest_name(k, KEYS.iter().copied())
                .map(|c| format!(" (did you mean \"{c}\"?)"))
                .unwrap_or_default();
            return Err(anyhow!("unknown key \"{k}\"{near}"));
        }
    }
    let pitch = parse_pitch(obj.get("pitch"))?;
    let clicks = parse_clicks(obj, &pitch)?;
    let get = |k: &str| obj.get(k).filter(|v| !v.is_null());
    let mut options = CalibrationOptions {
        pitch,
        ..CalibrationOptions::default()
    };
    if let Some(v) = get("sigma_px") {
        options.sigma_px = positive(v, "sigma_px").map_err(|e| anyhow!(e))?;
    }
    if let Some(v) = get("player_sigma_px") {
        options.player_sigma_px = Some(positive(v, "player_sigma_px").map_err(|e| anyhow!(e))?);
    }
    if let Some(v) = get("method") {
        options.method = CalibrationMethod::parse(string(v, "method").map_err(|e| anyhow!(e))?)
            .context("\"method\"")?;
    }
    if let Some(v) = get("uncertainty") {
        options.uncertainty = match string(v, "uncertainty").map_err(|e| anyhow!(e))? {
            "auto" => homog_core::pitch::UncertaintyMethod::Auto,
            "first_order" => homog_core::pitch::UncertaintyMethod::FirstOrder,
            "sampled" => homog_core::pitch::UncertaintyMethod::Sampled,
            other => {
                return Err(anyhow!(
                    "\"uncertainty\": expected \"auto\", \"first_order\" or \"sampled\", got \"{other}\""
                ))
            }
        };
    }
    let attacking = get("attacking")
        .map(|v| {
            Attacking::parse(string(v, "attacking").map_err(|e| anyhow!(e))?)
                .context("\"attacking\"")
        })
        .transpose()?;
    let mut attackers = Vec::new();
    if let Some(v) = get("attacker") {
        attackers.push(pair(v, "\"attacker\"").map_err(|e| anyhow!(e))?);
    }
    if let Some(v) = get("attackers") {
        attackers.extend(pairs(v, "\"attackers\"").map_err(|e| anyhow!(e))?);
    }
    let defenders = match get("defenders") {
        Some(v) => pairs(v, "\"defenders\"").map_err(|e| anyhow!(e))?,
        None => Vec::new(),
    };
    let ball = get("ball")
        .map(|v| pair(v, "\"ball\"").map_err(|e| anyhow!(e)))
        .transpose()?;
    let mut distances = Vec::new();
    if let Some(v) = get("distances") {
        let arr = v.as_array().ok_or_else(|| {
            anyhow!("\"distances\": expected an array of {{\"name\", \"from\", \"to\"}}")
        })?;
        for (i, d) in arr.iter().enumerate() {
            let what = format!("distances[{i}]");
            let field = |k: &str| {
                d.get(k)
                    .ok_or_else(|| anyhow!("{what}: missing key \"{k}\""))
            };
            distances.push(DistanceRequest {
                name: d
                    .get("name")
                    .and_then(Value::as_str)
                    .map_or_else(|| format!("distance {i}"), str::to_string),
                from: pair(field("from")?, &format!("{what}.from")).map_err(|e| anyhow!(e))?,
                to: pair(field("to")?, &format!("{what}.to")).map_err(|e| anyhow!(e))?,
            });
        }
    }
    let frame = get("frame")
        .map(|v| -> Result<PathBuf> {
            let f = PathBuf::from(string(v, "frame").map_err(|e| anyhow!(e))?);
            Ok(match dir {
                Some(d) if f.is_relative() => d.join(f),
                _ => f,
            })
        })
        .transpose()?;
    Ok(Scene {
        name: name.to_string(),
        frame,
        clicks,
        options,
        attacking,
        attackers,
        defenders,
        ball,
        distances,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene> {
        parse_scene("s.json", None, &serde_json::from_str(text).unwrap())
    }

    #[test]
    fn a_full_scene_parses() {
        let s = parse(
            r#"{"pitch": "seed000", "clicks": [{"landmark": "centre_mark", "px": [1, 2]},
               {"pitch": [3, 4], "px": [5, 6]}], "attacking": "left", "attacker": [1, 1],
               "defenders": [[2, 2]], "sigma_px": 2, "distances": [{"from": [0, 0], "to": [1, 1]}]}"#,
        )
        .unwrap();
        assert_eq!(s.clicks[0].pitch, Point2::new(55.0, 37.5));
        assert_eq!(s.attacking, Some(Attacking::Left));
        assert_eq!(s.options.sigma_px, 2.0);
        assert_eq!(s.distances[0].name, "distance 0");
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let e = |t: &str| format!("{:#}", parse(t).unwrap_err());
        assert!(e(r#"{"attacking": "right"}"#).contains("missing key \"clicks\""));
        assert!(e(r#"{"clicks": [], "attacking": "rigth"}"#).contains("did you mean `right`"));
        assert!(
            e(r#"{"clicks": [{"landmark": "centre_mrk", "px": [1, 2]}]}"#)
                .contains("unknown landmark `centre_mrk` (did you mean `centre_mark`?)")
        );
        assert!(e(r#"{"clicks": [], "atacking": "right"}"#).contains("did you mean \"attacking\""));
        assert!(e(r#"{"clicks": [], "sigma_px": -1}"#).contains("sigma_px"));
    }
}
