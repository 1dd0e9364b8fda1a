//! `homog serve` as a real process over loopback: the URL line, the page, the solve report
//! equal to `homog offside`'s, the body limit, path traversal, and the temporary folder
//! removed on SIGTERM.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_homog");
const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/pitch/scene.json"
);

struct Served {
    child: Child,
    addr: String,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve() -> Served {
    let mut child = Command::new(BIN)
        .args(["serve", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .trim()
        .strip_prefix("homog serve: listening on http://")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"));
    Served {
        child,
        addr: url.trim_end_matches('/').to_string(),
    }
}

/// Send a raw HTTP/1.0 request (so that the reply is not chunked); returns (status, body).
fn request(addr: &str, head: &str, body: &[u8]) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let split = out.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let status_line = String::from_utf8_lossy(&out[..split]).to_string();
    let status = status_line.split(' ').nth(1).unwrap().parse().unwrap();
    (status, out[split + 4..].to_vec())
}

fn get(addr: &str, path: &str) -> (u16, Vec<u8>) {
    request(
        addr,
        &format!("GET {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n"),
        &[],
    )
}

fn post(addr: &str, path: &str, body: &[u8]) -> (u16, Vec<u8>) {
    request(
        addr,
        &format!(
            "POST {path} HTTP/1.0\r\nHost: {addr}\r\nContent-Length: {}\r\n\r\n",
            body.len()
        ),
        body,
    )
}

#[test]
fn serve_answers_like_homog_offside() {
    let s = serve();
    let (status, page) = get(&s.addr, "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8(page)
        .unwrap()
        .contains("homog tira-teima"));
    let (status, body) = post(&s.addr, "/api/solve", &std::fs::read(SCENE).unwrap());
    assert_eq!(status, 200);
    let mut served: Value = serde_json::from_slice(&body).unwrap();
    served
        .as_object_mut()
        .unwrap()
        .remove("worst_click")
        .unwrap();
    let cli = Command::new(BIN).args(["offside", SCENE]).output().unwrap();
    assert_eq!(cli.status.code(), Some(0));
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap();
    assert_eq!(served, cli);
}

#[test]
fn serve_refuses_large_bodies_and_other_paths() {
    let s = serve();
    let (status, body) = request(
        &s.addr,
        &format!(
            "POST /api/frame?name=big.png HTTP/1.0\r\nHost: {}\r\nContent-Length: 40000000\r\n\r\n",
            s.addr
        ),
        &[],
    );
    assert_eq!(status, 413);
    let v: Value = serde_json::from_slice(&body).unwrap();
    assert!(v["error"].as_str().unwrap().contains("limit"));
    // Another site's name resolving to 127.0.0.1 (DNS rebinding) is refused.
    let port = s.addr.rsplit(':').next().unwrap();
    let (status, _) = request(
        &s.addr,
        &format!("GET /api/demo/scene.json HTTP/1.0\r\nHost: evil.example:{port}\r\n\r\n"),
        &[],
    );
    assert_eq!(status, 403);
    let (status, _) = get(&format!("localhost:{port}"), "/app.js");
    assert_eq!(status, 200);
    for p in ["/../../etc/passwd", "/%2e%2e/Cargo.toml", "/src/main.rs"] {
        assert_eq!(get(&s.addr, p).0, 404, "{p}");
    }
    let (status, body) = post(&s.addr, "/api/solve", b"{\"clicks\": ");
    assert_eq!(status, 400);
    let v: Value = serde_json::from_slice(&body).unwrap();
    assert!(v["error"].as_str().unwrap().contains("malformed JSON"));
}

#[test]
fn serve_removes_its_folder_on_sigterm() {
    let mut s = serve();
    assert_eq!(get(&s.addr, "/app.css").0, 200);
    let pid = s.child.id();
    let prefix = format!("homog-serve-{pid}-");
    let ours = || {
        std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with(&prefix))
    };
    assert!(ours(), "no per-run folder {prefix}* while serving");
    let killed = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = s.child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    assert!(!ours(), "the per-run folder outlived the server");
}

#[test]
fn serve_warns_off_loopback() {
    let mut child = Command::new(BIN)
        .args(["serve", "--port", "0", "--host", "0.0.0.0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        line.contains("warning") && line.contains("not loopback"),
        "{line}"
    );
}

#[test]
fn serve_draws_what_homog_offside_draws() {
    let s = serve();
    let (status, frame) = get(&s.addr, "/api/demo/frame.png");
    assert_eq!(status, 200);
    let dir = std::env::temp_dir().join(format!("homog-serve-draw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("frame.png"), &frame).unwrap();
    let mut scene: Value = serde_json::from_slice(&std::fs::read(SCENE).unwrap()).unwrap();
    scene["frame"] = "frame.png".into();
    let scene_path = dir.join("scene.json");
    std::fs::write(&scene_path, scene.to_string()).unwrap();
    let (draw, top) = (dir.join("draw.png"), dir.join("top.png"));
    let cli = Command::new(BIN)
        .arg("offside")
        .arg(&scene_path)
        .arg("--draw")
        .arg(&draw)
        .arg("--birds-eye")
        .arg(&top)
        .output()
        .unwrap();
    assert_eq!(
        cli.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let (status, up) = post(&s.addr, "/api/frame?name=frame.png", &frame);
    assert_eq!(status, 200);
    let id = serde_json::from_slice::<Value>(&up).unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let body = scene.to_string();
    for (route, file) in [("overlay.png", &draw), ("birds_eye.png", &top)] {
        let (status, png) = post(
            &s.addr,
            &format!("/api/{route}?frame={id}"),
            body.as_bytes(),
        );
        assert_eq!(status, 200, "{route}");
        let served = image::load_from_memory(&png).unwrap().to_rgb8();
        let written = image::open(file).unwrap().to_rgb8();
        assert!(
            served == written,
            "{route} differs from homog offside's picture"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
