//! Optional refinement of a robot calibration on the rim points themselves
//! (Levenberg–Marquardt on Sampson distances).
//!
//! Parameters: the camera `(Cx, Cy, H, pan_axis, tilt, roll)` of the forward model
//! `R_wc = Rz(roll)·R0(tilt, pan_axis)` in the calibration's world frame, with circle 1 fixed
//! at `(0, 0)`, circle 2 at `(W, 0)` (W the displacement the closed-form calibration measured,
//! already checked against the known one) and every further position free (`X_i, Y_i`). Residual of rim point x̃ of position i:
//! the Sampson distance `e/‖∇e‖`, `e = x̃ᵀC_i(p)x̃`, `∇e` the first two components of `2C_i x̃`
//! (px), with `C_i(p)` the image conic of the rim (radius r) at its centre. The Jacobian is
//! numerical (central differences at 1e-6 of the parameter scales 100 mm and 0.01 rad); the
//! damping is Marquardt's (`JᵀJ + λ·diag(JᵀJ)`). It stops when the relative step is below
//! 1e-10 or after 50 iterations.

use nalgebra::{DMatrix, DVector};

use super::ellipse::sampson;
use super::{CameraPose, RobotCalibration};
use crate::error::{Error, Result};
use crate::types::{check_finite_points, Point2};

/// Largest number of LM iterations.
pub const REFINE_MAX_ITERATIONS: usize = 50;

/// The outcome of [`refine_calibration`].
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationRefinement {
    /// The refined calibration (pose and positions; the diagnostics are those of the
    /// closed-form calibration it started from).
    pub calibration: RobotCalibration,
    /// RMS Sampson distance of all rim points at the start (px).
    pub initial_rms_px: f64,
    /// The same at the end (px).
    pub rms_px: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// Whether the relative step fell below 1e-10 before the iteration limit.
    pub converged: bool,
}

struct Problem<'a> {
    cal: &'a RobotCalibration,
    rims: &'a [Vec<Point2>],
    w: f64,
}

/// The camera of the parameter vector `(Cx, Cy, H, pan_axis, tilt, roll, …)`.
fn pose_of(p: &DVector<f64>) -> Option<CameraPose> {
    CameraPose::from_angles(p[2], p[4], p[3], p[5], [p[0], p[1]]).ok()
}

impl Problem<'_> {
    fn centre(&self, p: &DVector<f64>, i: usize) -> [f64; 2] {
        match i {
            0 => [0.0, 0.0],
            1 => [self.w, 0.0],
            _ => [p[6 + 2 * (i - 2)], p[7 + 2 * (i - 2)]],
        }
    }

    fn residuals(&self, p: &DVector<f64>) -> Option<DVector<f64>> {
        let pose = pose_of(p)?;
        let n: usize = self.rims.iter().map(Vec::len).sum();
        let mut r = DVector::zeros(n);
        let mut k = 0;
        for (i, rim) in self.rims.iter().enumerate() {
            let c = pose
                .circle_conic(&self.cal.intrinsics, self.centre(p, i), self.cal.radius_mm)
                .ok()?;
            for x in rim {
                let d = sampson(&c, *x);
                if !d.is_finite() {
                    return None;
                }
                r[k] = d;
                k += 1;
            }
        }
        Some(r)
    }
}

fn rms(r: &DVector<f64>) -> f64 {
    (r.norm_squared() / r.len() as f64).sqrt()
}

