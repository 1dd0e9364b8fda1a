//! Robot detection in an image: the sub-pixel edge points of the robot's **top rim** and the
//! ellipse fitted to them.
//!
//! The robot is a cylinder with a bright top plate seen from above by a fixed camera. The
//! pipeline (image coordinates in pixels, origin at the centre of the top-left pixel, x right,
//! y down):
//!
//! 1. **Grey level**: the image's luma (`0 … 1` as `f32` for the sub-pixel stage, `0 … 255`
//!    for the thresholds); 16-bit, RGB and RGBA inputs are converted.
//! 2. **Automatic threshold** (Otsu's level over the whole image): the robot against the
//!    floor. A fixed threshold fails as soon as the lighting changes; Otsu's level follows the
//!    image's histogram. When that level splits a bright floor texture instead (the largest
//!    blob touches the border, or three or more blobs of similar size), it is raised once to
//!    Otsu's level over the pixels above it.
//! 3. **Morphology**: an opening (removes specks of noise and thin bright texture) followed by
//!    a closing (fills small holes), both with an L∞ disc of [`DetectOptions::morphology_radius_px`].
//! 4. **The robot's blob**: the largest 8-connected component. Refused with
//!    [`Error::NotDetected`] when there is none of at least [`DetectOptions::min_area_px`]
//!    pixels (an empty floor), when the second largest has at least
//!    [`DetectOptions::max_second_blob_ratio`] of its area (two robots, or a robot and a
//!    reflection: which one is meant cannot be told), or when the blob touches the image border
//!    (the robot is cut: its rim is incomplete).
//! 5. **The top plate**: a second Otsu level over the blob's own pixels separates the bright
//!    plate from the darker body side; the plate is the largest component above it (the whole
//!    blob when that split leaves less than a third of it, e.g. a robot seen from straight above
//!    whose body is hidden).
//! 6. **Sub-pixel rim points**: along rays from the plate's centroid, the grey profile is
//!    sampled with bilinear interpolation around the plate mask's boundary; the rim point is
//!    where the profile crosses the *local* mid-level between the plate just inside and the
//!    surroundings just outside (the floor on the far arc, the body side on the near arc),
//!    located by linear interpolation between samples and re-centred twice. A ray gives no
//!    point when the step is weaker than [`DetectOptions::min_contrast`] or when the
//!    surroundings are not flat over the next 3 px (a floor texture edge next to the rim).
//!    At least half the rays must give a point. The silhouette (plate + body side) is never
//!    used: its ellipse axes are 17–45 % too large.
//!
//!    Known limit: where the body side shows as a sliver thinner than about a pixel (views
//!    close to the robot's vertical) and its grey level lies between the plate's and the
//!    floor's, the sliver is blended into the rim's edge pixels and biases those rim points
//!    outward by a fraction of the sliver's width; a body side close to the floor's grey
//!    level, or darker, does not.
//! 7. **Ellipse fit** ([`fit_ellipse`], normalised direct least squares) to the rim points,
//!    then one pass that drops points farther than `max(3 × 1.4826 × median, 0.5 px)` from the
//!    first ellipse (a floor texture edge touching the rim, a specular spot) and refits.
//!
//! A pixel-level contour (the mask's boundary pixels) costs about 0.3° of camera tilt in the
//! calibration; the mid-level crossing is what makes the points sub-pixel.

use image::{DynamicImage, GrayImage, Luma};
use imageproc::contrast::otsu_level;
use imageproc::distance_transform::Norm;
use imageproc::morphology::{close, open};
use imageproc::region_labelling::{connected_components, Connectivity};

use super::ellipse::{fit_ellipse, Ellipse};
use crate::error::{Error, Result};
use crate::types::Point2;

