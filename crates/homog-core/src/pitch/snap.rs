//! Line snap (feature `image`): refine a clicked calibration against the painted lines
//! visible in the frame.
//!
//! Clicks are noisy (σ ≈ 1 px) and few; the painted lines are long and everywhere. Given the
//! clicked `H` (pitch metres → image pixels), [`snap_to_lines`]:
//! 1. samples points `P` along every straight marking and every large arc (the centre circle,
//!    the penalty arcs) about [`SnapOptions::spacing_px`] apart in the image, skipping the
//!    parts within 1 m of a marking's ends and those whose search window would reach another
//!    marking (intersections, the arc where it meets the penalty area) or leave the image;
//! 2. at each `q = H·P` searches along the image normal `n` of the projected marking (± the
//!    search radius, ½ px steps, bilinear) on the frame's *minimum channel* (white paint is
//!    bright in all three, grass, shirts and skin are not) for the line's centre: the peak's
//!    run above half its contrast over the profile's lower quartile, its centre the centroid
//!    of the excess (sub-pixel). A peak whose contrast is below [`SnapOptions::min_contrast`],
//!    that is wider than the marking's expected image width (12 cm through `H`) + 3 px, or
//!    that touches the window's ends is no line point;
//! 3. fits `H` to the pairs (`P`, found point `c = q + t·n`) with the core's Levenberg–Marquardt
//!    refinement (Huber loss, 2 px), then repeats 2–3 from the new `H` with a window of
//!    `4σ̂ + 1` px until the projected points move less than 0.01 px. A pair fixes only the
//!    offset *across* its line (its along-line part is `H`'s own prediction), so the fixed
//!    point of this iteration is the **point-to-line** fit: `Σ (nᵢᵀ(H·Pᵢ − cᵢ))²` minimal;
//! 4. keeps the points whose normal residual is within 3 robust σ (MAD) and reports
//!    `σ̂ = sqrt(Σ rᵢ² / (m − 8))` and the covariance of `vec(H)` (row-major, `h33 = 1`)
//!    from the **point-to-line** residuals only — `σ̂² (JᵀJ)⁻¹` with `J` the Jacobian of the
//!    normal residuals in the 8 free entries, inverted through the SVD of the column-scaled
//!    `J` — so the along-line direction, which the lines do not measure, gets no false
//!    precision. Lines of a single direction do not determine `H`: that is an
//!    [`Error::Degenerate`].

use image::RgbImage;
use nalgebra::{DMatrix, Vector2};

use crate::error::{Error, Result};
use crate::homography::{Homography, Normalization};
use crate::pitch::calibrate::PitchCalibration;
use crate::pitch::ground::{image_scale_at, jacobian_at, Band};
use crate::pitch::overlay::pitch_centre;
use crate::pitch::uncertainty::UncertaintyMethod;
use crate::pitch::{Marking, Pitch};
use crate::refine::{refine_homography, Loss, Matrix9, RefineOptions};
use crate::types::Point2;

/// Width of a painted line (m), for the expected image width of a line.
const LINE_WIDTH_M: f64 = 0.12;
/// Arcs smaller than this (the corner arcs, r = 1 m) are not used (m).
const MIN_ARC_RADIUS_M: f64 = 5.0;
/// Samples within this distance of a marking's ends are not used (m).
const END_CLEARANCE_M: f64 = 1.0;
/// Factor on the covariance computed from the line points as if their errors were
/// independent. They are not: neighbouring points along a marking share the paint's and the
/// image's systematic offsets (anti-aliasing, a stripe edge beside the line, the slow
/// convergence along the lines), and on the synthetic broadcast frames the independent-error
/// covariance understates the snapped `H`'s actual error by about a factor 2 in standard
/// deviation (the integration test checks the scaled one). Variance factor 4 = (2)².
pub const COVARIANCE_INFLATION: f64 = 4.0;

/// Options of [`snap_to_lines`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapOptions {
    /// Half-length of the first search along each normal (px); the clicked `H` must put the
    /// markings within it. Default 12.
    pub search_px: f64,
    /// Spacing of the line points in the image (px). Default 6.
    pub spacing_px: f64,
    /// Smallest contrast of a line over the grass (grey levels of the minimum channel).
    /// Default 30.
    pub min_contrast: f64,
    /// Most search-and-fit passes. Default 60.
    pub max_passes: usize,
}

impl Default for SnapOptions {
    fn default() -> Self {
        SnapOptions {
            search_px: 12.0,
            spacing_px: 6.0,
            min_contrast: 30.0,
            max_passes: 60,
        }
    }
}

