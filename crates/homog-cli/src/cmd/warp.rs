//! `homog warp`: decode (with limits), warp with `homog_core::warp::warp_image`, encode.

use std::borrow::Cow;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use image::{ColorType, DynamicImage, ImageFormat};

use crate::cmd::Status;
use crate::config::WarpConfig;
use crate::input::read_homography;

/// Largest image (input or output) accepted, in pixels; largest decoded image, in bytes.
pub use homog_core::warp::{MAX_BYTES, MAX_PIXELS};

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

/// Decode an image (format guessed from its content) within [`MAX_PIXELS`] and [`MAX_BYTES`]
/// (`homog_core::warp::read_image`).
pub fn load_image(path: &Path) -> Result<DynamicImage> {
    Ok(homog_core::warp::read_image(path)?)
}

/// The image in a colour type the format can store (JPEG: no alpha, 8 bits; BMP/TGA: 8 bits;
/// PNG: no float).
fn storable(img: &DynamicImage, format: ImageFormat) -> Cow<'_, DynamicImage> {
    let c = img.color();
    let eight_bit = matches!(
        c,
        ColorType::L8 | ColorType::La8 | ColorType::Rgb8 | ColorType::Rgba8
    );
    let to8 = |img: &DynamicImage| match (c.has_color(), c.has_alpha()) {
        (false, false) => DynamicImage::ImageLuma8(img.to_luma8()),
        (false, true) => DynamicImage::ImageLumaA8(img.to_luma_alpha8()),
        (true, false) => DynamicImage::ImageRgb8(img.to_rgb8()),
        (true, true) => DynamicImage::ImageRgba8(img.to_rgba8()),
    };
    match format {
        ImageFormat::Jpeg => match c {
            ColorType::L8 | ColorType::Rgb8 => Cow::Borrowed(img),
            _ if c.has_color() => Cow::Owned(DynamicImage::ImageRgb8(img.to_rgb8())),
            _ => Cow::Owned(DynamicImage::ImageLuma8(img.to_luma8())),
        },
        ImageFormat::Png => match c {
            ColorType::Rgb32F => Cow::Owned(DynamicImage::ImageRgb16(img.to_rgb16())),
            ColorType::Rgba32F => Cow::Owned(DynamicImage::ImageRgba16(img.to_rgba16())),
            _ => Cow::Borrowed(img),
        },
        ImageFormat::Tiff => Cow::Borrowed(img),
        _ if eight_bit => Cow::Borrowed(img),
        _ => Cow::Owned(to8(img)),
    }
}

/// Encode `img` to `path`, the format from the extension.
pub fn save_image(img: &DynamicImage, path: &Path) -> Result<()> {
    let name = path.display().to_string();
    let format = ImageFormat::from_path(path).map_err(|_| {
        anyhow!("{name}: unknown image format (use .png, .jpg, .bmp, .tif or .tga)")
    })?;
    storable(img, format)
        .save_with_format(path, format)
        .with_context(|| name.clone())
}
