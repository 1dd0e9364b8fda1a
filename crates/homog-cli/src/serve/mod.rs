//! `homog serve`: the tira-teima as a local web page. A small single-threaded HTTP server
//! (`tiny_http`) serves the page's bundled assets and a JSON API over exactly what
//! `homog offside` runs — the same scene-file parser, calibration, offside decision, JSON
//! report and drawing; the page itself does no numerics, it only converts screen clicks to
//! frame pixels and asks the server.
//!
//! # Routes
//! | route | in | out |
//! |---|---|---|
//! | `GET /`, `/app.js`, `/app.css` | | the page (compiled in; nothing else is served) |
//! | `GET /api/landmarks?length=&width=` (or `?preset=seed000`) | | `{"pitch": {"length", "width"}, "landmarks": [{"name", "x", "y"}], "markings": [{"name", "points": [[x, y], …]}]}` (m) |
//! | `POST /api/frame?name=NAME` | PNG/JPEG bytes (≤ 32 MiB) | `{"id", "name", "width", "height"}` |
//! | `GET /api/frame/{id}` | | the uploaded bytes |
//! | `POST /api/solve` | scene JSON | the report of `homog offside` (with clicks only: `calibration`, `distances`, `verdicts: []`) plus `worst_click` (index of the largest residual) |
//! | `POST /api/overlay.png?frame=ID&circle=1` | scene JSON | the overlay on the frame (the drawing of `homog offside --draw`) |
//! | `POST /api/birds_eye.png?frame=ID&circle=1` | scene JSON | the bird's-eye view (`frame` optional) |
//! | `POST /api/scene` | scene JSON | the same scene, validated, as a `scene.json` download |
//! | `GET /api/demo/scene.json`, `GET /api/demo/frame.png` | | a synthetic 1920×1080 broadcast frame and its scene |
//!
//! The scene JSON is the scene file of `homog offside` (see `homog offside --help`): `clicks`
//! (≥ 4, landmark name or pitch point → px), `attacking`, `attacker`, `defenders`, `ball`,
//! `distances`, `sigma_px`, …; `circle=1` draws the 9.15 m circle about the ball.
//!
//! # Errors
//! `{"error": "…one line…"}` with 400 for bad input (what `homog offside` exits 2 on: a bad
//! scene, an unknown landmark with its suggestion, a bad or too large image), 422 when the
//! input is valid but gives no model (exit 1: collinear landmarks, near-degenerate view), 404
//! for anything not listed, 405 for a wrong method, 413 for a body over the limit.
//!
//! # Security
//! Binds 127.0.0.1 unless `--host` says otherwise (then it warns), and on loopback answers
//! only requests whose `Host` is its own loopback address (403 otherwise: a page of another
//! site whose name is rebound to 127.0.0.1 is refused); serves only its own assets and the
//! frames uploaded in this run (the last 8, at most 1 GiB decoded); bodies are capped at
//! 32 MiB and images decoded with the core's limits; uploads go through a per-run temporary
//! folder removed on exit (Ctrl-C, SIGTERM included); one request at a time; no shell is ever
//! run (`--open` starts the platform's opener with the URL as its only argument).

pub mod api;
pub mod assets;
pub mod frames;

use std::io::{Read, Write as _};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Result};
use tiny_http::{Header, Method, Request, Response, Server};

use api::{handle, Reply, State, BODY_LIMIT};

fn header(name: &str, value: &str) -> Option<Header> {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).ok()
}

/// Read a request's body, refusing one over [`BODY_LIMIT`] (413) before reading it whole.
fn read_body(req: &mut Request) -> Result<Vec<u8>, Reply> {
    if req.body_length().is_some_and(|n| n > BODY_LIMIT) {
        return Err(Reply::error(
            413,
            &format!("request body over the limit of {BODY_LIMIT} bytes"),
        ));
    }
    let mut body = Vec::new();
    let limit = u64::try_from(BODY_LIMIT).unwrap_or(u64::MAX) + 1;
    req.as_reader()
        .take(limit)
        .read_to_end(&mut body)
        .map_err(|e| Reply::error(400, &format!("reading the request: {e}")))?;
    if body.len() > BODY_LIMIT {
        return Err(Reply::error(
            413,
            &format!("request body over the limit of {BODY_LIMIT} bytes"),
        ));
    }
    Ok(body)
}