/// The result of [`snap_to_lines`].
#[derive(Debug, Clone, PartialEq)]
pub struct LineSnap {
    /// The snapped homography, pitch (m) → image (px), `h33 = 1`.
    pub h: Homography,
    /// Covariance of row-major `vec(H)` at `h33 = 1` (last row and column zero), from the
    /// point-to-line residuals with the estimated noise [`LineSnap::sigma_px`], scaled by
    /// [`COVARIANCE_INFLATION`].
    pub covariance: Matrix9,
    /// σ̂: the line points' normal-residual standard deviation (px), `sqrt(SSR / (m − 8))`.
    pub sigma_px: f64,
    /// RMS distance (px, across the line) of the line points found from the markings as the
    /// initial `H` projects them.
    pub before_rms_px: f64,
    /// The same for the snapped `H` (the kept points).
    pub after_rms_px: f64,
    /// Line points kept.
    pub points: usize,
    /// Markings they lie on.
    pub markings: usize,
    /// Search-and-fit passes run.
    pub passes: usize,
}

/// A point on a marking to look for.
#[derive(Debug, Clone, Copy)]
struct Sample {
    /// The pitch point (m).
    p: Point2,
    /// The marking's unit tangent there (pitch).
    tangent: Vector2<f64>,
    /// Which marking.
    marking: usize,
}

/// A line point found for a sample.
#[derive(Debug, Clone, Copy)]
struct Found {
    sample: usize,
    /// The image normal used (unit).
    n: Vector2<f64>,
    /// The line centre found (px).
    c: Point2,
    /// Its offset along `n` from the projected sample (px).
    t: f64,
}

