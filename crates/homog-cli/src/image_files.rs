//! Image files of the commands that read or write pictures (`warp`, `offside`, `robot`):
//! decoding within homog-core's limits, and encoding in a colour type the output format
//! (chosen by the file's extension) can store.

use std::borrow::Cow;
use std::path::Path;

use anyhow::{anyhow, Context, Result};
use image::{ColorType, DynamicImage, ImageFormat};

/// Largest decoded image accepted, in bytes.
pub use homog_core::image_io::MAX_BYTES;
/// Largest image (input or output) accepted, in pixels.
pub use homog_core::image_io::MAX_PIXELS;

/// Decode an image (format guessed from its content) within the decoding limits of
/// [`homog_core::image_io::read_image`] ([`MAX_PIXELS`] pixels, [`MAX_BYTES`] bytes).
pub fn load_image(path: &Path) -> Result<DynamicImage> {
    Ok(homog_core::image_io::read_image(path)?)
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
