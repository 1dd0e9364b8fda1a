//! The flags of `homog offside` and `homog distance` (the actions are `cmd/offside.rs`).

use std::path::PathBuf;

use clap::Args;

/// The scene file's documentation, shared by both commands' help.
macro_rules! scene_doc {
    () => {
        "\
Scene file (JSON):
  {\"pitch\": {\"length\": 105, \"width\": 68} | \"seed000\",          (optional; default 105 × 68)
   \"frame\": \"frame.png\",                                         (optional; for pictures)
   \"clicks\": [{\"landmark\": \"centre_mark\", \"px\": [u, v]},        (≥ 4 landmark clicks, by
              {\"pitch\": [x, y], \"px\": [u, v]}, …],               name or pitch metres)
   \"sigma_px\": 1.0,               landmark click noise σ (px)
   \"player_sigma_px\": null,       player/ball click noise (px; null = sigma_px)
   \"method\": \"auto\" | \"robust\",   exact at 4, least squares + LM above; robust on request
   \"uncertainty\": \"auto\" | \"first_order\" | \"sampled\",
   \"attacking\": \"right\" | \"left\", right = towards x = length
   \"attacker\": [u, v] (or \"attackers\": [[u, v], …]), \"defenders\": [[u, v], …],
   \"ball\": [u, v] (optional),
   \"distances\": [{\"name\": \"wall\", \"from\": [u, v], \"to\": [u, v]}]}
Pixels: origin at the centre of the top-left pixel, x right, y down. Pitch: metres, origin at
a corner, x along the touchline, y along the goal line. `homog pitch landmarks` lists the names.

Output (JSON): \"calibration\" (\"H\" pitch → image, \"clicks\" with each residual_px, \"rms_px\",
\"uncertainty\"), then \"verdicts\" (offside: offside, margin {value, std, ci95} in m, positive =
beyond the line, too_close_to_call, defined_by, defining_defender, line_x, line_image) and
\"distances\" (each value/std/ci95 in m). Exit code 1 when the clicks do not determine the view
(collinear landmarks on the pitch, near-degenerate view), 2 for a bad scene file.

"
    };
}

/// `homog offside`.
#[derive(Debug, Clone, Args)]
#[command(after_help = concat!("\
Law 11: the offside line is the second-last defender marked (with one marked, that one), or
the ball if it is nearer the goal line, or the halfway line (no offside in one's own half);
level is onside.

", scene_doc!(), "Examples:
  homog offside scene.json
  homog offside scene.json | jq .verdicts
  homog offside scene.json --draw overlay.png --birds-eye top.png
  homog offside scene.json --snap --draw overlay.png"))]
pub struct OffsideArgs {
    /// The scene file (JSON; see --help).
    pub scene: PathBuf,
    /// Draw the calibration (markings as it sees them, clicked landmarks with residuals) and
    /// the first attacker's offside lines, margin and interval on the scene's frame, and write
    /// it to this image (format from the extension). Needs the scene's "frame".
    #[arg(long, value_name = "OUT.png")]
    pub draw: Option<PathBuf>,
    /// Write the bird's-eye view (top-down pitch with the players, the ball and the offside
    /// line; over the rectified frame when the scene has one, a plain diagram otherwise).
    #[arg(long = "birds-eye", value_name = "OUT.png")]
    pub birds_eye: Option<PathBuf>,
    /// Refine the clicked calibration against the painted lines of the scene's frame before
    /// judging (reported under "snap"; exit 1 when the lines are not found near the clicks'
    /// projection, or when the snapped calibration does not reproduce the clicks within their
    /// σ — it locked onto another painted line). Needs the scene's "frame".
    #[arg(long)]
    pub snap: bool,
    /// Draw the 9.15 m free-kick circle about the ball (with --draw / --birds-eye).
    #[arg(long = "free-kick-circle")]
    pub free_kick_circle: bool,
}

/// `homog distance`.
#[derive(Debug, Clone, Args)]
#[command(after_help = concat!(scene_doc!(), "Examples:
  homog distance scene.json
  homog distance scene.json | jq .distances"))]
pub struct DistanceArgs {
    /// The scene file (JSON; see --help).
    pub scene: PathBuf,
}