/// Refine `initial` (pitch → image) against the painted lines of `frame` (see the module docs
/// for the method, the residuals and the covariance).
///
/// Errors: [`Error::InvalidInput`] for an empty frame or options out of range;
/// [`Error::NotDetected`] when fewer than 12 line points are found (the markings are not where
/// `initial` puts them, or not visible) or when the fit moves the markings (median over the
/// line points) further than the search radius from where `initial` puts them, puts a line
/// point behind the camera, or keeps fewer than half the line points first found (it latched
/// onto other lines); [`Error::Degenerate`] when the lines found do not
/// determine `H` (e.g. all parallel); errors of [`refine_homography`].
///
/// ```
/// use homog_core::pitch::snap::{snap_to_lines, SnapOptions};
/// use homog_core::pitch::Pitch;
/// use homog_core::Homography;
/// use image::{Rgb, RgbImage};
/// // A top-down frame at 10 px/m with white markings drawn through the true map…
/// let truth = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
/// let mut frame = RgbImage::from_pixel(1100, 720, Rgb([50, 120, 50]));
/// homog_core::pitch::overlay::draw_markings(&mut frame, &Pitch::default(), &truth, Rgb([240, 240, 240]), 2.0).unwrap();
/// // …and a calibration 1.5 px off.
/// let clicked = Homography::from_rows([[10.0, 0.0, 21.5], [0.0, -10.0, 699.0], [0.0, 0.0, 1.0]]).unwrap();
/// let s = snap_to_lines(&frame, &Pitch::default(), &clicked, &SnapOptions::default()).unwrap();
/// assert!(s.after_rms_px < 0.2 && s.before_rms_px > 1.0);
/// let p = homog_core::Point2::new(30.0, 20.0);
/// assert!((s.h.map(p) - truth.map(p)).norm() < 0.2);
/// ```
pub fn snap_to_lines(
    frame: &RgbImage,
    pitch: &Pitch,
    initial: &Homography,
    options: &SnapOptions,
) -> Result<LineSnap> {
    validate(frame, options)?;
    let mut h = initial.normalized(Normalization::H33);
    let samples = samples(frame, pitch, &h, options);
    let mut before_rms_px = f64::NAN;
    let mut first_found = 0;
    let mut sigma = options.search_px / 4.0;
    let mut passes = 0;
    let mut previous: Option<(nalgebra::Matrix3<f64>, f64)> = None;
    for pass in 0..options.max_passes {
        passes = pass + 1;
        let radius = if pass == 0 {
            options.search_px
        } else {
            (4.0 * sigma + 1.0).clamp(2.0, options.search_px)
        };
        let found = detect_all(frame, &h, &samples, radius, options.min_contrast);
        check_count(found.len())?;
        if pass == 0 {
            before_rms_px = rms(found.iter().map(|f| f.t));
            first_found = found.len();
        }
        let src: Vec<Point2> = found.iter().map(|f| samples[f.sample].p).collect();
        let dst: Vec<Point2> = found.iter().map(|f| f.c).collect();
        let r = refine_homography(
            &src,
            &dst,
            &h,
            &RefineOptions {
                loss: Loss::Huber(2.0),
                ..RefineOptions::default()
            },
        )?;
        let mut new_h = r.h.normalized(Normalization::H33);
        let moved = src
            .iter()
            .map(|p| (new_h.map(*p) - h.map(*p)).norm())
            .fold(0.0f64, f64::max);
        sigma = robust_sigma(found.iter().map(|f| f.t)).max(0.05);
        // The pairs' along-line parts are the previous H's prediction, so the slow mode of the
        // iteration shrinks geometrically, by the same ratio ρ each pass: once two successive
        // steps point the same way, jump to the limit, `H + Δ·ρ/(1 − ρ)`.
        let step = new_h.matrix() - h.matrix();
        let mut rate = None;
        if let Some((prev_step, prev_moved)) = previous {
            let rho = moved / prev_moved;
            let cos = step.dot(&prev_step) / (step.norm() * prev_step.norm()).max(1e-300);
            if cos > 0.95 && rho > 0.3 && rho < 0.995 && moved < 0.5 {
                rate = Some(rho);
            }
        }
        h = new_h;
        previous = Some((step, moved));
        if let Some(rho) = rate {
            let jump = h.matrix() + step * (rho / (1.0 - rho)).min(50.0);
            if let Ok(j) = Homography::from_matrix(jump) {
                new_h = j;
                h = new_h;
                previous = None;
            }
        }
        if moved < 0.002 && rate.is_none_or(|rho| moved * rho / (1.0 - rho) < 0.005) {
            break;
        }
    }
    // The search assumed the markings within `search_px` of where the clicked H puts them: a
    // fit that moves them further has latched onto other lines.
    let w = |g: &Homography, p: Point2| {
        let m = g.matrix();
        m[(2, 0)] * p.x + m[(2, 1)] * p.y + m[(2, 2)]
    };
    let flipped = samples
        .iter()
        .any(|s| w(&h, s.p).signum() != w(initial, s.p).signum());
    let mut moves: Vec<f64> = samples
        .iter()
        .filter_map(|s| Some((h.try_map(s.p)? - initial.try_map(s.p)?).norm()))
        .collect();
    moves.sort_by(f64::total_cmp);
    let drift = moves.get(moves.len() / 2).copied().unwrap_or(f64::INFINITY);
    if flipped || !(drift <= options.search_px) {
        return Err(Error::NotDetected {
            reason: format!(
                "the fit to the painted lines moved the markings by {drift:.1} px (median), beyond \
                 the {:.1} px search: the clicked calibration is too far off to snap",
                options.search_px
            ),
        });
    }
    // The final line points, at the converged H, and the point-to-line statistics.
    let radius = (4.0 * sigma + 1.0).clamp(2.0, options.search_px);
    let found = detect_all(frame, &h, &samples, radius, options.min_contrast);
    let cut = (3.0 * robust_sigma(found.iter().map(|f| f.t))).max(0.25);
    let kept: Vec<Found> = found.into_iter().filter(|f| f.t.abs() <= cut).collect();
    check_count(kept.len())?;
    if 2 * kept.len() < first_found {
        return Err(Error::NotDetected {
            reason: format!(
                "the snapped fit explains only {} of the {first_found} line points first found: \
                 the clicked calibration is too far off to snap",
                kept.len()
            ),
        });
    }
    let m = kept.len();
    let ssr: f64 = kept.iter().map(|f| f.t * f.t).sum();
    let sigma_px = (ssr / (m - 8) as f64).sqrt();
    let covariance = line_covariance(&h, &samples, &kept, sigma_px)? * COVARIANCE_INFLATION;
    let mut markings: Vec<usize> = kept.iter().map(|f| samples[f.sample].marking).collect();
    markings.sort_unstable();
    markings.dedup();
    Ok(LineSnap {
        h,
        covariance,
        sigma_px,
        before_rms_px,
        after_rms_px: rms(kept.iter().map(|f| f.t)),
        points: m,
        markings: markings.len(),
        passes,
    })
}

