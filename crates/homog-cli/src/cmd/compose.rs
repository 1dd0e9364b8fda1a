//! `homog compose A B`: print A ∘ B (apply B first), matrix A·B.

use std::io::Write;

use anyhow::{bail, Result};

use crate::cmd::Status;
use crate::config::HOpConfig;
use crate::input::read_homography;
use crate::output::{self, HFile};

/// Run `homog compose`.
pub fn run(cfg: &HOpConfig) -> Result<Status> {
    let [a, b] = cfg.inputs.as_slice() else {
        bail!("compose takes two H files, got {}", cfg.inputs.len());
    };
    let (a, b) = (read_homography(a)?, read_homography(b)?);
    let ab = a.compose(&b).normalized(cfg.normalize);
    let mut out = output::stdout();
    output::write_h(&mut out, cfg.format, &ab.to_rows(), &HFile::from(&ab))?;
    out.flush()?;
    Ok(Status::Success)
}
