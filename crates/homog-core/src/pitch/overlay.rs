//! The tira-teima overlay (feature `image`): what a calibration and an offside decision look
//! like on the frame.
//!
//! [`Overlay`] holds plain data — the calibrated `H` (pitch metres → image pixels), the clicked
//! landmarks with their reprojection residuals, the players' and the ball's pitch positions,
//! and optionally the offside decision — and [`Overlay::draw`] paints on an [`RgbImage`]:
//! * the pitch markings **as the calibration sees them** (projected with the calibrated `H`,
//!   thin cyan over the painted white lines: a wrong click shows at once as a line that
//!   misses its painted twin);
//! * each clicked landmark as a yellow cross at the click with a ring where `H` puts the
//!   landmark, labelled with its name and residual (px);
//! * the offside line (red) through the defining player or the ball, and the attacker's line
//!   (orange), both `x = const` on the pitch — parallel to the goal line, hence straight in
//!   the image — labelled with the signed margin (m), its 95 % interval and the verdict;
//! * optionally a 9.15 m circle about a free-kick ball.
//!
//! Pitch geometry is clipped on the pitch to the half-plane in front of the camera before it
//! is mapped (a line through the vanishing line would otherwise wrap around).

use image::{Rgb, RgbImage};
use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::pitch::calibrate::PitchCalibration;
use crate::pitch::draw::{draw_cross, draw_disc, draw_label, draw_polyline, draw_ring, Anchor};
use crate::pitch::offside::OffsideResult;
use crate::pitch::{Marking, Pitch};
use crate::types::Point2;

/// The free-kick distance (m): opponents stay this far from the ball (Law 13).
pub const FREE_KICK_DISTANCE_M: f64 = 9.15;

/// Colour of the markings projected with the calibrated `H`.
pub const MARKINGS_COLOUR: Rgb<u8> = Rgb([0, 230, 255]);
/// Colour of the clicked landmarks and their labels.
pub const LANDMARK_COLOUR: Rgb<u8> = Rgb([255, 230, 0]);
/// Colour of the offside line (through the defining player or the ball).
pub const OFFSIDE_LINE_COLOUR: Rgb<u8> = Rgb([255, 40, 40]);
/// Colour of the attacker's line.
pub const ATTACKER_LINE_COLOUR: Rgb<u8> = Rgb([255, 150, 0]);
/// Colour of the free-kick circle.
pub const CIRCLE_COLOUR: Rgb<u8> = Rgb([255, 255, 255]);

/// A landmark used by the calibration: where it was clicked and how well `H` fits it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClickedLandmark {
    /// Its name (a landmark name, or the pitch point written out for a free point).
    pub name: String,
    /// Its pitch position (m).
    pub pitch: Point2,
    /// Where it was clicked (image px).
    pub image: Point2,
    /// Its reprojection residual `‖H·pitch − image‖` (px).
    pub residual_px: f64,
}

/// The offside decision to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct OffsideMark {
    /// The offside line's x (pitch m): the defining defender's or the ball's.
    pub line_x: f64,
    /// The attacker's pitch position (m).
    pub attacker: Point2,
    /// The signed margin (m): positive when the attacker is beyond the line.
    pub margin_m: f64,
    /// The margin's 95 % interval (m).
    pub ci95_m: (f64, f64),
    /// The verdict as shown, e.g. `"OFFSIDE"`, `"ONSIDE"`, `"TOO CLOSE TO CALL"`.
    pub verdict: String,
}

/// Everything [`Overlay::draw`] and the bird's-eye view draw (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// The pitch.
    pub pitch: Pitch,
    /// The calibrated homography, pitch (m) → image (px).
    pub pitch_to_image: Homography,
    /// The landmarks the calibration used.
    pub landmarks: Vec<ClickedLandmark>,
    /// The attacking players' pitch positions (m).
    pub attackers: Vec<Point2>,
    /// The defending players' pitch positions (m).
    pub defenders: Vec<Point2>,
    /// The ball's pitch position (m), if known.
    pub ball: Option<Point2>,
    /// The offside decision, if one was made.
    pub offside: Option<OffsideMark>,
    /// Draw the 9.15 m free-kick circle about the ball.
    pub free_kick_circle: bool,
}