/// Snap a clicked calibration to the painted lines of its frame: [`snap_to_lines`] from
/// `cal.h`, then the calibration rebuilt on the snapped `H` — the clicks and their residuals
/// against the new `H` (a click that disagrees with the lines now shows a larger residual),
/// and the uncertainty of every position, distance and margin from the snapped `H`'s
/// covariance (first order; the clicks no longer define `H`, so image-space resampling of them
/// does not apply) plus the players' click noise as before.
///
/// The snapped `H` must also reproduce the clicks: a snap that locked onto the wrong painted
/// line moves the clicked landmarks away from where they were clicked. For every click used,
/// its residual `r = x − π(H·p)` under the snapped `H` has, if the snap is right, covariance
/// `Σ = σ²·I + J·C·Jᵀ` (σ = the calibration's `sigma_px`, `C` = the snapped `H`'s covariance,
/// `J` = the 2×9 Jacobian of `π(H·p)` in `vec(H)`); the snap is refused when any click's
/// `rᵀ Σ⁻¹ r` exceeds [`CLICK_CHI2_BOUND`] (the χ² quantile, 2 degrees of freedom,
/// p = 0.999), or when their sum over the `k` clicks used exceeds the p = 0.999 quantile of
/// χ² with `2k` degrees of freedom (a shift shared by all clicks, each within its own bound).
///
/// Errors: those of [`snap_to_lines`]; [`Error::Inconsistent`] when the snapped `H` does not
/// reproduce a click within that bound (the reason names the worst click, its residual in px
/// and its χ²); [`Error::Degenerate`] if the snapped `H` is singular.
///
/// ```
/// use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
/// use homog_core::pitch::snap::{snap_calibration, SnapOptions};
/// use homog_core::pitch::Pitch;
/// use homog_core::{Homography, Point2};
/// use image::{Rgb, RgbImage};
/// let pitch = Pitch::default();
/// let truth = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
/// let mut frame = RgbImage::from_pixel(1100, 720, Rgb([50, 120, 50]));
/// homog_core::pitch::overlay::draw_markings(&mut frame, &pitch, &truth, Rgb([240, 240, 240]), 2.0).unwrap();
/// // Four clicks, each a pixel or so off.
/// let names = ["left_bottom_corner", "right_bottom_corner", "right_top_corner", "left_top_corner"];
/// let off = [(1.0, -0.5), (-0.8, 1.0), (0.6, 0.9), (-1.0, -0.7)];
/// let clicks: Vec<Click> = names.iter().zip(off)
///     .map(|(n, (dx, dy))| Click::landmark(&pitch, n, truth.map(pitch.landmark(n).unwrap()) + nalgebra::Vector2::new(dx, dy)).unwrap())
///     .collect();
/// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
/// let (snapped, report) = snap_calibration(&cal, &frame, &SnapOptions::default()).unwrap();
/// let (a, b) = (truth.map(Point2::new(30.0, 20.0)), truth.map(Point2::new(60.0, 40.0)));
/// let d0 = cal.distance(a, b).unwrap();
/// let d1 = snapped.distance(a, b).unwrap();
/// let truth_m = (30.0f64.powi(2) + 20.0f64.powi(2)).sqrt();
/// assert!((d1.value - truth_m).abs() < (d0.value - truth_m).abs());
/// assert!(report.after_rms_px < report.before_rms_px);
/// ```
pub fn snap_calibration(
    cal: &PitchCalibration,
    frame: &RgbImage,
    options: &SnapOptions,
) -> Result<(PitchCalibration, LineSnap)> {
    let snap = snap_to_lines(frame, &cal.options.pitch, &cal.h, options)?;
    check_clicks(cal, &snap)?;
    let h = snap.h;
    let h_inv = h
        .inverse()
        .ok_or_else(|| Error::degenerate("the snapped homography is singular"))?;
    let residuals_px: Vec<f64> = cal
        .clicks
        .iter()
        .map(|c| h.transfer_error(c.pitch, c.image))
        .collect();
    let used: Vec<f64> = residuals_px
        .iter()
        .zip(&cal.inliers)
        .filter(|(_, i)| **i)
        .map(|(r, _)| *r)
        .collect();
    let rms_px = (used.iter().map(|r| r * r).sum::<f64>() / (2 * used.len().max(1)) as f64).sqrt();
    let centre = pitch_centre(&cal.options.pitch);
    let m = h.matrix();
    let w = m[(2, 0)] * centre.x + m[(2, 1)] * centre.y + m[(2, 2)];
    let s2 = cal.options.sigma_px.powi(2);
    let mut options = cal.options;
    options.uncertainty = UncertaintyMethod::FirstOrder;
    let snapped = PitchCalibration {
        h,
        h_inv,
        clicks: cal.clicks.clone(),
        residuals_px,
        rms_px,
        inliers: cal.inliers.clone(),
        options,
        uncertainty: UncertaintyMethod::FirstOrder,
        // The model scales `cov_unit` by the landmark σ²; the snap's covariance is absolute.
        cov_unit: snap.covariance / s2,
        front_sign: if w < 0.0 { -1.0 } else { 1.0 },
    };
    Ok((snapped, snap))
}

/// Bound on a click's `rᵀ Σ⁻¹ r` under the snapped `H` (see [`snap_calibration`]): the
/// p = 0.999 quantile of χ² with 2 degrees of freedom, `−2 ln(1 − p)`.
pub const CLICK_CHI2_BOUND: f64 = 13.815_510_557_964_274;