/// Options of [`detect_robot`]; [`Default`] gives the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectOptions {
    /// Smallest blob accepted as the robot, in pixels (default 200).
    pub min_area_px: usize,
    /// Refuse when the second largest blob has at least this fraction of the largest one's
    /// area (default 0.5: two robots of similar size in view cannot be told apart).
    pub max_second_blob_ratio: f64,
    /// Radius of the opening and the closing, in pixels (L∞ disc; default 1, 0 disables them).
    pub morphology_radius_px: u8,
    /// Smallest plate-to-surroundings step accepted on a ray, as a fraction of the full grey
    /// range (default 0.05); rays with less contrast give no rim point.
    pub min_contrast: f64,
    /// Number of rays cast from the plate's centre (default 0: one per pixel of the plate's
    /// perimeter, between 64 and 1440).
    pub num_rays: usize,
}

impl Default for DetectOptions {
    fn default() -> Self {
        DetectOptions {
            min_area_px: 200,
            max_second_blob_ratio: 0.5,
            morphology_radius_px: 1,
            min_contrast: 0.05,
            num_rays: 0,
        }
    }
}

/// What [`detect_robot`] found and used.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDetection {
    /// The ellipse fitted to the rim points (pixels; its `residual` is the RMS distance of the
    /// kept points to it).
    pub ellipse: Ellipse,
    /// The sub-pixel rim points kept for the final fit (pixels).
    pub rim_points: Vec<Point2>,
    /// Rim points dropped as outliers of the first fit.
    pub rejected_points: usize,
    /// The robot-versus-floor threshold (Otsu's level over the image; grey levels 0–255).
    pub blob_threshold: u8,
    /// The plate-versus-body threshold (Otsu's level over the blob; grey levels 0–255).
    pub plate_threshold: u8,
    /// Area of the robot's blob (plate and body side), in pixels.
    pub blob_area_px: usize,
    /// Area of the top plate's mask, in pixels.
    pub plate_area_px: usize,
    /// Image width and height, in pixels.
    pub image_size: (u32, u32),
}

impl RobotDetection {
    /// Number of rim points in the final fit.
    pub fn num_points(&self) -> usize {
        self.rim_points.len()
    }
}

