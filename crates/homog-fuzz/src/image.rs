//! Target `image`: the image reader `homog_core::image_io::read_image` (PNG, JPEG, BMP, TIFF,
//! TGA, the format guessed from the content, within the decoding limits), fed the bytes
//! through a temp file (the reader takes a path, as every caller has one). The first byte picks
//! the file's extension, which the reader falls back to when the content has no magic number
//! (TGA has none): `.png`, `.jpg`, `.bmp`, `.tif`, `.tga` or an unknown `.img`.

use homog_core::image_io::{read_image, MAX_PIXELS};

use crate::check;
use crate::temp::TempFile;

/// The extensions the first byte picks from.
const EXTENSIONS: [&str; 6] = ["png", "jpg", "bmp", "tif", "tga", "img"];

/// Decode `data[1..]` as an image file named with the extension picked by `data[0]`.
pub fn image(data: &[u8]) {
    let Some((&pick, body)) = data.split_first() else {
        return;
    };
    let file = TempFile::new(body, EXTENSIONS[usize::from(pick) % EXTENSIONS.len()]);
    match read_image(file.path()) {
        Ok(img) => {
            let (w, h) = (img.width(), img.height());
            assert!(w > 0 && h > 0, "Ok with an empty image {w}x{h}");
            assert!(
                u64::from(w) * u64::from(h) <= MAX_PIXELS,
                "{w}x{h} beyond the limit"
            );
            // The conversion the detectors make; must not panic on any decoded colour type.
            let grey = img.to_luma8();
            assert_eq!(grey.dimensions(), (w, h));
        }
        Err(e) => {
            check::error(&e);
            let name = file.path().display().to_string();
            assert!(
                e.to_string().contains(&name),
                "error does not name the file: {e}"
            );
        }
    }
}
