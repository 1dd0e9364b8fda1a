//! Integration tests of the `homog` binary: real processes on the fixtures in
//! `tests/data/cli/` (made by `tests/data/cli/generate.py`), checking stdout, stderr and the
//! exit code.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_homog");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/cli/");
/// The truth H of matches.txt / matches.csv / matches.json / savetxt.txt.
const TRUTH: [[f64; 3]; 3] = [[1.1, 0.05, 12.0], [-0.03, 0.95, 7.0], [2e-4, 1e-4, 1.0]];

fn data(name: &str) -> String {
    format!("{DATA}{name}")
}

fn homog(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn homog_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

/// A scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("homog-cli")
        .join(test);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn matrix(v: &Value) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| v[r][c].as_f64().unwrap()))
}

fn map(h: &[[f64; 3]; 3], x: f64, y: f64) -> (f64, f64) {
    let w = h[2][0] * x + h[2][1] * y + h[2][2];
    (
        (h[0][0] * x + h[0][1] * y + h[0][2]) / w,
        (h[1][0] * x + h[1][1] * y + h[1][2]) / w,
    )
}

/// Max distance between two maps over the 640×480 image.
fn map_distance(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let mut worst: f64 = 0.0;
    for &(x, y) in &[
        (0.0, 0.0),
        (640.0, 0.0),
        (640.0, 480.0),
        (0.0, 480.0),
        (320.0, 240.0),
    ] {
        let (p, q) = (map(a, x, y), map(b, x, y));
        worst = worst.max((p.0 - q.0).hypot(p.1 - q.1));
    }
    worst
}

/// Exit code `code`, nothing on stdout, exactly one `homog: error: …` line on stderr that
/// contains `expected`.
fn assert_error(o: &Output, code: i32, expected: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert!(o.stdout.is_empty(), "stdout: {}", stdout(o));
    assert_eq!(err.lines().count(), 1, "stderr: {err}");
    assert!(err.starts_with("homog: error: "), "stderr: {err}");
    assert!(err.contains(expected), "expected {expected:?} in: {err}");
}

// ---------------------------------------------------------------- solve

#[test]
fn solve_default_is_lo_ransac_json_with_every_field() {
    let o = homog(&["solve", &data("matches.txt")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(o.stderr.is_empty());
    let v = json(&o);
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    for k in [
        "H",
        "normalization",
        "method",
        "num_points",
        "inliers",
        "num_inliers",
        "iterations",
        "sample_draws",
        "score",
        "lo_runs",
        "rms",
        "stop_reason",
        "degeneracy",
    ] {
        assert!(keys.contains(&k), "missing {k} in {keys:?}");
    }
    assert_eq!(v["method"], "lo-ransac");
    assert_eq!(v["normalization"], "h33");
    assert_eq!(v["num_points"], 60);
    assert_eq!(v["num_inliers"], 50);
    let inliers: Vec<bool> = v["inliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_bool().unwrap())
        .collect();
    for (i, b) in inliers.iter().enumerate() {
        assert_eq!(*b, i % 6 != 5, "inlier mask at {i}");
    }
    assert_eq!(matrix(&v["H"])[2][2], 1.0);
    assert!(map_distance(&matrix(&v["H"]), &TRUTH) < 1.0);
    let d = v["degeneracy"].as_object().unwrap();
    for k in ["off_line_inliers", "conditioning", "singular_gap", "spread"] {
        assert!(d.contains_key(k), "degeneracy.{k}");
    }
    assert!(v["stop_reason"].is_string());
}

#[test]
fn solve_csv_with_named_columns_and_quality_as_text() {
    let o = homog(&[
        "solve",
        "--columns",
        "x1,y1,x2,y2",
        "--quality-column",
        "quality",
        "--format",
        "text",
        &data("matches.csv"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows: Vec<Vec<f64>> = stdout(&o)
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.len() == 3));
    let h: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| rows[r][c]));
    assert!(map_distance(&h, &TRUTH) < 1.0);
}

#[test]
fn solve_with_a_quality_column_stops_on_the_best_ranked_matches() {
    // Real SIFT matches (homogr boat, ratio test < 0.95, 16 % inliers) with quality = 1 − ratio:
    // PROSAC's own stop ends the search after far fewer samples than the uniform search
    // needs, on the same model.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/homogr_sift/boat_matches.csv"
    );
    let mut csv = String::from("x1,y1,x2,y2,q\n");
    for line in std::fs::read_to_string(path).unwrap().lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        writeln!(csv, "{},{},{},{},{}", f[0], f[1], f[2], f[3], 1.0 - f[4]).unwrap();
    }
    let cols = ["solve", "--columns", "x1,y1,x2,y2", "--format", "json"];
    let with_q = [&cols[..], &["--quality-column", "q"]].concat();
    let (a, b) = (
        homog_stdin(&with_q, csv.as_bytes()),
        homog_stdin(&cols, csv.as_bytes()),
    );
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert_eq!(b.status.code(), Some(0), "{}", stderr(&b));
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["stop_reason"], "converged");
    let draws = |v: &Value| v["sample_draws"].as_u64().unwrap();
    assert!(draws(&a) * 10 < draws(&b), "{} vs {}", draws(&a), draws(&b));
    assert!(map_distance(&matrix(&a["H"]), &matrix(&b["H"])) < 2.0);
    let inliers = |v: &Value| v["num_inliers"].as_i64().unwrap();
    assert!(
        (inliers(&a) - inliers(&b)).abs() <= 10,
        "{} vs {}",
        inliers(&a),
        inliers(&b)
    );
}

