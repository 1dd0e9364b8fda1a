//! Localisation of the robot at a new position on a calibrated camera.
//!
//! Positions are in the calibration's world frame, in mm on the rim plane: origin at the rim
//! centre of robot position 1, +X toward position 2, Z up and `Y = Z × X` (seen from above, Y is
//! X turned 90° counter-clockwise). So position 2 is at `(W, 0)`.
//!
//! * From the rim's conic: [`circle_pose()`] gives two candidate centres; the one whose plane
//!   normal is nearer the calibrated floor normal is taken, rescaled onto the calibrated plane
//!   (`c ← c·H/(n·c)`) and expressed in the world frame (`X = R_wcᵀ·c + C`). This is exact for
//!   a perfect conic: the image of a circle's centre is not the centre of its image ellipse.
//! * From an image point: the ray through the pixel meets the rim plane `Z = 0`
//!   ([`RobotCalibration::image_to_plane`]); use it for a point known to lie on the rim plane.

use nalgebra::{Matrix3, Vector3};

use super::{circle_pose, Ellipse, RobotCalibration, VirtualMap};
use crate::error::{Error, Result};
use crate::{Homography, Point2};

/// A robot position located from its rim conic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    /// Rim centre in the calibration's world frame (mm, relative to position 1).
    pub position_mm: [f64; 2],
    /// The plane distance this conic alone implies (mm); compare with the calibrated height.
    pub distance_mm: f64,
    /// Angle between this conic's chosen plane normal and the calibrated one (deg).
    pub normal_error_deg: f64,
}

impl RobotCalibration {
    /// The floor normal in camera coordinates, pointing from the camera toward the plane.
    fn plane_normal(&self) -> Vector3<f64> {
        -self.pose.r_wc.column(2).into_owned()
    }

