//! Fixed-camera calibration from a cylindrical robot (seed 001): ellipse fit to the robot's
//! top rim, closed-form pose of a circle of known radius, the camera's height, tilt, pan and
//! roll from two or more robot positions, the floor map (virtual map) and localisation.
//!
//! ## Conventions (the one place they are written for this module)
//! * **Units:** lengths in millimetres (any consistent unit works), angles in **radians** in
//!   every field and argument whose name ends in `_rad`; reports convert to degrees (`_deg`).
//! * **Image:** pixel coordinates `(u, v)`, u to the right, v down, undistorted (no lens model).
//!   Intrinsics `K = [[f, 0, cx], [0, f, cy], [0, 0, 1]]` ([`Intrinsics`]: square pixels, zero
//!   skew). For the seed's "image-plane units" use `f = d`, `cx = cy = 0`.
//! * **Camera frame:** x right, y down, z along the optical axis (forward).
//! * **World frame:** Z up; `Z = 0` is the plane of the observed circles (the robot's top rim),
//!   so the camera's height above the floor is the plane height `H` plus the robot height.
//!   In a calibration the origin is at the centre of circle 1 (robot position 1), +X points
//!   toward circle 2 and `Y = Z × X`. The forward model ([`CameraPose::from_angles`]) accepts
//!   any world frame of that orientation (Z up), e.g. a simulation frame.
//! * **Pose** ([`CameraPose`]): `R_wc` is the world→camera rotation, `x_cam = R_wc·(X − C)`,
//!   its columns are the world axes X̂, Ŷ, Ẑ in camera coordinates, its rows the camera axes in
//!   world coordinates (row 1 = image x-axis `e`, row 3 = optical axis `a`). The optical centre
//!   is `C = (Cx, Cy, H)` with `H > 0` the height above the circle plane.
//!   * `tilt = acos(−a_Z) ∈ [0, π/2)`: angle of the optical axis from the downward vertical
//!     (0 = looking straight down).
//!   * `pan = atan2(−e_Y, e_X)`: heading of the image x-axis. With zero roll the optical axis
//!     meets the plane at `(Cx, Cy) + H·tan(tilt)·(sin pan, cos pan)`.
//!   * `pan_axis = atan2(a_X, a_Y)`: azimuth of the optical axis, measured from +Y toward +X
//!     (equal to `pan` at zero roll, undefined at tilt 0).
//!   * `roll = atan2(n_x, n_y)` with `n = R_wc·(0, 0, −1)` the downward vertical in camera
//!     coordinates; 0 means image rows are horizontal.
//! * **Forward model:** `R_wc = Rz(roll)·R0(tilt, pan_axis)`, where R0 has the rows
//!   `x_c = (cos p, −sin p, 0)`, `z_c = (sin φ sin p, sin φ cos p, −cos φ)`, `y_c = z_c × x_c`
//!   (φ = tilt, p = pan_axis) and `Rz(ψ) = [[cos ψ, sin ψ, 0], [−sin ψ, cos ψ, 0], [0, 0, 1]]`.
//! * **Image conic of a floor circle** of centre `(X0, Y0)` and radius r on `Z = 0`:
//!   `Hp = K·[r1 r2 −R_wc·C]` (r1, r2 the first two columns of `R_wc`),
//!   `C_plane = [[1, 0, −X0], [0, 1, −Y0], [−X0, −Y0, X0² + Y0² − r²]]`,
//!   `C_img = Hp⁻ᵀ·C_plane·Hp⁻¹`; an image point p (homogeneous) is on the ellipse iff
//!   `pᵀ·C_img·p = 0`. Conics are returned with `‖C‖_F = 1` and a positive definite upper-left
//!   2×2 block (so `pᵀCp < 0` inside the ellipse).

pub mod camera;
pub mod camera_refine;
pub mod circle_pose;
#[cfg(feature = "image")]
pub mod detect;
pub mod ellipse;
pub mod floor_map;
#[cfg(feature = "image")]
pub mod from_images;
pub mod legacy;
pub mod locate;
#[cfg(feature = "image")]
pub mod overlay;
#[cfg(all(feature = "synth", feature = "image"))]
pub mod render;

