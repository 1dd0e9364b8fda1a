//! Drawing primitives for the tira-teima pictures (feature `image`): thick anti-aliased
//! polylines, discs, crosses and text labels on an [`RgbImage`], built on `imageproc`'s
//! anti-aliased polygon fill and `ab_glyph` text with the bundled DejaVu Sans font.
//!
//! Coordinates are image pixels (origin at the centre of the top-left pixel, x right, y down),
//! as everywhere in the crate. Geometry far outside the image is clipped before it reaches the
//! rasteriser, so a pitch line that projects to ±10⁶ px costs nothing and cannot overflow.

use std::sync::OnceLock;

use ab_glyph::{FontRef, PxScale};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_antialiased_polygon_mut, draw_text_mut, text_size};
use imageproc::pixelops::interpolate;
use imageproc::point::Point;

use crate::error::{Error, Result};
use crate::types::Point2;

/// DejaVu Sans, subset to the characters the labels use (see `assets/README.md` for the
/// subset and `assets/DejaVuSans-LICENSE.txt` for its licence).
const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

/// Margin (px) by which geometry may extend past the image before it is clipped.
const CLIP_MARGIN: f64 = 64.0;

/// The bundled font, parsed once.
///
/// Errors: [`Error::Image`] if the bundled font cannot be parsed (a broken build).
///
/// ```
/// let font = homog_core::pitch::draw::font().unwrap();
/// # let _ = font;
/// ```
pub fn font() -> Result<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
        .ok_or_else(|| Error::Image {
            reason: "the bundled font (DejaVu Sans) could not be parsed".into(),
        })
}

/// Clip the segment `a`–`b` to the image rectangle grown by [`CLIP_MARGIN`] (Liang–Barsky);
/// `None` when nothing of it is inside or a coordinate is not finite.
fn clip_segment(a: Point2, b: Point2, width: u32, height: u32) -> Option<(Point2, Point2)> {
    if !(a.x.is_finite() && a.y.is_finite() && b.x.is_finite() && b.y.is_finite()) {
        return None;
    }
    let (x0, x1) = (-CLIP_MARGIN, f64::from(width) + CLIP_MARGIN);
    let (y0, y1) = (-CLIP_MARGIN, f64::from(height) + CLIP_MARGIN);
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - x0),
        (d.x, x1 - a.x),
        (-d.y, a.y - y0),
        (d.y, y1 - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then(|| (a + d * t0, a + d * t1))
}

fn to_point(p: Point2) -> Point<i32> {
    Point::new(p.x.round() as i32, p.y.round() as i32)
}

/// The signed distance of a point inside one edge of the clipping window at the given limit.
type EdgeDistance = fn(Point2, f64) -> f64;

/// Clip a convex polygon to the image rectangle grown by [`CLIP_MARGIN`] (Sutherland–Hodgman):
/// a huge shape (a width or radius of 1e300 px) keeps only its visible part, whose vertices
/// fit the `i32` pixel grid of the fill (imageproc's fill overflows beyond it). Empty when a
/// vertex is not finite.
fn clip_polygon(poly: &[Point2], width: u32, height: u32) -> Vec<Point2> {
    if !poly.iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
        return Vec::new();
    }
    let (x1, y1) = (
        f64::from(width) + CLIP_MARGIN,
        f64::from(height) + CLIP_MARGIN,
    );
    // each edge of the window as (signed distance inside, the edge's coordinate)
    let edges: [(EdgeDistance, f64); 4] = [
        (|p, _| p.x + CLIP_MARGIN, 0.0),
        (|p, lim| lim - p.x, x1),
        (|p, _| p.y + CLIP_MARGIN, 0.0),
        (|p, lim| lim - p.y, y1),
    ];
    let mut out = poly.to_vec();
    for (dist, lim) in edges {
        let input = std::mem::take(&mut out);
        for (i, &b) in input.iter().enumerate() {
            let a = input[(i + input.len() - 1) % input.len()];
            let (da, db) = (dist(a, lim), dist(b, lim));
            if (da >= 0.0) != (db >= 0.0) {
                out.push(a + (b - a) * (da / (da - db)));
            }
            if db >= 0.0 {
                out.push(b);
            }
        }
    }
    // a crossing computed from far-off vertices (1e300) carries their round-off: put it back
    // on the window, where it belongs
    for p in &mut out {
        p.x = p.x.clamp(-CLIP_MARGIN, x1);
        p.y = p.y.clamp(-CLIP_MARGIN, y1);
    }
    out
}