impl Overlay {
    /// An overlay with only the calibration (no players, no decision).
    ///
    /// ```
    /// use homog_core::pitch::overlay::Overlay;
    /// use homog_core::pitch::Pitch;
    /// use homog_core::Homography;
    /// let o = Overlay::new(Pitch::default(), Homography::identity());
    /// assert!(o.landmarks.is_empty() && o.offside.is_none());
    /// ```
    pub fn new(pitch: Pitch, pitch_to_image: Homography) -> Overlay {
        Overlay {
            pitch,
            pitch_to_image,
            landmarks: Vec::new(),
            attackers: Vec::new(),
            defenders: Vec::new(),
            ball: None,
            offside: None,
            free_kick_circle: false,
        }
    }

    /// The overlay of a calibration: its pitch and `H`, and every click used with its residual.
    ///
    /// ```
    /// use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// use homog_core::pitch::overlay::Overlay;
    /// use homog_core::{Homography, Point2};
    /// let truth = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
    /// let pts = [(0.0, 0.0), (105.0, 0.0), (105.0, 68.0), (0.0, 68.0)];
    /// let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// let o = Overlay::from_calibration(&cal);
    /// assert_eq!(o.landmarks.len(), 4);
    /// ```
    pub fn from_calibration(cal: &PitchCalibration) -> Overlay {
        let mut o = Overlay::new(cal.options.pitch, cal.h);
        o.landmarks = cal
            .clicks
            .iter()
            .zip(&cal.residuals_px)
            .zip(&cal.inliers)
            .filter(|(_, inl)| **inl)
            .map(|((c, r), _)| ClickedLandmark {
                name: c.label(),
                pitch: c.pitch,
                image: c.image,
                residual_px: *r,
            })
            .collect();
        o
    }

    /// Add an offside decision: the attacker, the defenders and the ball (clicked in the image,
    /// mapped to the pitch with the calibration) and the verdict's lines and label.
    ///
    /// Errors: those of [`PitchCalibration::image_to_pitch`] (a click behind the camera).
    pub fn add_offside(
        &mut self,
        cal: &PitchCalibration,
        result: &OffsideResult,
        defenders_px: &[Point2],
        ball_px: Option<Point2>,
    ) -> Result<()> {
        self.attackers.push(result.attacker);
        for d in defenders_px {
            self.defenders.push(cal.image_to_pitch(*d)?);
        }
        if let Some(b) = ball_px {
            self.ball = Some(cal.image_to_pitch(b)?);
        }
        let verdict = if result.too_close_to_call {
            "TOO CLOSE TO CALL"
        } else if result.offside {
            "OFFSIDE"
        } else {
            "ONSIDE"
        };
        self.offside = Some(OffsideMark {
            line_x: result.line_x,
            attacker: result.attacker,
            margin_m: result.margin.value,
            ci95_m: result.margin.ci95,
            verdict: verdict.into(),
        });
        Ok(())
    }

