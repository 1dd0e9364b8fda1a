//! `homog offside --draw / --birds-eye / --snap` as real processes, on a synthetic broadcast
//! frame rendered by homog-core (the scene's clicks are its camera's exact landmark images,
//! nudged by up to a pixel).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::PathBuf;
use std::process::{Command, Output};

use homog_core::pitch::render::{render_broadcast_frame, RenderOptions};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::Pitch;
use homog_core::Point2;
use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_homog");

fn homog(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// A frame, its camera and a scene file on it (with or without the "frame" key).
fn scene(test: &str, with_frame: bool) -> (PathBuf, BroadcastCamera) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("homog-cli-offside-pictures")
        .join(test);
    std::fs::create_dir_all(&dir).unwrap();
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [60.0, -40.0, 22.0],
        Point2::new(84.0, 32.0),
        40.0,
        1280,
        720,
    )
    .unwrap();
    let frame = render_broadcast_frame(
        &pitch,
        &cam.h,
        1280,
        720,
        &[],
        None,
        &RenderOptions::default(),
    )
    .unwrap();
    frame.save(dir.join("frame.png")).unwrap();
    let nudge = [
        (0.6, -0.4),
        (-0.7, 0.5),
        (0.3, 0.8),
        (-0.5, -0.6),
        (0.4, 0.2),
        (-0.2, 0.7),
    ];
    let clicks: Vec<Value> = cam
        .visible_landmarks(&pitch, 20.0)
        .iter()
        .zip(nudge.iter().cycle())
        .map(|((l, q), (dx, dy))| json!({"landmark": l.name, "px": [q.x + dx, q.y + dy]}))
        .collect();
    let px = |x: f64, y: f64| {
        let q = cam.project(Point2::new(x, y)).unwrap();
        json!([q.x, q.y])
    };
    let mut s = json!({
        "clicks": clicks,
        "attacking": "right",
        "attacker": px(90.0, 30.0),
        "defenders": [px(103.0, 34.0), px(88.6, 40.0)],
        "ball": px(70.0, 30.0),
    });
    if with_frame {
        s["frame"] = json!("frame.png");
    }
    let p = dir.join("scene.json");
    std::fs::write(&p, serde_json::to_string(&s).unwrap()).unwrap();
    (p, cam)
}

#[test]
fn offside_draw_writes_the_frame_size_and_birds_eye_the_diagram() {
    let (scene_path, cam) = scene("draw", true);
    let dir = scene_path.parent().unwrap();
    let (draw, top) = (dir.join("overlay.png"), dir.join("top.jpg"));
    let o = homog(&[
        "offside",
        scene_path.to_str().unwrap(),
        "--draw",
        draw.to_str().unwrap(),
        "--birds-eye",
        top.to_str().unwrap(),
        "--free-kick-circle",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["verdicts"][0]["offside"], json!(true));
    let img = image::open(&draw).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (cam.width_px, cam.height_px));
    // The offside line (x = 88.6 m) is drawn in red at the image of a point on it.
    let q = cam.h.map(Point2::new(88.6, 10.0));
    let p = img.get_pixel(q.x.round() as u32, q.y.round() as u32).0;
    assert!(p[0] > 200 && p[1] < 90 && p[2] < 90, "{p:?}");
    assert_eq!(
        image::open(&top).unwrap().into_rgb8().dimensions(),
        (920, 624)
    );
}

#[test]
fn offside_snap_reports_the_line_fit() {
    let (scene_path, _) = scene("snap", true);
    let o = homog(&["offside", scene_path.to_str().unwrap(), "--snap"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let snap = &j["snap"];
    let (before, after) = (
        snap["before_rms_px"].as_f64().unwrap(),
        snap["after_rms_px"].as_f64().unwrap(),
    );
    assert!(after < before && after < 0.5, "{snap}");
    assert!(snap["points"].as_u64().unwrap() > 50);
    assert_eq!(j["calibration"]["uncertainty"], json!("first_order"));
}

#[test]
fn offside_pictures_refuse_without_a_frame_or_lines() {
    let (scene_path, _) = scene("no_frame", false);
    let dir = scene_path.parent().unwrap();
    let out = dir.join("overlay.png");
    for flags in [vec!["--draw", out.to_str().unwrap()], vec!["--snap"]] {
        let mut args = vec!["offside", scene_path.to_str().unwrap()];
        args.extend(flags);
        let o = homog(&args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("need the scene's \"frame\""),
            "{}",
            stderr(&o)
        );
        assert!(o.stdout.is_empty());
    }
    // The bird's-eye view needs no frame: a plain diagram.
    let top = dir.join("top.png");
    let o = homog(&[
        "offside",
        scene_path.to_str().unwrap(),
        "--birds-eye",
        top.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        image::open(&top).unwrap().into_rgb8().dimensions(),
        (920, 624)
    );
    // A frame without painted lines: the snap finds none (valid input, no model: exit 1).
    let (with_frame, _) = scene("blank", true);
    image::RgbImage::from_pixel(1280, 720, image::Rgb([60, 130, 55]))
        .save(with_frame.parent().unwrap().join("frame.png"))
        .unwrap();
    let o = homog(&["offside", with_frame.to_str().unwrap(), "--snap"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("line snap"), "{}", stderr(&o));
    // A truncated frame is a bad input (exit 2) naming the file.
    let bytes = std::fs::read(with_frame.parent().unwrap().join("frame.png")).unwrap();
    std::fs::write(
        with_frame.parent().unwrap().join("frame.png"),
        &bytes[..bytes.len() / 3],
    )
    .unwrap();
    let o = homog(&[
        "offside",
        with_frame.to_str().unwrap(),
        "--draw",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("frame.png"), "{}", stderr(&o));
}

#[test]
fn demo_tira_teima_section_reports_and_writes_its_pictures() {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("homog-cli-demo-tmpdir");
    std::fs::create_dir_all(&tmp).unwrap();
    let o = Command::new(BIN)
        .arg("demo")
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for s in [
        "Tira-teima",
        "true margin +0.300 m",
        "4 landmarks:",
        "visible landmarks:",
        "line snap",
    ] {
        assert!(out.contains(s), "{s:?} missing from:\n{out}");
    }
    let dir = tmp.join("homog-demo");
    let overlay = image::open(dir.join("homog_demo_offside.png"))
        .unwrap()
        .into_rgb8();
    assert_eq!(overlay.dimensions(), (1920, 1080));
    assert!(dir.join("homog_demo_birds_eye.png").is_file());
    // The scene it writes runs as it says.
    let scene = dir.join("scene.json");
    let o = homog(&["offside", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["verdicts"][0]["offside"], json!(true));
}