/// Fill a convex polygon (anti-aliased edges), clipped to the image first; vertices that round
/// to the same pixel are merged (imageproc refuses a closed or repeated path).
fn fill_polygon(img: &mut RgbImage, poly: &[Point2], colour: Rgb<u8>) {
    let poly = clip_polygon(poly, img.width(), img.height());
    let mut pts: Vec<Point<i32>> = Vec::with_capacity(poly.len());
    for p in &poly {
        let q = to_point(*p);
        if pts.last() != Some(&q) {
            pts.push(q);
        }
    }
    while pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    if pts.len() < 3 {
        // Degenerate (a sub-pixel feature): one pixel, if inside.
        if let Some(q) = pts.first() {
            if q.x >= 0 && q.y >= 0 && (q.x as u32) < img.width() && (q.y as u32) < img.height() {
                img.put_pixel(q.x as u32, q.y as u32, colour);
            }
        }
        return;
    }
    draw_antialiased_polygon_mut(img, &pts, colour, interpolate);
}

/// Draw the segment `a`–`b` as a band `width_px` wide with anti-aliased edges.
///
/// ```
/// use homog_core::pitch::draw::draw_segment;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(20, 10);
/// draw_segment(&mut img, Point2::new(2.0, 5.0), Point2::new(17.0, 5.0), Rgb([255, 0, 0]), 3.0);
/// assert_eq!(img.get_pixel(10, 5).0, [255, 0, 0]);
/// assert_eq!(img.get_pixel(10, 0).0, [0, 0, 0]);
/// ```
pub fn draw_segment(img: &mut RgbImage, a: Point2, b: Point2, colour: Rgb<u8>, width_px: f64) {
    let Some((a, b)) = clip_segment(a, b, img.width(), img.height()) else {
        return;
    };
    let d = b - a;
    let len = d.norm();
    let half = 0.5 * width_px.max(1.0);
    if !(len > 1e-9) {
        draw_disc(img, a, half, colour);
        return;
    }
    let n = nalgebra::Vector2::new(-d.y, d.x) * (half / len);
    fill_polygon(img, &[a + n, b + n, b - n, a - n], colour);
}

/// Draw a polyline (consecutive points joined) `width_px` wide, with round joins for widths
/// above 2 px.
///
/// ```
/// use homog_core::pitch::draw::draw_polyline;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(20, 20);
/// let pts = [Point2::new(2.0, 2.0), Point2::new(17.0, 2.0), Point2::new(17.0, 17.0)];
/// draw_polyline(&mut img, &pts, Rgb([0, 255, 0]), 2.0);
/// assert_eq!(img.get_pixel(17, 10).0, [0, 255, 0]);
/// ```
pub fn draw_polyline(img: &mut RgbImage, pts: &[Point2], colour: Rgb<u8>, width_px: f64) {
    for w in pts.windows(2) {
        draw_segment(img, w[0], w[1], colour, width_px);
    }
    if width_px > 2.0 && pts.len() > 2 {
        for p in &pts[1..pts.len() - 1] {
            draw_disc(img, *p, 0.5 * width_px, colour);
        }
    }
}

/// A filled ellipse about `centre` with semi-axes `rx_px` (along x) and `ry_px` (along y),
/// axis-aligned, anti-aliased edge.
///
/// ```
/// use homog_core::pitch::draw::draw_ellipse;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(20, 30);
/// draw_ellipse(&mut img, Point2::new(10.0, 15.0), 3.0, 10.0, Rgb([9, 9, 200]));
/// assert_eq!(img.get_pixel(10, 23).0, [9, 9, 200]);
/// assert_eq!(img.get_pixel(16, 15).0, [0, 0, 0]);
/// ```
pub fn draw_ellipse(img: &mut RgbImage, centre: Point2, rx_px: f64, ry_px: f64, colour: Rgb<u8>) {
    let (rx, ry) = (rx_px.max(0.5), ry_px.max(0.5));
    let r = rx.max(ry);
    if !(centre.x.is_finite() && centre.y.is_finite())
        || centre.x < -r - CLIP_MARGIN
        || centre.y < -r - CLIP_MARGIN
        || centre.x > f64::from(img.width()) + r + CLIP_MARGIN
        || centre.y > f64::from(img.height()) + r + CLIP_MARGIN
    {
        return;
    }
    let n = ((r * 2.0).ceil() as usize).clamp(8, 64);
    let poly: Vec<Point2> = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            Point2::new(centre.x + rx * t.cos(), centre.y + ry * t.sin())
        })
        .collect();
    fill_polygon(img, &poly, colour);
}