/// Detect the robot in `image` and fit an ellipse to its top rim (see the module docs for the
/// pipeline).
///
/// Errors: [`Error::InvalidInput`] for an empty image, [`Error::NotDetected`] when no plausible
/// robot is in view (empty floor, two blobs of near-equal size, a robot cut by the image
/// border, too few rim points), and the fit's own errors.
///
/// ```
/// use homog_core::robot::detect::{detect_robot, DetectOptions};
/// use image::{DynamicImage, GrayImage, Luma};
/// // A bright disc of radius 30 px centred at (80.3, 60.7) on a dark floor, 4×4 supersampled.
/// let img = GrayImage::from_fn(160, 120, |x, y| {
///     let mut inside = 0;
///     for i in 0..4 {
///         for j in 0..4 {
///             let (u, v) = (x as f64 + (i as f64 - 1.5) / 4.0, y as f64 + (j as f64 - 1.5) / 4.0);
///             if (u - 80.3).powi(2) + (v - 60.7).powi(2) < 900.0 { inside += 1; }
///         }
///     }
///     Luma([(40 + 180 * inside / 16) as u8])
/// });
/// let d = detect_robot(&DynamicImage::ImageLuma8(img), &DetectOptions::default()).unwrap();
/// assert!((d.ellipse.center - homog_core::Point2::new(80.3, 60.7)).norm() < 0.05);
/// assert!((d.ellipse.axes[0] - 30.0).abs() < 0.1 && (d.ellipse.axes[1] - 30.0).abs() < 0.1);
/// ```
pub fn detect_robot(image: &DynamicImage, options: &DetectOptions) -> Result<RobotDetection> {
    let (w, h) = (image.width(), image.height());
    if w == 0 || h == 0 {
        return Err(Error::InvalidInput {
            what: "image",
            reason: format!("the image is empty ({w}×{h})"),
        });
    }
    check_options(options)?;
    let grey = Grey::from_image(image);
    let grey8 = grey.to_u8();

    // 2–4: robot versus floor, cleaned; the robot's blob.
    let (blob_threshold, labels, robot) = find_blob(&grey8, options)?;
    let robot = &robot;
    let robot_label = robot.label;

    // 5: the top plate inside the blob.
    let mut hist = [0u64; 256];
    for (l, g) in labels.pixels().zip(grey8.pixels()) {
        if l.0[0] == robot_label {
            hist[usize::from(g.0[0])] += 1;
        }
    }
    let plate_threshold = otsu_histogram(&hist);
    let plate_mask = GrayImage::from_fn(w, h, |x, y| {
        let inside = labels.get_pixel(x, y).0[0] == robot_label
            && grey8.get_pixel(x, y).0[0] > plate_threshold;
        Luma([if inside { 255 } else { 0 }])
    });
    let plate_mask = if options.morphology_radius_px > 0 {
        open(&plate_mask, Norm::LInf, options.morphology_radius_px)
    } else {
        plate_mask
    };
    let plate_labels = connected_components(&plate_mask, Connectivity::Eight, Luma([0u8]));
    let plates = blob_stats(&plate_labels);
    let plate = plates.iter().max_by_key(|b| b.area);
    let (plate_label, plate_area, plate_in) = match plate {
        Some(p) if 3 * p.area >= robot.area => (p.label, p.area, &plate_labels),
        _ => (robot_label, robot.area, &labels),
    };
    let plate_area_px = plate_area;
    let mut cx = 0.0;
    let mut cy = 0.0;
    for (x, y, l) in plate_in.enumerate_pixels() {
        if l.0[0] == plate_label {
            cx += f64::from(x);
            cy += f64::from(y);
        }
    }
    let centre = Point2::new(cx / plate_area as f64, cy / plate_area as f64);
    let in_plate = |x: f64, y: f64| -> bool {
        let (xi, yi) = (x.round(), y.round());
        if xi < 0.0 || yi < 0.0 || xi >= f64::from(w) || yi >= f64::from(h) {
            return false;
        }
        plate_in.get_pixel(xi as u32, yi as u32).0[0] == plate_label
    };

    // 6: sub-pixel rim points along rays.
    let num_rays = if options.num_rays > 0 {
        options.num_rays
    } else {
        let perimeter = 2.0 * (std::f64::consts::PI * plate_area as f64).sqrt();
        (perimeter.round() as usize).clamp(64, 1440)
    };
    let reach = f64::from(robot.max_x - robot.min_x + robot.max_y - robot.min_y) + 4.0;
    let mut points = Vec::with_capacity(num_rays);
    for k in 0..num_rays {
        let theta = std::f64::consts::TAU * k as f64 / num_rays as f64;
        let dir = nalgebra::Vector2::new(theta.cos(), theta.sin());
        // The mask's boundary along the ray: the last plate pixel before leaving it.
        let mut r0 = 0.0;
        let mut r = 0.0;
        while r < reach {
            let p = centre + dir * r;
            if !in_plate(p.x, p.y) {
                break;
            }
            r0 = r;
            r += 0.5;
        }
        if let Some(r_edge) = rim_crossing(&grey, centre, dir, r0 + 0.5, options.min_contrast) {
            points.push(centre + dir * r_edge);
        }
    }
    if points.len() < 20 || 2 * points.len() < num_rays {
        return Err(Error::NotDetected {
            reason: format!(
                "only {} of {num_rays} rays found a sharp rim edge (at least half and 20 needed): \
                 no complete bright rim",
                points.len()
            ),
        });
    }

    // 7: fit, drop outliers, refit.
    let first = fit_ellipse(&points)?;
    let dists: Vec<f64> = points
        .iter()
        .map(|p| first.sampson_distance(*p).abs())
        .collect();
    let mut sorted = dists.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let cut = (3.0 * 1.4826 * median).max(0.5);
    let kept: Vec<Point2> = points
        .iter()
        .zip(&dists)
        .filter(|(_, d)| **d <= cut)
        .map(|(p, _)| *p)
        .collect();
    let rejected_points = points.len() - kept.len();
    let ellipse = if rejected_points == 0 {
        first
    } else if kept.len() >= 20 {
        fit_ellipse(&kept)?
    } else {
        return Err(Error::NotDetected {
            reason: format!(
                "the rim points do not lie on one ellipse ({} of {} within {cut:.2} px)",
                kept.len(),
                points.len()
            ),
        });
    };
    Ok(RobotDetection {
        ellipse,
        rim_points: kept,
        rejected_points,
        blob_threshold,
        plate_threshold,
        blob_area_px: robot.area,
        plate_area_px,
        image_size: (w, h),
    })
}

