//! `homog demo`'s robot section.

use std::io::Write;

use anyhow::Result;

/// The demo section (writes its report to `w`).
#[allow(clippy::unnecessary_wraps)] // replaced by the real section
pub fn section(_w: &mut dyn Write) -> Result<()> {
    Ok(())
}
