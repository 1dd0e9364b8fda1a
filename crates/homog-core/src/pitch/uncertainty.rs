//! The uncertainty of everything measured on the pitch: positions, distances, offside margins.
//!
//! ## Model
//! Every landmark click carries independent Gaussian noise σ (px, per coordinate, default 1),
//! every player / ball click σₚ (default σ). A quantity `f` is a function of the ground
//! positions `X_i = π(H⁻¹·q_i)` of clicked image points `q_i`; it depends on the clicks through
//! `H` (shared by all points: this is the correlation between two players) and through the
//! `q_i` themselves.
//!
//! ## First order
//! The covariance of `vec(H)` is `σ²·(JᵀJ)⁺`, `J` the Jacobian of the landmarks' forward
//! reprojection `π(H·p_j)` with respect to the nine entries of `H`. `J` has the scale of `H` as
//! its null direction, so it is computed stably: the columns of `J` are scaled to unit norm, the
//! scaled `J` is decomposed by SVD (of its QR factor `R`), the null singular value is dropped and the rest inverted
//! (`C = D·V·S⁻²·Vᵀ·D`). A direct inverse of `JᵀJ` loses the small eigenvalues of
//! near-degenerate views and can go negative. Then, with `∂X/∂H = −Dπ·H⁻¹·(I₃ ⊗ Pᵀ)`
//! (`P = H⁻¹·q`) and `∂X/∂q = Dπ·H⁻¹[:, 0..2]`,
//! `var f = σ²·gᵀ C g + σₚ²·Σᵢ ‖(∂X_i/∂q_i)ᵀ ∇_{X_i} f‖²` with `g = Σᵢ (∂X_i/∂H)ᵀ ∇_{X_i} f`.
//! The 95 % interval is `f ± 1.96·std`.
//!
//! ## Image-space sampling (Monte Carlo)
//! The clicks are redrawn around the observed ones (σ, σₚ), `H` is recomputed from the redrawn
//! landmarks (the exact 4-point solve, or the normalised DLT above 4), and `f` re-evaluated;
//! `std` is the draws' standard deviation and the 95 % interval the draws' 2.5 % and 97.5 %
//! quantiles (seeded, [`super::calibrate::CalibrationOptions::samples`] draws).
//!
//! ## The rule ([`UncertaintyMethod::Auto`])
//! * exactly 4 landmarks (no redundancy: first order is measured to have heavy tails on poorly
//!   conditioned views) → sampling;
//! * more than 4 → first order, unless the quantity is visibly non-linear in `H`: `f` is
//!   evaluated at `H ± δ`, `δ` the 2-standard-deviation step along the direction in which `f`
//!   changes fastest; if the second-order term `|f(H+δ) + f(H−δ) − 2f(H)| / 2` exceeds
//!   [`NONLINEARITY_MAX`] of the first-order change, that quantity is sampled.

use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector3};

use crate::error::{Error, Result};
use crate::pitch::calibrate::PitchCalibration;
pub use crate::pitch::calibrate::UncertaintyMethod;
use crate::robust::Rng;
use crate::solvers::{homography_dlt, solve_4pt};
use crate::types::Point2;

/// The largest second-order / first-order ratio over a 2σ step for which
/// [`UncertaintyMethod::Auto`] keeps first order above 4 landmarks.
pub const NONLINEARITY_MAX: f64 = 0.2;

/// The 97.5 % quantile of the standard normal distribution.
pub const Z95: f64 = 1.959963984540054;

/// A measured value with its standard deviation and 95 % interval (same unit as the value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// The estimate.
    pub value: f64,
    /// Its standard deviation.
    pub std: f64,
    /// The 95 % interval `(lo, hi)`.
    pub ci95: (f64, f64),
    /// How the interval was computed (`FirstOrder` or `Sampled`).
    pub method: UncertaintyMethod,
}

/// A ground position (m) with its 2×2 covariance (m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position {
    /// The pitch point (m).
    pub xy: Point2,
    /// Its covariance (m², first order through `H` and the click).
    pub covariance: Matrix2<f64>,
}

/// Ground position and its first-order derivatives for one image point.
struct Linearised {
    x: Point2,
    /// ∂X/∂vec(H) (2×9).
    dh: SMatrix<f64, 2, 9>,
    /// ∂X/∂q (2×2).
    dq: Matrix2<f64>,
}