    /// Locate the robot from its rim's image conic (see the module docs). Errors: those of
    /// [`circle_pose()`].
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 320.0, cy: 240.0 };
    /// let cam = CameraPose::from_angles(2000.0, 0.9, 0.2, 0.0, [-300.0, -1500.0]).unwrap();
    /// let conic = |x: f64, y: f64| cam.circle_conic(&k, [x, y], 300.0).unwrap();
    /// let mut o = CalibrationOptions::new(300.0);
    /// o.displacement_mm = Some(1000.0);
    /// let cal = calibrate_camera(&[conic(0.0, 0.0), conic(1000.0, 0.0)], &k, &o).unwrap();
    /// let p = cal.locate_conic(&conic(500.0, 700.0)).unwrap();
    /// assert!((p.position_mm[0] - 500.0).abs() < 1e-6 && (p.position_mm[1] - 700.0).abs() < 1e-6);
    /// ```
    pub fn locate_conic(&self, conic: &Matrix3<f64>) -> Result<Located> {
        let pose = circle_pose(conic, &self.intrinsics, self.radius_mm)?;
        let n = self.plane_normal();
        let angle = |c: &super::CircleCandidate| c.normal.cross(&n).norm().atan2(c.normal.dot(&n));
        let best = if angle(&pose.candidates[1]) < angle(&pose.candidates[0]) {
            pose.candidates[1]
        } else {
            pose.candidates[0]
        };
        let along = n.dot(&best.centre_mm);
        if !(along > 0.0) {
            return Err(Error::degenerate(
                "the rim centre is not in front of the calibrated floor",
            ));
        }
        let c = best.centre_mm * (self.pose.height_mm / along);
        let w = self.pose.r_wc.transpose() * c + self.pose.centre_mm();
        Ok(Located {
            position_mm: [w.x, w.y],
            distance_mm: pose.distance_mm,
            normal_error_deg: angle(&best).to_degrees(),
        })
    }

    /// [`RobotCalibration::locate_conic`] of an ellipse.
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 1.03, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let e = |y: f64| Ellipse::from_conic(&cam.circle_conic(&k, [0.0, y], 300.0).unwrap()).unwrap();
    /// let cal = calibrate_camera(&[e(1100.0).conic, e(2100.0).conic], &k, &CalibrationOptions::new(300.0)).unwrap();
    /// assert!((cal.locate_ellipse(&e(1600.0)).unwrap().position_mm[0] - 500.0).abs() < 1e-6);
    /// ```
    pub fn locate_ellipse(&self, ellipse: &Ellipse) -> Result<Located> {
        self.locate_conic(&ellipse.conic)
    }

    /// The rim-plane point (world frame, mm) seen at image point `image_px`: the ray through
    /// the pixel intersected with `Z = 0`. Errors: [`Error::AtInfinity`] for a pixel on or
    /// above the horizon, [`Error::NonFinite`].
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// # use homog_core::Point2;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 1.03, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let c: Vec<_> = [1100.0, 2100.0].iter().map(|y| cam.circle_conic(&k, [0.0, *y], 300.0).unwrap()).collect();
    /// let cal = calibrate_camera(&c, &k, &CalibrationOptions::new(300.0)).unwrap();
    /// let p = cal.image_to_plane(cal.plane_to_image(Point2::new(250.0, -40.0)).unwrap()).unwrap();
    /// assert!((p - Point2::new(250.0, -40.0)).norm() < 1e-6);
    /// ```
    pub fn image_to_plane(&self, image_px: Point2) -> Result<Point2> {
        if !(image_px.x.is_finite() && image_px.y.is_finite()) {
            return Err(Error::NonFinite {
                what: "image_px",
                index: 0,
            });
        }
        let ray = self.intrinsics.inverse_matrix() * Vector3::new(image_px.x, image_px.y, 1.0);
        let along = self.plane_normal().dot(&ray);
        if !(along > 1e-12 * ray.norm()) {
            return Err(Error::AtInfinity { index: 0 });
        }
        let c = ray * (self.pose.height_mm / along);
        let w = self.pose.r_wc.transpose() * c + self.pose.centre_mm();
        Ok(Point2::new(w.x, w.y))
    }

    /// The image point (px) of a rim-plane point (world frame, mm). Errors:
    /// [`Error::AtInfinity`] when it is not in front of the camera.
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// # use homog_core::Point2;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 1.03, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let c: Vec<_> = [1100.0, 2100.0].iter().map(|y| cam.circle_conic(&k, [0.0, *y], 300.0).unwrap()).collect();
    /// let cal = calibrate_camera(&c, &k, &CalibrationOptions::new(300.0)).unwrap();
    /// assert!(cal.plane_to_image(Point2::new(0.0, 0.0)).is_ok());
    /// ```
    pub fn plane_to_image(&self, plane_mm: Point2) -> Result<Point2> {
        self.pose
            .project(&self.intrinsics, Vector3::new(plane_mm.x, plane_mm.y, 0.0))
            .ok_or(Error::AtInfinity { index: 0 })
    }

    /// The calibrated camera's rim-plane homography as a [`VirtualMap`] (world frame of the
    /// calibration, mm ↔ px): a cross-check against a map fitted to robot positions.
    ///
    /// ```
    /// # use homog_core::robot::*;
    /// # use homog_core::Point2;
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 1.03, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let c: Vec<_> = [1100.0, 2100.0].iter().map(|y| cam.circle_conic(&k, [0.0, *y], 300.0).unwrap()).collect();
    /// let cal = calibrate_camera(&c, &k, &CalibrationOptions::new(300.0)).unwrap();
    /// let map = cal.virtual_map().unwrap();
    /// let uv = cal.plane_to_image(Point2::new(100.0, 50.0)).unwrap();
    /// assert!((map.locate(uv).unwrap() - Point2::new(100.0, 50.0)).norm() < 1e-6);
    /// ```
    pub fn virtual_map(&self) -> Result<VirtualMap> {
        VirtualMap::from_homography(Homography::from_matrix(
            self.pose.plane_to_image(&self.intrinsics),
        )?)
    }
}
