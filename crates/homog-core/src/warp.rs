//! Warping an image by a homography (bilinear interpolation, inverse mapping).
//!
//! Conventions (as everywhere in the crate): `H` maps a **source** point to a **destination**
//! point, `x_dst ~ H · x_src`; pixel coordinates have their origin at the centre of the
//! top-left pixel, x right, y down. The warp fills every output pixel `p` by sampling the input
//! at `H⁻¹ · p` with bilinear interpolation:
//!
//! * a neighbour that falls outside the input contributes the fill value `0` (black, or
//!   transparent for images with alpha), so the border fades out over one pixel, like OpenCV's
//!   `BORDER_CONSTANT`;
//! * output pixels whose pre-image lies on the far side of the input's vanishing line (where
//!   the projective map "wraps around") are left at `0` rather than showing a mirrored copy;
//! * an identity `H` reproduces the input exactly.
//!
//! The kernel is [`warp_raw`](crate::warp::warp_raw) (interleaved samples, `u8`, `u16` or
//! `f32`); [`warp_image`](crate::warp::warp_image) wraps it for [`image::DynamicImage`]. Per
//! output row it precomputes the homogeneous row start, so a pixel costs one division and four
//! taps per channel; it allocates nothing per pixel, works in cache-sized tiles, and runs bands
//! of rows in parallel on rayon's pool (with the `rayon` feature; one after the other without
//! it, with the same result).

use image::{DynamicImage, ImageBuffer, Pixel};
use nalgebra::{Matrix3, Vector3};
#[cfg(feature = "rayon")]
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::homography::Homography;

/// A channel sample type that [`warp_raw`] can interpolate (`u8`, `u16`, `f32`).
pub trait Sample: Copy + Default + Send + Sync + 'static {
    /// The sample as `f32` (integers keep their raw value, e.g. `0 ..= 255` for `u8`).
    fn to_f32(self) -> f32;
    /// The sample from an interpolated `f32`: rounded to nearest and saturated for integers,
    /// unchanged for `f32`.
    fn from_f32(v: f32) -> Self;
}

impl Sample for u8 {
    #[inline]
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
    #[inline]
    fn from_f32(v: f32) -> Self {
        // `as` saturates (and maps NaN to 0).
        (v + 0.5) as u8
    }
}

impl Sample for u16 {
    #[inline]
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
    #[inline]
    fn from_f32(v: f32) -> Self {
        (v + 0.5) as u16
    }
}

impl Sample for f32 {
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn from_f32(v: f32) -> Self {
        v
    }
}

/// Warp an interleaved image buffer by `h` (`x_dst ~ H · x_src`) into `dst`.
///
/// `src` holds `src_width × src_height` pixels of `channels` samples each (row-major, no row
/// padding), `dst` likewise `dst_width × dst_height`; every sample of `dst` is written. Output
/// pixels whose pre-image `H⁻¹ · p` falls outside the input are `0` (see the module docs for
/// the border rule).
///
/// Errors: [`Error::InvalidOption`] for `channels` outside `1 ..= 4`,
/// [`Error::LengthMismatch`] when a buffer's length does not match its dimensions, and
/// [`Error::Numerical`] if `H` cannot be inverted numerically.
///
/// ```
/// use homog_core::{warp::warp_raw, Homography};
/// // 3×1 grey image, shifted right by one pixel.
/// let src = [10u8, 20, 30];
/// let shift = Homography::from_rows([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
/// let mut dst = [0u8; 3];
/// warp_raw(&src, 3, 1, 1, &shift, &mut dst, 3, 1).unwrap();
/// assert_eq!(dst, [0, 10, 20]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn warp_raw<T: Sample>(
    src: &[T],
    src_width: usize,
    src_height: usize,
    channels: usize,
    h: &Homography,
    dst: &mut [T],
    dst_width: usize,
    dst_height: usize,
) -> Result<()> {
    if !(1..=4).contains(&channels) {
        return Err(Error::InvalidOption {
            name: "channels",
            reason: format!("must be 1, 2, 3 or 4, got {channels}"),
        });
    }
    let expect = |what, got: usize, w: usize, hh: usize| {
        let expected = w.saturating_mul(hh).saturating_mul(channels);
        if got == expected {
            Ok(())
        } else {
            Err(Error::LengthMismatch {
                what,
                expected,
                got,
            })
        }
    };
    expect("src", src.len(), src_width, src_height)?;
    expect("dst", dst.len(), dst_width, dst_height)?;
    if dst.is_empty() {
        return Ok(());
    }
    let m = inverse_map(h, src_width, src_height)?;
    let geo = Geometry {
        m,
        src_width,
        src_height,
        dst_width,
    };
    match channels {
        1 => warp_rows::<T, 1>(src, &geo, dst),
        2 => warp_rows::<T, 2>(src, &geo, dst),
        3 => warp_rows::<T, 3>(src, &geo, dst),
        _ => warp_rows::<T, 4>(src, &geo, dst),
    }
    Ok(())
}

