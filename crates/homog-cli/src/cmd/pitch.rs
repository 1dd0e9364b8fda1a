//! `homog pitch landmarks`: the pitch model's named landmarks.

use anyhow::{bail, Result};
use clap::Args;

use crate::cmd::Status;

/// `homog pitch`.
#[derive(Debug, Clone, Args)]
pub struct PitchArgs {}

/// Run `homog pitch`.
pub fn run(_args: &PitchArgs) -> Result<Status> {
    bail!("homog pitch: not implemented yet")
}
