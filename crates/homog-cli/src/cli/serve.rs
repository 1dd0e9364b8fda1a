//! The flags of `homog serve` (the action is `cmd/serve.rs`, the server `serve/`).

use clap::Args;

/// `homog serve`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
Serves a page (its own bundled assets, no network) and a JSON API over the same calibration,
offside and drawing as `homog offside`. Frames you open are kept in a per-run temporary folder
that is removed on exit (Ctrl-C included). Prints `homog serve: listening on URL` on stdout.

Examples:
  homog serve
  homog serve --port 0          (a free port)
  homog serve --port 8080 --open")]
pub struct ServeArgs {
    /// TCP port (0 = any free port).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Address to bind: loopback by default; anything else warns (the page has no login).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Open the page in the default browser (`xdg-open` / `open` with the URL only).
    #[arg(long)]
    pub open: bool,
}