    /// Draw the overlay on `frame` (in place). Line widths and text sizes scale with the
    /// frame's height (2 px lines and 18 px text at 1080 rows).
    ///
    /// Errors: [`Error::InvalidInput`] for an empty frame; [`Error::Image`] if the bundled
    /// font cannot be parsed.
    ///
    /// ```
    /// use homog_core::pitch::overlay::{Overlay, MARKINGS_COLOUR};
    /// use homog_core::pitch::Pitch;
    /// use homog_core::Homography;
    /// use image::RgbImage;
    /// // Top-down at 10 px/m: pitch (x, y) → image (10·x + 20, 700 − 10·y).
    /// let h = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
    /// let mut frame = RgbImage::new(1100, 720);
    /// Overlay::new(Pitch::default(), h).draw(&mut frame).unwrap();
    /// assert_eq!(frame.get_pixel(545, 360).0, MARKINGS_COLOUR.0); // the halfway line, x = 52.5 m
    /// ```
    pub fn draw(&self, frame: &mut RgbImage) -> Result<()> {
        if frame.width() == 0 || frame.height() == 0 {
            return Err(Error::InvalidInput {
                what: "image",
                reason: "the frame is empty (0 pixels)".into(),
            });
        }
        let k = (f64::from(frame.height()) / 1080.0).max(0.4);
        let (line, text) = (2.0 * k, (18.0 * k).round());
        let h = &self.pitch_to_image;
        let front = pitch_centre(&self.pitch);
        draw_markings(frame, &self.pitch, h, MARKINGS_COLOUR, line)?;

        for lm in &self.landmarks {
            if let Some(p) = h.try_map(lm.pitch) {
                draw_ring(frame, p, 5.0 * k, MARKINGS_COLOUR, line);
            }
            draw_cross(frame, lm.image, 6.0 * k, LANDMARK_COLOUR, line);
            let label = format!("{} {:.1} px", lm.name, lm.residual_px);
            draw_label(
                frame,
                lm.image + nalgebra::Vector2::new(8.0 * k, 6.0 * k),
                &label,
                LANDMARK_COLOUR,
                text * 0.8,
                Anchor::TopLeft,
            )?;
        }

        if self.free_kick_circle {
            if let Some(b) = self.ball {
                let circle = Marking::Arc {
                    centre: b,
                    radius: FREE_KICK_DISTANCE_M,
                    start: 0.0,
                    end: std::f64::consts::TAU,
                };
                draw_ground_polyline(
                    frame,
                    h,
                    &circle.sample(0.25)?,
                    front,
                    CIRCLE_COLOUR,
                    line * 1.5,
                );
                if let Some(p) = h.try_map(b + nalgebra::Vector2::new(0.0, -FREE_KICK_DISTANCE_M)) {
                    draw_label(frame, p, "9.15 m", CIRCLE_COLOUR, text, Anchor::TopLeft)?;
                }
            }
        }

        for p in &self.defenders {
            if let Some(q) = h.try_map(*p) {
                draw_disc(frame, q, 4.0 * k, OFFSIDE_LINE_COLOUR);
            }
        }
        for p in &self.attackers {
            if let Some(q) = h.try_map(*p) {
                draw_disc(frame, q, 4.0 * k, ATTACKER_LINE_COLOUR);
            }
        }
        if let Some(b) = self.ball {
            if let Some(q) = h.try_map(b) {
                draw_ring(frame, q, 5.0 * k, CIRCLE_COLOUR, line);
            }
        }

        if let Some(o) = &self.offside {
            let w = self.pitch.width();
            let across = |x: f64| [Point2::new(x, 0.0), Point2::new(x, w)];
            draw_ground_polyline(
                frame,
                h,
                &across(o.line_x),
                front,
                OFFSIDE_LINE_COLOUR,
                line * 1.5,
            );
            draw_ground_polyline(
                frame,
                h,
                &across(o.attacker.x),
                front,
                ATTACKER_LINE_COLOUR,
                line * 1.5,
            );
            let label = offside_label(o);
            if let Some(p) = h.try_map(o.attacker) {
                draw_label(
                    frame,
                    p + nalgebra::Vector2::new(10.0 * k, 10.0 * k),
                    &label,
                    Rgb([255, 255, 255]),
                    text,
                    Anchor::TopLeft,
                )?;
            }
            draw_label(
                frame,
                Point2::new(10.0 * k, 10.0 * k),
                &label,
                Rgb([255, 255, 255]),
                text * 1.3,
                Anchor::TopLeft,
            )?;
        }
        Ok(())
    }
}

/// The label of an offside decision: verdict, signed margin and its 95 % interval, e.g.
/// `OFFSIDE +0.42 m (95 %: +0.21 … +0.63 m)`.
///
/// ```
/// use homog_core::pitch::overlay::{offside_label, OffsideMark};
/// use homog_core::Point2;
/// let o = OffsideMark { line_x: 80.0, attacker: Point2::new(80.42, 30.0), margin_m: 0.42, ci95_m: (0.21, 0.63), verdict: "OFFSIDE".into() };
/// assert_eq!(offside_label(&o), "OFFSIDE +0.42 m (95 %: +0.21 … +0.63 m)");
/// ```
pub fn offside_label(o: &OffsideMark) -> String {
    format!(
        "{} {:+.2} m (95 %: {:+.2} … {:+.2} m)",
        o.verdict, o.margin_m, o.ci95_m.0, o.ci95_m.1
    )
}

/// Draw every marking of `pitch` through `pitch_to_image` (clipped to the part in front of the
/// camera), `width_px` wide.
///
/// Errors: none in practice (the sampling spacing is fixed and valid).
///
/// ```
/// use homog_core::pitch::overlay::draw_markings;
/// use homog_core::pitch::Pitch;
/// use homog_core::Homography;
/// use image::{Rgb, RgbImage};
/// let h = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
/// let mut img = RgbImage::new(1100, 720);
/// draw_markings(&mut img, &Pitch::default(), &h, Rgb([255, 255, 255]), 2.0).unwrap();
/// assert_eq!(img.get_pixel(20, 400).0, [255, 255, 255]); // the left goal line, x = 0
/// ```
pub fn draw_markings(
    img: &mut RgbImage,
    pitch: &Pitch,
    pitch_to_image: &Homography,
    colour: Rgb<u8>,
    width_px: f64,
) -> Result<()> {
    let front = pitch_centre(pitch);
    for m in pitch.markings() {
        match m.marking {
            Marking::Segment { from, to } => {
                draw_ground_polyline(img, pitch_to_image, &[from, to], front, colour, width_px);
            }
            Marking::Arc { .. } => {
                let pts = m.marking.sample(0.25)?;
                draw_ground_polyline(img, pitch_to_image, &pts, front, colour, width_px);
            }
            Marking::Spot { centre } => {
                if let Some(p) = pitch_to_image.try_map(centre) {
                    draw_disc(img, p, width_px, colour);
                }
            }
        }
    }
    Ok(())
}

