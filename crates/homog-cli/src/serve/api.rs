//! The JSON API's handlers (see the module docs of `serve` for the routes). Each handler takes
//! the request's method, path, query and body and returns a [`Reply`]; none does numerics:
//! they parse with the scene-file parser of `homog offside`, call homog-core and format.

use std::io::Cursor;

use anyhow::{anyhow, Context, Result};
use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::Overlay;
use homog_core::pitch::render::{render_broadcast_frame, Figure, RenderOptions};
use homog_core::pitch::{Attacking, OffsideResult, Pitch, PitchCalibration};
use image::{ImageFormat, Rgb, RgbImage};
use serde_json::{json, Value};

use crate::offside_json::{calibrate, calibration_json, distances_json, verdict_json};
use crate::scene::{parse_scene, Scene};
use crate::serve::assets::{asset, DEMO_SCENE};
use crate::serve::frames::{Frames, MAX_UPLOAD_BYTES};

/// An HTTP reply.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    /// Status code.
    pub status: u16,
    /// Content type.
    pub content_type: &'static str,
    /// Body.
    pub body: Vec<u8>,
    /// A download name (`Content-Disposition: attachment`), if any.
    pub filename: Option<&'static str>,
}

impl Reply {
    fn json(status: u16, v: &Value) -> Reply {
        Reply {
            status,
            content_type: "application/json",
            body: serde_json::to_vec_pretty(v).unwrap_or_default(),
            filename: None,
        }
    }

    /// `{"error": "…one line…"}` with this status.
    pub fn error(status: u16, msg: &str) -> Reply {
        Reply::json(status, &json!({"error": crate::exit::one_line(msg)}))
    }

    fn bytes(content_type: &'static str, body: Vec<u8>) -> Reply {
        Reply {
            status: 200,
            content_type,
            body,
            filename: None,
        }
    }

    /// The reply's body as JSON (for tests).
    #[cfg(test)]
    pub fn body_json(&self) -> Option<Value> {
        serde_json::from_slice(&self.body).ok()
    }
}

/// A failed request: 422 when the input is valid but gives no model (as `homog offside`'s
/// exit 1: degenerate landmarks, near-degenerate view), 400 otherwise (exit 2).
fn failure(err: &anyhow::Error) -> Reply {
    let status = if crate::exit::exit_code_of(err) == 1 {
        422
    } else {
        400
    };
    Reply::error(status, &format!("{err:#}"))
}

/// The server's state: the opened frames and the demo frame once rendered.
pub struct State {
    /// The opened frames.
    pub frames: Frames,
    demo_png: Option<Vec<u8>>,
}

impl State {
    /// A fresh state with its temporary folder.
    pub fn new() -> Result<State> {
        Ok(State {
            frames: Frames::new()?,
            demo_png: None,
        })
    }
}

/// `key=value&…` with `%XX` and `+` decoded.
fn query_pairs(query: &str) -> Vec<(String, String)> {
    fn decode(s: &str) -> String {
        let b = s.as_bytes();
        let mut out = Vec::with_capacity(b.len());
        let mut i = 0;
        while let Some(&c) = b.get(i) {
            match c {
                b'+' => out.push(b' '),
                b'%' => {
                    let hex = |k: usize| b.get(k).and_then(|c| (*c as char).to_digit(16));
                    match (hex(i + 1), hex(i + 2)) {
                        (Some(h), Some(l)) => {
                            out.push((h * 16 + l) as u8);
                            i += 2;
                        }
                        _ => out.push(b'%'),
                    }
                }
                c => out.push(c),
            }
            i += 1;
        }
        String::from_utf8_lossy(&out).into_owned()
    }
    query
        .split('&')
        .filter(|kv| !kv.is_empty())
        .map(|kv| {
            let (k, v) = kv.split_once('=').unwrap_or((kv, ""));
            (decode(k), decode(v))
        })
        .collect()
}

