//! `homog invert`: print H⁻¹.

use std::io::Write;

use anyhow::{anyhow, Result};

use crate::cmd::Status;
use crate::config::HOpConfig;
use crate::input::read_homography;
use crate::output::{self, HFile};

/// Run `homog invert`.
pub fn run(cfg: &HOpConfig) -> Result<Status> {
    let [input] = cfg.inputs.as_slice() else {
        return Err(anyhow!("invert takes one H file, got {}", cfg.inputs.len()));
    };
    let h = read_homography(input)?;
    let inv = h
        .inverse()
        .ok_or_else(|| anyhow!("{}: the homography is not invertible", input.name()))?
        .normalized(cfg.normalize);
    let mut out = output::stdout();
    output::write_h(&mut out, cfg.format, &inv.to_rows(), &HFile::from(&inv))?;
    out.flush()?;
    Ok(Status::Success)
}
