//! Calibration of the pitch → image homography from clicked landmarks.
//!
//! `H` maps pitch metres to image pixels (`x_img ~ H · (x, y, 1)`). With exactly 4 clicks the
//! solve is exact ([`homography_4pt`]); above 4 it is least squares (normalised DLT,
//! [`homography_dlt`], then Levenberg–Marquardt on the forward reprojection error,
//! [`refine_homography`]); with [`CalibrationMethod::Robust`] the robust loop
//! ([`estimate_homography`]) first sorts out wrong clicks.
//!
//! Refusals ([`Error::Degenerate`]), judged where the coordinates are exact:
//! * on the **pitch side**, the landmarks must hold four points in general position (no three
//!   collinear): four points on one touchline, or three halfway-line points plus one more, do
//!   not determine `H` however well the noisy clicks seem to fit; points closer than
//!   [`COLLINEAR_TOLERANCE_M`] to a common line count as collinear;
//! * on the **image side**, a view in which the horizon (the image of the line at infinity of
//!   the ground) passes through or next to the clicked region, or whose normalised `H` is
//!   nearly singular, is too close to degenerate to trust.

use nalgebra::{DMatrix, SVector, Vector3};

use crate::error::{Error, Result};
use crate::estimate::estimate_homography;
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::pitch::model::{Marking, Pitch};
use crate::refine::{refine_homography, Matrix9, RefineOptions};
use crate::robust::RobustOptions;
use crate::solvers::{homography_4pt, homography_dlt};
use crate::types::{check_finite_points, Point2};

/// Distance (m) below which a pitch point counts as lying on a line through two others.
pub const COLLINEAR_TOLERANCE_M: f64 = 0.1;

/// Smallest allowed ratio of the clicked points' homogeneous scale `|(H·p)₃|` to its largest
/// value over the clicks: below it a clicked point sits (nearly) on the horizon.
pub const HORIZON_RATIO_MIN: f64 = 0.02;

/// Smallest allowed ratio of the smallest to the largest singular value of the Hartley-normalised
/// `H`: below it the view is too poorly conditioned to calibrate.
pub const CONDITION_MIN: f64 = 1e-6;

/// One click: a pitch point (m), where it was clicked in the image (px), and the landmark name
/// when it was given by name.
#[derive(Debug, Clone, PartialEq)]
pub struct Click {
    /// The landmark's name, if it was given by name (for reports).
    pub name: Option<String>,
    /// The pitch point (m).
    pub pitch: Point2,
    /// The clicked image point (px).
    pub image: Point2,
}

impl Click {
    /// A click on the named landmark of `pitch` at image point `image` (px); an unknown name is
    /// an [`Error::UnknownName`] with the nearest known name.
    ///
    /// ```
    /// use homog_core::pitch::{calibrate::Click, Pitch};
    /// use homog_core::Point2;
    /// let c = Click::landmark(&Pitch::default(), "centre_mark", Point2::new(640.0, 360.0)).unwrap();
    /// assert_eq!(c.pitch, Point2::new(52.5, 34.0));
    /// ```
    pub fn landmark(pitch: &Pitch, name: &str, image: Point2) -> Result<Click> {
        Ok(Click {
            name: Some(name.to_string()),
            pitch: pitch.landmark(name)?,
            image,
        })
    }

    /// A click on a pitch point given by its coordinates (m).
    pub fn point(pitch: Point2, image: Point2) -> Click {
        Click {
            name: None,
            pitch,
            image,
        }
    }

    /// The name used in reports: the landmark name, or `(x, y)` in metres.
    pub fn label(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("({}, {})", self.pitch.x, self.pitch.y))
    }
}

/// How the homography is estimated from the clicks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CalibrationMethod {
    /// Exact at 4 clicks, least squares + LM above 4 (every click is trusted).
    #[default]
    Auto,
    /// The robust loop first (wrong clicks become outliers, reported in
    /// [`PitchCalibration::inliers`]), then least squares + LM on the inliers. Needs ≥ 5 clicks.
    Robust,
}