/// Steps 2–4: the first level is Otsu's over the whole image. When that level splits the floor
/// rather than separating the robot (the largest blob touches the border, or three or more
/// blobs of similar size: a bright floor texture under strong light), the level is raised
/// once to Otsu's level over the pixels above it, which separates the brightest class — the
/// robot's plate — from the bright floor.
fn find_blob(grey8: &GrayImage, options: &DetectOptions) -> Result<(u8, Labels, Blob)> {
    let (w, h) = grey8.dimensions();
    let mut hist = [0u64; 256];
    for g in grey8.pixels() {
        hist[usize::from(g.0[0])] += 1;
    }
    let mut level = otsu_level(grey8);
    let mut tried = Vec::new();
    loop {
        tried.push(level);
        let mut mask = binarize(grey8, level);
        if options.morphology_radius_px > 0 {
            mask = close(
                &open(&mask, Norm::LInf, options.morphology_radius_px),
                Norm::LInf,
                options.morphology_radius_px,
            );
        }
        let labels = connected_components(&mask, Connectivity::Eight, Luma([0u8]));
        let mut blobs = blob_stats(&labels);
        blobs.retain(|b| b.area >= options.min_area_px);
        blobs.sort_by_key(|b| std::cmp::Reverse(b.area));
        let levels = tried
            .iter()
            .map(u8::to_string)
            .collect::<Vec<_>>()
            .join(", then ");
        let Some(robot) = blobs.first() else {
            return Err(Error::NotDetected {
                reason: format!(
                    "no bright blob of at least {} px above the automatic threshold {levels} \
                     (an empty floor?)",
                    options.min_area_px
                ),
            });
        };
        let similar = blobs
            .iter()
            .filter(|b| b.area as f64 >= options.max_second_blob_ratio * robot.area as f64)
            .count();
        let touches =
            robot.min_x == 0 || robot.min_y == 0 || robot.max_x + 1 >= w || robot.max_y + 1 >= h;
        let mut upper = [0u64; 256];
        upper[usize::from(level) + 1..].copy_from_slice(&hist[usize::from(level) + 1..]);
        let next = otsu_histogram(&upper);
        if (touches || similar >= 3) && tried.len() < 2 && next > level {
            level = next;
            continue;
        }
        if similar >= 2 {
            return Err(Error::NotDetected {
                reason: format!(
                    "two blobs of near-equal size ({} px and {} px, ratio ≥ {}) above the \
                     automatic threshold {levels}: which one is the robot cannot be told",
                    robot.area, blobs[1].area, options.max_second_blob_ratio
                ),
            });
        }
        if touches {
            return Err(Error::NotDetected {
                reason: format!(
                    "the robot's blob ({} px, x {}…{}, y {}…{}) touches the image border: the \
                     robot is cut and its rim incomplete",
                    robot.area, robot.min_x, robot.max_x, robot.min_y, robot.max_y
                ),
            });
        }
        let blob = Blob { ..*robot };
        return Ok((level, labels, blob));
    }
}

fn check_options(o: &DetectOptions) -> Result<()> {
    if !(o.max_second_blob_ratio > 0.0 && o.max_second_blob_ratio <= 1.0) {
        return Err(Error::InvalidOption {
            name: "max_second_blob_ratio",
            reason: format!("must be in (0, 1], got {}", o.max_second_blob_ratio),
        });
    }
    if !(o.min_contrast > 0.0 && o.min_contrast < 1.0) {
        return Err(Error::InvalidOption {
            name: "min_contrast",
            reason: format!("must be in (0, 1), got {}", o.min_contrast),
        });
    }
    Ok(())
}