/// A filled disc of `radius_px` about `centre` (anti-aliased edge).
///
/// ```
/// use homog_core::pitch::draw::draw_disc;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(20, 20);
/// draw_disc(&mut img, Point2::new(10.0, 10.0), 4.0, Rgb([0, 0, 255]));
/// assert_eq!(img.get_pixel(10, 10).0, [0, 0, 255]);
/// assert_eq!(img.get_pixel(10, 16).0, [0, 0, 0]);
/// ```
pub fn draw_disc(img: &mut RgbImage, centre: Point2, radius_px: f64, colour: Rgb<u8>) {
    draw_ellipse(img, centre, radius_px, radius_px, colour);
}

/// A ring (the outline of a disc) of `radius_px`, `width_px` wide.
///
/// ```
/// use homog_core::pitch::draw::draw_ring;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(30, 30);
/// draw_ring(&mut img, Point2::new(15.0, 15.0), 10.0, Rgb([255, 255, 0]), 2.0);
/// assert_eq!(img.get_pixel(25, 15).0, [255, 255, 0]);
/// assert_eq!(img.get_pixel(15, 15).0, [0, 0, 0]);
/// ```
pub fn draw_ring(
    img: &mut RgbImage,
    centre: Point2,
    radius_px: f64,
    colour: Rgb<u8>,
    width_px: f64,
) {
    let n = ((radius_px * 0.5).ceil() as usize).clamp(16, 256);
    let pts: Vec<Point2> = (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            centre + nalgebra::Vector2::new(t.cos(), t.sin()) * radius_px
        })
        .collect();
    draw_polyline(img, &pts, colour, width_px);
}

/// A diagonal cross (×) of half-size `size_px` centred on `p`, `width_px` wide: the marker of
/// a clicked point.
///
/// ```
/// use homog_core::pitch::draw::draw_cross;
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::new(20, 20);
/// draw_cross(&mut img, Point2::new(10.0, 10.0), 5.0, Rgb([255, 0, 255]), 2.0);
/// assert_eq!(img.get_pixel(10, 10).0, [255, 0, 255]);
/// ```
pub fn draw_cross(img: &mut RgbImage, p: Point2, size_px: f64, colour: Rgb<u8>, width_px: f64) {
    let d1 = nalgebra::Vector2::new(size_px, size_px);
    let d2 = nalgebra::Vector2::new(size_px, -size_px);
    draw_segment(img, p - d1, p + d1, colour, width_px);
    draw_segment(img, p - d2, p + d2, colour, width_px);
}

/// Blend `colour` over the axis-aligned rectangle `[x0, x1) × [y0, y1)` (clipped) with
/// opacity `alpha` (0 … 1).
fn shade_rect(img: &mut RgbImage, x0: i64, y0: i64, x1: i64, y1: i64, colour: Rgb<u8>, alpha: f32) {
    let (w, h) = (i64::from(img.width()), i64::from(img.height()));
    for y in y0.clamp(0, h)..y1.clamp(0, h) {
        for x in x0.clamp(0, w)..x1.clamp(0, w) {
            let p = img.get_pixel_mut(x as u32, y as u32);
            *p = interpolate(colour, *p, alpha);
        }
    }
}

/// Where a label sits relative to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The label's top-left corner is at the anchor.
    TopLeft,
    /// The label's bottom-left corner is at the anchor.
    BottomLeft,
    /// The label is centred on the anchor.
    Centre,
}

