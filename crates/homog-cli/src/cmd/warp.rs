//! `homog warp`: decode (with limits), warp with `homog_core::warp::warp_image`, encode.

use anyhow::{bail, Result};

use crate::cmd::Status;
use crate::config::WarpConfig;
use crate::image_files::{load_image, save_image, MAX_BYTES, MAX_PIXELS};
use crate::input::read_homography;

/// Run `homog warp`.
pub fn run(cfg: &WarpConfig) -> Result<Status> {
    let h = read_homography(&cfg.homography)?;
    let img = load_image(&cfg.input)?;
    let (width, height) = cfg.size.unwrap_or((img.width(), img.height()));
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_PIXELS {
        bail!("--size: {width}x{height} is {pixels} pixels, more than the limit of {MAX_PIXELS}");
    }
    let bytes = pixels * u64::from(img.color().bytes_per_pixel());
    if bytes > MAX_BYTES {
        bail!("--size: a {width}x{height} output would take {bytes} bytes, more than the limit of {MAX_BYTES}");
    }
    let out = homog_core::warp::warp_image(&img, &h, width, height)?;
    save_image(&out, &cfg.output)?;
    Ok(Status::Success)
}
