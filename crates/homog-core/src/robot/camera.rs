//! The camera from m ≥ 2 images of a circle of known radius (the robot's top rim) at
//! different positions on one horizontal plane.
//!
//! 1. [`circle_pose()`] on each conic gives the plane distance `H_i` and two candidates
//!    `(n_i±, c_i±)` (camera frame).
//! 2. For each of the 2^m choices (m ≤ 10; beyond that the candidate of every circle nearest
//!    to either candidate of circle 1), with `n̄` the mean normal:
//!    `score = max_i ∠(n_i, n̄) [rad] + |‖c_2 − c_1‖ − W| / W` (the second term only when the
//!    displacement W between positions 1 and 2 is given). The lowest score wins;
//!    `margin = score₂ − score₁` (in degrees when reported), where the runner-up is the best
//!    choice that differs from the winner in a circle that is not seen frontally.
//! 3. `n = n̄`, `H = mean(H_i)`, each centre is rescaled onto the common plane,
//!    `c_i ← c_i·H/(n·c_i)`.
//! 4. World axes in camera coordinates: `Ẑ = −n`, `X̂ = normalise((c_2 − c_1) − ((c_2 − c_1)·Ẑ)Ẑ)`,
//!    `Ŷ = Ẑ × X̂`; `R_wc = [X̂ Ŷ Ẑ]` (columns). The world origin is circle 1's centre, +X
//!    points toward circle 2, Z up, and the camera centre is `C_w = (−c_1·X̂, −c_1·Ŷ, H)`.
//!    The angles follow from `R_wc` as in the module conventions of [`super`].
//!
//! The checks ([`CalibrationOptions`]) turn the diagnostics into outcomes: the normals' spread
//! and the heights' agreement ([`Error::Inconsistent`]: usually a wrong radius or focal length,
//! a floor that is not flat, or bad rim edges), the measured displacement against W
//! ([`Error::ScaleMismatch`]), the margin ([`Error::Ambiguous`]: add a position) and
//! positions closer than a diameter ([`Error::Degenerate`]).

use nalgebra::{Matrix3, Vector3};

use super::{circle_pose, CameraPose, CirclePose, Intrinsics};
use crate::error::{Error, Result};

/// Above this many positions the 2^m hypothesis search is replaced by the greedy one.
pub const MAX_EXHAUSTIVE_POSITIONS: usize = 10;

/// Inputs and tolerances of [`calibrate_camera`] beyond the conics and the intrinsics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// Radius of the observed circle, the robot's top rim (mm, > 0).
    pub radius_mm: f64,
    /// Height of that rim above the floor (mm, ≥ 0): added to the plane height for the
    /// camera's height above the floor.
    pub robot_height_mm: f64,
    /// Known distance between robot positions 1 and 2 (mm); `None` skips the scale check.
    pub displacement_mm: Option<f64>,
    /// Largest accepted angle between a position's plane normal and the mean normal (deg).
    pub max_spread_deg: f64,
    /// Largest accepted `(max H_i − min H_i) / H` (fraction).
    pub max_height_disagreement: f64,
    /// Largest accepted `|W_est − W| / W` (fraction).
    pub max_scale_error: f64,
    /// Smallest accepted margin between the best and the runner-up hypothesis (deg).
    pub min_margin_deg: f64,
}

impl CalibrationOptions {
    /// The defaults for a rim of `radius_mm`: robot height 0, no displacement, spread ≤ 1°,
    /// heights within 2 %, W within 2 %, margin ≥ 2°.
    ///
    /// ```
    /// let o = homog_core::robot::CalibrationOptions::new(300.0);
    /// assert_eq!((o.max_spread_deg, o.min_margin_deg), (1.0, 2.0));
    /// ```
    pub fn new(radius_mm: f64) -> Self {
        CalibrationOptions {
            radius_mm,
            robot_height_mm: 0.0,
            displacement_mm: None,
            max_spread_deg: 1.0,
            max_height_disagreement: 0.02,
            max_scale_error: 0.02,
            min_margin_deg: 2.0,
        }
    }