/// Warp `input` by `h` (`x_dst ~ H · x_src`) into a new `width × height` image of the same
/// colour type (bilinear, inverse mapping; uncovered pixels are `0` — black, or transparent
/// with alpha). See the module docs for the conventions.
///
/// 8- and 16-bit and `f32` images keep their sample type; any other colour type is converted
/// to `Rgba32F` first.
///
/// Errors: [`Error::InvalidOption`] for a zero `width` or `height`, and [`Error::Numerical`]
/// if `H` cannot be inverted numerically.
///
/// ```
/// use homog_core::{warp::warp_image, Homography};
/// use image::{DynamicImage, GrayImage, Luma};
/// let img = GrayImage::from_fn(4, 4, |x, y| Luma([(10 * x + 50 * y) as u8]));
/// // Translate by (+1, +2): output pixel (x, y) shows input pixel (x − 1, y − 2).
/// let h = Homography::from_rows([[1.0, 0.0, 1.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]]).unwrap();
/// let out = warp_image(&DynamicImage::ImageLuma8(img), &h, 4, 4).unwrap().into_luma8();
/// assert_eq!(out.get_pixel(3, 3).0, [20 + 50]);
/// assert_eq!(out.get_pixel(0, 0).0, [0]); // pre-image (−1, −2) is outside the input
/// ```
pub fn warp_image(
    input: &DynamicImage,
    h: &Homography,
    width: u32,
    height: u32,
) -> Result<DynamicImage> {
    if width == 0 || height == 0 {
        return Err(Error::InvalidOption {
            name: "size",
            reason: format!("the output size must be positive, got {width}×{height}"),
        });
    }
    Ok(match input {
        DynamicImage::ImageLuma8(b) => DynamicImage::ImageLuma8(warp_buffer(b, h, width, height)?),
        DynamicImage::ImageLumaA8(b) => {
            DynamicImage::ImageLumaA8(warp_buffer(b, h, width, height)?)
        }
        DynamicImage::ImageRgb8(b) => DynamicImage::ImageRgb8(warp_buffer(b, h, width, height)?),
        DynamicImage::ImageRgba8(b) => DynamicImage::ImageRgba8(warp_buffer(b, h, width, height)?),
        DynamicImage::ImageLuma16(b) => {
            DynamicImage::ImageLuma16(warp_buffer(b, h, width, height)?)
        }
        DynamicImage::ImageLumaA16(b) => {
            DynamicImage::ImageLumaA16(warp_buffer(b, h, width, height)?)
        }
        DynamicImage::ImageRgb16(b) => DynamicImage::ImageRgb16(warp_buffer(b, h, width, height)?),
        DynamicImage::ImageRgba16(b) => {
            DynamicImage::ImageRgba16(warp_buffer(b, h, width, height)?)
        }
        DynamicImage::ImageRgb32F(b) => {
            DynamicImage::ImageRgb32F(warp_buffer(b, h, width, height)?)
        }
        DynamicImage::ImageRgba32F(b) => {
            DynamicImage::ImageRgba32F(warp_buffer(b, h, width, height)?)
        }
        other => DynamicImage::ImageRgba32F(warp_buffer(&other.to_rgba32f(), h, width, height)?),
    })
}

