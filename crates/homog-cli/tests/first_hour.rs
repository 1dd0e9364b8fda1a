//! What stopped or confused a new user in the first hour (issue 15): each CLI papercut, and the
//! README's shell session run as written against `tests/data/cli/`.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::format_collect,
    missing_docs
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_homog");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/cli/");
const README: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");

fn data(name: &str) -> String {
    format!("{DATA}{name}")
}

fn homog(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("homog-first-hour")
        .join(test);
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Exit code `code`, nothing on stdout, one line on stderr containing every `parts`.
fn assert_error(o: &Output, code: i32, parts: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert!(o.stdout.is_empty(), "stdout: {}", stdout(o));
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    for p in parts {
        assert!(err.contains(p), "{p:?} missing from: {err}");
    }
}

#[test]
fn a_bare_json_array_is_an_h_file() {
    let dir = scratch("bare_json");
    let rows = write(&dir, "rows.json", "[[2, 0, 1], [0, 2, 1], [0, 0, 1]]\n");
    let flat = write(&dir, "flat.json", "[2, 0, 1, 0, 2, 1, 0, 0, 1]");
    let pts = write(&dir, "p.txt", "1 1\n");
    for h in [&rows, &flat] {
        let o = homog(&["project", "--homography", h, &pts]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(stdout(&o), "3.0 3.0\n");
    }
    let bad = write(&dir, "bad.json", "[[1, 0], [0, 1]]");
    assert_error(
        &homog(&["project", "--homography", &bad, &pts]),
        2,
        &["bad.json", "3 rows of 3 numbers"],
    );
}

#[test]
fn solve_help_quality_example_matches_the_bundled_file() {
    let help = stdout(&homog(&["solve", "--help"]));
    let example = help
        .lines()
        .map(str::trim)
        .find(|l| l.contains("--quality-column") && l.starts_with("homog solve"))
        .expect("a --quality-column example");
    // run it as printed, on the bundled file of that name
    let args: Vec<String> = example
        .split_whitespace()
        .skip(1)
        .map(|a| {
            if a == "matches.csv" {
                data(a)
            } else {
                a.to_string()
            }
        })
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = homog(&args);
    assert_eq!(o.status.code(), Some(0), "{example}: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["num_points"], 60);
}

#[test]
fn five_columns_hint_at_columns() {
    let dir = scratch("five_columns");
    let f = write(&dir, "m5.txt", "1 2 3 4 0.5\n5 6 7 8 0.25\n");
    assert_error(
        &homog(&["solve", &f]),
        2,
        &["m5.txt:1:", "expected 4 numbers, found 5", "--columns"],
    );
    // too few is not a --columns matter
    let f = write(&dir, "m3.txt", "1 2 3\n");
    let o = homog(&["solve", &f]);
    assert_error(&o, 2, &["m3.txt:1: expected 4 numbers, found 3"]);
    assert!(!stderr(&o).contains("--columns"));
}

#[test]
fn huge_coordinates_are_an_input_error() {
    let dir = scratch("huge");
    let rows: String = (0..8)
        .map(|i| {
            let x = f64::from(i) * 1e300;
            format!("{x:e} {:e} {x:e} 1.0\n", 1e300 * f64::from(i % 3))
        })
        .collect();
    let f = write(&dir, "huge.txt", &rows);
    for method in ["lo-ransac", "ransac", "lmeds"] {
        assert_error(&homog(&["solve", "--method", method, &f]), 2, &["overflow"]);
    }
}

#[test]
fn an_empty_file_is_named() {
    let dir = scratch("empty");
    for (name, text) in [("empty.txt", ""), ("blank.txt", "# nothing\n\n")] {
        let f = write(&dir, name, text);
        assert_error(&homog(&["solve", &f]), 2, &[name, "no correspondences"]);
    }
}

#[test]
fn a_trailing_comma_is_not_a_fifth_field() {
    let dir = scratch("trailing_comma");
    let text: String = std::fs::read_to_string(data("matches.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{},\n", l.split_whitespace().collect::<Vec<_>>().join(",")))
        .collect();
    let f = write(&dir, "trailing.csv", &text);
    let o = homog(&["solve", "--format", "text", &f]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let plain = homog(&["solve", "--format", "text", &data("matches.txt")]);
    assert_eq!(stdout(&o), stdout(&plain));
    // an empty field in the middle is still an error
    let f = write(&dir, "hole.csv", "1,2,3,4\n5,6,,8\n");
    assert_error(&homog(&["solve", &f]), 2, &["hole.csv:2:", "empty field"]);
}

#[test]
fn refine_and_no_refine_together_are_a_usage_error() {
    let o = homog(&["solve", "--refine", "--no-refine", &data("matches.txt")]);
    assert_error(&o, 2, &["--refine", "--no-refine"]);
    let o = homog(&["batch", "--no-refine", "--refine", &data("batch.jsonl")]);
    assert_error(&o, 2, &["--refine", "--no-refine"]);
}

#[test]
fn solve_on_a_terminal_prints_a_one_line_hint() {
    // `script` gives the child a pseudo-terminal as stdin; the Ctrl-D typed on it ends the
    // input at once (and `timeout` bounds the run if it did not), so the run ends with the
    // "no correspondences" error after the hint.
    let dir = scratch("pty");
    let log = dir.join("typescript");
    let child = Command::new("script")
        .args([
            "-qec",
            &format!("timeout 3 {BIN} solve"),
            log.to_str().unwrap(),
        ])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn();
    let Ok(mut child) = child else {
        panic!("`script` (util-linux) is needed for this test");
    };
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(300));
        stdin.write_all(b"\x04").unwrap();
    }
    let o = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).replace('\r', "");
    assert!(
        text.contains("reading correspondences from the terminal"),
        "no hint: {text:?}"
    );
    let hint = text
        .lines()
        .find(|l| l.contains("reading correspondences"))
        .unwrap();
    assert!(hint.starts_with("homog solve: "), "{hint}");
    // piped stdin: no hint
    let o = Command::new(BIN)
        .args(["solve", "-"])
        .stdin(std::fs::File::open(data("matches.txt")).unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn negative_zero_is_never_printed() {
    let dir = scratch("negative_zero");
    // a pure scaling: every off-diagonal entry is an exact zero, some computed as -0.0
    let text: String = [
        (0.0, 0.0),
        (10.0, 0.0),
        (10.0, 10.0),
        (0.0, 10.0),
        (5.0, 3.0),
    ]
    .iter()
    .map(|(x, y)| format!("{x} {y} {} {}\n", -2.0 * x, -2.0 * y))
    .collect();
    let f = write(&dir, "flip.txt", &text);
    for args in [
        vec!["solve", "--method", "exact", "--format", "text"],
        vec!["solve", "--method", "dlt", "--format", "json"],
        vec!["solve", "--format", "csv"],
    ] {
        let mut args = args;
        let four = write(
            &dir,
            "four.txt",
            &text.lines().take(4).collect::<Vec<_>>().join("\n"),
        );
        args.push(if args.contains(&"exact") { &four } else { &f });
        let o = homog(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        let out = stdout(&o);
        assert!(
            !out.contains("-0.0") && !out.contains("-0,") && !out.contains("-0\n"),
            "{args:?}: {out}"
        );
    }
    let h = write(&dir, "h.txt", "-1 0 0\n0 -1 0\n0 0 1\n");
    let p = write(&dir, "p.txt", "0 0\n");
    let o = homog(&["project", "--homography", &h, &p]);
    assert_eq!(stdout(&o), "0.0 0.0\n");
    let o = homog(&["invert", &h, "--format", "text"]);
    assert!(!stdout(&o).contains("-0"), "{}", stdout(&o));
}

#[test]
fn lmeds_is_a_method() {
    let o = homog(&["solve", "--method", "lmeds", &data("matches.txt")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["method"], "lmeds");
    assert_eq!(v["lo_runs"], 0);
    // every 6th of the 60 is an outlier (rows 5, 11, …, 59)
    let inliers = v["inliers"].as_array().unwrap();
    assert_eq!(inliers.len(), 60);
    for (i, b) in inliers.iter().enumerate() {
        assert_eq!(b.as_bool().unwrap(), i % 6 != 5, "row {i}");
    }
    assert!(stdout(&homog(&["solve", "--help"])).contains("lmeds"));
}

/// One `$ command` of the README's console block and the output printed under it.
struct Step {
    command: String,
    output: Vec<String>,
}

/// The steps of the README's ```console block.
fn readme_console_steps() -> Vec<Step> {
    let readme = std::fs::read_to_string(README).unwrap();
    let block = readme
        .split("```console\n")
        .nth(1)
        .and_then(|rest| rest.split("\n```").next())
        .expect("a ```console block in README.md");
    let mut steps: Vec<Step> = Vec::new();
    for line in block.lines() {
        if let Some(cmd) = line.strip_prefix("$ ") {
            steps.push(Step {
                command: cmd.to_string(),
                output: Vec::new(),
            });
        } else {
            steps
                .last_mut()
                .expect("output before the first $ command")
                .output
                .push(line.to_string());
        }
    }
    steps
}

#[test]
fn the_readme_shell_session_runs_as_written() {
    let steps = readme_console_steps();
    assert!(steps.len() >= 6, "{} steps", steps.len());
    // the session's working directory: the bundled inputs, and the one image it warps
    let dir = scratch("readme_session");
    for e in std::fs::read_dir(DATA).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
    }
    image::RgbImage::from_fn(64, 48, |x, y| {
        image::Rgb([(x * 4) as u8, (y * 5) as u8, 90])
    })
    .save(dir.join("frame.png"))
    .unwrap();
    let bin_dir = Path::new(BIN).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for step in &steps {
        let o = Command::new("sh")
            .args(["-c", &step.command])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .unwrap();
        // homog's messages go to stderr, everything else to stdout (the order of the two
        // streams through a pipe is not fixed, so compare them apart)
        let (want_err, want_out): (Vec<&String>, Vec<&String>) =
            step.output.iter().partition(|l| l.starts_with("homog: "));
        let (out, err) = (stdout(&o), stderr(&o));
        assert_eq!(
            out.lines().collect::<Vec<_>>(),
            want_out,
            "stdout of `$ {}` (stderr: {err})",
            step.command
        );
        assert_eq!(
            err.lines().collect::<Vec<_>>(),
            want_err,
            "stderr of `$ {}`",
            step.command
        );
    }
    // the session's files were made
    assert!(dir.join("H.json").exists() && dir.join("top_view.png").exists());
}
