//! The bad-input matrix of the `homog` binary: one row per (subcommand, bad input), each run
//! as a real process and checked for its exit code (1 = valid input but no model, 2 = bad
//! input, usage or I/O) and for exactly one line on stderr naming the problem. Valid-but-odd
//! inputs (a BOM, CRLF, a trailing comma, 1×1, 16-bit and RGBA images, an H with h33 ≈ 0) must
//! succeed. `docs/errors.md` is the same matrix as a table.
//!
//! Every row runs under a time limit (a FIFO nobody writes to must not hang the CLI), and all
//! failing rows are reported together.

#![allow(clippy::unwrap_used, missing_docs)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_homog");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/");
/// A row must finish within this (the FIFO rows wait 2 s for a writer).
const ROW_TIME_LIMIT: Duration = Duration::from_secs(20);

fn data(name: &str) -> String {
    format!("{DATA}{name}")
}

/// A scratch directory for one test, emptied first.
fn scratch(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("homog-cli-bad-input")
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// What a row expects.
enum Expect {
    /// Exit code 1 or 2 with one stderr line containing every needle (case-insensitive).
    Fail(i32, &'static [&'static str]),
    /// Exit 0, nothing on stderr, and stdout containing the needle.
    Succeed(&'static str),
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

/// Run the binary with `args` (and `stdin`), killing it after [`ROW_TIME_LIMIT`].
fn run(args: &[String], stdin: Option<&[u8]>) -> Outcome {
    let start = Instant::now();
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(input) = stdin {
        let mut pipe = child.stdin.take().unwrap();
        let input = input.to_vec();
        // a writer thread: the child may stop reading early (an error on line 1)
        std::thread::spawn(move || {
            let _ = pipe.write_all(&input);
        });
    }
    let id = child.id();
    let watchdog = std::thread::spawn(move || {
        let t0 = Instant::now();
        while t0.elapsed() < ROW_TIME_LIMIT {
            std::thread::sleep(Duration::from_millis(20));
            if !Path::new(&format!("/proc/{id}")).exists() {
                return;
            }
        }
        let _ = Command::new("kill").args(["-9", &id.to_string()]).status();
    });
    let out = child.wait_with_output().unwrap();
    drop(watchdog);
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        elapsed: start.elapsed(),
    }
}

#[derive(Default)]
struct Rows {
    failures: Vec<String>,
    count: usize,
}

impl Rows {
    fn row(&mut self, name: &str, args: &[String], stdin: Option<&[u8]>, expect: &Expect) {
        self.count += 1;
        let o = run(args, stdin);
        let lines: Vec<&str> = o.stderr.lines().collect();
        let problem = match (expect, o.code) {
            _ if o.elapsed >= ROW_TIME_LIMIT => {
                Some(format!("hung (killed after {:?})", o.elapsed))
            }
            (_, None) => Some("killed by a signal (a panic or abort?)".to_string()),
            (Expect::Fail(code, needles), Some(c)) => {
                let low = o.stderr.to_lowercase();
                if c != *code {
                    Some(format!("exit {c}, expected {code}"))
                } else if lines.len() != 1 {
                    Some(format!("{} stderr lines, expected 1", lines.len()))
                } else if !(lines[0].starts_with("homog: error: ")
                    || lines[0].starts_with("homog: batch: "))
                {
                    Some("stderr is not `homog: error: …` (or batch's summary)".to_string())
                } else {
                    needles
                        .iter()
                        .find(|n| !low.contains(&n.to_lowercase()))
                        .map(|n| format!("stderr does not name {n:?}"))
                }
            }
            (Expect::Succeed(needle), Some(c)) => {
                if c != 0 {
                    Some(format!("exit {c}, expected 0"))
                } else if !o.stderr.is_empty() {
                    Some("stderr is not empty".to_string())
                } else if !o.stdout.contains(needle) {
                    Some(format!("stdout does not contain {needle:?}"))
                } else {
                    None
                }
            }
        };
        if let Some(p) = problem {
            let out: String = o.stdout.chars().take(200).collect();
            self.failures.push(format!(
                "{name}: {p}\n    args: {args:?}\n    stderr: {:?}\n    stdout: {out:?}",
                o.stderr
            ));
        }
    }

    fn finish(self) {
        assert!(
            self.failures.is_empty(),
            "{} of {} rows failed:\n{}",
            self.failures.len(),
            self.count,
            self.failures.join("\n")
        );
    }
}

/// `homog <words…>` with `{name}` replaced by the file's path in `dir`.
fn args(dir: &Path, words: &[&str]) -> Vec<String> {
    words
        .iter()
        .map(|w| {
            if let Some(name) = w.strip_prefix('@') {
                s(&dir.join(name))
            } else if let Some(name) = w.strip_prefix('%') {
                data(name)
            } else {
                (*w).to_string()
            }
        })
        .collect()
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

/// A PNG chunk: length, type, data, CRC.
fn chunk(kind: [u8; 4], body: &[u8]) -> Vec<u8> {
    let mut out = (body.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(&kind);
    out.extend_from_slice(body);
    out.extend_from_slice(&crc32(&[&kind[..], body].concat()).to_be_bytes());
    out
}

/// A PNG whose header claims `w × h` 8-bit RGB pixels, with an empty IDAT.
fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let ihdr = [&w.to_be_bytes()[..], &h.to_be_bytes()[..], &[8, 2, 0, 0, 0]].concat();
    [
        &b"\x89PNG\r\n\x1a\n"[..],
        &chunk(*b"IHDR", &ihdr),
        &chunk(*b"IDAT", &[]),
        &chunk(*b"IEND", &[]),
    ]
    .concat()
}

/// The correspondences of `tests/data/cli/matches.txt` (60 rows, 10 outliers).
fn matches() -> String {
    std::fs::read_to_string(data("cli/matches.txt")).unwrap()
}

/// A 64 × 48 frame: a bright disc (the robot's top) on a dark floor, as 8-bit grey.
fn disc() -> image::GrayImage {
    image::GrayImage::from_fn(64, 48, |x, y| {
        let (u, v) = (f64::from(x) - 31.6, f64::from(y) - 23.3);
        image::Luma([if u * u + v * v < 144.0 { 220 } else { 40 }])
    })
}

/// Write every fixture of the matrix into `dir`.
fn fixtures(dir: &Path) {
    let w = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    let m = matches();
    let body: Vec<&str> = m.lines().filter(|l| !l.starts_with('#')).collect();
    // point tables
    w("missing_column.txt", b"x1 y1 x2 y2\n1 2 3 4\n5 6 7\n");
    w("text_field.txt", b"1 2 3 4\n5 6 seven 8\n");
    w("bom.txt", &[&b"\xef\xbb\xbf"[..], m.as_bytes()].concat());
    w("crlf.txt", m.replace('\n', "\r\n").as_bytes());
    let trailing: String = body
        .iter()
        .map(|l| format!("{},\n", l.split_whitespace().collect::<Vec<_>>().join(",")))
        .collect::<Vec<_>>()
        .concat();
    w("trailing_comma.csv", trailing.as_bytes());
    w("empty.txt", b"");
    w("comments_only.txt", b"# nothing\n\n   \n# here\n");
    w("nan.txt", b"1 2 3 4\n5 6 nan 8\n9 1 2 3\n4 4 5 5\n");
    w(
        "big.txt",
        b"0 0 1 1\n10 0 11 1\n10 10 11 11\n0 10 1e300 11\n5 3 6 4\n",
    );
    w("three.txt", b"0 0 1 1\n10 0 11 1\n10 10 11 11\n");
    let dup = "0 0 1 1\n10 0 11 1\n10 10 11 11\n10 10 11 11\n";
    w("duplicate.txt", dup.as_bytes());
    let line: String = (0..20)
        .map(|i| format!("{} {} {} {}\n", i, 2 * i, i * 3 + 1, i + 7))
        .collect::<Vec<_>>()
        .concat();
    w("collinear.txt", line.as_bytes());
    // JSON correspondences
    w("wrong_types.json", br#"{"src": "abc", "dst": [[1, 2]]}"#);
    w(
        "wrong_inner.json",
        br#"{"src": [[1, "2"], [3, 4], [5, 6], [7, 8]], "dst": [[1, 2], [3, 4], [5, 6], [7, 8]]}"#,
    );
    w("mismatch.json", br#"{"src": [[0, 0], [1, 0], [1, 1], [0, 1], [2, 3]], "dst": [[0, 0], [1, 0], [1, 1], [0, 1]]}"#);
    w("deep_array.json", "[".repeat(100_000).as_bytes());
    w(
        "deep_object.json",
        format!("{{\"src\": {}", "[".repeat(100_000)).as_bytes(),
    );
    w("truncated.json", br#"{"src": [[0, 0], [1, 0]"#);
    // H files
    w(
        "h33_zero.json",
        br#"{"H": [[1, 0.2, 3], [0.1, 1, 2], [0.001, 0.002, 1e-20]]}"#,
    );
    w(
        "h_nan.json",
        br#"{"H": [[1, 0, 0], [0, NaN, 0], [0, 0, 1]]}"#,
    );
    w("h_nan.txt", b"1 0 0\n0 nan 0\n0 0 1\n");
    w(
        "h_wrong_types.json",
        br#"{"H": [["1", 0, 0], [0, 1, 0], [0, 0, 1]]}"#,
    );
    w("h_two_rows.txt", b"1 0 0\n0 1 0\n");
    w("h_singular.txt", b"1 2 3\n2 4 6\n0 0 1\n");
    w("points.txt", b"10 20\n30 40\n");
    w("points_text.txt", b"10 20\n30 forty\n");
    w("points_big.txt", b"10 20\n1e300 40\n");
    w("points_horizon.txt", b"10 20\n0 0\n");
    w("h_horizon.txt", b"1 0.2 3\n0.1 1 2\n0.001 0.002 0\n");
    // batch
    let problem = serde_json::json!({
        "id": "ok",
        "src": [[0, 0], [100, 0], [100, 100], [0, 100], [50, 20]],
        "dst": [[1, 2], [205, 1], [203, 198], [2, 204], [103, 40]],
    });
    w(
        "batch_bad.jsonl",
        format!("{problem}\n{{\"src\": 5}}\n{}\n", "[".repeat(100_000)).as_bytes(),
    );
    // images
    let img = disc();
    img.save(dir.join("grey.png")).unwrap();
    image::GrayImage::new(1, 1)
        .save(dir.join("one.png"))
        .unwrap();
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(64, 48, |x, y| {
        image::Luma([u16::from(img.get_pixel(x, y).0[0]) * 257])
    })
    .save(dir.join("grey16.png"))
    .unwrap();
    image::RgbaImage::from_fn(64, 48, |x, y| {
        let g = img.get_pixel(x, y).0[0];
        image::Rgba([g, g, g, 255])
    })
    .save(dir.join("rgba.png"))
    .unwrap();
    let png = std::fs::read(dir.join("grey.png")).unwrap();
    w("truncated.png", &png[..png.len() / 2]);
    image::RgbImage::from_pixel(32, 24, image::Rgb([90, 120, 30]))
        .save(dir.join("frame.jpg"))
        .unwrap();
    let jpg = std::fs::read(dir.join("frame.jpg")).unwrap();
    w("truncated.jpg", &jpg[..jpg.len() / 3]);
    w("zero.png", &png_header_only(0, 0));
    w("huge.png", &png_header_only(100_000, 100_000));
    w("not_an_image.png", b"hello, not an image\n");
    // scene files, from the valid one
    let scene: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("pitch/scene.json")).unwrap()).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = scene.clone();
        f(&mut v);
        v.to_string()
    };
    w("scene_ok.json", scene.to_string().as_bytes());
    w(
        "scene_landmark.json",
        edit(&|v| v["clicks"][1]["landmark"] = "centre_mrak".into()).as_bytes(),
    );
    w(
        "scene_attacking.json",
        edit(&|v| v["attacking"] = "rigth".into()).as_bytes(),
    );
    w(
        "scene_frame.json",
        edit(&|v| v["frame"] = "no_such_frame.png".into()).as_bytes(),
    );
    w(
        "scene_frame_truncated.json",
        edit(&|v| v["frame"] = "truncated.png".into()).as_bytes(),
    );
    w(
        "scene_few.json",
        edit(&|v| {
            let c = v["clicks"].as_array_mut().unwrap();
            c.truncate(3);
        })
        .as_bytes(),
    );
    w(
        "scene_nan.json",
        edit(&|v| v["sigma_px"] = "NaN".into()).as_bytes(),
    );
    w(
        "scene_click_type.json",
        edit(&|v| v["clicks"][0]["px"] = serde_json::json!(["a", 3])).as_bytes(),
    );
    w("scene_array.json", b"[1, 2, 3]");
    // robot inputs
    w("ellipses_nan.txt", b"123 264 65 42 167\n511 nan 72 51 15\n");
    w("ellipses_one.txt", b"123.18 264.65 65.67 42.78 167.80\n");
    w(
        "ellipses_text.txt",
        b"123 264 65 42 167\n511 340 wide 51 15\n",
    );
    w(
        "floor_three.txt",
        b"0 0 92 247\n900 0 538 328\n0 900 237 51\n",
    );
    w(
        "floor_collinear.txt",
        b"0 0 92 247\n100 0 150 250\n200 0 210 253\n300 0 270 256\n",
    );
    w("calibration_bad.json", br#"{"pose": "nope"}"#);
    // a directory and a FIFO
    std::fs::create_dir_all(dir.join("a_directory")).unwrap();
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success(), "mkfifo failed");
    // an unreadable file (root reads it anyway: see `running_as_root`)
    w("unreadable.txt", m.as_bytes());
    let _ = Command::new("chmod")
        .args(["000", &s(&dir.join("unreadable.txt"))])
        .status();
}

/// Root ignores file permissions, so the chmod-000 rows cannot fail there.
fn running_as_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn point_tables_json_and_h_files() {
    use Expect::{Fail, Succeed};
    let dir = scratch("tables");
    fixtures(&dir);
    let mut rows = Rows::default();
    let mut row =
        |name: &str, words: &[&str], e: Expect| rows.row(name, &args(&dir, words), None, &e);
    // solve: CSV / text tables
    row(
        "solve: missing column",
        &["solve", "@missing_column.txt"],
        Fail(2, &["missing_column.txt:3", "expected 4 numbers, found 3"]),
    );
    row(
        "solve: text in a number field",
        &["solve", "@text_field.txt"],
        Fail(2, &["text_field.txt:2", "\"seven\" is not a number"]),
    );
    row(
        "solve: BOM (valid)",
        &["solve", "@bom.txt"],
        Succeed("\"H\""),
    );
    row(
        "solve: CRLF (valid)",
        &["solve", "@crlf.txt"],
        Succeed("\"H\""),
    );
    row(
        "solve: trailing comma (valid)",
        &["solve", "@trailing_comma.csv"],
        Succeed("\"H\""),
    );
    row(
        "solve: empty file",
        &["solve", "@empty.txt"],
        Fail(2, &["empty.txt", "no correspondences"]),
    );
    row(
        "solve: comments only",
        &["solve", "@comments_only.txt"],
        Fail(2, &["no correspondences"]),
    );
    row(
        "solve: NaN",
        &["solve", "@nan.txt"],
        Fail(2, &["nan.txt:2", "non-finite"]),
    );
    row(
        "solve: 1e300",
        &["solve", "@big.txt"],
        Fail(2, &["invalid dst", "too large", "index 3"]),
    );
    row(
        "solve: 3 points",
        &["solve", "@three.txt"],
        Fail(2, &["too few points", "got 3"]),
    );
    row(
        "solve --method exact: 4 with a duplicate",
        &["solve", "--method", "exact", "@duplicate.txt"],
        Fail(2, &["duplicates"]),
    );
    row(
        "solve --method dlt: 4 with a duplicate",
        &["solve", "--method", "dlt", "@duplicate.txt"],
        Fail(2, &["duplicates"]),
    );
    row(
        "solve: collinear",
        &["solve", "@collinear.txt"],
        Fail(1, &["collinear"]),
    );
    row(
        "solve --method dlt: collinear",
        &["solve", "--method", "dlt", "@collinear.txt"],
        Fail(1, &["collinear"]),
    );
    // options
    row(
        "solve: threshold 0",
        &["solve", "--threshold", "0", "%cli/matches.txt"],
        Fail(2, &["threshold"]),
    );
    row(
        "solve: threshold NaN",
        &["solve", "--threshold", "NaN", "%cli/matches.txt"],
        Fail(2, &["threshold"]),
    );
    row(
        "solve: threshold -1",
        &["solve", "--threshold=-1", "%cli/matches.txt"],
        Fail(2, &["threshold"]),
    );
    row(
        "solve: confidence 1.5",
        &["solve", "--confidence", "1.5", "%cli/matches.txt"],
        Fail(2, &["confidence"]),
    );
    row(
        "solve: confidence 0",
        &["solve", "--confidence", "0", "%cli/matches.txt"],
        Fail(2, &["confidence"]),
    );
    row(
        "solve: max-iterations 0",
        &["solve", "--max-iterations", "0", "%cli/matches.txt"],
        Fail(2, &["max-iterations"]),
    );
    row(
        "solve: max-iterations -1",
        &["solve", "--max-iterations=-1", "%cli/matches.txt"],
        Fail(2, &["max-iterations"]),
    );
    // JSON
    row(
        "solve: JSON wrong types",
        &["solve", "@wrong_types.json"],
        Fail(2, &["wrong_types.json", "\"src\" must be an array"]),
    );
    row(
        "solve: JSON wrong inner type",
        &["solve", "@wrong_inner.json"],
        Fail(2, &["\"src\"[0]", "two numbers"]),
    );
    row(
        "solve: JSON length mismatch",
        &["solve", "@mismatch.json"],
        Fail(2, &["length mismatch"]),
    );
    row(
        "solve: JSON deep array",
        &["solve", "@deep_array.json"],
        Fail(2, &["deep_array.json", "JSON array"]),
    );
    row(
        "solve: JSON deep object",
        &["solve", "@deep_object.json"],
        Fail(2, &["deep_object.json", "recursion limit"]),
    );
    row(
        "solve: JSON truncated",
        &["solve", "@truncated.json"],
        Fail(2, &["truncated.json", "malformed JSON"]),
    );
    // files that are not files
    row(
        "solve: a directory",
        &["solve", "@a_directory"],
        Fail(2, &["a_directory", "is a directory"]),
    );
    row(
        "solve: a FIFO with no writer",
        &["solve", "@fifo"],
        Fail(2, &["fifo", "no correspondences"]),
    );
    row(
        "solve: no such file",
        &["solve", "@missing.txt"],
        Fail(2, &["missing.txt", "no such file"]),
    );
    if running_as_root() {
        // skipped as root: root reads a chmod-000 file
        eprintln!("row `solve: unreadable file` skipped: running as root");
    } else {
        row(
            "solve: unreadable file",
            &["solve", "@unreadable.txt"],
            Fail(2, &["unreadable.txt", "permission denied"]),
        );
    }
    // project / invert / compose: H files and point files
    row(
        "project: h33 ≈ 0 (valid)",
        &["project", "-H", "@h33_zero.json", "@points.txt"],
        Succeed("\n"),
    );
    row(
        "project: a point on the vanishing line",
        &["project", "-H", "@h_horizon.txt", "@points_horizon.txt"],
        Fail(2, &["infinity"]),
    );
    row(
        "project: NaN in H (JSON)",
        &["project", "-H", "@h_nan.json", "@points.txt"],
        Fail(2, &["h_nan.json"]),
    );
    row(
        "project: NaN in H (text)",
        &["project", "-H", "@h_nan.txt", "@points.txt"],
        Fail(2, &["h_nan.txt", "non-finite"]),
    );
    row(
        "project: H of wrong types",
        &["project", "-H", "@h_wrong_types.json", "@points.txt"],
        Fail(2, &["h_wrong_types.json", "3 rows of 3 numbers"]),
    );
    row(
        "project: H deep nesting",
        &["project", "-H", "@deep_array.json", "@points.txt"],
        Fail(2, &["deep_array.json", "recursion limit"]),
    );
    row(
        "project: text in a point",
        &["project", "-H", "%cli/H_truth.json", "@points_text.txt"],
        Fail(2, &["points_text.txt:2", "\"forty\" is not a number"]),
    );
    row(
        "project: 1e300 point",
        &["project", "-H", "%cli/H_truth.json", "@points_big.txt"],
        Fail(2, &["points_big.txt:2", "too large"]),
    );
    row(
        "project: H is a FIFO",
        &["project", "-H", "@fifo", "@points.txt"],
        Fail(2, &["fifo", "not an H file"]),
    );
    row(
        "project: points are a directory",
        &["project", "-H", "%cli/H_truth.json", "@a_directory"],
        Fail(2, &["is a directory"]),
    );
    row(
        "invert: h33 ≈ 0 (valid)",
        &["invert", "@h33_zero.json"],
        Succeed("\"H\""),
    );
    row(
        "invert: singular H",
        &["invert", "@h_singular.txt"],
        Fail(2, &["h_singular.txt", "singular"]),
    );
    row(
        "invert: two rows",
        &["invert", "@h_two_rows.txt"],
        Fail(2, &["h_two_rows.txt", "3 rows"]),
    );
    row(
        "invert: empty file",
        &["invert", "@empty.txt"],
        Fail(2, &["empty.txt", "not an H file"]),
    );
    row(
        "invert: a directory",
        &["invert", "@a_directory"],
        Fail(2, &["is a directory"]),
    );
    row("invert: a FIFO", &["invert", "@fifo"], Fail(2, &["fifo"]));
    row(
        "compose: one bad H",
        &["compose", "%cli/H_truth.json", "@h_nan.txt"],
        Fail(2, &["h_nan.txt"]),
    );
    row(
        "compose: h33 ≈ 0 twice (valid)",
        &["compose", "@h33_zero.json", "@h33_zero.json"],
        Succeed("\"H\""),
    );
    // batch: bad lines are reported on stdout, the summary is the one stderr line
    row(
        "batch: wrong types and deep nesting",
        &["batch", "@batch_bad.jsonl"],
        Fail(2, &["2 of 3 problems failed", "malformed"]),
    );
    // 100 MB of whitespace, generated here: every reader stops fast without holding it all
    let blank = dir.join("blank.txt");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&blank).unwrap());
        let chunk = vec![b' '; 1 << 20];
        for i in 0..100 {
            f.write_all(&chunk).unwrap();
            if i % 10 == 0 {
                f.write_all(b"\n").unwrap();
            }
        }
    }
    for (name, words) in [
        ("solve: 100 MB of whitespace", vec!["solve", "@blank.txt"]),
        ("invert: 100 MB of whitespace", vec!["invert", "@blank.txt"]),
        (
            "offside: 100 MB of whitespace",
            vec!["offside", "@blank.txt"],
        ),
    ] {
        let t = Instant::now();
        let needle: &'static [&'static str] = if name.starts_with("solve") {
            &["blank.txt", "no correspondences"]
        } else {
            &["blank.txt", "larger than"]
        };
        rows.row(name, &args(&dir, &words), None, &Expect::Fail(2, needle));
        let took = t.elapsed();
        if took > Duration::from_secs(10) {
            rows.failures.push(format!("{name}: took {took:?}"));
        }
    }
    // standard input too
    rows.row(
        "solve: BOM + CRLF on stdin (valid)",
        &args(&dir, &["solve", "-"]),
        Some(format!("\u{feff}{}", matches().replace('\n', "\r\n")).as_bytes()),
        &Expect::Succeed("\"H\""),
    );
    rows.row(
        "solve: text on stdin",
        &args(&dir, &["solve"]),
        Some(b"1 2 3 4\n1 2 3 x\n"),
        &Expect::Fail(2, &["<stdin>:2", "\"x\" is not a number"]),
    );
    rows.finish();
}

