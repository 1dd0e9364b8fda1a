//! The flags of `homog pitch` (the action is `cmd/pitch.rs`).

use clap::{Args, Subcommand, ValueEnum};

const PITCH_AFTER_HELP: &str = "\
Pitch coordinates: metres, origin at a corner, x along the touchline (0 … length), y along the
goal line (0 … width). `left` = the goal line at x = 0, `right` = at x = length; `bottom` =
the touchline at y = 0, `top` = at y = width.

Examples:
  homog pitch landmarks
  homog pitch landmarks --preset seed000 --format json
  homog pitch landmarks --length 100 --width 64";

/// `homog pitch`.
#[derive(Debug, Clone, Args)]
#[command(after_help = PITCH_AFTER_HELP)]
pub struct PitchArgs {
    /// What to show.
    #[command(subcommand)]
    pub what: PitchCommand,
}

/// `homog pitch` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum PitchCommand {
    /// List every named landmark: name, x, y (metres).
    #[command(after_help = PITCH_AFTER_HELP)]
    Landmarks(LandmarksArgs),
}

/// Output format of `homog pitch landmarks`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ListFormat {
    /// One landmark a line: `name x y`.
    Text,
    /// `{"pitch": {"length", "width"}, "landmarks": [{"name", "x", "y"}, …]}`.
    Json,
}

/// `homog pitch landmarks`.
#[derive(Debug, Clone, Args)]
pub struct LandmarksArgs {
    /// Pitch length (m, 90–120).
    #[arg(long, requires = "width", conflicts_with = "preset")]
    pub length: Option<f64>,
    /// Pitch width (m, 45–90).
    #[arg(long, requires = "length", conflicts_with = "preset")]
    pub width: Option<f64>,
    /// A preset: `standard` (105 × 68) or `seed000` (110 × 75).
    #[arg(long)]
    pub preset: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: ListFormat,
}
