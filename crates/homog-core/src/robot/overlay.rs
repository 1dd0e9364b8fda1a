//! Drawing a robot detection on its image (feature `image`): the fitted rim ellipse in green,
//! the rim points it was fitted to in red and its centre as a yellow cross, so a user can see
//! what the calibration used.

use image::{DynamicImage, Rgb, RgbImage};
use imageproc::drawing::{draw_cross_mut, draw_line_segment_mut};

use super::detect::RobotDetection;
use super::ellipse::Ellipse;

const ELLIPSE_COLOUR: Rgb<u8> = Rgb([0, 230, 0]);
const POINT_COLOUR: Rgb<u8> = Rgb([255, 40, 40]);
const CENTRE_COLOUR: Rgb<u8> = Rgb([255, 230, 0]);

/// `image` as RGB with `detection`'s ellipse, rim points and centre drawn on it (pixel
/// coordinates: origin at the centre of the top-left pixel, x right, y down).
///
/// ```
/// use homog_core::robot::{overlay::draw_detection, detect::{detect_robot, DetectOptions}};
/// use image::{DynamicImage, GrayImage, Luma};
/// let img = DynamicImage::ImageLuma8(GrayImage::from_fn(120, 100, |x, y| {
///     let d = ((x as f64 - 60.0).powi(2) + (y as f64 - 50.0).powi(2)).sqrt();
///     Luma([if d < 25.0 { 220 } else { 40 }])
/// }));
/// let det = detect_robot(&img, &DetectOptions::default()).unwrap();
/// let out = draw_detection(&img, &det);
/// assert_eq!(out.get_pixel(60, 50).0, [255, 230, 0]); // the centre cross
/// ```
pub fn draw_detection(image: &DynamicImage, detection: &RobotDetection) -> RgbImage {
    let mut out = image.to_rgb8();
    draw_ellipse(&mut out, &detection.ellipse, ELLIPSE_COLOUR);
    for p in &detection.rim_points {
        let (x, y) = (p.x.round(), p.y.round());
        if x >= 0.0 && y >= 0.0 && x < f64::from(out.width()) && y < f64::from(out.height()) {
            out.put_pixel(x as u32, y as u32, POINT_COLOUR);
        }
    }
    let c = detection.ellipse.center;
    draw_cross_mut(
        &mut out,
        CENTRE_COLOUR,
        c.x.round() as i32,
        c.y.round() as i32,
    );
    out
}

/// The ellipse as a closed polyline of segments about 2 px long.
fn draw_ellipse(out: &mut RgbImage, e: &Ellipse, colour: Rgb<u8>) {
    let n = ((std::f64::consts::TAU * e.axes[0] / 2.0).ceil() as usize).clamp(16, 4096);
    let mut prev = e.point_at(0.0);
    for k in 1..=n {
        let p = e.point_at(std::f64::consts::TAU * k as f64 / n as f64);
        draw_line_segment_mut(
            out,
            (prev.x as f32, prev.y as f32),
            (p.x as f32, p.y as f32),
            colour,
        );
        prev = p;
    }
}