/// The sub-pixel rim crossing along the ray `centre + t·dir` near `t = r_start` (the plate
/// mask's boundary): the profile crosses the mid-level between the plate just inside and the
/// surroundings just outside; re-centred twice on the crossing found. `None` when the step is
/// weaker than `min_contrast`, leaves the image, or has no crossing near the mask boundary.
fn rim_crossing(
    grey: &Grey,
    centre: Point2,
    dir: nalgebra::Vector2<f64>,
    r_start: f64,
    min_contrast: f64,
) -> Option<f64> {
    const STEP: f64 = 0.25;
    // Samples at t = r_start + (i − HALF)·STEP, i = 0 … 2·HALF (±5 px).
    const HALF: usize = 20;
    let mut prof = [0f32; 2 * HALF + 1];
    for (i, s) in prof.iter_mut().enumerate() {
        let t = r_start + (i as f64 - HALF as f64) * STEP;
        if t < 0.0 {
            *s = f32::NAN;
            continue;
        }
        let p = centre + dir * t;
        *s = grey.bilinear(p.x, p.y)?;
    }
    let mean = |a: isize, b: isize| -> Option<f64> {
        if a < 0 || b as usize >= prof.len() {
            return None;
        }
        let vals = &prof[a as usize..=b as usize];
        if vals.iter().any(|v| v.is_nan()) {
            return None;
        }
        Some(vals.iter().map(|&v| f64::from(v)).sum::<f64>() / vals.len() as f64)
    };
    // Windows 1 … 1.5 px inside and outside the current estimate. For an edge blurred by a
    // symmetric kernel (the pixel's area, then the bilinear interpolation) the mean of two
    // samples placed symmetrically about the edge is the mid-level however much of the blur
    // they catch, so the windows may be this close; being close is what lets them see the thin
    // sliver of body side on the near arc rather than the floor beyond it.
    let mut centre_i = HALF as f64;
    let mut found = None;
    for _ in 0..3 {
        let c = centre_i.round() as isize;
        let inner = mean(c - 6, c - 4)?;
        let outer = mean(c + 4, c + 6)?;
        if inner - outer < min_contrast {
            return None;
        }
        let mid = 0.5 * (inner + outer) as f32;
        // The crossing (from above to below the mid-level) nearest to the current estimate,
        // within ±1 px of it.
        let mut best: Option<f64> = None;
        let lo = (c - 4).max(0) as usize;
        let hi = ((c + 4) as usize).min(prof.len() - 1);
        for i in lo..hi {
            let (a, b) = (prof[i], prof[i + 1]);
            if a >= mid && b < mid {
                let x = i as f64 + f64::from((a - mid) / (a - b));
                if best.is_none_or(|bx| (x - centre_i).abs() < (bx - centre_i).abs()) {
                    best = Some(x);
                }
            }
        }
        let x = best?;
        found = Some(x);
        if (x - centre_i).abs() < 0.25 {
            break;
        }
        centre_i = x;
    }
    let x = found?;
    // The surroundings must be flat over the next 3 px: a second step right beyond the rim
    // (the thin sliver of body side seen at a grazing angle, a floor texture edge) would pull
    // the mid-level toward it; such rays give no point.
    let c = x.round() as isize;
    let inner = mean(c - 6, c - 4)?;
    let outer = mean(c + 4, c + 6)?;
    let far = mean(c + 8, c + 12)?;
    if (outer - far).abs() > FLAT_SURROUNDINGS * (inner - outer) {
        return None;
    }
    Some(r_start + (x - HALF as f64) * STEP)
}

/// Largest change of the surroundings between 1–1.5 px and 2–3 px beyond the rim, as a
/// fraction of the plate-to-surroundings step, for a rim point to be kept.
const FLAT_SURROUNDINGS: f64 = 0.1;

