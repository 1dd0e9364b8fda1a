//! What every section of `homog demo` shares: the signature of a section and the note said
//! after its timings. `demo.rs` lists the sections; each section file (`demo_tira_teima.rs`,
//! `demo_robot.rs`) imports this file and nothing of `demo.rs`.

use std::io::Write;

use anyhow::Result;

/// One section of the report: writes its part to `w`.
pub type Section = fn(&mut dyn Write) -> Result<()>;

/// Said after a timing: debug builds are several times slower than release builds.
pub const BUILD: &str = if cfg!(debug_assertions) {
    " (debug build)"
} else {
    ""
};
