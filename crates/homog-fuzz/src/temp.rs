//! A scratch file per call for the entry points that read a path (`InputPath`, `read_image`):
//! the fuzz input is written to it, read back by the entry point, and removed.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A file in the temp directory holding `data`, removed on drop. Unique per process and call,
/// so the replay test's threads do not share one.
pub struct TempFile {
    path: PathBuf,
}

impl TempFile {
    /// Write `data` to a fresh file named `homog-fuzz-<pid>-<n>.<ext>`.
    pub fn new(data: &[u8], ext: &str) -> TempFile {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("homog-fuzz-{}-{n}.{ext}", std::process::id()));
        std::fs::write(&path, data).expect("cannot write the fuzz input to the temp directory");
        TempFile { path }
    }

    /// The file's path.
    pub fn path(&self) -> &std::path::Path {
        &self.path
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}
