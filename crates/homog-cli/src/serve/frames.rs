//! The frames a user opened: written to a per-run temporary folder (removed on exit, Ctrl-C
//! included) under server-chosen names, decoded with the core's image reader and its limits.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use image::RgbImage;

/// Largest upload accepted (bytes).
pub const MAX_UPLOAD_BYTES: usize = 32 << 20;
/// Frames kept at once; opening one more forgets the oldest.
pub const MAX_FRAMES: usize = 8;
/// Decoded bytes kept at once (the newest frame is always kept; older ones are forgotten
/// beyond this).
pub const MAX_DECODED_BYTES: usize = 1 << 30;

/// One opened frame.
pub struct Frame {
    /// The name the user's file had (for the exported scene; never used as a path).
    pub name: String,
    /// The encoded bytes as uploaded (served back by `GET /api/frame/{id}`).
    pub bytes: Vec<u8>,
    /// The content type of `bytes` (`image/png` or `image/jpeg`).
    pub mime: &'static str,
    /// The decoded frame.
    pub image: RgbImage,
}

/// The per-run folder and the frames in it.
pub struct Frames {
    dir: PathBuf,
    next_id: u64,
    stored: BTreeMap<u64, Frame>,
}

/// The content type of a PNG or JPEG file from its first bytes; other formats are refused.
fn sniff(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}

impl Frames {
    /// A new, empty folder under the system's temporary directory.
    pub fn new() -> Result<Frames> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir =
            std::env::temp_dir().join(format!("homog-serve-{}-{nanos:08x}", std::process::id()));
        std::fs::create_dir(&dir)
            .with_context(|| format!("{}: cannot create the frame folder", dir.display()))?;
        Ok(Frames {
            dir,
            next_id: 1,
            stored: BTreeMap::new(),
        })
    }

    /// The folder (removed by [`Frames::remove_dir`] and on drop).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Store and decode an upload; returns its id. Errors (one line): too large, not a PNG or
    /// JPEG, or the core's decoding error (corrupt, truncated, beyond the pixel limits).
    pub fn add(&mut self, name: &str, bytes: Vec<u8>) -> Result<u64> {
        if bytes.len() > MAX_UPLOAD_BYTES {
            return Err(anyhow!(
                "frame: {} bytes, more than the upload limit of {MAX_UPLOAD_BYTES}",
                bytes.len()
            ));
        }
        let mime = sniff(&bytes).ok_or_else(|| anyhow!("frame: not a PNG or JPEG file"))?;
        let id = self.next_id;
        let ext = if mime == "image/png" { "png" } else { "jpg" };
        let path = self.dir.join(format!("frame-{id}.{ext}"));
        std::fs::write(&path, &bytes).context("frame: cannot store the upload")?;
        let decoded = homog_core::image_io::read_image(&path);
        let _ = std::fs::remove_file(&path);
        // The core's error names the server's file; the user knows the frame by its own name.
        let image = decoded
            .map_err(|e| {
                anyhow!(
                    "{}",
                    e.to_string().replace(&path.display().to_string(), "frame")
                )
            })?
            .to_rgb8();
        self.next_id += 1;
        let name: String = name.chars().filter(|c| !c.is_control()).take(200).collect();
        self.stored.insert(
            id,
            Frame {
                name,
                bytes,
                mime,
                image,
            },
        );
        let decoded =
            |m: &BTreeMap<u64, Frame>| m.values().map(|f| f.image.as_raw().len()).sum::<usize>();
        while self.stored.len() > MAX_FRAMES
            || (self.stored.len() > 1 && decoded(&self.stored) > MAX_DECODED_BYTES)
        {
            self.stored.pop_first();
        }
        Ok(id)
    }

    /// The frame with this id.
    pub fn get(&self, id: u64) -> Option<&Frame> {
        self.stored.get(&id)
    }

    /// Remove the folder and everything in it.
    pub fn remove_dir(&self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        self.remove_dir();
    }
}