/// Refine `calibration` on the rim edge points `rims` (one set per position, in the order of
/// the calibration's positions; px) — see the module docs.
///
/// Errors: [`Error::LengthMismatch`] when the number of rim sets differs from the number of
/// positions, [`Error::TooFewPoints`] for a rim with fewer than 6 points, [`Error::NonFinite`],
/// [`Error::Numerical`] when the start is not evaluable (a rim not in front of the camera).
///
/// ```
/// use homog_core::robot::*;
/// let k = Intrinsics { focal_px: 800.0, cx: 320.0, cy: 240.0 };
/// let cam = CameraPose::from_angles(1300.0, 0.84, -0.26, 0.0, [800.0, -1200.0]).unwrap();
/// let rims: Vec<Vec<_>> = [[0.0, 0.0], [900.0, 0.0]].iter().map(|p| {
///     let e = Ellipse::from_conic(&cam.circle_conic(&k, *p, 150.0).unwrap()).unwrap();
///     (0..300).map(|i| { let q = e.point_at(i as f64 * 0.021); q + nalgebra::Vector2::new(0.2 * (i as f64).sin(), 0.2 * (2.0 * i as f64).cos()) }).collect()
/// }).collect();
/// let conics: Vec<_> = rims.iter().map(|r| fit_ellipse(r).unwrap().conic).collect();
/// let mut o = CalibrationOptions::new(150.0);
/// o.displacement_mm = Some(900.0);
/// let cal = calibrate_camera(&conics, &k, &o).unwrap();
/// let refined = refine_calibration(&cal, &rims).unwrap();
/// assert!(refined.rms_px <= refined.initial_rms_px);
/// assert!((refined.calibration.pose.height_mm - 1300.0).abs() < 5.0);
/// ```
pub fn refine_calibration(
    calibration: &RobotCalibration,
    rims: &[Vec<Point2>],
) -> Result<CalibrationRefinement> {
    let m = calibration.positions_mm.len();
    if rims.len() != m {
        return Err(Error::LengthMismatch {
            what: "rims",
            expected: m,
            got: rims.len(),
        });
    }
    for rim in rims {
        if rim.len() < 6 {
            return Err(Error::TooFewPoints {
                needed: 6,
                got: rim.len(),
            });
        }
        check_finite_points(rim, "rims")?;
    }
    let w = calibration
        .positions_mm
        .get(1)
        .map_or(0.0, |p| p[0].hypot(p[1]));
    let prob = Problem {
        cal: calibration,
        rims,
        w,
    };
    let pose = &calibration.pose;
    let np = 6 + 2 * m.saturating_sub(2);
    let mut p = DVector::zeros(np);
    p[0] = pose.position_mm[0];
    p[1] = pose.position_mm[1];
    p[2] = pose.height_mm;
    p[3] = pose.pan_axis_rad;
    p[4] = pose.tilt_rad;
    p[5] = pose.roll_rad;
    for i in 2..m {
        p[6 + 2 * (i - 2)] = calibration.positions_mm[i][0];
        p[7 + 2 * (i - 2)] = calibration.positions_mm[i][1];
    }
    let scale = DVector::from_fn(np, |j, _| if (3..6).contains(&j) { 0.01 } else { 100.0 });
    let mut r = prob.residuals(&p).ok_or(Error::Numerical {
        stage: "robot refinement start",
    })?;
    let initial_rms_px = rms(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < REFINE_MAX_ITERATIONS {
        iterations += 1;
        let mut jac = DMatrix::zeros(r.len(), np);
        for j in 0..np {
            let h = 1e-6 * scale[j];
            let mut pp = p.clone();
            pp[j] += h;
            let mut pm = p.clone();
            pm[j] -= h;
            let (Some(rp), Some(rm)) = (prob.residuals(&pp), prob.residuals(&pm)) else {
                return Err(Error::Numerical {
                    stage: "robot refinement Jacobian",
                });
            };
            jac.set_column(j, &((rp - rm) / (2.0 * h)));
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let cost = r.norm_squared();
        let mut improved = false;
        for _ in 0..10 {
            let mut a = jtj.clone();
            for d in 0..np {
                a[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &p + &step;
            match prob.residuals(&trial) {
                Some(rt) if rt.norm_squared() < cost && trial[2] > 0.0 => {
                    let rel =
                        step.component_div(&scale).norm() / (1.0 + p.component_div(&scale).norm());
                    p = trial;
                    r = rt;
                    lambda = (lambda * 0.1).max(1e-12);
                    improved = true;
                    if rel < 1e-10 {
                        converged = true;
                    }
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !improved {
            // No step lowers the cost: the start is a minimum to the working precision.
            converged = true;
        }
        if converged {
            break;
        }
    }
    let pose = pose_of(&p).ok_or(Error::Numerical {
        stage: "robot refinement result",
    })?;
    let mut refined = calibration.clone();
    refined.pose = pose;
    refined.positions_mm = (0..m).map(|i| prob.centre(&p, i)).collect();
    Ok(CalibrationRefinement {
        calibration: refined,
        initial_rms_px,
        rms_px: rms(&r),
        iterations,
        converged,
    })
}