impl CalibrationMethod {
    /// Parse `"auto"` / `"robust"`.
    ///
    /// ```
    /// use homog_core::pitch::calibrate::CalibrationMethod;
    /// assert_eq!(CalibrationMethod::parse("robust").unwrap(), CalibrationMethod::Robust);
    /// assert!(CalibrationMethod::parse("robst").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<CalibrationMethod> {
        match s {
            "auto" => Ok(CalibrationMethod::Auto),
            "robust" => Ok(CalibrationMethod::Robust),
            _ => Err(Error::UnknownName {
                kind: "calibration method",
                name: s.to_string(),
                suggestion: crate::pitch::model::nearest_name(s, ["auto", "robust"].into_iter()),
            }),
        }
    }
}

/// Options of [`calibrate_pitch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// The pitch (for the halfway line and the offside line's extent). Default 105 × 68.
    pub pitch: Pitch,
    /// Estimation method. Default [`CalibrationMethod::Auto`].
    pub method: CalibrationMethod,
    /// Landmark click noise σ (px, per coordinate). Default `1.0`.
    pub sigma_px: f64,
    /// Player (and ball) click noise σ (px, per coordinate); `None` = `sigma_px`.
    pub player_sigma_px: Option<f64>,
    /// How intervals are computed. Default [`UncertaintyMethod::Auto`] (see
    /// [`crate::pitch::uncertainty`] for the rule).
    pub uncertainty: UncertaintyMethod,
    /// Monte Carlo draws when the clicks are sampled in image space. Default `400`.
    pub samples: usize,
    /// Seed of the Monte Carlo draws (deterministic). Default `0`.
    pub seed: u64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            pitch: Pitch::default(),
            method: CalibrationMethod::Auto,
            sigma_px: 1.0,
            player_sigma_px: None,
            uncertainty: UncertaintyMethod::Auto,
            samples: 400,
            seed: 0,
        }
    }
}

/// A calibrated view: the pitch → image homography, the clicks and their residuals, and what
/// the uncertainty of every derived quantity stands on.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchCalibration {
    /// Pitch (m) → image (px).
    pub h: Homography,
    /// Image (px) → pitch (m): `H⁻¹`.
    pub h_inv: Homography,
    /// The clicks, in the order given.
    pub clicks: Vec<Click>,
    /// Each click's reprojection residual `‖π(H·p) − x‖` (px).
    pub residuals_px: Vec<f64>,
    /// RMS of the inliers' residual components (px; 0 at exactly 4 clicks).
    pub rms_px: f64,
    /// Which clicks were used (all, unless the robust method rejected some).
    pub inliers: Vec<bool>,
    /// The options it was calibrated with.
    pub options: CalibrationOptions,
    /// The uncertainty method chosen for this calibration (never `Auto`).
    pub uncertainty: UncertaintyMethod,
    /// Covariance of row-major `vec(H)` for 1 px of click noise (gauge: the minimum-norm
    /// solution in the column-scaled parametrisation; only scale-free functions of `H` may be
    /// propagated with it).
    pub(crate) cov_unit: Matrix9,
    /// Sign of `(H·p)₃` for points in front of the camera.
    pub(crate) front_sign: f64,
}