/// The consistency check of [`snap_calibration`]: every click used must lie within
/// [`CLICK_CHI2_BOUND`] of where the snapped `H` puts its landmark.
fn check_clicks(cal: &PitchCalibration, snap: &LineSnap) -> Result<()> {
    let m = snap.h.matrix();
    let s2 = cal.options.sigma_px.powi(2);
    let mut worst: Option<(f64, f64, String)> = None;
    let (mut total, mut k) = (0.0, 0usize);
    for (c, _) in cal.clicks.iter().zip(&cal.inliers).filter(|(_, i)| **i) {
        let pv = [c.pitch.x, c.pitch.y, 1.0];
        let q = m * nalgebra::Vector3::new(pv[0], pv[1], pv[2]);
        if !(q.z.abs() > 1e-12) {
            return Err(Error::Inconsistent {
                reason: format!(
                    "the snapped homography puts the clicked landmark {} on the horizon",
                    c.label()
                ),
            });
        }
        let (u, v) = (q.x / q.z, q.y / q.z);
        let mut j = nalgebra::SMatrix::<f64, 2, 9>::zeros();
        for k in 0..3 {
            j[(0, k)] = pv[k] / q.z;
            j[(0, 6 + k)] = -u * pv[k] / q.z;
            j[(1, 3 + k)] = pv[k] / q.z;
            j[(1, 6 + k)] = -v * pv[k] / q.z;
        }
        let sigma = nalgebra::Matrix2::identity() * s2 + j * snap.covariance * j.transpose();
        let r = c.image - Point2::new(u, v);
        let chi2 = sigma
            .try_inverse()
            .map_or(f64::INFINITY, |inv| (r.transpose() * inv * r)[(0, 0)]);
        total += chi2;
        k += 1;
        if worst.as_ref().is_none_or(|w| !(chi2 <= w.0)) {
            worst = Some((chi2, r.norm(), c.label()));
        }
    }
    let total_bound = chi2_even_quantile_999(k);
    match worst {
        Some((chi2, r, label)) if !(chi2 <= CLICK_CHI2_BOUND && total <= total_bound) => {
            Err(Error::Inconsistent {
                reason: format!(
                    "the snapped lines disagree with the clicks: {label} is {r:.2} px from where \
                     the snapped calibration puts it (χ² {chi2:.1}, bound {CLICK_CHI2_BOUND:.1}; \
                     all {k} clicks χ² {total:.1}, bound {total_bound:.1}; σ = {} px): the snap \
                     probably locked onto another painted line",
                    cal.options.sigma_px
                ),
            })
        }
        _ => Ok(()),
    }
}

