//! `homog offside SCENE.json` and `homog distance SCENE.json`: the tira-teima on a scene file.

use anyhow::{bail, Result};
use clap::Args;

use crate::cmd::Status;

/// `homog offside`.
#[derive(Debug, Clone, Args)]
pub struct OffsideArgs {}

/// `homog distance`.
#[derive(Debug, Clone, Args)]
pub struct DistanceArgs {}

/// Run `homog offside`.
pub fn run_offside(_args: &OffsideArgs) -> Result<Status> {
    bail!("homog offside: not implemented yet")
}

/// Run `homog distance`.
pub fn run_distance(_args: &DistanceArgs) -> Result<Status> {
    bail!("homog distance: not implemented yet")
}