#[test]
fn solve_json_input_and_index_columns() {
    let a = json(&homog(&[
        "solve",
        "--method",
        "msac",
        &data("matches.json"),
    ]));
    assert_eq!(a["num_inliers"], 50);
    assert_eq!(a["method"], "msac");
    // the same data from the CSV, picking columns by 0-based index
    let b = json(&homog(&[
        "solve",
        "--method",
        "msac",
        "--columns",
        "1,2,3,4",
        &data("matches.csv"),
    ]));
    assert_eq!(a["inliers"], b["inliers"]);
}

#[test]
fn solve_numpy_savetxt_input_as_csv() {
    let o = homog(&[
        "solve",
        "--format",
        "csv",
        "--seed",
        "3",
        &data("savetxt.txt"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 3);
    assert!(out.lines().all(|l| l.split(',').count() == 3), "{out}");
}

#[test]
fn solve_reads_stdin() {
    let text = std::fs::read(data("matches.txt")).unwrap();
    let a = homog_stdin(&["solve", "-"], &text);
    let b = homog_stdin(&["solve"], &text);
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(json(&a)["num_inliers"], 50);
}

#[test]
fn solve_same_seed_same_output() {
    let a = homog(&["solve", "--seed", "11", &data("matches.txt")]);
    let b = homog(&["solve", "--seed", "11", &data("matches.txt")]);
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn solve_gauss_jordan_keeps_the_seed_scale() {
    let v = json(&homog(&[
        "solve",
        "--method",
        "gauss-jordan",
        &data("seed000.txt"),
    ]));
    assert_eq!(v["method"], "gauss-jordan");
    assert_eq!(v["normalization"], "none");
    let h = matrix(&v["H"]);
    assert!((h[0][0] - 9.349207674238633).abs() < 1e-8, "{h:?}");
    let s: Vec<f64> = v["scales"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (s[0] - 0.448).abs() < 1e-3 && (s[1] - 0.670).abs() < 1e-3 && (s[2] - 0.643).abs() < 1e-3,
        "{s:?}"
    );
    // --normalize rescales it
    let v = json(&homog(&[
        "solve",
        "--method",
        "gauss-jordan",
        "--normalize",
        "h33",
        &data("seed000.txt"),
    ]));
    assert_eq!(v["normalization"], "h33");
    assert_eq!(matrix(&v["H"])[2][2], 1.0);
}

#[test]
fn solve_exact_and_unit_normalisation() {
    let v = json(&homog(&[
        "solve",
        "--method",
        "exact",
        &data("seed000.txt"),
    ]));
    assert_eq!(v["method"], "exact");
    let h = matrix(&v["H"]);
    let (u, w) = map(&h, 93.5, 21.0);
    assert!((u + 119.0).abs() < 1e-9 && (w + 90.0).abs() < 1e-9);
    let v = json(&homog(&[
        "solve",
        "--method",
        "exact",
        "--normalize",
        "unit",
        &data("seed000.txt"),
    ]));
    assert_eq!(v["normalization"], "unit");
    let n: f64 = matrix(&v["H"]).iter().flatten().map(|x| x * x).sum();
    assert!((n - 1.0).abs() < 1e-12);
}

#[test]
fn solve_dlt_refine_reports_rms_and_covariance() {
    let v = json(&homog(&[
        "solve",
        "--method",
        "dlt",
        "--refine",
        &data("matches.txt"),
    ]));
    assert_eq!(v["method"], "dlt");
    assert!(v["rms"].as_f64().unwrap() > 0.0);
    let c = v["covariance"].as_array().unwrap();
    assert_eq!(c.len(), 9);
    assert!(c.iter().all(|r| r.as_array().unwrap().len() == 9));
    assert!(v.get("inliers").is_none());
    // without --refine: no rms, no covariance
    let v = json(&homog(&["solve", "--method", "dlt", &data("matches.txt")]));
    assert!(v.get("rms").is_none() && v.get("covariance").is_none());
}

#[test]
fn solve_no_refine_and_robust_flags_are_accepted() {
    let o = homog(&[
        "solve",
        "--method",
        "ransac",
        "--threshold",
        "2.5",
        "--confidence",
        "0.99",
        "--max-iterations",
        "500",
        "--min-iterations",
        "10",
        "--max-sample-draws",
        "5000",
        "--seed",
        "5",
        "--no-refine",
        &data("matches.txt"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["method"], "ransac");
    assert!(v["iterations"].as_u64().unwrap() >= 10);
}

#[test]
fn solve_help_lists_every_robust_flag() {
    let o = homog(&["solve", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = stdout(&o);
    for field in homog_core::RobustOptions::FIELD_NAMES {
        let flag = if field == "quality" {
            "--quality-column".to_string()
        } else {
            format!("--{}", field.replace('_', "-"))
        };
        assert!(help.contains(&flag), "{flag} missing from solve --help");
    }
    for extra in [
        "--no-refine",
        "--normalize",
        "--format",
        "--columns",
        "Examples:",
    ] {
        assert!(help.contains(extra), "{extra} missing from solve --help");
    }
    for m in homog_core::RobustMethod::ALL {
        assert!(help.contains(m.as_str()), "method {m} missing");
    }
    assert!(help.contains("gauss-jordan") && help.contains("exact") && help.contains("dlt"));
}

#[test]
fn every_subcommand_has_examples_in_its_help() {
    for sub in [
        "solve", "project", "invert", "compose", "warp", "batch", "demo",
    ] {
        let o = homog(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0), "{sub}");
        assert!(
            stdout(&o).contains("Example"),
            "{sub} --help has no examples"
        );
    }
}

#[test]
fn version() {
    let o = homog(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        stdout(&o).trim(),
        format!("homog {}", env!("CARGO_PKG_VERSION"))
    );
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_row_length_names_file_and_line() {
    let o = homog(&["solve", &data("short_row.txt")]);
    assert_error(&o, 2, "short_row.txt:17: expected 4 numbers, found 3");
    let o = homog_stdin(&["solve"], b"# from a pipe\n1 2 3 4\n1 2 3\n");
    assert_error(
        &o,
        2,
        "homog: error: <stdin>:3: expected 4 numbers, found 3",
    );
}

#[test]
fn nan_value_names_its_line() {
    assert_error(
        &homog(&["solve", &data("nan.txt")]),
        2,
        "nan.txt:10: column \"x2\": non-finite value \"nan\"",
    );
}

#[test]
fn inf_value_names_its_line() {
    assert_error(
        &homog(&["solve", &data("inf.txt")]),
        2,
        "inf.txt:12: column \"y1\": non-finite value \"inf\"",
    );
}

#[test]
fn fewer_than_four_points() {
    assert_error(
        &homog(&["solve", &data("three_points.txt")]),
        2,
        "too few points: need at least 4, got 3",
    );
}

#[test]
fn json_length_mismatch() {
    assert_error(
        &homog(&["solve", &data("mismatch.json")]),
        2,
        "mismatch.json: length mismatch",
    );
}

#[test]
fn malformed_json() {
    assert_error(
        &homog(&["solve", &data("malformed.json")]),
        2,
        "malformed.json:2: malformed JSON",
    );
}

#[test]
fn malformed_csv() {
    assert_error(
        &homog(&["solve", &data("malformed.csv")]),
        2,
        "malformed.csv:3: column \"x2\": \"abc\" is not a number",
    );
}

#[test]
fn unreadable_file() {
    // Permissions do not stop root, so: a file that is not text, and a directory.
    let dir = scratch("unreadable_file");
    let bin = dir.join("binary.dat");
    std::fs::write(&bin, [0x89, b'P', b'N', b'G', 0xff, 0xfe, b'\n']).unwrap();
    assert_error(
        &homog(&["solve", bin.to_str().unwrap()]),
        2,
        "binary.dat:1: stream did not contain valid UTF-8",
    );
    assert_error(
        &homog(&["solve", dir.to_str().unwrap()]),
        2,
        "is a directory",
    );
}

#[test]
fn missing_file() {
    assert_error(
        &homog(&["solve", &data("no_such_file.txt")]),
        2,
        "no_such_file.txt: No such file or directory",
    );
}

#[test]
fn bad_h_file() {
    let o = homog(&[
        "project",
        "--homography",
        &data("bad_h.json"),
        &data("points.txt"),
    ]);
    assert_error(&o, 2, "bad_h.json: not an H file");
}

#[test]
fn singular_h() {
    let o = homog(&["invert", &data("singular_h.txt")]);
    assert_error(
        &o,
        2,
        "singular_h.txt: not a valid homography: the homography matrix is singular",
    );
}

#[test]
fn collinear_points_have_no_model_exit_1() {
    let o = homog(&["solve", &data("collinear.txt")]);
    assert_error(
        &o,
        1,
        "homog: error: degenerate configuration: all 200 source points are collinear",
    );
}

#[test]
fn usage_errors_are_one_line_exit_2() {
    assert_error(
        &homog(&["solve", "--bogus"]),
        2,
        "unexpected argument '--bogus'",
    );
    assert_error(&homog(&["solve", "--method", "nope"]), 2, "possible values");
    assert_error(
        &homog(&[
            "solve",
            "--method",
            "dlt",
            "--threshold",
            "2",
            &data("matches.txt"),
        ]),
        2,
        "--threshold only applies to the robust methods",
    );
    assert_error(
        &homog(&["solve", "--threshold", "-1", &data("matches.txt")]),
        2,
        "--threshold: must be positive",
    );
    assert_error(
        &homog(&["solve", "--method", "exact", &data("matches.txt")]),
        2,
        "takes exactly 4 correspondences, got 60",
    );
    assert_error(
        &homog(&["solve", "--columns", "x1,y1,zz,y2", &data("matches.txt")]),
        2,
        "no column named \"zz\"",
    );
}

// ---------------------------------------------------------------- project, invert, compose

#[test]
fn project_text_json_csv_and_inverse() {
    let h = data("H_truth.json");
    let o = homog(&["project", "--homography", &h, &data("points.txt")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lines: Vec<(f64, f64)> = stdout(&o)
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0], (12.0, 7.0));
    let expect = map(&TRUTH, 320.0, 240.0);
    assert!((lines[2].0 - expect.0).abs() < 1e-9 && (lines[2].1 - expect.1).abs() < 1e-9);

    let v = json(&homog(&[
        "project",
        "-H",
        &h,
        "--format",
        "json",
        &data("points.txt"),
    ]));
    assert_eq!(v["points"].as_array().unwrap().len(), 3);
    let o = homog(&[
        "project",
        "-H",
        &data("H_truth.txt"),
        "--format",
        "csv",
        &data("points.txt"),
    ]);
    assert!(stdout(&o).starts_with("u,v\n12.0,7.0\n"), "{}", stdout(&o));

    // --inverse undoes the forward map
    let fwd = stdout(&homog(&["project", "-H", &h, &data("points.txt")]));
    let back = homog_stdin(&["project", "-H", &h, "--inverse"], fwd.as_bytes());
    let p: Vec<f64> = stdout(&back)
        .lines()
        .nth(1)
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(
        (p[0] - 100.0).abs() < 1e-9 && (p[1] - 50.0).abs() < 1e-9,
        "{p:?}"
    );
}

#[test]
fn project_point_at_infinity_names_its_line() {
    let o = homog(&[
        "project",
        "-H",
        &data("H_horizon.json"),
        &data("horizon_points.txt"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1);
    assert!(
        err.contains("horizon_points.txt:3: point (100, 7) maps to infinity"),
        "{err}"
    );
}

#[test]
fn pipeline_solve_into_project() {
    let mut solve = Command::new(BIN)
        .args(["solve", &data("matches.txt")])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let project = Command::new(BIN)
        .args(["project", "--homography", "-", &data("points.txt")])
        .stdin(solve.stdout.take().unwrap())
        .output()
        .unwrap();
    assert!(solve.wait().unwrap().success());
    assert_eq!(project.status.code(), Some(0), "{}", stderr(&project));
    let first: Vec<f64> = stdout(&project)
        .lines()
        .next()
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(
        (first[0] - 12.0).abs() < 0.5 && (first[1] - 7.0).abs() < 0.5,
        "{first:?}"
    );
}

#[test]
fn invert_and_compose() {
    let dir = scratch("invert_and_compose");
    let inv = homog(&["invert", &data("H_truth.json")]);
    assert_eq!(inv.status.code(), Some(0), "{}", stderr(&inv));
    let inv_path = dir.join("inv.json");
    std::fs::write(&inv_path, &inv.stdout).unwrap();
    // H ∘ H⁻¹ = identity
    let id = json(&homog(&[
        "compose",
        &data("H_truth.json"),
        inv_path.to_str().unwrap(),
    ]));
    let m = matrix(&id["H"]);
    for (r, row) in m.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12, "{m:?}");
        }
    }
    // compose A B = A·B (apply B first): a shift after a scaling
    std::fs::write(dir.join("a.txt"), "1 0 1\n0 1 0\n0 0 1\n").unwrap();
    std::fs::write(
        dir.join("b.json"),
        "{\"H\": [[2, 0, 0], [0, 2, 0], [0, 0, 1]]}",
    )
    .unwrap();
    let o = homog(&[
        "compose",
        dir.join("a.txt").to_str().unwrap(),
        dir.join("b.json").to_str().unwrap(),
        "--format",
        "text",
    ]);
    assert_eq!(stdout(&o), "2.0 0.0 1.0\n0.0 2.0 0.0\n0.0 0.0 1.0\n");
}

// ---------------------------------------------------------------- warp

#[test]
fn warp_small_png() {
    let dir = scratch("warp_small_png");
    let input = dir.join("in.png");
    let img = image::RgbImage::from_fn(8, 6, |x, y| {
        image::Rgb([(x * 30) as u8, (y * 40) as u8, 200])
    });
    img.save(&input).unwrap();
    let h = dir.join("shift.txt");
    std::fs::write(&h, "1 0 2\n0 1 1\n0 0 1\n").unwrap();
    let output = dir.join("out.png");
    let o = homog(&[
        "warp",
        "--homography",
        h.to_str().unwrap(),
        input.to_str().unwrap(),
        output.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = image::open(&output).unwrap().into_rgb8();
    assert_eq!(out.dimensions(), (8, 6));
    assert_eq!(out.get_pixel(5, 4).0, [90, 120, 200]); // input (3, 3)
    assert_eq!(out.get_pixel(0, 0).0, [0, 0, 0]); // no pre-image
                                                  // --size, and another format
    let bmp = dir.join("out.bmp");
    let o = homog(&[
        "warp",
        "-H",
        h.to_str().unwrap(),
        "--size",
        "4x3",
        input.to_str().unwrap(),
        bmp.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(image::open(&bmp).unwrap().into_rgb8().dimensions(), (4, 3));
}

#[test]
fn warp_bad_images_are_clear_errors() {
    let dir = scratch("warp_bad_images");
    let h = data("H_truth.json");
    let out = dir.join("out.png");
    let o = homog(&[
        "warp",
        "-H",
        &h,
        &data("matches.txt"),
        out.to_str().unwrap(),
    ]);
    assert_error(&o, 2, "matches.txt: ");
    let fake = dir.join("fake.png");
    std::fs::write(&fake, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    assert_error(
        &homog(&[
            "warp",
            "-H",
            &h,
            fake.to_str().unwrap(),
            out.to_str().unwrap(),
        ]),
        2,
        "fake.png: ",
    );
    // a PNG header claiming 60000 × 60000 pixels
    let mut header = b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR".to_vec();
    let ihdr = [
        &60000u32.to_be_bytes()[..],
        &60000u32.to_be_bytes()[..],
        &[8, 2, 0, 0, 0],
    ]
    .concat();
    header.extend_from_slice(&ihdr);
    let crc = crc32(&[&b"IHDR"[..], &ihdr].concat());
    header.extend_from_slice(&crc.to_be_bytes());
    // an empty IDAT chunk, so that the decoder gets as far as the image data
    header.extend_from_slice(b"\x00\x00\x00\x00IDAT");
    header.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    let huge = dir.join("huge.png");
    std::fs::write(&huge, &header).unwrap();
    assert_error(
        &homog(&[
            "warp",
            "-H",
            &h,
            huge.to_str().unwrap(),
            out.to_str().unwrap(),
        ]),
        2,
        "limit",
    );
    let small = dir.join("small.png");
    image::RgbImage::new(2, 2).save(&small).unwrap();
    assert_error(
        &homog(&[
            "warp",
            "-H",
            &h,
            "--size",
            "20000x20000",
            small.to_str().unwrap(),
            out.to_str().unwrap(),
        ]),
        2,
        "more than the limit",
    );
    assert_error(
        &homog(&[
            "warp",
            "-H",
            &h,
            small.to_str().unwrap(),
            dir.join("out.xyz").to_str().unwrap(),
        ]),
        2,
        "unknown image format",
    );
}

/// CRC-32 (PNG chunks), bitwise.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

// ---------------------------------------------------------------- batch

#[test]
fn batch_three_lines_one_malformed() {
    let o = homog(&["batch", "--quiet", &data("batch.jsonl")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "--quiet: {}", stderr(&o));
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0]["line"], 1);
    assert_eq!(lines[0]["id"], "a");
    assert_eq!(lines[0]["method"], "msac");
    assert_eq!(lines[0]["num_inliers"], 50);
    assert_eq!(lines[1]["line"], 2);
    assert!(lines[1]["error"]
        .as_str()
        .unwrap()
        .contains("malformed JSON"));
    assert_eq!(lines[2]["line"], 3);
    assert_eq!(lines[2]["id"], "c");
    assert!(lines[2]["error"].as_str().unwrap().contains("collinear"));
}

#[test]
fn batch_exit_codes_and_defaults() {
    let text = std::fs::read_to_string(data("batch.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // a good line and a no-model line: exit 1 and a one-line summary on stderr
    let o = homog_stdin(
        &["batch", "-"],
        format!("{}\n\n{}\n", lines[0], lines[2]).as_bytes(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    let out: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(out[1]["line"], 3); // blank line 2 skipped, numbering kept
                                   // all good, flags as defaults, line keys override
    let good = format!(
        "{}\n{}\n",
        lines[0],
        lines[0].replace("\"method\": \"msac\", ", "")
    );
    let o = homog_stdin(&["batch", "--method", "ransac", "-j", "2"], good.as_bytes());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(out[0]["method"], "msac");
    assert_eq!(out[1]["method"], "ransac");
    // unknown keys are malformed
    let o = homog_stdin(
        &["batch", "-q"],
        b"{\"src\": [], \"dst\": [], \"treshold\": 2}\n",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stdout(&o).contains("unknown key \\\"treshold\\\""),
        "{}",
        stdout(&o)
    );
}

// ---------------------------------------------------------------- pipes, demo

#[test]
fn broken_pipe_ends_quietly_with_0() {
    let mut child = Command::new(BIN)
        .args(["project", "--homography", &data("H_truth.json")])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let line = b"1.5 2.5\n".repeat(1000);
        for _ in 0..200 {
            if stdin.write_all(&line).is_err() {
                break;
            }
        }
    });
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    assert!(!first.is_empty());
    drop(out); // like `| head -1`
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    writer.join().unwrap();
    assert_eq!(status.code(), Some(0), "stderr: {err}");
    assert!(err.is_empty(), "stderr: {err}");
}

#[test]
fn demo_report() {
    let o = homog(&["demo"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for s in [
        "9.3492",
        "9.36",
        "0.4480",
        "0.6696",
        "0.6428",
        "Fig. 28",
        "1000 matches",
        "error to truth",
        "BostonLib",
        "validation",
    ] {
        assert!(out.contains(s), "{s:?} missing from:\n{out}");
    }
}

// ---------------------------------------------------------------- robot

fn robot_data(name: &str) -> String {
    format!("{DATA}../robot/{name}")
}

#[test]
fn robot_calibrate_from_an_ellipse_file() {
    for file in ["ellipses.txt", "ellipses.json"] {
        let o = homog(&[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--robot-height",
            "240",
            "--focal",
            "800",
            "--principal-point",
            "320,240",
            "--displacement",
            "900",
            "--ellipses",
            &robot_data(file),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v = json(&o);
        assert!(
            (v["height_mm"].as_f64().unwrap() - 1540.0).abs() < 1e-6,
            "{file}"
        );
        assert!((v["plane_height_mm"].as_f64().unwrap() - 1300.0).abs() < 1e-6);
        assert!((v["tilt_deg"].as_f64().unwrap() - 48.0).abs() < 1e-9);
        assert!((v["pan_deg"].as_f64().unwrap() + 15.0).abs() < 1e-9);
        assert!(v["roll_deg"].as_f64().unwrap().abs() < 1e-9);
        assert!((v["position_mm"][0].as_f64().unwrap() - 800.0).abs() < 1e-6);
        assert!((v["position_mm"][1].as_f64().unwrap() + 1200.0).abs() < 1e-6);
        let d = &v["diagnostics"];
        assert!((d["displacement_est_mm"].as_f64().unwrap() - 900.0).abs() < 1e-6);
        assert!(d["margin_deg"].as_f64().unwrap() > 2.0);
    }
}

#[test]
fn robot_calibrate_then_locate() {
    let dir = scratch("robot_locate");
    let cal = dir.join("cal.json");
    let o = homog(&[
        "robot",
        "calibrate",
        "--radius",
        "150",
        "--focal",
        "800",
        "--principal-point",
        "320,240",
        "--displacement",
        "900",
        "--ellipses",
        &robot_data("ellipses.txt"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(&cal, &o.stdout).unwrap();
    let cal = cal.to_str().unwrap();
    let o = homog(&[
        "robot",
        "locate",
        "--calibration",
        cal,
        "--ellipse",
        "511.07638617961396,340.586379085692,72.60702907576513,51.70897524219345,15.39619946097305",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let p = &json(&o)["positions"][0]["position_mm"];
    assert!((p[0].as_f64().unwrap() - 900.0).abs() < 1e-6 && p[1].as_f64().unwrap().abs() < 1e-6);
    let o = homog(&[
        "robot",
        "locate",
        "--calibration",
        cal,
        "--ellipses",
        &robot_data("ellipses.json"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    let p = &v["positions"][0]["position_mm"];
    assert!(p[0].as_f64().unwrap().abs() < 1e-6 && p[1].as_f64().unwrap().abs() < 1e-6);
    assert_error(
        &homog(&[
            "robot",
            "locate",
            "--calibration",
            cal,
            "--ellipse",
            "1,2,3",
        ]),
        2,
        "five numbers",
    );
    assert_error(
        &homog(&[
            "robot",
            "locate",
            "--calibration",
            &robot_data("floor.txt"),
            "--ellipse",
            "1,2,3,4,5",
        ]),
        2,
        "malformed JSON",
    );
}

#[test]
fn robot_calibrate_failures_and_exit_codes() {
    let base = |focal: &str, w: &str| {
        homog(&[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            focal,
            "--principal-point",
            "320,240",
            "--displacement",
            w,
            "--ellipses",
            &robot_data("ellipses.txt"),
        ])
    };
    assert_error(&base("1000", "900"), 1, "inconsistent");
    assert_error(&base("800", "1200"), 1, "scale mismatch");
    assert_error(
        &homog(&[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "800",
            "--displacement",
            "900",
            "--ellipses",
            &robot_data("ellipses.txt"),
        ]),
        2,
        "--principal-point",
    );
    assert_error(
        &homog(&[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "800",
            "--displacement",
            "900",
            "a.png",
            "b.png",
        ]),
        2,
        "a.png: No such file",
    );
    assert_error(
        &homog(&[
            "robot",
            "calibrate",
            "--radius=-1",
            "--focal",
            "800",
            "--principal-point",
            "320,240",
            "--ellipses",
            &robot_data("ellipses.txt"),
        ]),
        2,
        "radius",
    );
    // --ellipses and images are mutually exclusive (a usage error).
    let o = homog(&[
        "robot",
        "calibrate",
        "--radius",
        "150",
        "--focal",
        "800",
        "--ellipses",
        &robot_data("ellipses.txt"),
        "a.png",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let dir = scratch("robot_bad_ellipses");
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "1 2 3 4 5\n1 2 3 4\n").unwrap();
    assert_error(
        &homog(&[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "800",
            "--principal-point",
            "0,0",
            "--ellipses",
            bad.to_str().unwrap(),
        ]),
        2,
        "bad.txt:2",
    );
}

#[test]
fn robot_map_locates_and_decomposes() {
    let o = homog(&[
        "robot",
        "map",
        "--floor",
        &robot_data("square.txt"),
        "--principal-point",
        "320,240",
        "--locate",
        "123.872193,262.043959",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    let d = &v["decomposition"];
    assert!((d["focal_px"].as_f64().unwrap() - 800.0).abs() < 1e-3);
    assert!((d["height_mm"].as_f64().unwrap() - 1300.0).abs() < 1e-3);
    assert!((d["tilt_deg"].as_f64().unwrap() - 48.0).abs() < 1e-5);
    let f = &v["located"][0]["floor_mm"];
    assert!(f[0].as_f64().unwrap().abs() < 1e-3 && f[1].as_f64().unwrap().abs() < 1e-3);
    // The seed's table: the map works, its decomposition is refused (the two focal lengths
    // disagree by more than 10 %).
    let o = homog(&[
        "robot",
        "map",
        "--floor",
        &robot_data("floor.txt"),
        "--locate",
        "311.2321,116.0344",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(json(&o)["rms_px"].as_f64().unwrap() < 10.0);
    assert_error(
        &homog(&[
            "robot",
            "map",
            "--floor",
            &robot_data("floor.txt"),
            "--principal-point",
            "320,240",
        ]),
        1,
        "focal",
    );
    assert!(stdout(&homog(&["robot", "map", "--help"])).contains("Example"));
    assert!(stdout(&homog(&["robot", "calibrate", "--help"])).contains("angle_deg"));
}
