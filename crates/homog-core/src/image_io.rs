//! Reading image files within decoding limits (feature `image`): PNG, JPEG, BMP, TIFF and TGA,
//! the format guessed from the file's content. The limits bound what a hostile or corrupt file
//! can make the decoder allocate: [`MAX_PIXELS`], [`MAX_BYTES`] and [`MAX_SIDE`].
#![deny(clippy::indexing_slicing)] // decodes user files

use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageReader, Limits};

use crate::error::{Error, Result};

/// Largest image accepted, in pixels.
pub const MAX_PIXELS: u64 = 100_000_000;
/// Largest decoded image accepted, in bytes.
pub const MAX_BYTES: u64 = 1 << 30;
/// Largest side accepted, in pixels.
pub const MAX_SIDE: u32 = 1 << 20;

/// Decode the image file at `path` (format guessed from its content) within [`MAX_PIXELS`],
/// [`MAX_BYTES`] and [`MAX_SIDE`]. The colour type is kept (8- or 16-bit, grey, RGB, alpha).
///
/// Errors: [`Error::Image`] whose reason starts with the file name, for a missing file, a
/// directory, an unknown, truncated or corrupt format, an empty (0-pixel) image, or an image
/// beyond the limits (checked from the header, before anything is allocated).
///
/// ```
/// use homog_core::image_io::read_image;
/// let path = std::env::temp_dir().join("homog_read_image_doc.png");
/// image::GrayImage::from_pixel(3, 2, image::Luma([7])).save(&path).unwrap();
/// let img = read_image(&path).unwrap();
/// assert_eq!((img.width(), img.height()), (3, 2));
/// assert!(read_image(std::path::Path::new("no_such.png")).unwrap_err().to_string().contains("no_such.png"));
/// ```
pub fn read_image(path: &Path) -> Result<DynamicImage> {
    let name = path.display().to_string();
    let fail = |reason: String| Error::Image {
        reason: format!("{name}: {reason}"),
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if meta.is_dir() {
        return Err(fail("is a directory".into()));
    }
    // a FIFO or device would block (or never end) where an image file needs its whole length
    if !meta.is_file() {
        return Err(fail("not a regular file (a FIFO, socket or device)".into()));
    }
    let mut reader = ImageReader::open(path)
        .map_err(|e| fail(e.to_string()))?
        .with_guessed_format()
        .map_err(|e| fail(e.to_string()))?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_BYTES);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(|e| fail(e.to_string()))?;
    let (w, h) = decoder.dimensions();
    let pixels = u64::from(w) * u64::from(h);
    if pixels == 0 {
        return Err(fail(format!("the image is empty ({w}x{h} pixels)")));
    }
    if pixels > MAX_PIXELS {
        return Err(fail(format!(
            "the image is {w}x{h} = {pixels} pixels, more than the limit of {MAX_PIXELS}"
        )));
    }
    if decoder.total_bytes() > MAX_BYTES {
        return Err(fail(format!(
            "the decoded image would take {} bytes, more than the limit of {MAX_BYTES}",
            decoder.total_bytes()
        )));
    }
    DynamicImage::from_decoder(decoder).map_err(|e| fail(e.to_string()))
}
