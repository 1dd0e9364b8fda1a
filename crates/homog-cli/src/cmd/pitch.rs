//! `homog pitch landmarks`: the pitch model's named landmarks.

use anyhow::Result;
use homog_core::pitch::Pitch;
use serde_json::json;

use crate::cli::pitch::{ListFormat, PitchArgs, PitchCommand};
use crate::cmd::Status;
use crate::output::{stdout, write_json};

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