pub use camera::{calibrate_camera, CalibrationDiagnostics, CalibrationOptions, RobotCalibration};
pub use camera_refine::{refine_calibration, CalibrationRefinement};
pub use circle_pose::{circle_pose, CircleCandidate, CirclePose};
pub use ellipse::{fit_ellipse, Ellipse};
pub use floor_map::{MapDecomposition, VirtualMap};
pub use locate::Located;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::types::Point2;

/// Pinhole intrinsics with square pixels and zero skew: `K = [[f, 0, cx], [0, f, cy], [0, 0, 1]]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length in pixels (`f > 0`).
    pub focal_px: f64,
    /// Principal point, u coordinate in pixels.
    pub cx: f64,
    /// Principal point, v coordinate in pixels.
    pub cy: f64,
}

impl Intrinsics {
    /// Checked constructor: `focal_px` must be positive and finite, the principal point finite.
    ///
    /// ```
    /// use homog_core::robot::Intrinsics;
    /// let k = Intrinsics::new(800.0, 320.0, 240.0).unwrap();
    /// assert_eq!(k.matrix()[(0, 2)], 320.0);
    /// assert!(Intrinsics::new(-1.0, 0.0, 0.0).is_err());
    /// ```
    pub fn new(focal_px: f64, cx: f64, cy: f64) -> Result<Self> {
        let k = Intrinsics { focal_px, cx, cy };
        k.validate()?;
        Ok(k)
    }

    /// Check the invariants of [`Intrinsics::new`] on a value built field by field.
    pub fn validate(&self) -> Result<()> {
        if !(self.focal_px > 0.0 && self.focal_px.is_finite()) {
            return Err(Error::InvalidInput {
                what: "focal_px",
                reason: format!(
                    "the focal length must be positive and finite, got {}",
                    self.focal_px
                ),
            });
        }
        if !(self.cx.is_finite() && self.cy.is_finite()) {
            return Err(Error::InvalidInput {
                what: "principal_point",
                reason: format!("must be finite, got ({}, {})", self.cx, self.cy),
            });
        }
        Ok(())
    }

    /// The 3×3 matrix K.
    ///
    /// ```
    /// let k = homog_core::robot::Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// assert_eq!(k.matrix()[(1, 1)], 1000.0);
    /// ```
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.focal_px,
            0.0,
            self.cx,
            0.0,
            self.focal_px,
            self.cy,
            0.0,
            0.0,
            1.0,
        )
    }

    /// K⁻¹ (exists whenever `focal_px ≠ 0`).
    ///
    /// ```
    /// let k = homog_core::robot::Intrinsics { focal_px: 800.0, cx: 320.0, cy: 240.0 };
    /// assert!((k.matrix() * k.inverse_matrix() - nalgebra::Matrix3::identity()).norm() < 1e-12);
    /// ```
    pub fn inverse_matrix(&self) -> Matrix3<f64> {
        let f = self.focal_px;
        Matrix3::new(
            1.0 / f,
            0.0,
            -self.cx / f,
            0.0,
            1.0 / f,
            -self.cy / f,
            0.0,
            0.0,
            1.0,
        )
    }
}

/// A camera pose relative to the circle plane `Z = 0` (see the module conventions for the
/// frames and the angle definitions). Angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    /// `H`: height of the optical centre above the circle plane (mm, > 0).
    pub height_mm: f64,
    /// Angle of the optical axis from the downward vertical (rad, 0 = straight down).
    pub tilt_rad: f64,
    /// Heading of the image x-axis, `atan2(−e_Y, e_X)` (rad).
    pub pan_rad: f64,
    /// Azimuth of the optical axis from +Y toward +X, `atan2(a_X, a_Y)` (rad).
    pub pan_axis_rad: f64,
    /// Roll about the optical axis, `atan2(n_x, n_y)` of the downward vertical n in camera
    /// coordinates (rad, 0 = image rows horizontal).
    pub roll_rad: f64,
    /// `(Cx, Cy)`: the camera's foot on the plane (mm).
    pub position_mm: [f64; 2],
    /// World→camera rotation `R_wc` (`x_cam = R_wc·(X − C)`).
    pub r_wc: Matrix3<f64>,
}