/// Calibrate the pitch → image homography from ≥ 4 clicks (see the module docs for the
/// methods and the refusals).
///
/// ```
/// use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
/// use homog_core::pitch::Pitch;
/// use homog_core::{Homography, Point2};
/// let pitch = Pitch::default();
/// // A camera's ground-plane map (pitch m → px) and the clicks it would give.
/// let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
/// let names = ["centre_mark", "halfway_top", "right_penalty_area_top_corner", "right_penalty_area_bottom_corner", "right_penalty_mark"];
/// let clicks: Vec<Click> = names.iter()
///     .map(|n| Click::landmark(&pitch, n, truth.map(pitch.landmark(n).unwrap())).unwrap())
///     .collect();
/// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
/// assert!(cal.residuals_px.iter().all(|r| *r < 1e-6));
/// let d = cal.distance(truth.map(Point2::new(30.0, 10.0)), truth.map(Point2::new(33.0, 14.0))).unwrap();
/// assert!((d.value - 5.0).abs() < 1e-6);
/// ```
pub fn calibrate_pitch(clicks: &[Click], options: &CalibrationOptions) -> Result<PitchCalibration> {
    if clicks.len() < 4 {
        return Err(Error::TooFewPoints {
            needed: 4,
            got: clicks.len(),
        });
    }
    for (what, v) in [
        ("sigma_px", Some(options.sigma_px)),
        ("player_sigma_px", options.player_sigma_px),
    ] {
        if let Some(v) = v {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::InvalidOption {
                    name: what,
                    reason: format!("must be positive and finite (px), got {v}"),
                });
            }
        }
    }
    if options.samples < 50 {
        return Err(Error::InvalidOption {
            name: "samples",
            reason: format!(
                "at least 50 Monte Carlo draws are needed, got {}",
                options.samples
            ),
        });
    }
    let pitch_pts: Vec<Point2> = clicks.iter().map(|c| c.pitch).collect();
    let image_pts: Vec<Point2> = clicks.iter().map(|c| c.image).collect();
    check_finite_points(&pitch_pts, "pitch points")?;
    check_finite_points(&image_pts, "image points")?;
    check_general_position(&pitch_pts, clicks, &options.pitch)?;

    let n = clicks.len();
    let (h, inliers) = match options.method {
        CalibrationMethod::Auto => (fit(&pitch_pts, &image_pts)?, vec![true; n]),
        CalibrationMethod::Robust => {
            if n < 5 {
                return Err(Error::TooFewPoints { needed: 5, got: n });
            }
            let ropts = RobustOptions {
                threshold: 3.0 * options.sigma_px,
                seed: options.seed,
                ..RobustOptions::default()
            };
            let r = estimate_homography(&pitch_pts, &image_pts, &ropts)?;
            let (ps, is): (Vec<Point2>, Vec<Point2>) = pitch_pts
                .iter()
                .zip(&image_pts)
                .zip(&r.inliers)
                .filter(|(_, inl)| **inl)
                .map(|((p, q), _)| (*p, *q))
                .unzip();
            let kept: Vec<Click> = clicks
                .iter()
                .zip(&r.inliers)
                .filter(|(_, inl)| **inl)
                .map(|(c, _)| c.clone())
                .collect();
            check_general_position(&ps, &kept, &options.pitch)?;
            (fit(&ps, &is)?, r.inliers)
        }
    };
    let front_sign = check_view(&h, &pitch_pts, &image_pts, &inliers)?;
    let h_inv = h
        .inverse()
        .ok_or_else(|| Error::degenerate("the calibrated homography is singular"))?;
    let residuals_px: Vec<f64> = pitch_pts
        .iter()
        .zip(&image_pts)
        .map(|(p, q)| h.transfer_error(*p, *q))
        .collect();
    let used: Vec<f64> = residuals_px
        .iter()
        .zip(&inliers)
        .filter(|(_, i)| **i)
        .map(|(r, _)| *r)
        .collect();
    let rms_px = (used.iter().map(|r| r * r).sum::<f64>() / (2 * used.len()) as f64).sqrt();
    let (ps, qs): (Vec<Point2>, Vec<Point2>) = pitch_pts
        .iter()
        .zip(&image_pts)
        .zip(&inliers)
        .filter(|(_, i)| **i)
        .map(|((p, q), _)| (*p, *q))
        .unzip();
    let cov_unit = homography_covariance_unit(&h, &ps)?;
    let mut cal = PitchCalibration {
        h,
        h_inv,
        clicks: clicks.to_vec(),
        residuals_px,
        rms_px,
        inliers,
        options: *options,
        uncertainty: UncertaintyMethod::FirstOrder,
        cov_unit,
        front_sign,
    };
    cal.uncertainty = choose_method(&cal, &qs);
    Ok(cal)
}

/// Least-squares fit: exact at 4 points, DLT + LM above.
pub(crate) fn fit(pitch: &[Point2], image: &[Point2]) -> Result<Homography> {
    if pitch.len() == 4 {
        return homography_4pt(pitch, image);
    }
    let h0 = homography_dlt(pitch, image, None)?;
    Ok(refine_homography(pitch, image, &h0, &RefineOptions::default())?.h)
}

