//! The page's bundled assets (compiled into the binary: no CDN, no files read at run time).

/// `GET /`.
pub const INDEX_HTML: &str = include_str!("../../assets/web/index.html");
/// `GET /app.js`.
pub const APP_JS: &str = include_str!("../../assets/web/app.js");
/// `GET /app.css`.
pub const APP_CSS: &str = include_str!("../../assets/web/app.css");
/// The demo scene (`GET /api/demo/scene.json`): the clicks, players and ball of the test
/// fixture `tests/data/pitch/scene.json` (a synthetic 1920×1080 broadcast camera).
pub const DEMO_SCENE: &str = include_str!("../../assets/web/demo_scene.json");

/// The asset served at `path`, with its content type; `None` for anything else (only these
/// fixed names are served: no file system lookup, so no path traversal).
pub fn asset(path: &str) -> Option<(&'static str, &'static str)> {
    match path {
        "/" | "/index.html" => Some(("text/html; charset=utf-8", INDEX_HTML)),
        "/app.js" => Some(("text/javascript; charset=utf-8", APP_JS)),
        "/app.css" => Some(("text/css; charset=utf-8", APP_CSS)),
        _ => None,
    }
}