/// Check the robot's dimensions: `radius_mm` > 0 and `robot_height_mm` ≥ 0, both finite
/// (`Error::InvalidInput` naming the field otherwise). Shared by the calibration options and
/// the renderer's scene.
pub(crate) fn check_robot_size(radius_mm: f64, robot_height_mm: f64) -> Result<()> {
    if !(radius_mm > 0.0 && radius_mm.is_finite()) {
        return Err(Error::InvalidInput {
            what: "radius_mm",
            reason: format!("must be positive, got {radius_mm}"),
        });
    }
    if !(robot_height_mm >= 0.0 && robot_height_mm.is_finite()) {
        return Err(Error::InvalidInput {
            what: "robot_height_mm",
            reason: format!("must be ≥ 0, got {robot_height_mm}"),
        });
    }
    Ok(())
}

/// `Rz(ψ)·R0(φ, p)` of the module's forward model.
fn forward_rotation(tilt_rad: f64, pan_axis_rad: f64, roll_rad: f64) -> Matrix3<f64> {
    let (sf, cf) = tilt_rad.sin_cos();
    let (sp, cp) = pan_axis_rad.sin_cos();
    let xc = Vector3::new(cp, -sp, 0.0);
    let zc = Vector3::new(sf * sp, sf * cp, -cf);
    let yc = zc.cross(&xc);
    let r0 = Matrix3::from_rows(&[xc.transpose(), yc.transpose(), zc.transpose()]);
    let (sr, cr) = roll_rad.sin_cos();
    let rz = Matrix3::new(cr, sr, 0.0, -sr, cr, 0.0, 0.0, 0.0, 1.0);
    rz * r0
}