/// Otsu's level over a 256-bin histogram: the `t` maximising the between-class variance of
/// `{≤ t}` and `{> t}` (imageproc's `otsu_level` takes a whole image; this takes the blob's
/// own pixels).
fn otsu_histogram(hist: &[u64; 256]) -> u8 {
    let total: u64 = hist.iter().sum();
    if total == 0 {
        return 0;
    }
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &n)| i as f64 * n as f64)
        .sum();
    let (mut w0, mut sum0) = (0.0, 0.0);
    let (mut best, mut best_t) = (-1.0, 0u8);
    for (t, &n) in hist.iter().enumerate() {
        w0 += n as f64;
        sum0 += t as f64 * n as f64;
        let w1 = total as f64 - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let d = sum0 / w0 - (sum_all - sum0) / w1;
        let v = w0 * w1 * d * d;
        if v > best {
            best = v;
            best_t = t as u8;
        }
    }
    best_t
}

fn binarize(grey8: &GrayImage, t: u8) -> GrayImage {
    GrayImage::from_fn(grey8.width(), grey8.height(), |x, y| {
        Luma([if grey8.get_pixel(x, y).0[0] > t {
            255
        } else {
            0
        }])
    })
}

/// Connected-component labels (0 = background).
type Labels = image::ImageBuffer<Luma<u32>, Vec<u32>>;

/// Area and bounding box of one connected component.
#[derive(Clone, Copy)]
struct Blob {
    label: u32,
    area: usize,
    min_x: u32,
    max_x: u32,
    min_y: u32,
    max_y: u32,
}

fn blob_stats(labels: &Labels) -> Vec<Blob> {
    let mut blobs: Vec<Blob> = Vec::new();
    for (x, y, l) in labels.enumerate_pixels() {
        let l = l.0[0];
        if l == 0 {
            continue;
        }
        let i = l as usize - 1;
        while blobs.len() <= i {
            blobs.push(Blob {
                label: blobs.len() as u32 + 1,
                area: 0,
                min_x: u32::MAX,
                max_x: 0,
                min_y: u32::MAX,
                max_y: 0,
            });
        }
        let b = &mut blobs[i];
        b.area += 1;
        b.min_x = b.min_x.min(x);
        b.max_x = b.max_x.max(x);
        b.min_y = b.min_y.min(y);
        b.max_y = b.max_y.max(y);
    }
    blobs.retain(|b| b.area > 0);
    blobs
}

/// The image's luma in `0 … 1`, row-major.
struct Grey {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl Grey {
    fn from_image(image: &DynamicImage) -> Grey {
        let data: Vec<f32> = match image {
            DynamicImage::ImageLuma8(b) => {
                b.as_raw().iter().map(|&v| f32::from(v) / 255.0).collect()
            }
            DynamicImage::ImageLuma16(b) => {
                b.as_raw().iter().map(|&v| f32::from(v) / 65535.0).collect()
            }
            other => other.to_luma32f().into_raw(),
        };
        Grey {
            width: image.width() as usize,
            height: image.height() as usize,
            data,
        }
    }

    fn to_u8(&self) -> GrayImage {
        let raw = self
            .data
            .iter()
            .map(|&v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
            .collect();
        GrayImage::from_raw(self.width as u32, self.height as u32, raw)
            .unwrap_or_else(|| GrayImage::new(self.width as u32, self.height as u32))
    }

    /// Bilinear sample at `(x, y)` (pixel centres at integers); `None` outside the image.
    fn bilinear(&self, x: f64, y: f64) -> Option<f32> {
        if !(x >= 0.0 && y >= 0.0) {
            return None;
        }
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        if x0 + 1 >= self.width || y0 + 1 >= self.height {
            return None;
        }
        let (fx, fy) = ((x - x0 as f64) as f32, (y - y0 as f64) as f32);
        let i = y0 * self.width + x0;
        let (a, b) = (self.data[i], self.data[i + 1]);
        let (c, d) = (self.data[i + self.width], self.data[i + self.width + 1]);
        Some((a + (b - a) * fx) * (1.0 - fy) + (c + (d - c) * fx) * fy)
    }
}
