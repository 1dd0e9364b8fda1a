//! The API handlers called directly (the loopback and browser tests are
//! `crates/homog-cli/tests/serve.rs` and `tests/browser/test_serve.py`).

#![allow(clippy::unwrap_used)]

use std::path::Path;

use serde_json::{json, Value};

use super::*;
use crate::scene::read_scene;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/pitch/scene.json"
);

fn state() -> State {
    State::new().unwrap()
}

fn fixture() -> Vec<u8> {
    std::fs::read(FIXTURE).unwrap()
}

/// A 1920×1080 grey PNG frame (the fixture scene's frame size).
fn frame_png() -> Vec<u8> {
    png(&RgbImage::from_pixel(1920, 1080, Rgb([90, 120, 90]))).unwrap()
}

/// The reply is an error with this status and a one-line message containing `needle`.
fn assert_error(r: &Reply, status: u16, needle: &str) {
    assert_eq!(r.status, status, "{:?}", String::from_utf8_lossy(&r.body));
    let msg = r.body_json().unwrap()["error"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(!msg.contains('\n'), "{msg}");
    assert!(msg.contains(needle), "{msg} lacks {needle}");
}

/// The two JSON values are equal, numbers to 1e-12 relative: the core's calibration can differ
/// in the last bit between two runs in one process (see `solve_gives_the_report_of_homog_offside`).
fn assert_json_close(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                assert_json_close(p, q, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}: keys"
            );
            for (k, p) in x {
                assert_json_close(p, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn landmarks_lists_the_pitch_model() {
    let mut s = state();
    let r = handle(&mut s, "GET", "/api/landmarks", "", &[]);
    assert_eq!(r.status, 200);
    let v = r.body_json().unwrap();
    let pitch = Pitch::default();
    assert_eq!(v["pitch"], json!({"length": 105.0, "width": 68.0}));
    let names: Vec<&str> = v["landmarks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    let expected: Vec<&str> = pitch.landmarks().iter().map(|l| l.name).collect();
    assert_eq!(names, expected);
    assert_eq!(
        v["markings"].as_array().unwrap().len(),
        pitch.markings().len()
    );
    let seed = handle(&mut s, "GET", "/api/landmarks", "preset=seed000", &[]);
    assert_eq!(seed.body_json().unwrap()["pitch"]["length"], json!(110.0));
    let sized = handle(&mut s, "GET", "/api/landmarks", "length=100&width=64", &[]);
    assert_eq!(sized.body_json().unwrap()["pitch"]["width"], json!(64.0));
    assert_error(
        &handle(&mut s, "GET", "/api/landmarks", "length=130&width=68", &[]),
        400,
        "130",
    );
    assert_error(
        &handle(&mut s, "GET", "/api/landmarks", "length=100", &[]),
        400,
        "both",
    );
    assert_error(
        &handle(&mut s, "GET", "/api/landmarks", "length=abc&width=60", &[]),
        400,
        "finite number",
    );
}

#[test]
fn solve_gives_the_report_of_homog_offside() {
    let mut s = state();
    let r = handle(&mut s, "POST", "/api/solve", "", &fixture());
    assert_eq!(r.status, 200);
    let mut v = r.body_json().unwrap();
    let scene = read_scene(Path::new(FIXTURE)).unwrap();
    let cli = Solved::of(&scene).unwrap().report(&scene).unwrap();
    let worst = v.as_object_mut().unwrap().remove("worst_click").unwrap();
    // Exactly the same report across processes (the loopback test compares with `homog
    // offside`'s stdout byte for byte); within one process the last bit of H can differ.
    assert_json_close(&v, &cli, "report");
    // The worst click is the largest residual.
    let res: Vec<f64> = cli["calibration"]["clicks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["residual_px"].as_f64().unwrap())
        .collect();
    let w = usize::try_from(worst.as_u64().unwrap()).unwrap();
    assert!(res.iter().all(|r| *r <= res[w]));
    assert_eq!(v["verdicts"][0]["offside"], json!(true));
}

#[test]
fn solve_with_clicks_only_gives_the_calibration() {
    let mut s = state();
    let mut scene: Value = serde_json::from_slice(&fixture()).unwrap();
    for k in ["attacker", "defenders", "ball", "attacking"] {
        scene.as_object_mut().unwrap().remove(k);
    }
    let r = handle(
        &mut s,
        "POST",
        "/api/solve",
        "",
        scene.to_string().as_bytes(),
    );
    assert_eq!(r.status, 200);
    let v = r.body_json().unwrap();
    assert_eq!(v["verdicts"], json!([]));
    assert_eq!(v["calibration"]["num_clicks"], json!(9));
    assert_eq!(v["distances"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_scenes_are_one_line_errors() {
    let mut s = state();
    let solve = |s: &mut State, body: &str| handle(s, "POST", "/api/solve", "", body.as_bytes());
    assert_error(&solve(&mut s, "{\"clicks\": [1,"), 400, "malformed JSON");
    assert_error(&solve(&mut s, "[1, 2]"), 400, "JSON object");
    assert_error(
        &handle(&mut s, "POST", "/api/solve", "", &[0xff, 0xfe]),
        400,
        "UTF-8",
    );
    assert_error(
        &solve(
            &mut s,
            r#"{"clicks": [{"landmark": "centre_mrk", "px": [1, 2]}]}"#,
        ),
        400,
        "did you mean `centre_mark`",
    );
    assert_error(
        &solve(&mut s, r#"{"clicks": [], "atacking": "right"}"#),
        400,
        "attacking",
    );
    // Four landmarks on one touchline: valid input, no model (homog offside exits 1).
    let collinear = json!({"clicks": [
        {"landmark": "left_bottom_corner", "px": [10, 700]},
        {"landmark": "halfway_bottom", "px": [600, 690]},
        {"landmark": "right_bottom_corner", "px": [1200, 680]},
        {"pitch": [30.0, 0.0], "px": [300, 695]}]});
    let r = solve(&mut s, &collinear.to_string());
    assert_eq!(r.status, 422, "{}", String::from_utf8_lossy(&r.body));
}

#[test]
fn uploads_are_checked_and_served_back() {
    let mut s = state();
    let png = frame_png();
    let r = handle(&mut s, "POST", "/api/frame", "name=my%20frame.png", &png);
    assert_eq!(r.status, 200);
    let v = r.body_json().unwrap();
    assert_eq!(v["name"], json!("my frame.png"));
    assert_eq!(
        (v["width"].clone(), v["height"].clone()),
        (json!(1920), json!(1080))
    );
    let id = v["id"].as_str().unwrap().to_string();
    let back = handle(&mut s, "GET", &format!("/api/frame/{id}"), "", &[]);
    assert_eq!((back.status, back.content_type), (200, "image/png"));
    assert_eq!(back.body, png);
    // Not an image, a truncated PNG, an empty body.
    let up = |s: &mut State, b: &[u8]| handle(s, "POST", "/api/frame", "name=x.png", b);
    assert_error(&up(&mut s, b"hello"), 400, "not a PNG or JPEG");
    assert_error(&up(&mut s, &png[..png.len() / 2]), 400, "frame");
    assert_error(&up(&mut s, &[]), 400, "not a PNG or JPEG");
    // Over the upload limit (checked before anything is written or decoded).
    let mut big = png.clone();
    big.resize(MAX_UPLOAD_BYTES + 1, 0);
    assert_error(&up(&mut s, &big), 400, "upload limit");
    // At most MAX_FRAMES kept: the oldest are forgotten.
    for _ in 0..crate::serve::frames::MAX_FRAMES {
        assert_eq!(up(&mut s, &png).status, 200);
    }
    let first = handle(&mut s, "GET", &format!("/api/frame/{id}"), "", &[]);
    assert_eq!(first.status, 404);
    // Nothing of the uploads is left in the folder; it goes with the state.
    let dir = s.frames.dir().to_path_buf();
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    drop(s);
    assert!(!dir.exists());
}

#[test]
fn only_assets_and_uploaded_frames_are_served() {
    let mut s = state();
    assert_eq!(handle(&mut s, "GET", "/", "", &[]).status, 200);
    assert_eq!(
        handle(&mut s, "GET", "/app.js", "", &[]).content_type,
        "text/javascript; charset=utf-8"
    );
    for p in [
        "/../Cargo.toml",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/assets/web/index.html",
        "/api/frame/../../Cargo.toml",
        "/api/frame/1",
        "/api/frame/-1",
        "/app.js/../../main.rs",
    ] {
        assert_error(&handle(&mut s, "GET", p, "", &[]), 404, "not found");
    }
    assert_error(&handle(&mut s, "POST", "/", "", &[]), 405, "not allowed");
    assert_error(
        &handle(&mut s, "GET", "/api/solve", "", &[]),
        405,
        "not allowed",
    );
}

#[test]
fn pictures_are_the_overlay_and_the_birds_eye_view() {
    let mut s = state();
    let r = handle(&mut s, "POST", "/api/frame", "name=f.png", &frame_png());
    let id = r.body_json().unwrap()["id"].as_str().unwrap().to_string();
    let ov = handle(
        &mut s,
        "POST",
        "/api/overlay.png",
        &format!("frame={id}"),
        &fixture(),
    );
    assert_eq!((ov.status, ov.content_type), (200, "image/png"));
    let img = image::load_from_memory(&ov.body).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1920, 1080));
    // The same drawing as the core's Overlay on the same frame.
    let scene = read_scene(Path::new(FIXTURE)).unwrap();
    let solved = Solved::of(&scene).unwrap();
    let mut expected = RgbImage::from_pixel(1920, 1080, Rgb([90, 120, 90]));
    overlay_of(&scene, &solved, false)
        .unwrap()
        .draw(&mut expected)
        .unwrap();
    assert!(img == expected, "the overlay differs from Overlay::draw");
    let with_circle = handle(
        &mut s,
        "POST",
        "/api/overlay.png",
        &format!("frame={id}&circle=1"),
        &fixture(),
    );
    assert_ne!(with_circle.body, ov.body);
    let be = handle(&mut s, "POST", "/api/birds_eye.png", "", &fixture());
    assert_eq!(be.status, 200);
    let view = image::load_from_memory(&be.body).unwrap();
    assert_eq!((view.width(), view.height()), (920, 624));
    assert_error(
        &handle(&mut s, "POST", "/api/overlay.png", "", &fixture()),
        400,
        "missing \"frame\"",
    );
    assert_error(
        &handle(&mut s, "POST", "/api/overlay.png", "frame=77", &fixture()),
        400,
        "not found",
    );
}

#[test]
fn the_exported_scene_reads_back_to_the_same_verdict() {
    let mut s = state();
    let mut scene: Value = serde_json::from_slice(&fixture()).unwrap();
    scene["frame"] = json!("demo_frame.png");
    let r = handle(
        &mut s,
        "POST",
        "/api/scene",
        "",
        scene.to_string().as_bytes(),
    );
    assert_eq!((r.status, r.filename), (200, Some("scene.json")));
    let dir = std::env::temp_dir().join(format!("homog-serve-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.json");
    std::fs::write(&path, &r.body).unwrap();
    let back = read_scene(&path).unwrap();
    let report = Solved::of(&back).unwrap().report(&back).unwrap();
    let mut direct = solve(scene.to_string().as_bytes()).unwrap();
    direct.as_object_mut().unwrap().remove("worst_click");
    assert_json_close(&report, &direct, "report");
    assert_eq!(back.frame, Some(dir.join("demo_frame.png")));
    std::fs::remove_dir_all(&dir).unwrap();
    assert_error(
        &handle(&mut s, "POST", "/api/scene", "", b"{}"),
        400,
        "clicks",
    );
}

#[test]
fn query_strings_are_decoded() {
    assert_eq!(
        query_pairs("a=1&name=my+fr%61me.png&bad=%zz&&x"),
        vec![
            ("a".into(), "1".into()),
            ("name".into(), "my frame.png".into()),
            ("bad".into(), "%zz".into()),
            ("x".into(), String::new()),
        ]
    );
}

#[test]
fn the_demo_scene_is_the_fixture() {
    let demo: Value = serde_json::from_str(DEMO_SCENE).unwrap();
    let fixture: Value = serde_json::from_slice(&fixture()).unwrap();
    assert_eq!(
        demo, fixture,
        "assets/web/demo_scene.json is a copy of tests/data/pitch/scene.json"
    );
}
