//! The bird's-eye view (feature `image`): a top-down picture of the pitch with the players,
//! the ball and the offside line at their pitch positions.
//!
//! The view is a scaled copy of the pitch plane: pitch point `(x, y)` (metres) is diagram pixel
//! `u = s·(x + m)`, `v = s·(W − y + m)` (`s` px/m, `m` the margin in metres, `W` the width),
//! so the left goal line is on the left and the bottom touchline (`y = 0`, the broadcast
//! camera's side) at the bottom — the broadcast view seen from above. Given the frame, the view
//! shows the frame itself rectified through `A·H⁻¹` (`A` the map above, `H` pitch → image),
//! bilinear, over a flat green where the frame does not reach; the markings are drawn over it
//! through `A`, so a misaligned painted line shows where the calibration is off.

use image::{DynamicImage, Rgb, RgbImage};
use imageproc::pixelops::interpolate;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::pitch::draw::{draw_disc, draw_label, draw_ring, Anchor};
use crate::pitch::overlay::{
    draw_ground_polyline, draw_markings, offside_label, pitch_centre, Overlay,
    ATTACKER_LINE_COLOUR, CIRCLE_COLOUR, FREE_KICK_DISTANCE_M, MARKINGS_COLOUR,
    OFFSIDE_LINE_COLOUR,
};
use crate::pitch::{Marking, Pitch};
use crate::types::Point2;

/// The flat green of the diagram where the frame does not reach.
const DIAGRAM_GREEN: Rgb<u8> = Rgb([40, 96, 44]);
/// Largest diagram side (px).
const MAX_SIDE_PX: f64 = 8192.0;

/// Size of the bird's-eye view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BirdsEyeOptions {
    /// Pixels per metre (default 8: a 105 × 68 m pitch is 920 × 624 px with the margin).
    pub scale_px_per_m: f64,
    /// Margin around the pitch (m, default 5).
    pub margin_m: f64,
}

impl Default for BirdsEyeOptions {
    fn default() -> Self {
        BirdsEyeOptions {
            scale_px_per_m: 8.0,
            margin_m: 5.0,
        }
    }
}

impl BirdsEyeOptions {
    fn validate(&self, pitch: &Pitch) -> Result<(u32, u32)> {
        let (s, m) = (self.scale_px_per_m, self.margin_m);
        if !(s > 0.0 && s.is_finite()) {
            return Err(Error::InvalidInput {
                what: "scale_px_per_m",
                reason: format!("must be positive and finite, got {s}"),
            });
        }
        if !(m >= 0.0 && m.is_finite()) {
            return Err(Error::InvalidInput {
                what: "margin_m",
                reason: format!("must be non-negative and finite, got {m}"),
            });
        }
        let w = (s * (pitch.length() + 2.0 * m)).round();
        let h = (s * (pitch.width() + 2.0 * m)).round();
        if !(w >= 1.0 && h >= 1.0 && w <= MAX_SIDE_PX && h <= MAX_SIDE_PX) {
            return Err(Error::InvalidInput {
                what: "scale_px_per_m",
                reason: format!(
                    "the view would be {w}×{h} px; each side must be 1 … {MAX_SIDE_PX}"
                ),
            });
        }
        Ok((w as u32, h as u32))
    }
}

/// The map `A` from pitch metres to bird's-eye pixels (see the module docs).
///
/// Errors: [`Error::InvalidInput`] for a scale or margin that is not positive and finite or
/// gives a view larger than 8192 px a side.
///
/// ```
/// use homog_core::pitch::birds_eye::{birds_eye_homography, BirdsEyeOptions};
/// use homog_core::{pitch::Pitch, Point2};
/// let a = birds_eye_homography(&Pitch::default(), &BirdsEyeOptions::default()).unwrap();
/// // The left bottom corner (0, 0) is 5 m in from the left and the bottom.
/// assert_eq!(a.map(Point2::new(0.0, 0.0)), Point2::new(40.0, 584.0));
/// ```
pub fn birds_eye_homography(pitch: &Pitch, options: &BirdsEyeOptions) -> Result<Homography> {
    options.validate(pitch)?;
    let (s, m) = (options.scale_px_per_m, options.margin_m);
    let rows = [
        [s, 0.0, s * m],
        [0.0, -s, s * (pitch.width() + m)],
        [0.0, 0.0, 1.0],
    ];
    Homography::from_rows(rows)
}

