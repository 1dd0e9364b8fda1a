//! `homog robot calibrate|locate|map`: fixed-camera calibration from a cylindrical robot.

use anyhow::{bail, Result};
use clap::Args;

use crate::cmd::Status;

/// `homog robot`.
#[derive(Debug, Clone, Args)]
pub struct RobotArgs {}

/// Run `homog robot`.
pub fn run(_args: &RobotArgs) -> Result<Status> {
    bail!("homog robot: not implemented yet")
}