/// Two independent standard normal deviates (Box–Muller).
fn normal_pair(rng: &mut Rng) -> (f64, f64) {
    let uni = |r: &mut Rng| (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let a = uni(rng).max(f64::MIN_POSITIVE);
    let b = uni(rng);
    let r = (-2.0 * a.ln()).sqrt();
    let t = std::f64::consts::TAU * b;
    (r * t.cos(), r * t.sin())
}

/// `π(G·q)` for a 3×3 `G`, or `None` at infinity.
fn back_project(g: &Matrix3<f64>, q: Point2) -> Option<Point2> {
    let p = g * Vector3::new(q.x, q.y, 1.0);
    (p.z.abs() > 1e-300).then(|| Point2::new(p.x / p.z, p.y / p.z))
}

impl PitchCalibration {
    fn linearise(&self, g: &Matrix3<f64>, q: Point2) -> Result<Linearised> {
        let x = self.image_to_pitch(q)?;
        let p = g * Vector3::new(q.x, q.y, 1.0);
        let iw = 1.0 / p.z;
        let dpi = SMatrix::<f64, 2, 3>::new(iw, 0.0, -x.x * iw, 0.0, iw, -x.y * iw);
        let mut mm = SMatrix::<f64, 3, 9>::zeros();
        for r in 0..3 {
            for k in 0..3 {
                mm[(r, 3 * r + k)] = p[k];
            }
        }
        let dg = dpi * g;
        let dh = -(dg * mm);
        let dq = Matrix2::new(dg[(0, 0)], dg[(0, 1)], dg[(1, 0)], dg[(1, 1)]);
        Ok(Linearised { x, dh, dq })
    }

    fn exact_inverse(&self) -> Result<Matrix3<f64>> {
        self.h
            .matrix()
            .try_inverse()
            .ok_or(Error::Numerical { stage: "inverse" })
    }

    /// The landmark clicks actually used (inliers): (pitch m, image px).
    fn used_clicks(&self) -> (Vec<Point2>, Vec<Point2>) {
        self.clicks
            .iter()
            .zip(&self.inliers)
            .filter(|(_, i)| **i)
            .map(|(c, _)| (c.pitch, c.image))
            .unzip()
    }

    /// Measure a quantity `f` of the ground positions of the image points `pts_px` (px), with
    /// its uncertainty (see the module docs for the model and the rule). `f` receives the
    /// pitch positions (m) in the order of `pts_px`.
    ///
    /// ```
    /// # use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// # use homog_core::{Homography, Point2};
    /// # let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    /// # let pts = [(0.0, 0.0), (50.0, 0.0), (50.0, 60.0), (0.0, 60.0), (25.0, 30.0)];
    /// # let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// // The x coordinate of a player's feet.
    /// let m = cal.measure(&[truth.map(Point2::new(40.0, 20.0))], |x| x[0].x).unwrap();
    /// assert!((m.value - 40.0).abs() < 1e-9 && m.std > 0.0 && m.ci95.0 < 40.0 && 40.0 < m.ci95.1);
    /// ```
    pub fn measure<F>(&self, pts_px: &[Point2], f: F) -> Result<Measurement>
    where
        F: Fn(&[Point2]) -> f64,
    {
        let g = self.exact_inverse()?;
        let lin: Vec<Linearised> = pts_px
            .iter()
            .map(|q| self.linearise(&g, *q))
            .collect::<Result<_>>()?;
        let xs: Vec<Point2> = lin.iter().map(|l| l.x).collect();
        let value = f(&xs);
        if !value.is_finite() {
            return Err(Error::Numerical { stage: "measure" });
        }
        if self.uncertainty == UncertaintyMethod::Sampled {
            return self.sample(pts_px, value, &f);
        }
        // ∇_X f by central differences (f is cheap and at most piecewise linear in X here).
        let step = 1e-5;
        let mut grad = vec![[0.0f64; 2]; xs.len()];
        let mut xp = xs.clone();
        for i in 0..xs.len() {
            for c in 0..2 {
                xp[i][c] = xs[i][c] + step;
                let fp = f(&xp);
                xp[i][c] = xs[i][c] - step;
                let fm = f(&xp);
                xp[i][c] = xs[i][c];
                grad[i][c] = (fp - fm) / (2.0 * step);
            }
        }
        let mut gh = SVector::<f64, 9>::zeros();
        let mut var_q = 0.0;
        for (l, gr) in lin.iter().zip(&grad) {
            let gv = nalgebra::Vector2::new(gr[0], gr[1]);
            gh += l.dh.transpose() * gv;
            var_q += (l.dq.transpose() * gv).norm_squared();
        }
        let s2 = self.options.sigma_px.powi(2);
        let var_h = s2 * (gh.transpose() * self.cov_unit * gh)[(0, 0)];
        let sp = self.player_sigma_px();
        let var = var_h.max(0.0) + sp * sp * var_q;
        if self.options.uncertainty == UncertaintyMethod::Auto && var_h > 0.0 {
            // Non-linearity check along the direction f changes fastest in H.
            let sh = var_h.sqrt();
            let delta = self.cov_unit * gh * (2.0 * s2 / sh);
            let eval = |sign: f64| -> Option<f64> {
                let hm = self.h.matrix() + Matrix3::from_fn(|r, c| sign * delta[3 * r + c]);
                let gi = hm.try_inverse()?;
                let xs2: Option<Vec<Point2>> =
                    pts_px.iter().map(|q| back_project(&gi, *q)).collect();
                Some(f(&xs2?))
            };
            let nonlinear = match (eval(1.0), eval(-1.0)) {
                (Some(a), Some(b)) => {
                    (a + b - 2.0 * value).abs() / 2.0 > NONLINEARITY_MAX * 2.0 * sh
                }
                _ => true,
            };
            if nonlinear {
                return self.sample(pts_px, value, &f);
            }
        }
        let std = var.sqrt();
        Ok(Measurement {
            value,
            std,
            ci95: (value - Z95 * std, value + Z95 * std),
            method: UncertaintyMethod::FirstOrder,
        })
    }

    /// Monte Carlo in image space (module docs).
    fn sample<F>(&self, pts_px: &[Point2], value: f64, f: &F) -> Result<Measurement>
    where
        F: Fn(&[Point2]) -> f64,
    {
        let (pitch, image) = self.used_clicks();
        let (s, sp) = (self.options.sigma_px, self.player_sigma_px());
        let mut rng = Rng::new(self.options.seed ^ 0x5A4D_1E5E_ED00);
        let n_draws = self.options.samples;
        let mut vals = Vec::with_capacity(n_draws);
        let mut noisy = image.clone();
        let mut xs = vec![Point2::origin(); pts_px.len()];
        let src4: Option<[[f64; 2]; 4]> =
            (pitch.len() == 4).then(|| std::array::from_fn(|i| [pitch[i].x, pitch[i].y]));
        for _ in 0..n_draws {
            for (o, q) in noisy.iter_mut().zip(&image) {
                let (a, b) = normal_pair(&mut rng);
                *o = Point2::new(q.x + s * a, q.y + s * b);
            }
            let hm = match &src4 {
                Some(src) => {
                    let d: [[f64; 2]; 4] = std::array::from_fn(|i| [noisy[i].x, noisy[i].y]);
                    solve_4pt(src, &d).ok().map(|h| Matrix3::from_row_slice(&h))
                }
                None => homography_dlt(&pitch, &noisy, None)
                    .ok()
                    .map(|h| *h.matrix()),
            };
            let Some(gi) = hm.and_then(nalgebra::Matrix::try_inverse) else {
                continue;
            };
            let mut ok = true;
            for (x, q) in xs.iter_mut().zip(pts_px) {
                let (a, b) = normal_pair(&mut rng);
                match back_project(&gi, Point2::new(q.x + sp * a, q.y + sp * b)) {
                    Some(p) => *x = p,
                    None => ok = false,
                }
            }
            let v = f(&xs);
            if ok && v.is_finite() {
                vals.push(v);
            }
        }
        if vals.len() * 10 < n_draws * 9 {
            return Err(Error::degenerate(format!(
                "near-degenerate view: {} of {n_draws} redrawn calibrations failed",
                n_draws - vals.len()
            )));
        }
        let m = vals.len() as f64;
        let mean = vals.iter().sum::<f64>() / m;
        let std = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt();
        vals.sort_by(f64::total_cmp);
        let quantile = |p: f64| {
            let t = p * (m - 1.0);
            let (i, fr) = (t.floor() as usize, t - t.floor());
            let j = (i + 1).min(vals.len() - 1);
            vals[i] * (1.0 - fr) + vals[j] * fr
        };
        let (lo, hi) = (quantile(0.025), quantile(0.975));
        Ok(Measurement {
            value,
            std,
            ci95: (lo.min(value), hi.max(value)),
            method: UncertaintyMethod::Sampled,
        })
    }

    /// The ground position (m) under an image point (px) with its 2×2 covariance (m², first
    /// order through `H` and the click; see the module docs).
    ///
    /// ```
    /// # use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// # use homog_core::{Homography, Point2};
    /// # let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    /// # let pts = [(0.0, 0.0), (50.0, 0.0), (50.0, 60.0), (0.0, 60.0), (25.0, 30.0)];
    /// # let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// let p = cal.position(truth.map(Point2::new(40.0, 20.0))).unwrap();
    /// assert!((p.xy - Point2::new(40.0, 20.0)).norm() < 1e-9);
    /// assert!(p.covariance[(0, 0)] > 0.0 && p.covariance.determinant() > 0.0);
    /// ```
    pub fn position(&self, q_px: Point2) -> Result<Position> {
        let g = self.exact_inverse()?;
        let l = self.linearise(&g, q_px)?;
        let s2 = self.options.sigma_px.powi(2);
        let sp2 = self.player_sigma_px().powi(2);
        let covariance =
            l.dh * self.cov_unit * l.dh.transpose() * s2 + l.dq * l.dq.transpose() * sp2;
        Ok(Position {
            xy: l.x,
            covariance: (covariance + covariance.transpose()) * 0.5,
        })
    }

    /// The distance (m) on the ground between two clicked image points (px), with its
    /// uncertainty (correlated through the shared `H`).
    ///
    /// ```
    /// # use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// # use homog_core::{Homography, Point2};
    /// # let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    /// # let pts = [(0.0, 0.0), (50.0, 0.0), (50.0, 60.0), (0.0, 60.0), (25.0, 30.0)];
    /// # let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// let d = cal.distance(truth.map(Point2::new(11.0, 34.0)), truth.map(Point2::new(0.0, 34.0))).unwrap();
    /// assert!((d.value - 11.0).abs() < 1e-9 && d.ci95.0 < 11.0 && d.ci95.1 > 11.0);
    /// ```
    pub fn distance(&self, a_px: Point2, b_px: Point2) -> Result<Measurement> {
        self.measure(&[a_px, b_px], |x| (x[0] - x[1]).norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::homography::Homography;
    use crate::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};

    fn setup(n: usize, method: UncertaintyMethod) -> (Homography, PitchCalibration) {
        let truth =
            Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]])
                .unwrap();
        let pts = [
            (0.0, 0.0),
            (50.0, 0.0),
            (50.0, 60.0),
            (0.0, 60.0),
            (25.0, 30.0),
            (10.0, 45.0),
        ];
        let clicks: Vec<Click> = pts[..n]
            .iter()
            .map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y))))
            .collect();
        let opts = CalibrationOptions {
            uncertainty: method,
            samples: 4000,
            ..CalibrationOptions::default()
        };
        (truth, calibrate_pitch(&clicks, &opts).unwrap())
    }

    #[test]
    fn first_order_and_sampling_agree_on_a_benign_view() {
        for n in [4, 6] {
            let (truth, fo) = setup(n, UncertaintyMethod::FirstOrder);
            let (_, mc) = setup(n, UncertaintyMethod::Sampled);
            let (a, b) = (
                truth.map(Point2::new(30.0, 20.0)),
                truth.map(Point2::new(38.0, 25.0)),
            );
            let d1 = fo.distance(a, b).unwrap();
            let d2 = mc.distance(a, b).unwrap();
            assert_eq!(d1.method, UncertaintyMethod::FirstOrder);
            assert_eq!(d2.method, UncertaintyMethod::Sampled);
            assert!(
                (d1.std / d2.std - 1.0).abs() < 0.1,
                "n={n}: {} vs {}",
                d1.std,
                d2.std
            );
        }
    }

    #[test]
    fn auto_samples_at_four_landmarks_only() {
        assert_eq!(
            setup(4, UncertaintyMethod::Auto).1.uncertainty,
            UncertaintyMethod::Sampled
        );
        assert_eq!(
            setup(6, UncertaintyMethod::Auto).1.uncertainty,
            UncertaintyMethod::FirstOrder
        );
    }

    #[test]
    fn position_covariance_matches_the_measured_coordinates() {
        let (truth, cal) = setup(6, UncertaintyMethod::FirstOrder);
        let q = truth.map(Point2::new(40.0, 20.0));
        let p = cal.position(q).unwrap();
        let mx = cal.measure(&[q], |x| x[0].x).unwrap();
        let my = cal.measure(&[q], |x| x[0].y).unwrap();
        assert!((p.covariance[(0, 0)].sqrt() - mx.std).abs() < 1e-6 * mx.std);
        assert!((p.covariance[(1, 1)].sqrt() - my.std).abs() < 1e-6 * my.std);
    }
}
