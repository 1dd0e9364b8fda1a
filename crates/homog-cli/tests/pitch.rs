//! `homog pitch landmarks`, `homog offside` and `homog distance` as real processes, on the
//! scene in `tests/data/pitch/scene.json` (made by `tests/data/pitch/generate.py`) and edited
//! copies of it.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_homog");
const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/pitch/scene.json"
);

fn homog(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn json_out(o: &Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn scene() -> Value {
    serde_json::from_str(&std::fs::read_to_string(SCENE).unwrap()).unwrap()
}

/// Write `value` as a scene file in this test's scratch directory.
fn write_scene(test: &str, value: &Value) -> String {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("homog-cli-pitch");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(format!("{test}.json"));
    std::fs::write(&p, serde_json::to_string(value).unwrap()).unwrap();
    p.display().to_string()
}

/// Exit code `code`, nothing on stdout, one `homog: error:` line containing every `expected`.
fn assert_error(o: &Output, code: i32, expected: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert!(o.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("homog: error: "), "{err}");
    for e in expected {
        assert!(err.contains(e), "expected {e:?} in: {err}");
    }
}

#[test]
fn offside_pitch_landmarks_text_and_json() {
    let o = homog(&["pitch", "landmarks"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 35);
    assert!(text
        .lines()
        .any(|l| l.split_whitespace().collect::<Vec<_>>() == ["centre_mark", "52.500", "34.000"]));
    let j = json_out(&homog(&[
        "pitch",
        "landmarks",
        "--preset",
        "seed000",
        "--format",
        "json",
    ]));
    assert_eq!(j["pitch"]["length"], 110.0);
    let pm = j["landmarks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == "right_penalty_mark")
        .unwrap()
        .clone();
    assert_eq!(
        (pm["x"].as_f64(), pm["y"].as_f64()),
        (Some(99.0), Some(37.5))
    );
    assert_error(
        &homog(&["pitch", "landmarks", "--length", "130", "--width", "70"]),
        2,
        &["pitch length", "Laws of the Game"],
    );
    assert_error(
        &homog(&["pitch", "landmarks", "--preset", "seed00"]),
        2,
        &["did you mean `seed000`"],
    );
}

#[test]
fn offside_verdict_margin_and_distances_from_the_scene() {
    let j = json_out(&homog(&["offside", SCENE]));
    let cal = &j["calibration"];
    assert_eq!(cal["method"], "least_squares");
    assert_eq!(cal["uncertainty"], "first_order");
    assert_eq!(cal["clicks"].as_array().unwrap().len(), 9);
    assert!(cal["clicks"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["residual_px"].as_f64().unwrap() < 0.5));
    let v = &j["verdicts"][0];
    // Attacker at x = 90, defenders at 102 (goalkeeper) and 88.6: offside by 1.4 m.
    assert_eq!(v["offside"], true);
    let m = v["margin"]["value"].as_f64().unwrap();
    assert!((m - 1.4).abs() < 0.1, "{m}");
    let ci = v["margin"]["ci95"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() > 0.0 && ci[1].as_f64().unwrap() > m);
    assert_eq!(v["too_close_to_call"], false);
    assert_eq!(v["defining_defender"], 1);
    assert_eq!(v["defined_by"], "defender 1");
    assert!((v["line_x"].as_f64().unwrap() - 88.6).abs() < 0.1);
    let d = &j["distances"][0];
    assert!((d["value"].as_f64().unwrap() - 11.0).abs() < 0.1);
    let dj = json_out(&homog(&["distance", SCENE]));
    assert_eq!(dj["distances"], j["distances"]);
    assert!((dj["distances"][1]["value"].as_f64().unwrap() - 5.5).abs() < 0.1);
}

#[test]
fn offside_four_clicks_are_exact_and_sampled() {
    let mut s = scene();
    s["clicks"] = json!(s["clicks"].as_array().unwrap()[..4].to_vec());
    s["clicks"][2] = s["clicks"].as_array().unwrap()[3].clone();
    s["clicks"][3] = scene()["clicks"][5].clone();
    let j = json_out(&homog(&["offside", &write_scene("four", &s)]));
    assert_eq!(j["calibration"]["method"], "exact");
    assert_eq!(j["calibration"]["uncertainty"], "sampled");
    assert_eq!(j["verdicts"][0]["margin"]["method"], "sampled");
}

#[test]
fn offside_typo_in_a_landmark_name_suggests_the_nearest() {
    let mut s = scene();
    s["clicks"][1]["landmark"] = json!("centre_mrk");
    let path = write_scene("typo", &s);
    assert_error(
        &homog(&["offside", &path]),
        2,
        &[
            &path,
            "clicks[1]",
            "unknown landmark `centre_mrk` (did you mean `centre_mark`?)",
        ],
    );
}

#[test]
fn offside_bad_scene_files_get_clear_errors() {
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, Vec<&str>)> = vec![
        (
            "noclicks",
            Box::new(|s: &mut Value| {
                s.as_object_mut().unwrap().remove("clicks");
            }),
            vec!["missing key \"clicks\""],
        ),
        (
            "rigth",
            Box::new(|s: &mut Value| s["attacking"] = json!("rigth")),
            vec![
                "\"attacking\"",
                "unknown attacking direction `rigth`",
                "did you mean `right`",
            ],
        ),
        (
            "nodir",
            Box::new(|s: &mut Value| {
                s.as_object_mut().unwrap().remove("attacking");
            }),
            vec!["missing key \"attacking\""],
        ),
        (
            "sigma",
            Box::new(|s: &mut Value| s["sigma_px"] = json!(0)),
            vec!["sigma_px", "positive"],
        ),
        (
            "px",
            Box::new(|s: &mut Value| s["clicks"][0]["px"] = json!([1.0])),
            vec!["clicks[0].px", "two finite numbers"],
        ),
        (
            "both",
            Box::new(|s: &mut Value| s["clicks"][0]["pitch"] = json!([1.0, 2.0])),
            vec!["clicks[0]", "exactly one"],
        ),
        (
            "key",
            Box::new(|s: &mut Value| s["defenderz"] = json!([])),
            vec!["unknown key \"defenderz\"", "did you mean \"defenders\""],
        ),
        (
            "three",
            Box::new(|s: &mut Value| {
                s["clicks"] = json!(s["clicks"].as_array().unwrap()[..3].to_vec());
            }),
            vec!["too few points"],
        ),
    ];
    for (name, edit, expected) in cases {
        let mut s = scene();
        edit(&mut s);
        let path = write_scene(name, &s);
        assert_error(&homog(&["offside", &path]), 2, &expected);
    }
    // Non-finite numbers: JSON has no NaN, and out-of-range numbers are malformed JSON.
    let text = std::fs::read_to_string(SCENE).unwrap().replacen(
        "\"sigma_px\": 1.0",
        "\"sigma_px\": 1e999",
        1,
    );
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("homog-cli-pitch");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("inf.json");
    std::fs::write(&p, text).unwrap();
    let o = homog(&["offside", p.to_str().unwrap()]);
    assert_error(&o, 2, &["inf.json"]);
    assert_error(
        &homog(&["offside", "/nonexistent/scene.json"]),
        2,
        &["cannot read"],
    );
}

#[test]
fn offside_collinear_landmarks_exit_1_naming_the_line() {
    let mut s = scene();
    let pick = |n: &str| {
        s["clicks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["landmark"] == n)
            .unwrap()
            .clone()
    };
    let clicks = json!([
        pick("halfway_bottom"),
        pick("centre_mark"),
        pick("centre_circle_top"),
        pick("right_penalty_mark")
    ]);
    s["clicks"] = clicks;
    let path = write_scene("collinear", &s);
    assert_error(
        &homog(&["offside", &path]),
        1,
        &["general position", "halfway line"],
    );
}

#[test]
fn offside_help_documents_the_scene_file() {
    for sub in ["offside", "distance"] {
        let o = homog(&[sub, "--help"]);
        let h = String::from_utf8(o.stdout).unwrap();
        assert!(
            h.contains("Example") && h.contains("\"clicks\"") && h.contains("sigma_px"),
            "{h}"
        );
    }
}