fn warp_buffer<P>(
    img: &ImageBuffer<P, Vec<P::Subpixel>>,
    h: &Homography,
    width: u32,
    height: u32,
) -> Result<ImageBuffer<P, Vec<P::Subpixel>>>
where
    P: Pixel,
    P::Subpixel: Sample,
{
    let mut out = ImageBuffer::<P, Vec<P::Subpixel>>::new(width, height);
    warp_raw(
        img.as_raw(),
        img.width() as usize,
        img.height() as usize,
        usize::from(P::CHANNEL_COUNT),
        h,
        &mut out,
        width as usize,
        height as usize,
    )?;
    Ok(out)
}

/// `H⁻¹`, signed so that an output pixel is valid exactly when its pre-image has a positive
/// homogeneous coordinate (same side of the vanishing line as the input's centre).
fn inverse_map(h: &Homography, src_width: usize, src_height: usize) -> Result<Matrix3<f64>> {
    let hm = h.matrix();
    let inv = hm.try_inverse().ok_or(Error::Numerical {
        stage: "warp: inverse of H",
    })?;
    // For q = H⁻¹·p and the pre-image x = q / q.z, H·x = p / q.z: the forward homogeneous
    // coordinate of x has the sign of q.z. Valid pre-images share the sign of the centre's.
    let centre = Vector3::new(
        (src_width as f64 - 1.0) * 0.5,
        (src_height as f64 - 1.0) * 0.5,
        1.0,
    );
    let w_centre = (hm * centre).z;
    Ok(if w_centre < 0.0 { -inv } else { inv })
}

struct Geometry {
    m: Matrix3<f64>,
    src_width: usize,
    src_height: usize,
    dst_width: usize,
}

/// Output rows per tile.
const BAND: usize = 32;
/// Output columns per tile.
const STRIP: usize = 128;

/// Relative size of the homogeneous coordinate below which a pre-image is at infinity.
const W_EPSILON: f64 = 1e-12;

/// Warp every band of `BAND` output rows, in parallel (rayon).
#[cfg(feature = "rayon")]
fn warp_rows<T: Sample, const C: usize>(src: &[T], g: &Geometry, dst: &mut [T]) {
    let row_len = g.dst_width * C;
    dst.par_chunks_mut(BAND * row_len)
        .enumerate()
        .for_each(|(band_index, band)| warp_band::<T, C>(src, g, band_index, band));
}

/// Warp every band of `BAND` output rows, one after the other (no `rayon` feature).
#[cfg(not(feature = "rayon"))]
fn warp_rows<T: Sample, const C: usize>(src: &[T], g: &Geometry, dst: &mut [T]) {
    let row_len = g.dst_width * C;
    dst.chunks_mut(BAND * row_len)
        .enumerate()
        .for_each(|(band_index, band)| warp_band::<T, C>(src, g, band_index, band));
}