/// On loopback, the `Host` a request names must be this server's loopback address: a page on
/// another site that rebinds its DNS name to 127.0.0.1 sends its own name and is refused.
fn host_allowed(req: &Request, allowed: Option<&[String]>) -> bool {
    let Some(allowed) = allowed else {
        return true;
    };
    req.headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .is_some_and(|h| allowed.iter().any(|a| a == h.value.as_str()))
}

fn respond(mut req: Request, state: &Mutex<State>, allowed_hosts: Option<&[String]>) {
    let method = match req.method() {
        Method::Get => "GET",
        Method::Post => "POST",
        _ => "OTHER",
    };
    let url = req.url().to_string();
    let (path, query) = url.split_once('?').unwrap_or((&url, ""));
    let reply = match read_body(&mut req) {
        _ if !host_allowed(&req, allowed_hosts) => Reply::error(
            403,
            "Host header is not this server's loopback address (open the printed URL)",
        ),
        Err(r) => r,
        Ok(body) => match state.lock() {
            Ok(mut s) => handle(&mut s, method, path, query, &body),
            Err(_) => Reply::error(500, "internal error: the server state is poisoned"),
        },
    };
    let mut resp = Response::from_data(reply.body).with_status_code(reply.status);
    let mut headers = vec![
        header("Content-Type", reply.content_type),
        header("Cache-Control", "no-store"),
        header("X-Content-Type-Options", "nosniff"),
    ];
    if let Some(f) = reply.filename {
        headers.push(header(
            "Content-Disposition",
            &format!("attachment; filename=\"{f}\""),
        ));
    }
    for h in headers.into_iter().flatten() {
        resp.add_header(h);
    }
    let _ = req.respond(resp);
}

/// Start the platform's URL opener with the URL as its only argument (no shell).
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener).arg(url).spawn() {
        let _ = writeln!(
            std::io::stderr(),
            "homog serve: could not start {opener} ({e}); open {url} yourself"
        );
    }
}

/// Serve until interrupted (Ctrl-C / SIGTERM remove the frame folder and exit 0).
pub fn run(host: &str, port: u16, open: bool) -> Result<()> {
    let loopback = matches!(host, "127.0.0.1" | "localhost" | "::1");
    if !loopback {
        let _ = writeln!(
            std::io::stderr(),
            "homog serve: warning: binding {host}, not loopback: anyone who can reach this \
             address can use the page and upload frames"
        );
    }
    let server = Server::http((host, port))
        .map_err(|e| anyhow!("homog serve: cannot listen on {host}:{port}: {e}"))?;
    let addr = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| anyhow!("homog serve: not listening on an IP address"))?;
    let state = Arc::new(Mutex::new(State::new()?));
    let dir = state
        .lock()
        .map_err(|_| anyhow!("homog serve: state poisoned"))?
        .frames
        .dir()
        .to_path_buf();
    ctrlc::set_handler(move || {
        let _ = std::fs::remove_dir_all(&dir);
        std::process::exit(0);
    })
    .map_err(|e| anyhow!("homog serve: cannot handle Ctrl-C: {e}"))?;
    let url = format!("http://{addr}/");
    let mut out = std::io::stdout();
    writeln!(out, "homog serve: listening on {url}")?;
    out.flush()?;
    if open {
        open_browser(&url);
    }
    let port = addr.port();
    let allowed: Option<Vec<String>> = loopback.then(|| {
        ["127.0.0.1", "localhost", "[::1]"]
            .iter()
            .map(|h| format!("{h}:{port}"))
            .collect()
    });
    for req in server.incoming_requests() {
        respond(req, &state, allowed.as_deref());
    }
    Ok(())
}