    fn validate(&self) -> Result<()> {
        let bad = |what: &'static str, reason: String| Err(Error::InvalidInput { what, reason });
        super::check_robot_size(self.radius_mm, self.robot_height_mm)?;
        if let Some(w) = self.displacement_mm {
            if !(w > 0.0 && w.is_finite()) {
                return bad("displacement_mm", format!("must be positive, got {w}"));
            }
        }
        for (name, v) in [
            ("max_spread_deg", self.max_spread_deg),
            ("max_height_disagreement", self.max_height_disagreement),
            ("max_scale_error", self.max_scale_error),
            ("min_margin_deg", self.min_margin_deg),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::InvalidOption {
                    name,
                    reason: format!("must be ≥ 0 and finite, got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// How well the positions agree (what the checks of [`CalibrationOptions`] look at).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationDiagnostics {
    /// Largest angle between a position's plane normal and the mean normal (deg).
    pub spread_deg: f64,
    /// Score difference between the runner-up and the chosen hypothesis (deg; the scale term
    /// counts 1° per 1/57.3 of relative W error). Infinite when there is no runner-up.
    pub margin_deg: f64,
    /// Each position's plane distance `H_i` from its own conic (mm).
    pub heights_mm: Vec<f64>,
    /// `(max H_i − min H_i) / H`.
    pub height_disagreement: f64,
    /// Measured distance between positions 1 and 2 on the common plane (mm).
    pub displacement_est_mm: f64,
    /// Which candidate of [`CirclePose::candidates`] each position uses (0 or 1).
    pub hypotheses: Vec<usize>,
    /// Which positions are seen frontally (their two candidates coincide).
    pub frontal: Vec<bool>,
}

/// A calibrated camera: its pose in the world frame of position 1 (origin at the rim centre
/// of position 1, +X toward position 2, Z up, Z = 0 the rim plane) and the inputs that define
/// the scale.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotCalibration {
    /// The camera pose; `pose.height_mm` is the height above the rim plane.
    pub pose: CameraPose,
    /// The intrinsics used.
    pub intrinsics: Intrinsics,
    /// The rim radius (mm).
    pub radius_mm: f64,
    /// The rim's height above the floor (mm).
    pub robot_height_mm: f64,
    /// Every position's rim centre in the world frame (mm); the first is `(0, 0)`.
    pub positions_mm: Vec<[f64; 2]>,
    /// The agreement measures.
    pub diagnostics: CalibrationDiagnostics,
}

impl RobotCalibration {
    /// Height of the optical centre above the floor: plane height + robot height (mm).
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 1.03, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let c: Vec<_> = [[0.0, 1100.0], [0.0, 2100.0]].iter().map(|p| cam.circle_conic(&k, *p, 300.0).unwrap()).collect();
    /// let mut o = CalibrationOptions::new(300.0);
    /// o.robot_height_mm = 240.0;
    /// let cal = calibrate_camera(&c, &k, &o).unwrap();
    /// assert!((cal.height_above_floor_mm() - 2240.0).abs() < 1e-6);
    /// ```
    pub fn height_above_floor_mm(&self) -> f64 {
        self.pose.height_mm + self.robot_height_mm
    }
}

/// Angle between two unit vectors (rad), robust near 0.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

struct Hypothesis {
    choice: Vec<usize>,
    score: f64,
    spread_rad: f64,
    mean_normal: Vector3<f64>,
}

fn evaluate(poses: &[CirclePose], choice: Vec<usize>, w: Option<f64>) -> Option<Hypothesis> {
    let normals: Vec<Vector3<f64>> = poses
        .iter()
        .zip(&choice)
        .map(|(p, &c)| p.candidates[c].normal)
        .collect();
    let sum: Vector3<f64> = normals.iter().sum();
    let mean_normal = sum.try_normalize(1e-12)?;
    let spread_rad = normals
        .iter()
        .map(|n| angle_between(n, &mean_normal))
        .fold(0.0, f64::max);
    let mut score = spread_rad;
    if let Some(w) = w {
        let h = poses.iter().map(|p| p.distance_mm).sum::<f64>() / poses.len() as f64;
        let c: Vec<Vector3<f64>> = (0..2)
            .map(|i| {
                let c = poses[i].candidates[choice[i]].centre_mm;
                c * (h / mean_normal.dot(&c))
            })
            .collect();
        score += ((c[1] - c[0]).norm() - w).abs() / w;
    }
    Some(Hypothesis {
        choice,
        score,
        spread_rad,
        mean_normal,
    })
}

/// The candidate choices to score: all 2^m for m ≤ [`MAX_EXHAUSTIVE_POSITIONS`], otherwise,
/// for each candidate of circle 1, every other circle's candidate nearest to it.
fn choices(poses: &[CirclePose]) -> Vec<Vec<usize>> {
    let m = poses.len();
    if m <= MAX_EXHAUSTIVE_POSITIONS {
        (0..1usize << m)
            .map(|bits| (0..m).map(|i| (bits >> i) & 1).collect())
            .collect()
    } else {
        (0..2)
            .map(|first| {
                let n1 = poses[0].candidates[first].normal;
                std::iter::once(first)
                    .chain(poses[1..].iter().map(|p| {
                        usize::from(
                            angle_between(&p.candidates[1].normal, &n1)
                                < angle_between(&p.candidates[0].normal, &n1),
                        )
                    }))
                    .collect()
            })
            .collect()
    }
}

/// Calibrate the camera from the image conics of the rim at m ≥ 2 positions (see the module
/// docs). Conic i is robot position i; positions 1 and 2 (the first two conics) define the
/// world frame and the displacement W.
///
/// Errors: [`Error::TooFewPoints`] for fewer than 2 conics; input errors; from
/// [`circle_pose()`]; [`Error::Degenerate`] for positions closer than one rim diameter;
/// [`Error::Inconsistent`], [`Error::ScaleMismatch`] and [`Error::Ambiguous`] when the checks
/// of `opts` fail.
///
/// ```
/// use homog_core::robot::{calibrate_camera, CalibrationOptions, CameraPose, Intrinsics};
/// let k = Intrinsics { focal_px: 800.0, cx: 320.0, cy: 240.0 };
/// let truth = CameraPose::from_angles(1300.0, 48f64.to_radians(), -0.26, 0.0, [800.0, -1200.0]).unwrap();
/// let conics: Vec<_> = [[0.0, 0.0], [900.0, 0.0]].iter().map(|p| truth.circle_conic(&k, *p, 150.0).unwrap()).collect();
/// let mut opts = CalibrationOptions::new(150.0);
/// opts.displacement_mm = Some(900.0);
/// let cal = calibrate_camera(&conics, &k, &opts).unwrap();
/// assert!((cal.pose.height_mm - 1300.0).abs() < 1e-6);
/// assert!((cal.pose.tilt_rad.to_degrees() - 48.0).abs() < 1e-9);
/// ```
pub fn calibrate_camera(
    conics: &[Matrix3<f64>],
    k: &Intrinsics,
    opts: &CalibrationOptions,
) -> Result<RobotCalibration> {
    opts.validate()?;
    k.validate()?;
    if conics.len() < 2 {
        return Err(Error::TooFewPoints {
            needed: 2,
            got: conics.len(),
        });
    }
    let r = opts.radius_mm;
    let poses: Vec<CirclePose> = conics
        .iter()
        .map(|c| circle_pose(c, k, r))
        .collect::<Result<_>>()?;
    let mut hyps: Vec<Hypothesis> = choices(&poses)
        .into_iter()
        .filter_map(|c| evaluate(&poses, c, opts.displacement_mm))
        .collect();
    if hyps.is_empty() {
        return Err(Error::degenerate(
            "no consistent plane normal among the positions",
        ));
    }
    hyps.sort_by(|a, b| a.score.total_cmp(&b.score));
    let best = &hyps[0];
    let frontal: Vec<bool> = poses.iter().map(|p| p.frontal).collect();
    // The runner-up must differ in a circle whose two candidates are distinct.
    let runner_up = hyps[1..].iter().find(|h| {
        h.choice
            .iter()
            .zip(&best.choice)
            .zip(&frontal)
            .any(|((a, b), f)| a != b && !f)
    });
    let margin_deg = runner_up.map_or(f64::INFINITY, |h| (h.score - best.score).to_degrees());

    let n = best.mean_normal;
    let heights_mm: Vec<f64> = poses.iter().map(|p| p.distance_mm).collect();
    let h = heights_mm.iter().sum::<f64>() / heights_mm.len() as f64;
    let hmax = heights_mm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let hmin = heights_mm.iter().copied().fold(f64::INFINITY, f64::min);
    let height_disagreement = (hmax - hmin) / h;
    let centres: Vec<Vector3<f64>> = poses
        .iter()
        .zip(&best.choice)
        .map(|(p, &c)| {
            let c = p.candidates[c].centre_mm;
            c * (h / n.dot(&c))
        })
        .collect();
    let d = centres[1] - centres[0];
    let displacement_est_mm = d.norm();
    let spread_deg = best.spread_rad.to_degrees();
    let diagnostics = CalibrationDiagnostics {
        spread_deg,
        margin_deg,
        heights_mm,
        height_disagreement,
        displacement_est_mm,
        hypotheses: best.choice.clone(),
        frontal,
    };

    if displacement_est_mm < 2.0 * r {
        return Err(Error::degenerate(format!(
            "positions 1 and 2 are {displacement_est_mm:.1} mm apart, less than the rim diameter {:.1} mm (the same position twice?)",
            2.0 * r
        )));
    }
    if spread_deg > opts.max_spread_deg || height_disagreement > opts.max_height_disagreement {
        return Err(Error::Inconsistent {
            reason: format!(
                "the positions disagree on the floor plane: normals spread {spread_deg:.3}° (max {}°), heights {:.2} % apart (max {} %) — check the radius, the focal length and the rim edges",
                opts.max_spread_deg,
                100.0 * height_disagreement,
                100.0 * opts.max_height_disagreement
            ),
        });
    }
    if let Some(w) = opts.displacement_mm {
        let rel = (displacement_est_mm - w) / w;
        if rel.abs() > opts.max_scale_error {
            return Err(Error::ScaleMismatch {
                reason: format!(
                    "positions 1 and 2 measure {displacement_est_mm:.1} mm apart, the displacement given is {w:.1} mm ({:+.2} %, max {} %) — check the radius, the displacement and the focal length",
                    100.0 * rel,
                    100.0 * opts.max_scale_error
                ),
            });
        }
    }
    if margin_deg < opts.min_margin_deg {
        return Err(Error::Ambiguous {
            reason: format!(
                "two plane orientations explain the ellipses almost equally well (margin {margin_deg:.3}°, need {}°): add a robot position or move them apart",
                opts.min_margin_deg
            ),
        });
    }

    let z = -n;
    let x = (d - z * d.dot(&z))
        .try_normalize(1e-12)
        .ok_or_else(|| Error::degenerate("the displacement is along the plane normal"))?;
    let y = z.cross(&x);
    let r_wc = Matrix3::from_columns(&[x, y, z]);
    let c1 = centres[0];
    let pose = CameraPose::from_rotation(r_wc, h, [-c1.dot(&x), -c1.dot(&y)])?;
    let positions_mm = centres
        .iter()
        .map(|c| {
            let rel = c - c1;
            [rel.dot(&x), rel.dot(&y)]
        })
        .collect();
    Ok(RobotCalibration {
        pose,
        intrinsics: *k,
        radius_mm: r,
        robot_height_mm: opts.robot_height_mm,
        positions_mm,
        diagnostics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conic(v: [f64; 5]) -> Matrix3<f64> {
        Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], 1.0)
    }

    fn k1000() -> Intrinsics {
        Intrinsics {
            focal_px: 1000.0,
            cx: 0.0,
            cy: 0.0,
        }
    }

    fn check(
        cal: &RobotCalibration,
        h: f64,
        tilt: f64,
        roll: f64,
        pan: f64,
        pan_axis: f64,
        c: [f64; 2],
    ) {
        let p = &cal.pose;
        assert!((p.height_mm / h - 1.0).abs() < 1e-9, "H {}", p.height_mm);
        assert!(
            (p.tilt_rad.to_degrees() - tilt).abs() < 1e-9,
            "tilt {}",
            p.tilt_rad.to_degrees()
        );
        assert!(
            (p.roll_rad.to_degrees() - roll).abs() < 1e-9,
            "roll {}",
            p.roll_rad.to_degrees()
        );
        assert!(
            (p.pan_rad.to_degrees() - pan).abs() < 1e-9,
            "pan {}",
            p.pan_rad.to_degrees()
        );
        assert!(
            (p.pan_axis_rad.to_degrees() - pan_axis).abs() < 1e-8,
            "pan_axis {}",
            p.pan_axis_rad.to_degrees()
        );
        assert!(
            (p.position_mm[0] - c[0]).abs() < 1e-6 * h
                && (p.position_mm[1] - c[1]).abs() < 1e-6 * h,
            "{:?}",
            p.position_mm
        );
    }

    fn opts(r: f64, w: f64) -> CalibrationOptions {
        let mut o = CalibrationOptions::new(r);
        o.displacement_mm = Some(w);
        o
    }

    #[test]
    fn tv5_1() {
        let c1 = conic([
            3.0922550815059544e-06,
            0.0,
            0.0,
            2.958086504327622e-06,
            -0.0017813569091656952,
        ]);
        let c2 = conic([
            1.0624038492818603e-05,
            0.0,
            0.0,
            2.1098000065062695e-05,
            -0.004861849383490069,
        ]);
        let cal = calibrate_camera(&[c1, c2], &k1000(), &opts(300.0, 1000.0)).unwrap();
        check(&cal, 2000.0, 59.0, 0.0, 90.0, 90.0, [-1100.0, 0.0]);
        assert!((cal.diagnostics.displacement_est_mm - 1000.0).abs() < 1e-6);
        assert!(
            (cal.positions_mm[1][0] - 1000.0).abs() < 1e-6 && cal.positions_mm[1][1].abs() < 1e-6
        );
    }

    #[test]
    fn tv5_2_to_4() {
        let cal = calibrate_camera(
            &[
                conic([
                    6.75831354700353e-06,
                    5.665347850448173e-07,
                    0.0015565415292462153,
                    9.559864917193016e-06,
                    0.0028006721991783237,
                ]),
                conic([
                    2.0397665918616358e-06,
                    -3.112543392657739e-08,
                    -8.551642688399796e-05,
                    3.5690771657700634e-06,
                    0.0019116510895622729,
                ]),
            ],
            &k1000(),
            &opts(300.0, 984.885780180),
        )
        .unwrap();
        check(
            &cal,
            2000.0,
            20.0,
            0.0,
            53.962488975,
            53.962488975,
            [-883.351163666, -1248.875783114],
        );
        let cal = calibrate_camera(
            &[
                conic([
                    6.168855216307621e-06,
                    -5.186390074326949e-08,
                    -0.0004291595886234713,
                    7.374206150498385e-06,
                    0.002949720310666449,
                ]),
                conic([
                    2.0193357201944155e-06,
                    -2.5413907934177914e-07,
                    -0.0014619996524718,
                    2.2051810999808153e-06,
                    0.00038497389578631024,
                ]),
            ],
            &k1000(),
            &opts(300.0, 1118.033988750),
        )
        .unwrap();
        check(
            &cal,
            1500.0,
            10.0,
            2.0,
            -27.725513908,
            -29.695153531,
            [348.826604490, -876.538647180],
        );
        let cal = calibrate_camera(
            &[
                conic([
                    -0.00010845569591802758,
                    -2.0086999680762411e-07,
                    -0.00229595456956667,
                    -0.00010897367060283635,
                    0.001827827406148823,
                ]),
                conic([
                    9.526769839278174e-06,
                    2.597277444557152e-07,
                    0.00296870170360706,
                    9.38417912481321e-06,
                    -0.001187907510827128,
                ]),
            ],
            &k1000(),
            &opts(300.0, 943.398113206),
        )
        .unwrap();
        check(
            &cal,
            3000.0,
            5.0,
            0.0,
            -157.994616792,
            -157.994616792,
            [21.199957600, 222.599554801],
        );
    }

    #[test]
    fn tv5_5_pixel_camera() {
        let k = Intrinsics {
            focal_px: 800.0,
            cx: 320.0,
            cy: 240.0,
        };
        let c1 = conic([
            5.556037993974032e-06,
            1.4678632803383373e-06,
            -0.0010728833180785452,
            1.2030117566803821e-05,
            -0.003364573885534276,
        ]);
        let c2 = conic([
            2.618854772176652e-06,
            -6.095693081715554e-07,
            -0.0011308238294213593,
            4.664595833779563e-06,
            -0.0012771613257788602,
        ]);
        let e1 = super::super::Ellipse::from_conic(&c1).unwrap();
        assert!(
            (e1.center.x - 123.184004606).abs() < 1e-7 && (e1.axes[1] - 42.775587228).abs() < 1e-7
        );
        let cal = calibrate_camera(&[c1, c2], &k, &opts(150.0, 900.0)).unwrap();
        check(&cal, 1300.0, 48.0, 0.0, -15.0, -15.0, [800.0, -1200.0]);
        assert!((cal.diagnostics.displacement_est_mm - 900.0).abs() < 1e-6);
    }
}