/// Warp one band of output rows (rows `band_index · BAND …`), in tiles of `STRIP` columns so
/// that the input pixels a tile reads stay in cache.
fn warp_band<T: Sample, const C: usize>(
    src: &[T],
    g: &Geometry,
    band_index: usize,
    band: &mut [T],
) {
    let m = &g.m;
    let (sw, sh) = (g.src_width, g.src_height);
    let (swf, shf) = (sw as f64, sh as f64);
    let stride = sw * C;
    let w_min = W_EPSILON * m.row(2).abs().sum();
    let row_len = g.dst_width * C;
    {
        for i0 in (0..g.dst_width).step_by(STRIP) {
            let i1 = (i0 + STRIP).min(g.dst_width);
            for (r, row) in band.chunks_exact_mut(row_len).enumerate() {
                let jf = (band_index * BAND + r) as f64;
                // Homogeneous pre-image of (0, j): the row start; each step in x adds column 0.
                let bx = m[(0, 1)] * jf + m[(0, 2)];
                let by = m[(1, 1)] * jf + m[(1, 2)];
                let bw = m[(2, 1)] * jf + m[(2, 2)];
                for (i, px) in (i0..i1).zip(row[i0 * C..i1 * C].chunks_exact_mut(C)) {
                    let fi = i as f64;
                    let w = m[(2, 0)] * fi + bw;
                    // NaN-safe: a NaN fails every comparison.
                    let in_front = w > w_min;
                    if !in_front {
                        px.fill(T::default());
                        continue;
                    }
                    let inv_w = 1.0 / w;
                    let x = (m[(0, 0)] * fi + bx) * inv_w;
                    let y = (m[(1, 0)] * fi + by) * inv_w;
                    let inside = x > -1.0 && x < swf && y > -1.0 && y < shf;
                    if !inside {
                        px.fill(T::default());
                        continue;
                    }
                    // floor without a libm call: x + 1 > 0, so truncation is floor.
                    let (x0, y0) = ((x + 1.0) as isize - 1, (y + 1.0) as isize - 1);
                    let (fx, fy) = ((x - x0 as f64) as f32, (y - y0 as f64) as f32);
                    if x0 >= 0 && y0 >= 0 && (x0 as usize) + 1 < sw && (y0 as usize) + 1 < sh {
                        // All four taps inside (the common case): two 2-pixel runs, separable lerp.
                        let base = (y0 as usize) * stride + (x0 as usize) * C;
                        let top = &src[base..base + 2 * C];
                        let bottom = &src[base + stride..base + stride + 2 * C];
                        for c in 0..C {
                            let (p00, p10) = (top[c].to_f32(), top[C + c].to_f32());
                            let (p01, p11) = (bottom[c].to_f32(), bottom[C + c].to_f32());
                            let t = p00 + fx * (p10 - p00);
                            let b = p01 + fx * (p11 - p01);
                            px[c] = T::from_f32(t + fy * (b - t));
                        }
                    } else {
                        // Near the border: taps outside the input contribute the fill value 0.
                        let weights = [
                            (1.0 - fx) * (1.0 - fy),
                            fx * (1.0 - fy),
                            (1.0 - fx) * fy,
                            fx * fy,
                        ];
                        let offsets = [(0, 0), (1, 0), (0, 1), (1, 1)];
                        let mut acc = [0.0f32; C];
                        for ((dx, dy), wt) in offsets.iter().zip(weights) {
                            let (xt, yt) = (x0 + dx, y0 + dy);
                            if xt < 0 || yt < 0 || xt as usize >= sw || yt as usize >= sh {
                                continue;
                            }
                            let t = (yt as usize) * stride + (xt as usize) * C;
                            let s = &src[t..t + C];
                            for c in 0..C {
                                acc[c] += wt * s[c].to_f32();
                            }
                        }
                        for c in 0..C {
                            px[c] = T::from_f32(acc[c]);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{Rgb, RgbImage};

    fn gradient(w: u32, h: u32) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| {
            Rgb([
                (x * 7 % 256) as u8,
                (y * 5 % 256) as u8,
                ((x + y) % 256) as u8,
            ])
        })
    }

    #[test]
    fn identity_reproduces_the_input() {
        let img = gradient(17, 9);
        let out = warp_image(
            &DynamicImage::ImageRgb8(img.clone()),
            &Homography::identity(),
            17,
            9,
        )
        .unwrap();
        assert_eq!(out.into_rgb8(), img);
    }

    #[test]
    fn integer_shift_across_tiles_and_bands() {
        // Larger than one tile (STRIP columns × BAND rows) in both directions.
        let img = gradient(300, 70);
        let h = Homography::from_rows([[1.0, 0.0, 3.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]]).unwrap();
        let out = warp_image(&DynamicImage::ImageRgb8(img.clone()), &h, 301, 71)
            .unwrap()
            .into_rgb8();
        for (x, y, p) in out.enumerate_pixels() {
            let expect = if x >= 3 && y >= 2 && x - 3 < 300 && y - 2 < 70 {
                img.get_pixel(x - 3, y - 2).0
            } else {
                [0, 0, 0]
            };
            assert_eq!(p.0, expect, "pixel ({x}, {y})");
        }
    }

    #[test]
    fn half_pixel_shift_averages_neighbours() {
        let src = [0u8, 100, 200, 100];
        let h = Homography::from_rows([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
        let mut dst = [0u8; 4];
        warp_raw(&src, 4, 1, 1, &h, &mut dst, 4, 1).unwrap();
        // pre-images −0.5, 0.5, 1.5, 2.5: the first fades with the zero fill.
        assert_eq!(dst, [0, 50, 150, 150]);
    }

    #[test]
    fn scaling_with_sixteen_bit_and_float_samples() {
        let src16 = [0u16, 1000, 2000, 3000];
        let half =
            Homography::from_rows([[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
        let mut dst16 = [0u16; 7];
        warp_raw(&src16, 4, 1, 1, &half, &mut dst16, 7, 1).unwrap();
        assert_eq!(dst16, [0, 500, 1000, 1500, 2000, 2500, 3000]);
        let srcf = [0.0f32, 1.0];
        let mut dstf = [9.0f32; 3];
        warp_raw(&srcf, 2, 1, 1, &half, &mut dstf, 3, 1).unwrap();
        assert_eq!(dstf, [0.0, 0.5, 1.0]);
    }

    #[test]
    fn far_side_of_the_vanishing_line_is_left_empty() {
        // H⁻¹ = [[1,0,0],[0,1,0],[1,0,−2]]: the vanishing line x = 1 splits the 4×4 input; its
        // centre (1.5, 1.5) is in front, input column 0 behind.
        let h =
            Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.0, -0.5]]).unwrap();
        let img = RgbImage::from_pixel(4, 4, Rgb([255, 255, 255]));
        let out = warp_image(&DynamicImage::ImageRgb8(img), &h, 8, 4)
            .unwrap()
            .into_rgb8();
        // Output (3, 1) comes from input (3, 1), in front: covered.
        assert_eq!(out.get_pixel(3, 1).0, [255, 255, 255]);
        // Output (0, 0) would come from input (0, 0), which lies behind: left empty.
        assert_eq!(out.get_pixel(0, 0).0, [0, 0, 0]);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let h = Homography::identity();
        let mut dst = [0u8; 4];
        assert!(matches!(
            warp_raw(&[0u8; 3], 2, 2, 1, &h, &mut dst, 2, 2),
            Err(Error::LengthMismatch { what: "src", .. })
        ));
        assert!(matches!(
            warp_raw(&[0u8; 4], 2, 2, 5, &h, &mut dst, 2, 2),
            Err(Error::InvalidOption { .. })
        ));
        let img = DynamicImage::ImageRgb8(gradient(2, 2));
        assert!(warp_image(&img, &h, 0, 3).is_err());
        // An empty input gives an all-zero output without panicking.
        let empty = DynamicImage::ImageRgb8(RgbImage::new(0, 0));
        let out = warp_image(&empty, &h, 3, 3).unwrap().into_rgb8();
        assert!(out.pixels().all(|p| p.0 == [0, 0, 0]));
    }

    /// Full-HD smoke test (run with `cargo test -p homog-core --release -- --ignored`; time it
    /// with `homog warp` in release, see the CLI docs).
    #[test]
    #[ignore = "large image; a smoke test for release builds"]
    fn full_hd_rgb_warp() {
        let img = gradient(1920, 1080);
        let h = Homography::from_rows([[0.9, 0.05, 30.0], [-0.04, 0.95, 20.0], [2e-5, 1e-5, 1.0]])
            .unwrap();
        let out = warp_image(&DynamicImage::ImageRgb8(img), &h, 1920, 1080).unwrap();
        assert_eq!((out.width(), out.height()), (1920, 1080));
    }
}
