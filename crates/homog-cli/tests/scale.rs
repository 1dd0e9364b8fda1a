//! The CLI at UTM scale: a pixel → UTM-metres homography (entries of 5·10⁶) read from an H
//! file is accepted by `project` (forward and `--inverse`) and `invert`, and `solve` finds it
//! from matches whose destination is in UTM metres.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_homog");

/// The pixel map of `tests/data/cli/matches.txt`.
const TRUTH: [[f64; 3]; 3] = [[1.1, 0.05, 12.0], [-0.03, 0.95, 7.0], [2e-4, 1e-4, 1.0]];
/// Pixels → UTM metres: 0.1 m a pixel, easting 5·10⁵ m, northing 5·10⁶ m.
const S: f64 = 0.1;
const O: [f64; 2] = [5e5, 5e6];

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn map(h: &[[f64; 3]; 3], x: f64, y: f64) -> (f64, f64) {
    let w = h[2][0] * x + h[2][1] * y + h[2][2];
    (
        (h[0][0] * x + h[0][1] * y + h[0][2]) / w,
        (h[1][0] * x + h[1][1] * y + h[1][2]) / w,
    )
}

/// `F·TRUTH` with `F = [[S, 0, O₀], [0, S, O₁], [0, 0, 1]]`.
fn utm() -> [[f64; 3]; 3] {
    let t = TRUTH;
    std::array::from_fn(|r| {
        std::array::from_fn(|c| match r {
            2 => t[2][c],
            _ => S * t[r][c] + O[r] * t[2][c],
        })
    })
}

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("homog-cli-scale");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn numbers(o: &Output) -> Vec<Vec<f64>> {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn utm_homography_file_projects_and_inverts() {
    let d = dir();
    let h = utm();
    let hfile = d.join("H_utm.txt");
    let mut text = String::new();
    for r in &h {
        writeln!(text, "{:?} {:?} {:?}", r[0], r[1], r[2]).unwrap();
    }
    std::fs::write(&hfile, text).unwrap();
    let pts = d.join("px.txt");
    std::fs::write(&pts, "0 0\n320 240\n640 480\n").unwrap();
    let hs = hfile.to_str().unwrap();
    let fwd = run(&["project", "-H", hs, pts.to_str().unwrap()]);
    let out = numbers(&fwd);
    for (p, q) in [(0.0, 0.0), (320.0, 240.0), (640.0, 480.0)]
        .iter()
        .zip(&out)
    {
        let e = map(&h, p.0, p.1);
        // 1 µm at 5·10⁶ m: round-off of the coordinates (ε·5·10⁶ ≈ 1 nm) with room
        assert!(
            (q[0] - e.0).abs() < 1e-6 && (q[1] - e.1).abs() < 1e-6,
            "{q:?} {e:?}"
        );
    }
    // back to pixels through --inverse
    let utm_pts = d.join("utm.txt");
    std::fs::write(&utm_pts, String::from_utf8_lossy(&fwd.stdout).as_bytes()).unwrap();
    let back = numbers(&run(&[
        "project",
        "-H",
        hs,
        "--inverse",
        utm_pts.to_str().unwrap(),
    ]));
    for (p, q) in [(0.0, 0.0), (320.0, 240.0), (640.0, 480.0)]
        .iter()
        .zip(&back)
    {
        assert!(
            (q[0] - p.0).abs() < 1e-5 && (q[1] - p.1).abs() < 1e-5,
            "{q:?} {p:?}"
        );
    }
    let inv = run(&["invert", hs]);
    assert_eq!(
        inv.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&inv.stderr)
    );
}

#[test]
fn solve_finds_the_pixel_to_utm_map() {
    let d = dir();
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/cli/matches.txt"
    ))
    .unwrap();
    let mut out = String::from("x1 y1 x2 y2\n");
    for l in src
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
    {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        writeln!(
            out,
            "{:?} {:?} {:?} {:?}",
            v[0],
            v[1],
            S * v[2] + O[0],
            S * v[3] + O[1]
        )
        .unwrap();
    }
    let f = d.join("matches_utm.txt");
    std::fs::write(&f, out).unwrap();
    let solve = |file: &str, threshold: &str| -> (serde_json::Value, [[f64; 3]; 3]) {
        let o = run(&["solve", "--threshold", threshold, file]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let hm: Vec<Vec<f64>> = serde_json::from_value(v["H"].clone()).unwrap();
        (
            v,
            std::array::from_fn(|r| std::array::from_fn(|c| hm[r][c])),
        )
    };
    let (vu, hu) = solve(f.to_str().unwrap(), "0.3");
    let px = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/cli/matches.txt"
    );
    let (vp, hp) = solve(px, "3");
    assert_eq!(vu["num_inliers"], vp["num_inliers"]);
    assert_eq!(vu["inliers"], vp["inliers"]);
    // the same answer as in pixels: F·H_px, to 1 µm (1e-5 px) over the image
    for (x, y) in [
        (0.0, 0.0),
        (640.0, 0.0),
        (320.0, 240.0),
        (0.0, 480.0),
        (640.0, 480.0),
    ] {
        let a = map(&hu, x, y);
        let b = map(&hp, x, y);
        let b = (S * b.0 + O[0], S * b.1 + O[1]);
        assert!((a.0 - b.0).hypot(a.1 - b.1) < 1e-6, "{a:?} {b:?}");
        let t = map(&utm(), x, y);
        assert!((a.0 - t.0).hypot(a.1 - t.1) < 0.05, "{a:?} {t:?}"); // 0.5 px of noise
    }
    // the score is in destination units² (m²): the pixel score × S²
    let (su, sp) = (vu["score"].as_f64().unwrap(), vp["score"].as_f64().unwrap());
    assert!((su / (S * S) - sp).abs() < 1e-6 * sp, "{su} {sp}");
}