#[test]
fn images_scenes_and_robot_inputs() {
    use Expect::{Fail, Succeed};
    let dir = scratch("images");
    fixtures(&dir);
    let mut rows = Rows::default();
    let mut row =
        |name: &str, words: &[&str], e: Expect| rows.row(name, &args(&dir, words), None, &e);
    let h = "%cli/H_truth.json";
    // warp
    row(
        "warp: truncated PNG",
        &["warp", "-H", h, "@truncated.png", "@out.png"],
        Fail(2, &["truncated.png"]),
    );
    row(
        "warp: truncated JPEG",
        &["warp", "-H", h, "@truncated.jpg", "@out.png"],
        Fail(2, &["truncated.jpg"]),
    );
    row(
        "warp: 0×0 PNG",
        &["warp", "-H", h, "@zero.png", "@out.png"],
        Fail(2, &["zero.png"]),
    );
    row(
        "warp: header claiming 100000×100000",
        &["warp", "-H", h, "@huge.png", "@out.png"],
        Fail(2, &["huge.png", "limit"]),
    );
    row(
        "warp: not an image",
        &["warp", "-H", h, "@not_an_image.png", "@out.png"],
        Fail(2, &["not_an_image.png"]),
    );
    row(
        "warp: 1×1 (valid)",
        &["warp", "-H", h, "@one.png", "@out1.png"],
        Succeed(""),
    );
    row(
        "warp: 16-bit grey (valid)",
        &["warp", "-H", h, "@grey16.png", "@out16.png"],
        Succeed(""),
    );
    row(
        "warp: RGBA (valid)",
        &["warp", "-H", h, "@rgba.png", "@outa.png"],
        Succeed(""),
    );
    row(
        "warp: --size 0x0",
        &["warp", "-H", h, "--size", "0x0", "@grey.png", "@out.png"],
        Fail(2, &["size"]),
    );
    row(
        "warp: input is a FIFO",
        &["warp", "-H", h, "@fifo", "@out.png"],
        Fail(2, &["fifo", "not a regular file"]),
    );
    row(
        "warp: input is a directory",
        &["warp", "-H", h, "@a_directory", "@out.png"],
        Fail(2, &["a_directory", "is a directory"]),
    );
    row(
        "warp: no such input",
        &["warp", "-H", h, "@missing.png", "@out.png"],
        Fail(2, &["missing.png"]),
    );
    row(
        "warp: H with NaN",
        &["warp", "-H", "@h_nan.txt", "@grey.png", "@out.png"],
        Fail(2, &["h_nan.txt"]),
    );
    // scenes: offside and distance
    for cmd in ["offside", "distance"] {
        let r = |n: &str| format!("{cmd}: {n}");
        row(&r("valid scene"), &[cmd, "@scene_ok.json"], Succeed("{"));
        row(
            &r("unknown landmark"),
            &[cmd, "@scene_landmark.json"],
            Fail(2, &["centre_mrak", "did you mean `centre_mark`"]),
        );
        row(
            &r("attacking misspelt"),
            &[cmd, "@scene_attacking.json"],
            Fail(2, &["rigth", "right"]),
        );
        row(
            &r("3 clicks"),
            &[cmd, "@scene_few.json"],
            Fail(2, &["too few points", "got 3"]),
        );
        row(
            &r("sigma_px not a number"),
            &[cmd, "@scene_nan.json"],
            Fail(2, &["sigma_px"]),
        );
        row(
            &r("click of wrong type"),
            &[cmd, "@scene_click_type.json"],
            Fail(2, &["clicks"]),
        );
        row(
            &r("scene is an array"),
            &[cmd, "@scene_array.json"],
            Fail(2, &["JSON object"]),
        );
        row(
            &r("scene is truncated"),
            &[cmd, "@truncated.json"],
            Fail(2, &["malformed JSON"]),
        );
        row(&r("scene is a FIFO"), &[cmd, "@fifo"], Fail(2, &["fifo"]));
        row(
            &r("scene is a directory"),
            &[cmd, "@a_directory"],
            Fail(2, &["is a directory"]),
        );
        row(
            &r("deep nesting"),
            &[cmd, "@deep_object.json"],
            Fail(2, &["recursion limit"]),
        );
    }
    row(
        "offside --draw: missing frame file",
        &["offside", "@scene_frame.json", "--draw", "@overlay.png"],
        Fail(2, &["no_such_frame.png"]),
    );
    row(
        "offside --draw: truncated frame",
        &[
            "offside",
            "@scene_frame_truncated.json",
            "--draw",
            "@overlay.png",
        ],
        Fail(2, &["truncated.png"]),
    );
    // robot
    row(
        "robot detect: truncated PNG",
        &["robot", "detect", "@truncated.png"],
        Fail(2, &["truncated.png"]),
    );
    row(
        "robot detect: 0×0 PNG",
        &["robot", "detect", "@zero.png"],
        Fail(2, &["zero.png"]),
    );
    row(
        "robot detect: header claiming 100000×100000",
        &["robot", "detect", "@huge.png"],
        Fail(2, &["huge.png", "limit"]),
    );
    row(
        "robot detect: 1×1",
        &["robot", "detect", "@one.png"],
        Fail(1, &["not detected"]),
    );
    row(
        "robot detect: 8-bit grey (valid)",
        &["robot", "detect", "@grey.png"],
        Succeed("center"),
    );
    row(
        "robot detect: 16-bit grey (valid)",
        &["robot", "detect", "@grey16.png"],
        Succeed("center"),
    );
    row(
        "robot detect: RGBA (valid)",
        &["robot", "detect", "@rgba.png"],
        Succeed("center"),
    );
    row(
        "robot detect: a FIFO",
        &["robot", "detect", "@fifo"],
        Fail(2, &["fifo", "not a regular file"]),
    );
    row(
        "robot detect: a directory",
        &["robot", "detect", "@a_directory"],
        Fail(2, &["is a directory"]),
    );
    let cal = [
        "robot",
        "calibrate",
        "--radius",
        "150",
        "--focal",
        "800",
        "--principal-point",
        "320,240",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        cal.iter().copied().chain(extra.iter().copied()).collect()
    };
    row(
        "robot calibrate: valid ellipses",
        &with(&["--ellipses", "%robot/ellipses.txt"]),
        Succeed("{"),
    );
    row(
        "robot calibrate: NaN in an ellipse",
        &with(&["--ellipses", "@ellipses_nan.txt"]),
        Fail(2, &["ellipses_nan.txt:2"]),
    );
    row(
        "robot calibrate: text in an ellipse",
        &with(&["--ellipses", "@ellipses_text.txt"]),
        Fail(2, &["ellipses_text.txt:2", "\"wide\" is not a number"]),
    );
    row(
        "robot calibrate: one ellipse",
        &with(&["--ellipses", "@ellipses_one.txt"]),
        Fail(2, &["too few", "got 1"]),
    );
    row(
        "robot calibrate: ellipses from a FIFO",
        &with(&["--ellipses", "@fifo"]),
        Fail(2, &["fifo"]),
    );
    row(
        "robot calibrate: ellipses are a directory",
        &with(&["--ellipses", "@a_directory"]),
        Fail(2, &["is a directory"]),
    );
    row(
        "robot calibrate: radius NaN",
        &[
            "robot",
            "calibrate",
            "--radius",
            "NaN",
            "--focal",
            "800",
            "--principal-point",
            "320,240",
            "--ellipses",
            "%robot/ellipses.txt",
        ],
        Fail(2, &["radius"]),
    );
    row(
        "robot calibrate: focal 0",
        &[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "0",
            "--principal-point",
            "320,240",
            "--ellipses",
            "%robot/ellipses.txt",
        ],
        Fail(2, &["focal"]),
    );
    row(
        "robot calibrate: one image",
        &[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "800",
            "@grey.png",
        ],
        Fail(2, &["too few", "got 1"]),
    );
    row(
        "robot calibrate: a truncated image",
        &[
            "robot",
            "calibrate",
            "--radius",
            "150",
            "--focal",
            "800",
            "@grey.png",
            "@truncated.png",
        ],
        Fail(2, &["truncated.png"]),
    );
    row(
        "robot map: 3 floor points",
        &["robot", "map", "--floor", "@floor_three.txt"],
        Fail(2, &["too few points", "got 3"]),
    );
    row(
        "robot map: collinear floor points",
        &["robot", "map", "--floor", "@floor_collinear.txt"],
        Fail(1, &["collinear"]),
    );
    row(
        "robot map: floor file is a FIFO",
        &["robot", "map", "--floor", "@fifo"],
        Fail(2, &["fifo"]),
    );
    row(
        "robot locate: calibration of wrong types",
        &[
            "robot",
            "locate",
            "--calibration",
            "@calibration_bad.json",
            "--ellipse",
            "320,240,50,30,0",
        ],
        Fail(2, &["calibration_bad.json"]),
    );
    row(
        "robot locate: calibration is deeply nested",
        &[
            "robot",
            "locate",
            "--calibration",
            "@deep_object.json",
            "--ellipse",
            "320,240,50,30,0",
        ],
        Fail(2, &["recursion limit"]),
    );
    rows.finish();
}