/// Refuse pitch point sets without four points in general position, naming the line.
fn check_general_position(pts: &[Point2], clicks: &[Click], pitch: &Pitch) -> Result<()> {
    let n = pts.len();
    let off_line = |a: Point2, b: Point2, c: Point2| {
        let ab = b - a;
        let len = ab.norm();
        len > COLLINEAR_TOLERANCE_M
            && (ab.x * (c - a).y - ab.y * (c - a).x).abs() / len > COLLINEAR_TOLERANCE_M
    };
    let general = |q: [usize; 4]| {
        let [a, b, c, d] = q.map(|i| pts[i]);
        off_line(a, b, c) && off_line(a, b, d) && off_line(a, c, d) && off_line(b, c, d)
    };
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                if !off_line(pts[i], pts[j], pts[k]) {
                    continue;
                }
                for l in k + 1..n {
                    if general([i, j, k, l]) {
                        return Ok(());
                    }
                }
            }
        }
    }
    // No four in general position: find the line through the most points to say why.
    let mut best: (usize, usize, usize) = (0, 0, 0);
    for i in 0..n {
        for j in i + 1..n {
            if (pts[j] - pts[i]).norm() <= COLLINEAR_TOLERANCE_M {
                continue;
            }
            let on = (0..n)
                .filter(|&k| !off_line(pts[i], pts[j], pts[k]) || k == i || k == j)
                .count();
            if on > best.0 {
                best = (on, i, j);
            }
        }
    }
    let (on, i, j) = best;
    if on < 2 {
        return Err(Error::degenerate(
            "the clicked pitch points (nearly) coincide: no four in general position",
        ));
    }
    let line = describe_line(pts[i], pts[j], pitch);
    let names: Vec<String> = (0..n)
        .filter(|&k| !off_line(pts[i], pts[j], pts[k]) || k == i || k == j)
        .map(|k| clicks[k].label())
        .collect();
    Err(Error::degenerate(format!(
        "no four of the {n} landmarks are in general position on the pitch: {on} of them lie on \
         one line ({line}: {}), which does not determine the homography; click landmarks off \
         that line",
        names.join(", ")
    )))
}

/// The marking a line lies on, or its equation.
fn describe_line(a: Point2, b: Point2, pitch: &Pitch) -> String {
    let on = |p: Point2| {
        let ab = b - a;
        (ab.x * (p - a).y - ab.y * (p - a).x).abs() / ab.norm() <= COLLINEAR_TOLERANCE_M
    };
    for m in pitch.markings() {
        if let Marking::Segment { from, to } = m.marking {
            if on(from) && on(to) {
                return format!("the {}", m.name.replace('_', " "));
            }
        }
    }
    if (a.x - b.x).abs() <= COLLINEAR_TOLERANCE_M {
        format!("x = {} m", a.x)
    } else if (a.y - b.y).abs() <= COLLINEAR_TOLERANCE_M {
        format!("y = {} m", a.y)
    } else {
        format!("the line through ({}, {}) and ({}, {})", a.x, a.y, b.x, b.y)
    }
}

/// Refuse near-degenerate views; return the sign of `(H·p)₃` in front of the camera.
fn check_view(h: &Homography, pitch: &[Point2], image: &[Point2], inliers: &[bool]) -> Result<f64> {
    let w: Vec<f64> = pitch
        .iter()
        .zip(inliers)
        .filter(|(_, i)| **i)
        .map(|(p, _)| (h.matrix() * Vector3::new(p.x, p.y, 1.0)).z)
        .collect();
    let wmax = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sign = w[0].signum();
    if w.iter().any(|v| v.signum() != sign) {
        return Err(Error::degenerate(
            "the horizon passes through the clicked region: some landmarks would lie behind the \
             camera (a wrong click, or a landmark name swapped)",
        ));
    }
    let wmin = w.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if wmin < HORIZON_RATIO_MIN * wmax {
        return Err(Error::degenerate(format!(
            "near-degenerate view: a clicked landmark lies next to the horizon (depth ratio \
             {:.1e} < {HORIZON_RATIO_MIN})",
            wmin / wmax
        )));
    }
    let ts = Similarity::hartley(pitch, None)
        .ok_or_else(|| Error::degenerate("all pitch points coincide"))?;
    let td = Similarity::hartley(image, None)
        .ok_or_else(|| Error::degenerate("all image points coincide"))?;
    let hn = td.matrix() * h.matrix() * ts.inverse_matrix();
    let sv = hn.singular_values();
    let (smax, smin) = (sv.max(), sv.min());
    if !(smin > CONDITION_MIN * smax) {
        return Err(Error::degenerate(format!(
            "near-degenerate view: the normalised homography is poorly conditioned (singular \
             value ratio {:.1e} < {CONDITION_MIN})",
            smin / smax
        )));
    }
    Ok(sign)
}