/// The p = 0.999 quantile of χ² with `2k` degrees of freedom, by bisection on its closed-form
/// upper tail `P(X > x) = e^(−x/2) Σ_{j<k} (x/2)^j / j!`.
fn chi2_even_quantile_999(k: usize) -> f64 {
    let tail = |x: f64| {
        let (mut term, mut sum) = (1.0f64, 0.0f64);
        for j in 0..k.max(1) {
            if j > 0 {
                term *= 0.5 * x / j as f64;
            }
            sum += term;
        }
        (-0.5 * x).exp() * sum
    };
    let (mut lo, mut hi) = (0.0f64, 20.0 + 10.0 * k as f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > 1e-3 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn validate(frame: &RgbImage, o: &SnapOptions) -> Result<()> {
    if frame.width() == 0 || frame.height() == 0 {
        return Err(Error::InvalidInput {
            what: "image",
            reason: "the frame is empty (0 pixels)".into(),
        });
    }
    let bad = |what: &'static str, reason: String| Err(Error::InvalidInput { what, reason });
    if !(o.search_px >= 2.0 && o.search_px <= 64.0) {
        return bad(
            "search_px",
            format!("must be 2 … 64 px, got {}", o.search_px),
        );
    }
    if !(o.spacing_px >= 1.0 && o.spacing_px.is_finite()) {
        return bad(
            "spacing_px",
            format!("must be ≥ 1 px, got {}", o.spacing_px),
        );
    }
    if !(o.min_contrast > 0.0 && o.min_contrast < 255.0) {
        return bad(
            "min_contrast",
            format!("must be in (0, 255) grey levels, got {}", o.min_contrast),
        );
    }
    if o.max_passes == 0 {
        return bad("max_passes", "must be at least 1".into());
    }
    Ok(())
}

fn check_count(n: usize) -> Result<()> {
    if n < 12 {
        return Err(Error::NotDetected {
            reason: format!(
                "only {n} painted-line points found near the projected markings (need 12): \
                 the calibration is too far off, or the lines are not visible"
            ),
        });
    }
    Ok(())
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// 1.4826 × the median absolute value (the σ of a Gaussian sample, robust to outliers).
fn robust_sigma(v: impl Iterator<Item = f64>) -> f64 {
    let mut a: Vec<f64> = v.map(f64::abs).collect();
    if a.is_empty() {
        return 0.0;
    }
    let mid = a.len() / 2;
    let (_, m, _) = a.select_nth_unstable_by(mid, f64::total_cmp);
    1.4826 * *m
}

/// The line points to look for (see the module docs, step 1).
fn samples(frame: &RgbImage, pitch: &Pitch, h: &Homography, o: &SnapOptions) -> Vec<Sample> {
    let markings = pitch.markings();
    let bands: Vec<Band> = markings
        .iter()
        .map(|m| Band::new(&m.marking, 0.5 * LINE_WIDTH_M, 0.11))
        .collect();
    let front = pitch_centre(pitch);
    let w_of = |p: Point2| {
        let m = h.matrix();
        m[(2, 0)] * p.x + m[(2, 1)] * p.y + m[(2, 2)]
    };
    let front_sign = w_of(front).signum();
    let margin = o.search_px + 2.0;
    let (fw, fh) = (f64::from(frame.width()), f64::from(frame.height()));
    let mut out = Vec::new();
    for (k, pm) in markings.iter().enumerate() {
        let (pts, ends): (Vec<Point2>, [Point2; 2]) = match pm.marking {
            Marking::Segment { from, to } => match pm.marking.sample(0.25) {
                Ok(p) => (p, [from, to]),
                Err(_) => continue,
            },
            Marking::Arc {
                centre,
                radius,
                start,
                end,
            } if radius >= MIN_ARC_RADIUS_M => match pm.marking.sample(0.25) {
                Ok(p) => (
                    p,
                    [
                        centre + Vector2::new(start.cos(), start.sin()) * radius,
                        centre + Vector2::new(end.cos(), end.sin()) * radius,
                    ],
                ),
                Err(_) => continue,
            },
            _ => continue,
        };
        let mut last: Option<Point2> = None;
        for p in pts {
            if (p - ends[0]).norm() < END_CLEARANCE_M || (p - ends[1]).norm() < END_CLEARANCE_M {
                continue;
            }
            if w_of(p).signum() != front_sign {
                continue;
            }
            let Some(q) = h.try_map(p) else { continue };
            if q.x < margin || q.y < margin || q.x > fw - 1.0 - margin || q.y > fh - 1.0 - margin {
                continue;
            }
            if last.is_some_and(|l| (q - l).norm() < o.spacing_px) {
                continue;
            }
            let Some(scale) = image_scale_at(h, p) else {
                continue;
            };
            let near_other = bands
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .any(|(_, b)| b.distance(p).0 * scale < o.search_px + 3.0);
            if near_other {
                continue;
            }
            let tangent = match pm.marking {
                Marking::Segment { from, to } => (to - from).normalize(),
                Marking::Arc { centre, .. } => {
                    let r = p - centre;
                    Vector2::new(-r.y, r.x).normalize()
                }
                Marking::Spot { .. } => continue,
            };
            last = Some(q);
            out.push(Sample {
                p,
                tangent,
                marking: k,
            });
        }
    }
    out
}

/// Look for every sample's line centre around its projection by `h` (steps 2 of the module
/// docs).
fn detect_all(
    frame: &RgbImage,
    h: &Homography,
    samples: &[Sample],
    radius: f64,
    min_contrast: f64,
) -> Vec<Found> {
    let mut out = Vec::with_capacity(samples.len());
    for (i, s) in samples.iter().enumerate() {
        let (Some(q), Some(j)) = (h.try_map(s.p), jacobian_at(h, s.p)) else {
            continue;
        };
        let t_img = j * s.tangent;
        let len = t_img.norm();
        if !(len > 1e-9) {
            continue;
        }
        let n = Vector2::new(-t_img.y, t_img.x) / len;
        let normal_pitch = Vector2::new(-s.tangent.y, s.tangent.x);
        let expected_px = LINE_WIDTH_M * n.dot(&(j * normal_pitch)).abs();
        if let Some(t) = line_centre(frame, q, n, radius, expected_px + 3.0, min_contrast) {
            out.push(Found {
                sample: i,
                n,
                c: q + n * t,
                t,
            });
        }
    }
    out
}

/// The minimum of the three channels at `(x, y)`, bilinear; `None` outside the frame.
fn min_channel(frame: &RgbImage, x: f64, y: f64) -> Option<f64> {
    let (w, h) = (frame.width(), frame.height());
    if !(x >= 0.0 && y >= 0.0 && x < f64::from(w - 1) && y < f64::from(h - 1)) {
        return None;
    }
    let (x0, y0) = (x as u32, y as u32);
    let (fx, fy) = (x - f64::from(x0), y - f64::from(y0));
    let v = |xx: u32, yy: u32| {
        let p = frame.get_pixel(xx, yy).0;
        f64::from(p[0].min(p[1]).min(p[2]))
    };
    let top = v(x0, y0) * (1.0 - fx) + v(x0 + 1, y0) * fx;
    let bottom = v(x0, y0 + 1) * (1.0 - fx) + v(x0 + 1, y0 + 1) * fx;
    Some(top * (1.0 - fy) + bottom * fy)
}

/// The offset (px along `n` from `q`) of a bright line's centre within `± radius`, or `None`
/// when the profile holds no clean line (see the module docs, step 2).
fn line_centre(
    frame: &RgbImage,
    q: Point2,
    n: Vector2<f64>,
    radius: f64,
    max_width_px: f64,
    min_contrast: f64,
) -> Option<f64> {
    const STEP: f64 = 0.5;
    let k = (radius / STEP).ceil() as i32;
    let mut prof = Vec::with_capacity((2 * k + 1) as usize);
    for i in -k..=k {
        let p = q + n * (f64::from(i) * STEP);
        prof.push(min_channel(frame, p.x, p.y)?);
    }
    let mut sorted = prof.clone();
    sorted.sort_by(f64::total_cmp);
    let background = sorted[sorted.len() / 4];
    let (imax, vmax) = prof
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let contrast = vmax - background;
    if contrast < min_contrast {
        return None;
    }
    let half = background + 0.5 * contrast;
    let (mut a, mut b) = (imax, imax);
    while a > 0 && prof[a - 1] > half {
        a -= 1;
    }
    while b + 1 < prof.len() && prof[b + 1] > half {
        b += 1;
    }
    if a == 0 || b + 1 == prof.len() {
        return None;
    }
    if (b - a + 1) as f64 * STEP > max_width_px {
        return None;
    }
    let (mut sw, mut st) = (0.0, 0.0);
    for (i, v) in prof.iter().enumerate().take(b + 1).skip(a) {
        let wgt = v - half;
        sw += wgt;
        st += wgt * ((i as f64 - f64::from(k)) * STEP);
    }
    (sw > 0.0).then(|| st / sw)
}

/// `σ² (JᵀJ)⁻¹` of the point-to-line residuals in the 8 free entries of `H` (`h33 = 1`),
/// through the SVD of the column-scaled `J`; embedded in the 9×9 of `vec(H)`.
fn line_covariance(
    h: &Homography,
    samples: &[Sample],
    kept: &[Found],
    sigma: f64,
) -> Result<Matrix9> {
    let m = h.matrix();
    let mut j = DMatrix::<f64>::zeros(kept.len(), 8);
    for (row, f) in kept.iter().enumerate() {
        let p = samples[f.sample].p;
        let pv = [p.x, p.y, 1.0];
        let q2 = m[(2, 0)] * p.x + m[(2, 1)] * p.y + m[(2, 2)];
        let u = (m[(0, 0)] * p.x + m[(0, 1)] * p.y + m[(0, 2)]) / q2;
        let v = (m[(1, 0)] * p.x + m[(1, 1)] * p.y + m[(1, 2)]) / q2;
        for c in 0..3 {
            j[(row, c)] = f.n.x * pv[c] / q2;
            j[(row, 3 + c)] = f.n.y * pv[c] / q2;
        }
        for c in 0..2 {
            j[(row, 6 + c)] = -(f.n.x * u + f.n.y * v) * pv[c] / q2;
        }
    }
    let scale: Vec<f64> = (0..8).map(|c| j.column(c).norm().max(1e-300)).collect();
    for c in 0..8 {
        let s = scale[c];
        j.column_mut(c).iter_mut().for_each(|x| *x /= s);
    }
    let svd = j.svd(false, true);
    let v_t = svd.v_t.ok_or(Error::Numerical {
        stage: "line snap: SVD of the line Jacobian",
    })?;
    let sv = &svd.singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    if !(smin > 1e-7 * smax) {
        return Err(Error::degenerate(
            "the painted lines found do not determine the homography (too few directions, \
             e.g. only parallel lines in view)",
        ));
    }
    let mut cov = Matrix9::zeros();
    for a in 0..8 {
        for b in 0..8 {
            let mut s = 0.0;
            for k in 0..8 {
                s += v_t[(k, a)] * v_t[(k, b)] / (sv[k] * sv[k]);
            }
            cov[(a, b)] = sigma * sigma * s / (scale[a] * scale[b]);
        }
    }
    Ok(cov)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    #[test]
    fn line_centre_is_sub_pixel() {
        // A vertical line 3 px wide centred at x = 20.3 (box-filtered).
        let frame = RgbImage::from_fn(40, 20, |x, _| {
            let d = (f64::from(x) - 20.3).abs();
            let cover = ((d + 0.5).min(1.5) - (d - 0.5).max(-1.5)).clamp(0.0, 1.0);
            let v = (50.0 + 190.0 * cover) as u8;
            Rgb([v, v, v])
        });
        let t = line_centre(
            &frame,
            Point2::new(18.0, 10.0),
            Vector2::new(1.0, 0.0),
            8.0,
            6.0,
            30.0,
        )
        .unwrap();
        assert!((t - 2.3).abs() < 0.05, "{t}");
        // Too wide for the expected width, or too faint: no line.
        assert!(line_centre(
            &frame,
            Point2::new(18.0, 10.0),
            Vector2::new(1.0, 0.0),
            8.0,
            2.0,
            30.0
        )
        .is_none());
        assert!(line_centre(
            &frame,
            Point2::new(18.0, 10.0),
            Vector2::new(1.0, 0.0),
            8.0,
            6.0,
            250.0
        )
        .is_none());
    }

    #[test]
    fn a_snap_that_moves_the_clicks_is_inconsistent() {
        use crate::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
        let pitch = Pitch::default();
        let truth =
            Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]])
                .unwrap();
        let mut frame = RgbImage::from_pixel(1100, 720, Rgb([50, 120, 50]));
        crate::pitch::overlay::draw_markings(&mut frame, &pitch, &truth, Rgb([240, 240, 240]), 2.0)
            .unwrap();
        let names = [
            "left_bottom_corner",
            "right_bottom_corner",
            "right_top_corner",
            "left_top_corner",
        ];
        // Every click 5 px off the same way (σ = 1 px clicks cannot do that): the lines pull H
        // back to the truth, 5 px from every click.
        let clicks: Vec<Click> = names
            .iter()
            .map(|n| {
                let q = truth.map(pitch.landmark(n).unwrap()) + Vector2::new(4.0, -3.0);
                Click::landmark(&pitch, n, q).unwrap()
            })
            .collect();
        let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
        let snap = snap_to_lines(&frame, &pitch, &cal.h, &SnapOptions::default()).unwrap();
        let p = Point2::new(30.0, 20.0);
        assert!((snap.h.map(p) - truth.map(p)).norm() < 0.3);
        match snap_calibration(&cal, &frame, &SnapOptions::default()) {
            Err(Error::Inconsistent { reason }) => {
                assert!(
                    reason.contains("corner") && reason.contains("px"),
                    "{reason}"
                );
            }
            other => panic!("{other:?}"),
        }
        // The same clicks with σ = 5 px are consistent with the lines.
        let loose = calibrate_pitch(
            &clicks,
            &CalibrationOptions {
                sigma_px: 5.0,
                ..CalibrationOptions::default()
            },
        )
        .unwrap();
        assert!(snap_calibration(&loose, &frame, &SnapOptions::default()).is_ok());
    }

    #[test]
    fn chi2_quantiles_match_the_tables() {
        // χ²(0.999) for 2, 4 and 8 degrees of freedom.
        assert!((chi2_even_quantile_999(1) - CLICK_CHI2_BOUND).abs() < 1e-9);
        assert!((chi2_even_quantile_999(2) - 18.467).abs() < 1e-3);
        assert!((chi2_even_quantile_999(4) - 26.124).abs() < 1e-3);
    }

    #[test]
    fn bad_options_are_errors() {
        let f = RgbImage::new(10, 10);
        let p = Pitch::default();
        let h = Homography::identity();
        for o in [
            SnapOptions {
                search_px: 0.5,
                ..SnapOptions::default()
            },
            SnapOptions {
                spacing_px: f64::NAN,
                ..SnapOptions::default()
            },
            SnapOptions {
                min_contrast: 0.0,
                ..SnapOptions::default()
            },
            SnapOptions {
                max_passes: 0,
                ..SnapOptions::default()
            },
        ] {
            assert!(
                matches!(
                    snap_to_lines(&f, &p, &h, &o),
                    Err(Error::InvalidInput { .. })
                ),
                "{o:?}"
            );
        }
        assert!(matches!(
            snap_to_lines(&RgbImage::new(0, 0), &p, &h, &SnapOptions::default()),
            Err(Error::InvalidInput { .. })
        ));
        // A blank frame holds no lines.
        let blank = RgbImage::from_pixel(400, 300, Rgb([50, 120, 50]));
        let top =
            Homography::from_rows([[4.0, 0.0, 0.0], [0.0, -4.0, 272.0], [0.0, 0.0, 1.0]]).unwrap();
        assert!(matches!(
            snap_to_lines(&blank, &p, &top, &SnapOptions::default()),
            Err(Error::NotDetected { .. })
        ));
    }
}