/// Draw a polyline given on the pitch (m) through `pitch_to_image`: each segment is clipped
/// on the pitch to the half-plane in front of the camera — the side of the vanishing line
/// where the ground point `front` lies (the homogeneous coordinate `h₃·p` is linear in `p`, so
/// the clip is exact) — then mapped and drawn. A straight pitch segment
/// is a straight image segment, so only curves need dense points.
///
/// ```
/// use homog_core::pitch::overlay::draw_ground_polyline;
/// use homog_core::{Homography, Point2};
/// use image::{Rgb, RgbImage};
/// let h = Homography::from_rows([[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
/// let mut img = RgbImage::new(100, 100);
/// let pts = [Point2::new(1.0, 5.0), Point2::new(9.0, 5.0)];
/// draw_ground_polyline(&mut img, &h, &pts, Point2::new(5.0, 5.0), Rgb([255, 0, 0]), 2.0);
/// assert_eq!(img.get_pixel(50, 50).0, [255, 0, 0]);
/// ```
pub fn draw_ground_polyline(
    img: &mut RgbImage,
    pitch_to_image: &Homography,
    pts: &[Point2],
    front: Point2,
    colour: Rgb<u8>,
    width_px: f64,
) {
    for (a, b) in front_segments(pitch_to_image, pts, front) {
        draw_polyline(img, &[a, b], colour, width_px);
    }
}

/// The image segments of a pitch polyline, clipped to the side of the vanishing line where
/// the ground point `front` (one known to be in front of the camera, e.g. the pitch centre)
/// lies.
pub(crate) fn front_segments(
    h: &Homography,
    pts: &[Point2],
    front: Point2,
) -> Vec<(Point2, Point2)> {
    let m = h.matrix();
    let w = |p: Point2| (m * Vector3::new(p.x, p.y, 1.0)).z;
    let sign = if w(front) < 0.0 { -1.0 } else { 1.0 };
    let w_min = 1e-9 * w(front).abs();
    let mut out = Vec::with_capacity(pts.len());
    for s in pts.windows(2) {
        let (mut a, mut b) = (s[0], s[1]);
        let (wa, wb) = (sign * w(a), sign * w(b));
        if wa <= w_min && wb <= w_min {
            continue;
        }
        if wa <= w_min {
            a = a + (b - a) * ((w_min - wa) / (wb - wa));
        } else if wb <= w_min {
            b = a + (b - a) * ((wa - w_min) / (wa - wb));
        }
        if let (Some(p), Some(q)) = (h.try_map(a), h.try_map(b)) {
            out.push((p, q));
        }
    }
    out
}

/// The centre mark (m): the ground point every broadcast camera has in front of it.
pub(crate) fn pitch_centre(pitch: &Pitch) -> Point2 {
    Point2::new(0.5 * pitch.length(), 0.5 * pitch.width())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_behind_the_camera_are_clipped() {
        // w = 1 − x/10: the vanishing line is x = 10; the polyline from x = 0 to x = 20 keeps
        // only x < 10.
        let h =
            Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.1, 0.0, 1.0]]).unwrap();
        let pts = [
            Point2::new(0.0, 1.0),
            Point2::new(5.0, 1.0),
            Point2::new(20.0, 1.0),
        ];
        let segs = front_segments(&h, &pts, Point2::new(0.0, 0.0));
        assert_eq!(segs.len(), 2);
        assert!(segs
            .iter()
            .all(|(a, b)| a.x.is_finite() && b.x.is_finite() && a.x >= 0.0 && b.x > 0.0));
        // The clipped end runs far out (towards the vanishing line), not back to negative x.
        assert!(segs[1].1.x > 1e3);
    }

    #[test]
    fn empty_frame_is_an_error() {
        let o = Overlay::new(Pitch::default(), Homography::identity());
        assert!(matches!(
            o.draw(&mut RgbImage::new(0, 0)),
            Err(Error::InvalidInput { .. })
        ));
    }
}