impl CameraPose {
    /// The forward model: the pose with the given tilt, optical-axis azimuth and roll,
    /// `R_wc = Rz(roll)·R0(tilt, pan_axis)`, optical centre `(Cx, Cy, H)`. `pan_rad` is
    /// derived from the rotation (it equals `pan_axis_rad` at zero roll).
    ///
    /// ```
    /// use homog_core::robot::CameraPose;
    /// let p = CameraPose::from_angles(2000.0, 59f64.to_radians(), 0.3, 0.0, [0.0, 0.0]).unwrap();
    /// assert!((p.pan_rad - 0.3).abs() < 1e-12 && (p.tilt_rad - 59f64.to_radians()).abs() < 1e-12);
    /// ```
    pub fn from_angles(
        height_mm: f64,
        tilt_rad: f64,
        pan_axis_rad: f64,
        roll_rad: f64,
        position_mm: [f64; 2],
    ) -> Result<Self> {
        if ![tilt_rad, pan_axis_rad, roll_rad]
            .iter()
            .all(|a| a.is_finite())
        {
            return Err(Error::InvalidInput {
                what: "camera angles",
                reason: "tilt, pan_axis and roll must be finite".into(),
            });
        }
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&tilt_rad) {
            return Err(Error::InvalidInput {
                what: "tilt_rad",
                reason: format!(
                    "the tilt must be in [0, 90°), got {}°",
                    tilt_rad.to_degrees()
                ),
            });
        }
        let mut pose = Self::from_rotation(
            forward_rotation(tilt_rad, pan_axis_rad, roll_rad),
            height_mm,
            position_mm,
        )?;
        // Keep the exact input angles (the rotation round trip is exact only to rounding, and
        // `pan_axis` is undefined at tilt 0).
        pose.tilt_rad = tilt_rad;
        pose.pan_axis_rad = pan_axis_rad;
        pose.roll_rad = roll_rad;
        Ok(pose)
    }

    /// The pose of a given world→camera rotation, with every angle read off its rows as in the
    /// module conventions. `r_wc` must be a rotation (orthonormal, det +1, to 1e-6) and
    /// `height_mm` positive; the optical axis must point below the horizon.
    ///
    /// ```
    /// use homog_core::robot::CameraPose;
    /// let a = CameraPose::from_angles(1500.0, 0.6, -0.4, 0.03, [10.0, -20.0]).unwrap();
    /// let b = CameraPose::from_rotation(a.r_wc, 1500.0, [10.0, -20.0]).unwrap();
    /// assert!((a.roll_rad - b.roll_rad).abs() < 1e-12 && (a.pan_axis_rad - b.pan_axis_rad).abs() < 1e-12);
    /// ```
    pub fn from_rotation(
        r_wc: Matrix3<f64>,
        height_mm: f64,
        position_mm: [f64; 2],
    ) -> Result<Self> {
        if !(height_mm > 0.0 && height_mm.is_finite()) {
            return Err(Error::InvalidInput {
                what: "height_mm",
                reason: format!("the camera must be above the circle plane, got H = {height_mm}"),
            });
        }
        if !(position_mm[0].is_finite() && position_mm[1].is_finite()) {
            return Err(Error::InvalidInput {
                what: "position_mm",
                reason: "must be finite".into(),
            });
        }
        let orth = (r_wc * r_wc.transpose() - Matrix3::identity()).norm();
        if !(orth < 1e-6 && r_wc.determinant() > 0.0) {
            return Err(Error::InvalidInput {
                what: "r_wc",
                reason: format!("not a rotation (‖RRᵀ − I‖ = {orth:.1e})"),
            });
        }
        let e = r_wc.row(0);
        let a = r_wc.row(2);
        if !(a[2] < 0.0) {
            return Err(Error::InvalidInput {
                what: "r_wc",
                reason: "the optical axis does not point below the horizon".into(),
            });
        }
        let n = r_wc * Vector3::new(0.0, 0.0, -1.0);
        Ok(CameraPose {
            height_mm,
            tilt_rad: (-a[2]).clamp(-1.0, 1.0).acos(),
            pan_rad: (-e[1]).atan2(e[0]),
            pan_axis_rad: a[0].atan2(a[1]),
            roll_rad: n[0].atan2(n[1]),
            position_mm,
            r_wc,
        })
    }

    /// The optical centre `C = (Cx, Cy, H)` in world coordinates (mm).
    ///
    /// ```
    /// let p = homog_core::robot::CameraPose::from_angles(1000.0, 0.5, 0.0, 0.0, [1.0, 2.0]).unwrap();
    /// assert_eq!(p.centre_mm(), nalgebra::Vector3::new(1.0, 2.0, 1000.0));
    /// ```
    pub fn centre_mm(&self) -> Vector3<f64> {
        Vector3::new(self.position_mm[0], self.position_mm[1], self.height_mm)
    }

    /// World point (mm, Z relative to the circle plane) → camera coordinates.
    ///
    /// ```
    /// let p = homog_core::robot::CameraPose::from_angles(1000.0, 0.0, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// assert!((p.world_to_camera(nalgebra::Vector3::zeros()).z - 1000.0).abs() < 1e-9);
    /// ```
    pub fn world_to_camera(&self, world_mm: Vector3<f64>) -> Vector3<f64> {
        self.r_wc * (world_mm - self.centre_mm())
    }

    /// Project a world point (mm) to pixels; `None` if it is not in front of the camera.
    ///
    /// ```
    /// use homog_core::robot::{CameraPose, Intrinsics};
    /// let k = Intrinsics { focal_px: 800.0, cx: 320.0, cy: 240.0 };
    /// let p = CameraPose::from_angles(1000.0, 0.0, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let uv = p.project(&k, nalgebra::Vector3::zeros()).unwrap();
    /// assert!((uv.x - 320.0).abs() < 1e-9 && (uv.y - 240.0).abs() < 1e-9);
    /// ```
    pub fn project(&self, k: &Intrinsics, world_mm: Vector3<f64>) -> Option<Point2> {
        let c = self.world_to_camera(world_mm);
        if !(c.z > 0.0) {
            return None;
        }
        Some(Point2::new(
            k.focal_px * c.x / c.z + k.cx,
            k.focal_px * c.y / c.z + k.cy,
        ))
    }

    /// The plane→image homography `Hp = K·[r1 r2 −R_wc·C]` of the circle plane `Z = 0`
    /// (`(u, v, 1) ~ Hp·(X, Y, 1)`).
    ///
    /// ```
    /// use homog_core::robot::{CameraPose, Intrinsics};
    /// let k = Intrinsics { focal_px: 800.0, cx: 320.0, cy: 240.0 };
    /// let p = CameraPose::from_angles(1200.0, 0.7, 0.2, 0.01, [100.0, -900.0]).unwrap();
    /// let x = p.plane_to_image(&k) * nalgebra::Vector3::new(300.0, 200.0, 1.0);
    /// let uv = p.project(&k, nalgebra::Vector3::new(300.0, 200.0, 0.0)).unwrap();
    /// assert!((x.x / x.z - uv.x).abs() < 1e-9 && (x.y / x.z - uv.y).abs() < 1e-9);
    /// ```
    pub fn plane_to_image(&self, k: &Intrinsics) -> Matrix3<f64> {
        let t = -(self.r_wc * self.centre_mm());
        let m = Matrix3::from_columns(&[
            self.r_wc.column(0).into_owned(),
            self.r_wc.column(1).into_owned(),
            t,
        ]);
        k.matrix() * m
    }

    /// The image conic of the circle of centre `centre_mm = (X0, Y0)` and radius `radius_mm`
    /// on the plane `Z = 0`: `C_img = Hp⁻ᵀ·C_plane·Hp⁻¹`, scaled to `‖C‖_F = 1` with a positive
    /// definite upper-left block. Errors: radius not positive, the plane seen edge-on
    /// (`Degenerate`), or a circle that does not image to an ellipse (it crosses the camera's
    /// horizon plane: `Degenerate`).
    ///
    /// ```
    /// use homog_core::robot::{CameraPose, Intrinsics, Ellipse};
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let p = CameraPose::from_angles(2000.0, 59f64.to_radians(), 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let c = p.circle_conic(&k, [0.0, 1100.0], 300.0).unwrap();
    /// let e = Ellipse::from_conic(&c).unwrap();
    /// assert!((e.center.y - 602.1990589388).abs() < 1e-6);
    /// ```
    pub fn circle_conic(
        &self,
        k: &Intrinsics,
        centre_mm: [f64; 2],
        radius_mm: f64,
    ) -> Result<Matrix3<f64>> {
        if !(radius_mm > 0.0 && radius_mm.is_finite()) {
            return Err(Error::InvalidInput {
                what: "radius_mm",
                reason: format!("the radius must be positive and finite, got {radius_mm}"),
            });
        }
        let [x0, y0] = centre_mm;
        // The whole circle must be in front of the camera (depth > 0 on every rim point).
        let c0 = self.world_to_camera(Vector3::new(x0, y0, 0.0));
        let depth_gradient = (self.r_wc[(2, 0)].powi(2) + self.r_wc[(2, 1)].powi(2)).sqrt();
        if !(c0.z - radius_mm * depth_gradient > 0.0) {
            return Err(Error::degenerate(
                "the circle is not entirely in front of the camera: it does not image to an ellipse",
            ));
        }
        let hp = self.plane_to_image(k);
        let hinv = hp
            .try_inverse()
            .ok_or_else(|| Error::degenerate("the circle plane is seen edge-on"))?;
        let cp = Matrix3::new(
            1.0,
            0.0,
            -x0,
            0.0,
            1.0,
            -y0,
            -x0,
            -y0,
            x0 * x0 + y0 * y0 - radius_mm * radius_mm,
        );
        let c = hinv.transpose() * cp * hinv;
        ellipse::normalise_conic(&c)
    }
}
