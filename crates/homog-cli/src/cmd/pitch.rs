//! `homog pitch landmarks`: the pitch model's named landmarks.

use anyhow::Result;
use clap::{Args, Subcommand, ValueEnum};
use homog_core::pitch::Pitch;
use serde_json::json;

use crate::cmd::Status;
use crate::output::{stdout, write_json};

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

/// Run `homog pitch`.
pub fn run(args: &PitchArgs) -> Result<Status> {
    let PitchCommand::Landmarks(a) = &args.what;
    let pitch = match (&a.preset, a.length, a.width) {
        (Some(p), _, _) => Pitch::preset(p)?,
        (None, Some(l), Some(w)) => Pitch::new(l, w)?,
        _ => Pitch::default(),
    };
    let mut out = stdout();
    let lm = pitch.landmarks();
    match a.format {
        ListFormat::Text => {
            let width = lm.iter().map(|l| l.name.len()).max().unwrap_or(0);
            for l in &lm {
                writeln!(
                    out,
                    "{:width$}  {:>8.3}  {:>7.3}",
                    l.name, l.position.x, l.position.y
                )?;
            }
        }
        ListFormat::Json => {
            let list: Vec<_> = lm
                .iter()
                .map(|l| json!({"name": l.name, "x": l.position.x, "y": l.position.y}))
                .collect();
            write_json(
                &mut out,
                &json!({"pitch": {"length": pitch.length(), "width": pitch.width()}, "landmarks": list}),
            )?;
        }
    }
    out.flush()?;
    Ok(Status::Success)
}

use std::io::Write as _;