/// The bird's-eye view of `overlay` (its players, ball, offside line and markings), over the
/// rectified `frame` when one is given (see the module docs).
///
/// Errors: [`Error::InvalidInput`] for a scale or margin that is not positive and finite or
/// gives a view larger than 8192 px a side, or an empty frame; [`Error::Numerical`] when the
/// calibration's `H` cannot be inverted.
///
/// ```
/// use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
/// use homog_core::pitch::overlay::Overlay;
/// use homog_core::{pitch::Pitch, Homography, Point2};
/// let mut o = Overlay::new(Pitch::default(), Homography::identity());
/// o.defenders.push(Point2::new(80.0, 30.0));
/// let img = birds_eye(&o, None, &BirdsEyeOptions::default()).unwrap();
/// assert_eq!(img.dimensions(), (920, 624));
/// // The defender's disc at u = 8·(80 + 5), v = 8·(68 − 30 + 5).
/// assert_eq!(img.get_pixel(680, 344).0, [255, 40, 40]);
/// ```
pub fn birds_eye(
    overlay: &Overlay,
    frame: Option<&RgbImage>,
    options: &BirdsEyeOptions,
) -> Result<RgbImage> {
    let pitch = &overlay.pitch;
    let (w, h) = options.validate(pitch)?;
    let a = birds_eye_homography(pitch, options)?;
    let mut img = RgbImage::from_pixel(w, h, DIAGRAM_GREEN);
    if let Some(frame) = frame {
        if frame.width() == 0 || frame.height() == 0 {
            return Err(Error::InvalidInput {
                what: "image",
                reason: "the frame is empty (0 pixels)".into(),
            });
        }
        let inv = overlay.pitch_to_image.inverse().ok_or(Error::Numerical {
            stage: "bird's-eye view: inverse of H",
        })?;
        // Image → view: A·H⁻¹. Warped with alpha so that uncovered pixels stay green.
        let rgba = DynamicImage::ImageRgba8(DynamicImage::ImageRgb8(frame.clone()).to_rgba8());
        let warped = crate::warp::warp_image(&rgba, &a.compose(&inv), w, h)?.into_rgba8();
        for (dst, src) in img.pixels_mut().zip(warped.pixels()) {
            let alpha = f32::from(src.0[3]) / 255.0;
            if alpha > 0.0 {
                // The warp premultiplies by coverage at the border: undo it before blending.
                let c = |k: usize| (f32::from(src.0[k]) / alpha).round().min(255.0) as u8;
                *dst = interpolate(Rgb([c(0), c(1), c(2)]), *dst, alpha);
            }
        }
    }
    let s = options.scale_px_per_m;
    let line = (0.25 * s).clamp(1.0, 4.0);
    draw_markings(&mut img, pitch, &a, MARKINGS_COLOUR, line)?;
    let front = pitch_centre(pitch);
    if let Some(o) = &overlay.offside {
        let across = |x: f64| [Point2::new(x, 0.0), Point2::new(x, pitch.width())];
        draw_ground_polyline(
            &mut img,
            &a,
            &across(o.line_x),
            front,
            OFFSIDE_LINE_COLOUR,
            line * 1.5,
        );
        draw_ground_polyline(
            &mut img,
            &a,
            &across(o.attacker.x),
            front,
            ATTACKER_LINE_COLOUR,
            line * 1.5,
        );
        draw_label(
            &mut img,
            Point2::new(6.0, 6.0),
            &offside_label(o),
            Rgb([255, 255, 255]),
            (2.0 * s).clamp(10.0, 28.0),
            Anchor::TopLeft,
        )?;
    }
    if let (true, Some(b)) = (overlay.free_kick_circle, overlay.ball) {
        let circle = Marking::Arc {
            centre: b,
            radius: FREE_KICK_DISTANCE_M,
            start: 0.0,
            end: std::f64::consts::TAU,
        };
        draw_ground_polyline(
            &mut img,
            &a,
            &circle.sample(0.25)?,
            front,
            CIRCLE_COLOUR,
            line,
        );
    }
    let r = (0.6 * s).max(3.0);
    for p in &overlay.defenders {
        draw_disc(&mut img, a.map(*p), r, OFFSIDE_LINE_COLOUR);
    }
    for p in &overlay.attackers {
        draw_disc(&mut img, a.map(*p), r, ATTACKER_LINE_COLOUR);
    }
    if let Some(b) = overlay.ball {
        draw_disc(&mut img, a.map(b), (0.35 * s).max(2.0), CIRCLE_COLOUR);
        draw_ring(
            &mut img,
            a.map(b),
            (0.35 * s).max(2.0) + 1.0,
            Rgb([0, 0, 0]),
            1.0,
        );
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_options_are_errors() {
        let o = Overlay::new(Pitch::default(), Homography::identity());
        for opts in [
            BirdsEyeOptions {
                scale_px_per_m: 0.0,
                margin_m: 5.0,
            },
            BirdsEyeOptions {
                scale_px_per_m: f64::NAN,
                margin_m: 5.0,
            },
            BirdsEyeOptions {
                scale_px_per_m: 100.0,
                margin_m: 5.0,
            },
            BirdsEyeOptions {
                scale_px_per_m: 8.0,
                margin_m: -1.0,
            },
        ] {
            assert!(
                matches!(birds_eye(&o, None, &opts), Err(Error::InvalidInput { .. })),
                "{opts:?}"
            );
        }
        assert!(birds_eye(&o, Some(&RgbImage::new(0, 0)), &BirdsEyeOptions::default()).is_err());
    }

    #[test]
    fn the_rectified_frame_lands_on_the_diagram() {
        // A frame that *is* a top-down view at 4 px/m (pitch (x, y) → (4x, 4(68 − y))), white
        // everywhere: rectified, it covers the pitch area of the view, not the margin beyond
        // the frame.
        let h =
            Homography::from_rows([[4.0, 0.0, 0.0], [0.0, -4.0, 272.0], [0.0, 0.0, 1.0]]).unwrap();
        let frame = RgbImage::from_pixel(421, 273, Rgb([250, 250, 250]));
        let o = Overlay::new(Pitch::default(), h);
        let opts = BirdsEyeOptions::default();
        let img = birds_eye(&o, Some(&frame), &opts).unwrap();
        let a = birds_eye_homography(&Pitch::default(), &opts).unwrap();
        let inside = a.map(Point2::new(30.0, 20.0));
        let outside = a.map(Point2::new(-3.0, 20.0));
        assert_eq!(
            img.get_pixel(inside.x as u32, inside.y as u32).0,
            [250, 250, 250]
        );
        assert_eq!(
            img.get_pixel(outside.x as u32, outside.y as u32).0,
            DIAGRAM_GREEN.0
        );
    }
}