impl PitchCalibration {
    /// The pitch point (m) under an image point (px); a point on or above the horizon is an
    /// [`Error::InvalidInput`] (it is not on the ground).
    ///
    /// ```
    /// # use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// # use homog_core::{Homography, Point2};
    /// # let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    /// # let pts = [(0.0, 0.0), (50.0, 0.0), (50.0, 60.0), (0.0, 60.0)];
    /// # let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// let p = cal.image_to_pitch(truth.map(Point2::new(20.0, 30.0))).unwrap();
    /// assert!((p - Point2::new(20.0, 30.0)).norm() < 1e-9);
    /// ```
    pub fn image_to_pitch(&self, q: Point2) -> Result<Point2> {
        let p = self.h_inv.matrix() * Vector3::new(q.x, q.y, 1.0);
        // H·(p/p₃) = q/p₃ · const: the point is in front when the sign agrees.
        let hp = self.h.matrix() * p;
        if !(q.x.is_finite() && q.y.is_finite()) {
            return Err(Error::InvalidInput {
                what: "image point",
                reason: format!("non-finite coordinates ({}, {})", q.x, q.y),
            });
        }
        if !(p.z.abs() > 1e-12 * p.xy().norm()) || (hp.z / p.z) * self.front_sign <= 0.0 {
            return Err(Error::InvalidInput {
                what: "image point",
                reason: format!(
                    "({}, {}) px is on or above the horizon: it is not on the ground",
                    q.x, q.y
                ),
            });
        }
        Ok(Point2::new(p.x / p.z, p.y / p.z))
    }

    /// The image point (px) of a pitch point (m); a point behind the camera is an
    /// [`Error::InvalidInput`].
    pub fn pitch_to_image(&self, p: Point2) -> Result<Point2> {
        let q = self.h.matrix() * Vector3::new(p.x, p.y, 1.0);
        if !(p.x.is_finite() && p.y.is_finite()) || q.z * self.front_sign <= 0.0 {
            return Err(Error::InvalidInput {
                what: "pitch point",
                reason: format!("({}, {}) m is not in front of the camera", p.x, p.y),
            });
        }
        Ok(Point2::new(q.x / q.z, q.y / q.z))
    }

    /// [`PitchCalibration::image_to_pitch`] for a polyline (or any list of points).
    pub fn image_to_pitch_points(&self, pts: &[Point2]) -> Result<Vec<Point2>> {
        pts.iter().map(|q| self.image_to_pitch(*q)).collect()
    }

    /// [`PitchCalibration::pitch_to_image`] for a polyline (or any list of points). A straight
    /// pitch line stays straight in the image, so two end points suffice for a line.
    pub fn pitch_to_image_points(&self, pts: &[Point2]) -> Result<Vec<Point2>> {
        pts.iter().map(|p| self.pitch_to_image(*p)).collect()
    }

    /// The player click noise σ (px) in use.
    pub fn player_sigma_px(&self) -> f64 {
        self.options
            .player_sigma_px
            .unwrap_or(self.options.sigma_px)
    }
}

/// How intervals are computed (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UncertaintyMethod {
    /// The module's rule: sampling at exactly 4 landmarks or for a non-linear quantity, first
    /// order otherwise.
    #[default]
    Auto,
    /// First-order propagation.
    FirstOrder,
    /// Monte Carlo sampling of the clicks in image space.
    Sampled,
}

impl UncertaintyMethod {
    /// The name used in reports: `"auto"`, `"first_order"`, `"sampled"`.
    pub fn as_str(self) -> &'static str {
        match self {
            UncertaintyMethod::Auto => "auto",
            UncertaintyMethod::FirstOrder => "first_order",
            UncertaintyMethod::Sampled => "sampled",
        }
    }
}