fn query_get<'a>(q: &'a [(String, String)], key: &str) -> Option<&'a str> {
    q.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn query_number(q: &[(String, String)], key: &str) -> Result<Option<f64>> {
    query_get(q, key)
        .map(|v| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| anyhow!("\"{key}\": expected a finite number, got \"{v}\""))
        })
        .transpose()
}

/// Route a request (path without the query) to its handler.
pub fn handle(state: &mut State, method: &str, path: &str, query: &str, body: &[u8]) -> Reply {
    let q = query_pairs(query);
    let result = match (method, path) {
        ("GET", p) if asset(p).is_some() => {
            let (ct, text) = asset(p).unwrap_or(("text/plain", ""));
            return Reply::bytes(ct, text.as_bytes().to_vec());
        }
        ("GET", "/api/landmarks") => landmarks(&q).map(|v| Reply::json(200, &v)),
        ("POST", "/api/frame") => upload(state, &q, body).map(|v| Reply::json(200, &v)),
        ("GET", p) if p.starts_with("/api/frame/") => return frame(state, &p[11..]),
        ("POST", "/api/solve") => solve(body).map(|v| Reply::json(200, &v)),
        ("POST", "/api/overlay.png") => picture(state, &q, body, false),
        ("POST", "/api/birds_eye.png") => picture(state, &q, body, true),
        ("POST", "/api/scene") => export_scene(body),
        ("GET", "/api/demo/scene.json") => Ok(Reply::bytes(
            "application/json",
            DEMO_SCENE.as_bytes().to_vec(),
        )),
        ("GET", "/api/demo/frame.png") => demo_frame(state),
        (_, p) if asset(p).is_some() || p.starts_with("/api/") => {
            return Reply::error(405, &format!("{method} {p}: method not allowed"))
        }
        _ => return Reply::error(404, &format!("{path}: not found")),
    };
    result.unwrap_or_else(|e| failure(&e))
}

/// `GET /api/landmarks?length=&width=` (or `?preset=`): the pitch, its named landmarks and
/// its markings as polylines (m) for the page's pitch diagram.
fn landmarks(q: &[(String, String)]) -> Result<Value> {
    let pitch = match (
        query_get(q, "preset"),
        query_number(q, "length")?,
        query_number(q, "width")?,
    ) {
        (Some(p), _, _) => Pitch::preset(p)?,
        (None, Some(l), Some(w)) => Pitch::new(l, w)?,
        (None, None, None) => Pitch::default(),
        _ => {
            return Err(anyhow!(
                "give both \"length\" and \"width\" (m), or neither"
            ))
        }
    };
    let landmarks: Vec<Value> = pitch
        .landmarks()
        .iter()
        .map(|l| json!({"name": l.name, "x": l.position.x, "y": l.position.y}))
        .collect();
    let markings = pitch
        .markings()
        .iter()
        .map(|m| {
            let pts = m.marking.sample(0.5)?;
            Ok(json!({"name": m.name, "points": pts.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()}))
        })
        .collect::<Result<Vec<Value>>>()?;
    Ok(json!({
        "pitch": {"length": pitch.length(), "width": pitch.width()},
        "landmarks": landmarks,
        "markings": markings,
    }))
}

/// `POST /api/frame?name=NAME` with the PNG/JPEG bytes as body → `{"id", "name", "width",
/// "height"}`.
fn upload(state: &mut State, q: &[(String, String)], body: &[u8]) -> Result<Value> {
    let name = query_get(q, "name").unwrap_or("frame");
    let id = state.frames.add(name, body.to_vec())?;
    let f = state
        .frames
        .get(id)
        .ok_or_else(|| anyhow!("frame {id}: not stored"))?;
    Ok(
        json!({"id": id.to_string(), "name": f.name, "width": f.image.width(), "height": f.image.height()}),
    )
}