/// Draw `text` (one line) at `at` in `colour`, `size_px` high, on a translucent dark box so
/// that it reads on grass and on white lines alike. The box is moved inside the image when
/// the anchor is near a border. Returns the box as `(x, y, width, height)` in pixels.
///
/// Errors: [`Error::Image`] if the bundled font cannot be parsed.
///
/// ```
/// use homog_core::pitch::draw::{draw_label, Anchor};
/// use homog_core::Point2;
/// use image::{Rgb, RgbImage};
/// let mut img = RgbImage::from_pixel(200, 40, Rgb([0, 128, 0]));
/// let (x, y, w, h) = draw_label(&mut img, Point2::new(5.0, 5.0), "offside +0.42 m", Rgb([255, 255, 255]), 16.0, Anchor::TopLeft).unwrap();
/// assert!(w > 50 && h >= 16 && x >= 0 && y >= 0);
/// // Some pixel of the box is now white text.
/// assert!((x..x + w as i64).any(|px| (y..y + h as i64).any(|py| img.get_pixel(px as u32, py as u32).0[0] > 200)));
/// ```
pub fn draw_label(
    img: &mut RgbImage,
    at: Point2,
    text: &str,
    colour: Rgb<u8>,
    size_px: f64,
    anchor: Anchor,
) -> Result<(i64, i64, u32, u32)> {
    let font = font()?;
    let scale = PxScale::from(size_px.max(4.0) as f32);
    let (tw, th) = text_size(scale, font, text);
    let pad = (size_px * 0.25).ceil() as u32;
    let (bw, bh) = (tw + 2 * pad, (size_px.ceil() as u32).max(th) + 2 * pad);
    let (ax, ay) = (at.x.round() as i64, at.y.round() as i64);
    let (mut x, mut y) = match anchor {
        Anchor::TopLeft => (ax, ay),
        Anchor::BottomLeft => (ax, ay - i64::from(bh)),
        Anchor::Centre => (ax - i64::from(bw) / 2, ay - i64::from(bh) / 2),
    };
    let (iw, ih) = (i64::from(img.width()), i64::from(img.height()));
    x = x.min(iw - i64::from(bw)).max(0);
    y = y.min(ih - i64::from(bh)).max(0);
    shade_rect(
        img,
        x,
        y,
        x + i64::from(bw),
        y + i64::from(bh),
        Rgb([0, 0, 0]),
        0.6,
    );
    draw_text_mut(
        img,
        colour,
        (x + i64::from(pad)) as i32,
        (y + i64::from(pad)) as i32,
        scale,
        font,
        text,
    );
    Ok((x, y, bw, bh))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_parts_and_drops_outside_ones() {
        let (a, b) =
            clip_segment(Point2::new(-1e9, 10.0), Point2::new(1e9, 10.0), 100, 50).unwrap();
        assert!((a.x + CLIP_MARGIN).abs() < 1e-6 && (b.x - 100.0 - CLIP_MARGIN).abs() < 1e-6);
        assert!(clip_segment(Point2::new(-1e9, -1e3), Point2::new(1e9, -1e3), 100, 50).is_none());
        assert!(clip_segment(Point2::new(f64::NAN, 0.0), Point2::new(1.0, 1.0), 100, 50).is_none());
    }

    #[test]
    fn a_huge_segment_draws_only_its_visible_part() {
        let mut img = RgbImage::new(64, 32);
        draw_segment(
            &mut img,
            Point2::new(-1e12, 16.0),
            Point2::new(1e12, 16.0),
            Rgb([255, 255, 255]),
            3.0,
        );
        assert!((0..64).all(|x| img.get_pixel(x, 16).0 == [255, 255, 255]));
        assert!((0..64).all(|x| img.get_pixel(x, 5).0 == [0, 0, 0]));
    }

    #[test]
    fn anti_aliased_edges_blend() {
        // A band whose edge falls between pixel centres leaves partly covered pixels.
        let mut img = RgbImage::new(40, 40);
        draw_segment(
            &mut img,
            Point2::new(3.0, 3.0),
            Point2::new(36.0, 30.0),
            Rgb([200, 200, 200]),
            4.0,
        );
        let partial = img.pixels().filter(|p| p.0[0] > 0 && p.0[0] < 200).count();
        assert!(partial > 10, "{partial} blended pixels");
    }

    #[test]
    fn labels_stay_inside_the_image() {
        let mut img = RgbImage::new(120, 30);
        let (x, y, w, h) = draw_label(
            &mut img,
            Point2::new(115.0, 28.0),
            "9.15 m",
            Rgb([255, 255, 0]),
            14.0,
            Anchor::TopLeft,
        )
        .unwrap();
        assert!(x + i64::from(w) <= 120 && y + i64::from(h) <= 30 && x >= 0 && y >= 0);
    }
}