/// The covariance of row-major `vec(H)` for 1 px of landmark click noise (module docs), from
/// the landmarks' pitch points.
pub(crate) fn homography_covariance_unit(h: &Homography, pitch: &[Point2]) -> Result<Matrix9> {
    let m = h.matrix();
    let n = pitch.len();
    let mut j = DMatrix::<f64>::zeros(2 * n, 9);
    for (i, p) in pitch.iter().enumerate() {
        let pv = Vector3::new(p.x, p.y, 1.0);
        let q = m * pv;
        let (u, v) = (q.x / q.z, q.y / q.z);
        for k in 0..3 {
            j[(2 * i, k)] = pv[k] / q.z;
            j[(2 * i, 6 + k)] = -u * pv[k] / q.z;
            j[(2 * i + 1, 3 + k)] = pv[k] / q.z;
            j[(2 * i + 1, 6 + k)] = -v * pv[k] / q.z;
        }
    }
    let mut d = [0.0f64; 9];
    for (c, dc) in d.iter_mut().enumerate() {
        let norm = j.column(c).norm();
        *dc = if norm > 0.0 { 1.0 / norm } else { 1.0 };
        j.column_mut(c).scale_mut(*dc);
    }
    // J = Q·R: R (9×9) has J's singular values and right singular vectors, at a fraction of
    // the cost of decomposing the tall J itself. The 8 largest singular values are kept (with
    // 2N = 8 rows there are only 8; above, the 9th is the scale of H).
    let m = if j.nrows() > 9 { j.qr().r() } else { j };
    let svd = m.svd(false, true);
    let vt = svd.v_t.ok_or(Error::Numerical {
        stage: "covariance",
    })?;
    let s = &svd.singular_values;
    // Order the singular values; drop the smallest (the scale of H).
    let mut idx: Vec<usize> = (0..s.len()).collect();
    idx.sort_by(|a, b| s[*b].total_cmp(&s[*a]));
    let smax = s[idx[0]];
    let s8 = s[idx[7]];
    if !(s8 > 1e-10 * smax) {
        return Err(Error::degenerate(format!(
            "near-degenerate view: the landmarks barely constrain the homography (singular value \
             ratio {:.1e})",
            s8 / smax
        )));
    }
    let mut c = Matrix9::zeros();
    for &k in &idx[..8] {
        let vk = SVector::<f64, 9>::from_fn(|r, _| vt[(k, r)] * d[r]);
        c += vk * vk.transpose() / (s[k] * s[k]);
    }
    Ok(c)
}

/// The automatic method at calibration time: sampling at exactly 4 landmarks.
pub(crate) fn choose_method(cal: &PitchCalibration, landmarks_px: &[Point2]) -> UncertaintyMethod {
    match cal.options.uncertainty {
        UncertaintyMethod::Auto if landmarks_px.len() == 4 => UncertaintyMethod::Sampled,
        UncertaintyMethod::Auto => UncertaintyMethod::FirstOrder,
        m => m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clicks_through(h: &Homography, pts: &[(f64, f64)]) -> Vec<Click> {
        pts.iter()
            .map(|&(x, y)| Click::point(Point2::new(x, y), h.map(Point2::new(x, y))))
            .collect()
    }

    #[test]
    fn a_horizon_through_the_clicked_region_is_refused() {
        // w = 0.02·x − 1 changes sign at x = 50: the map folds the clicked region through the
        // line at infinity, though every click is a finite pixel and the fit is exact.
        let h =
            Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.02, 0.0, -1.0]]).unwrap();
        let clicks = clicks_through(
            &h,
            &[
                (20.0, 10.0),
                (30.0, 50.0),
                (70.0, 10.0),
                (80.0, 50.0),
                (60.0, 30.0),
            ],
        );
        match calibrate_pitch(&clicks, &CalibrationOptions::default()) {
            Err(Error::Degenerate { reason }) => assert!(reason.contains("horizon"), "{reason}"),
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn exact_at_four_and_least_squares_above() {
        let h = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]])
            .unwrap();
        let pts = [
            (0.0, 0.0),
            (50.0, 0.0),
            (50.0, 60.0),
            (0.0, 60.0),
            (25.0, 30.0),
        ];
        for n in [4, 5] {
            let cal = calibrate_pitch(
                &clicks_through(&h, &pts[..n]),
                &CalibrationOptions::default(),
            )
            .unwrap();
            assert!((cal.h.matrix() - h.matrix()).norm() < 1e-9 * h.matrix().norm());
            assert_eq!(cal.residuals_px.len(), n);
        }
        let few = clicks_through(&h, &pts[..3]);
        assert!(matches!(
            calibrate_pitch(&few, &CalibrationOptions::default()),
            Err(Error::TooFewPoints { .. })
        ));
        let bad = CalibrationOptions {
            sigma_px: 0.0,
            ..CalibrationOptions::default()
        };
        assert!(matches!(
            calibrate_pitch(&clicks_through(&h, &pts), &bad),
            Err(Error::InvalidOption { .. })
        ));
    }
}