/// `GET /api/frame/{id}`: the uploaded bytes.
fn frame(state: &State, id: &str) -> Reply {
    match id.parse::<u64>().ok().and_then(|i| state.frames.get(i)) {
        Some(f) => Reply::bytes(f.mime, f.bytes.clone()),
        None => Reply::error(404, &format!("frame \"{id}\": not found")),
    }
}

/// A scene from a request body (the scene-file format of `homog offside`).
fn scene_of(body: &[u8]) -> Result<Scene> {
    let text = std::str::from_utf8(body).map_err(|_| anyhow!("scene: not UTF-8 text"))?;
    let value: Value =
        serde_json::from_str(text).map_err(|e| crate::input::json_error("scene", &e, 0))?;
    parse_scene("scene", None, &value).context("scene")
}

/// A scene's calibration and, when it has an attacking direction, an attacker and a defender,
/// one offside result per attacker (what `homog offside` computes, without `--snap`).
pub(crate) struct Solved {
    cal: PitchCalibration,
    offside: Option<(Attacking, Vec<OffsideResult>)>,
}

impl Solved {
    pub(crate) fn of(scene: &Scene) -> Result<Solved> {
        let cal = calibrate(scene)?;
        let offside = match scene.attacking {
            Some(dir) if !scene.attackers.is_empty() && !scene.defenders.is_empty() => {
                let results = scene
                    .attackers
                    .iter()
                    .map(|a| {
                        cal.offside(*a, &scene.defenders, scene.ball, dir)
                            .with_context(|| format!("{}: offside", scene.name))
                    })
                    .collect::<Result<Vec<_>>>()?;
                Some((dir, results))
            }
            _ => None,
        };
        Ok(Solved { cal, offside })
    }

    /// The report `homog offside` prints (its keys in its order); without players,
    /// `calibration`, `verdicts: []` and `distances`.
    pub(crate) fn report(&self, scene: &Scene) -> Result<Value> {
        let cal = &self.cal;
        Ok(match &self.offside {
            Some((dir, results)) => json!({
                "calibration": calibration_json(scene, cal),
                "attacking": dir.as_str(),
                "verdicts": scene.attackers.iter().zip(results)
                    .map(|(a, r)| verdict_json(*a, r)).collect::<Vec<_>>(),
                "distances": distances_json(scene, cal)?,
            }),
            None => json!({
                "calibration": calibration_json(scene, cal),
                "verdicts": [],
                "distances": distances_json(scene, cal)?,
            }),
        })
    }
}

/// `POST /api/solve` (scene JSON): with players, exactly the report `homog offside` prints;
/// with clicks only, its `calibration` and `distances` (and `verdicts: []`). Also
/// `worst_click`: the index of the click with the largest residual.
pub fn solve(body: &[u8]) -> Result<Value> {
    let scene = scene_of(body)?;
    let solved = Solved::of(&scene)?;
    let mut report = solved.report(&scene)?;
    let worst = solved
        .cal
        .residuals_px
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i);
    if let Some(o) = report.as_object_mut() {
        o.insert("worst_click".into(), json!(worst));
    }
    Ok(report)
}

/// What the overlay and the bird's-eye view draw for a solved scene: as `homog offside --draw`
/// builds it (the calibration, the first attacker's decision, the other attackers), or with
/// clicks only the calibration and whatever players and ball are clicked.
pub(crate) fn overlay_of(scene: &Scene, solved: &Solved, circle: bool) -> Result<Overlay> {
    let cal = &solved.cal;
    let mut o = Overlay::from_calibration(cal);
    if let Some((_, [first, ..])) = solved.offside.as_ref().map(|(d, r)| (d, r.as_slice())) {
        o.add_offside(cal, first, &scene.defenders, scene.ball)?;
        for a in scene.attackers.iter().skip(1) {
            o.attackers.push(cal.image_to_pitch(*a)?);
        }
    } else {
        o.attackers = cal.image_to_pitch_points(&scene.attackers)?;
        o.defenders = cal.image_to_pitch_points(&scene.defenders)?;
        o.ball = scene.ball.map(|b| cal.image_to_pitch(b)).transpose()?;
    }
    o.free_kick_circle = circle && o.ball.is_some();
    Ok(o)
}

fn png(img: &RgbImage) -> Result<Vec<u8>> {
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, ImageFormat::Png)
        .context("encoding the PNG")?;
    Ok(out.into_inner())
}

/// `POST /api/overlay.png?frame=ID&circle=1` and `POST /api/birds_eye.png?frame=ID&circle=1`
/// (scene JSON): the calibration/offside overlay on the frame, or the bird's-eye view over the
/// rectified frame (without `frame`, over the plain diagram).
fn picture(state: &State, q: &[(String, String)], body: &[u8], birds: bool) -> Result<Reply> {
    let scene = scene_of(body)?;
    let circle = matches!(query_get(q, "circle"), Some("1" | "true"));
    let frame = match query_get(q, "frame") {
        Some(id) => Some(
            id.parse::<u64>()
                .ok()
                .and_then(|i| state.frames.get(i))
                .ok_or_else(|| anyhow!("frame \"{id}\": not found (open the frame again)"))?,
        ),
        None => None,
    };
    let solved = Solved::of(&scene)?;
    let overlay = overlay_of(&scene, &solved, circle)?;
    let img = if birds {
        birds_eye(
            &overlay,
            frame.map(|f| &f.image),
            &BirdsEyeOptions::default(),
        )?
    } else {
        let mut img = frame
            .ok_or_else(|| anyhow!("overlay: missing \"frame\" (the id of an opened frame)"))?
            .image
            .clone();
        overlay.draw(&mut img)?;
        img
    };
    Ok(Reply::bytes("image/png", png(&img)?))
}

/// `POST /api/scene` (scene JSON): validated as `homog offside` reads it, returned as a
/// download (`scene.json`).
fn export_scene(body: &[u8]) -> Result<Reply> {
    scene_of(body)?;
    let value: Value = serde_json::from_slice(body).context("scene")?;
    let mut r = Reply::json(200, &value);
    r.filename = Some("scene.json");
    Ok(r)
}

/// `GET /api/demo/frame.png`: the demo scene's frame, rendered by the synthetic broadcast
/// renderer through the homography its clicks calibrate (players at their clicked feet).
fn demo_frame(state: &mut State) -> Result<Reply> {
    if let Some(p) = &state.demo_png {
        return Ok(Reply::bytes("image/png", p.clone()));
    }
    let scene = scene_of(DEMO_SCENE.as_bytes())?;
    let cal = calibrate(&scene)?;
    let kit = |shirt: [u8; 3], shorts: [u8; 3]| (Rgb(shirt), Rgb(shorts));
    let (att, def) = (
        kit([250, 200, 30], [30, 30, 120]),
        kit([200, 30, 40], [240, 240, 240]),
    );
    let mut figures = Vec::new();
    for (pts, (shirt, shorts)) in [(&scene.attackers, att), (&scene.defenders, def)] {
        for p in cal.image_to_pitch_points(pts)? {
            figures.push(Figure {
                feet: p,
                shirt,
                shorts,
            });
        }
    }
    let ball = scene.ball.map(|b| cal.image_to_pitch(b)).transpose()?;
    let img = render_broadcast_frame(
        &cal.options.pitch,
        &cal.h,
        1920,
        1080,
        &figures,
        ball,
        &RenderOptions::default(),
    )?;
    let bytes = png(&img)?;
    state.demo_png = Some(bytes.clone());
    Ok(Reply::bytes("image/png", bytes))
}

/// The upload limit, for the server loop.
pub const BODY_LIMIT: usize = MAX_UPLOAD_BYTES;

#[cfg(test)]
#[path = "api_tests.rs"]
mod tests;
