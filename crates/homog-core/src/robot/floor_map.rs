//! The "virtual map": the floor↔image homography from ≥ 4 robot positions (e.g. the corners of
//! a square the robot was driven around), robot localisation through it, and its
//! decomposition into a camera.
//!
//! * **Fit:** the core's normalised DLT ([`homography_dlt`]) on floor (mm) → image (px)
//!   correspondences, refined by [`refine_homography`] (reprojection error in the image) when
//!   there are more than 4. `x_img ~ H·(X, Y, 1)`.
//! * **Map:** image → floor through `H⁻¹`.
//! * **Decomposition** (`H = K·[r1 r2 t]` up to scale, floor coordinates right-handed with Z up):
//!   with only the principal point `(cx, cy)` known, write `h_i = (x_i, y_i, z_i)` for the
//!   columns of H after subtracting the principal point; `r1 ⟂ r2` and `‖r1‖ = ‖r2‖` give
//!   `f² = −(x1x2 + y1y2)/(z1z2)` and `f² = (x1² + y1² − x2² − y2²)/(z2² − z1²)`, which must
//!   agree (within 10 % in f). With K known, `r1 = λK⁻¹h1`, `r2 = λK⁻¹h2`, `t = λK⁻¹h3` with
//!   `λ = 2/(‖K⁻¹h1‖ + ‖K⁻¹h2‖)` signed so that `t_z > 0` (the floor origin in front of the
//!   camera), `[r1 r2 r1×r2]` orthonormalised by SVD, camera centre `C = −Rᵀt`; the angles are
//!   those of the module conventions of [`super`] (tilt from the downward vertical, pan of the
//!   image x-axis …), in the floor frame of the given points. The height is above the plane of
//!   the mapped points (for robot-centre positions: the plane of whatever point of the robot
//!   was imaged).

use nalgebra::{Matrix3, Vector3};

use super::{CameraPose, Intrinsics};
use crate::error::{Error, Result};
use crate::{homography_dlt, refine_homography, Homography, Point2, RefineOptions};

/// Largest accepted relative difference between the two focal-length estimates.
pub const MAX_FOCAL_DISAGREEMENT: f64 = 0.10;

/// A floor↔image homography (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualMap {
    /// Floor (mm) → image (px).
    pub floor_to_image: Homography,
    /// Image (px) → floor (mm).
    pub image_to_floor: Homography,
    /// RMS distance between the mapped floor points and their image points (px); 0 for a map
    /// given as a matrix.
    pub rms_px: f64,
    /// Sign of `w` in `H·(X, Y, 1) = w·(u, v, 1)` for floor points in front of the camera.
    front_sign: f64,
}

/// A camera recovered from a [`VirtualMap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapDecomposition {
    /// The focal length used (px).
    pub focal_px: f64,
    /// The two focal-length estimates of the orthogonality and equal-norm constraints (px);
    /// both equal `focal_px` when the focal length was given.
    pub focal_estimates_px: [f64; 2],
    /// The intrinsics used.
    pub intrinsics: Intrinsics,
    /// The camera pose in the floor frame of the map's points.
    pub pose: CameraPose,
}

impl VirtualMap {
    /// Fit the map to n ≥ 4 floor positions (mm) and their image positions (px), at least 4 of
    /// them non-collinear. Errors: input errors and [`Error::Degenerate`] from the DLT.
    ///
    /// ```
    /// use homog_core::{robot::VirtualMap, Point2};
    /// let floor = [Point2::new(0.0, 0.0), Point2::new(900.0, 0.0), Point2::new(900.0, 900.0), Point2::new(0.0, 900.0)];
    /// let image = [Point2::new(92.8, 247.9), Point2::new(538.7, 328.3), Point2::new(560.2, 109.7), Point2::new(237.3, 51.5)];
    /// let map = VirtualMap::fit(&floor, &image).unwrap();
    /// let p = map.locate(Point2::new(538.7, 328.3)).unwrap();
    /// assert!((p - Point2::new(900.0, 0.0)).norm() < 1e-6);
    /// ```
    pub fn fit(floor_mm: &[Point2], image_px: &[Point2]) -> Result<Self> {
        let h0 = homography_dlt(floor_mm, image_px, None)?;
        let h = if floor_mm.len() > 4 {
            refine_homography(floor_mm, image_px, &h0, &RefineOptions::default())?.h
        } else {
            h0
        };
        let mut map = Self::from_homography(h)?;
        let w0 =
            h.matrix()
                .row(2)
                .transpose()
                .dot(&Vector3::new(floor_mm[0].x, floor_mm[0].y, 1.0));
        map.front_sign = if w0 < 0.0 { -1.0 } else { 1.0 };
        let ss: f64 = floor_mm
            .iter()
            .zip(image_px)
            .map(|(f, i)| {
                h.try_map(*f)
                    .map_or(f64::INFINITY, |p| (p - i).norm_squared())
            })
            .sum();
        if !ss.is_finite() {
            // a floor position at (or beyond f64's range from) the fitted map's horizon: the
            // map does not hold its own points
            return Err(Error::degenerate(
                "a floor position maps to infinity under the fitted floor→image map",
            ));
        }
        map.rms_px = (ss / floor_mm.len() as f64).sqrt();
        Ok(map)
    }

    /// The map of a given floor→image homography, whose floor origin must be in front of the
    /// camera (as the robot's position 1 is). Errors: [`Error::Degenerate`] when it is not
    /// invertible.
    ///
    /// ```
    /// use homog_core::{robot::VirtualMap, Homography};
    /// assert!(VirtualMap::from_homography(Homography::identity()).is_ok());
    /// ```
    pub fn from_homography(floor_to_image: Homography) -> Result<Self> {
        let image_to_floor = floor_to_image
            .inverse()
            .ok_or_else(|| Error::degenerate("the floor homography is singular"))?;
        Ok(VirtualMap {
            floor_to_image,
            image_to_floor,
            rms_px: 0.0,
            front_sign: if floor_to_image.matrix()[(2, 2)] < 0.0 {
                -1.0
            } else {
                1.0
            },
        })
    }

    /// Floor position (mm) of an image point (px). Errors: [`Error::NonFinite`], and
    /// [`Error::AtInfinity`] for a point on (or above) the image of the horizon.
    ///
    /// ```
    /// use homog_core::{robot::VirtualMap, Homography, Point2};
    /// let m = VirtualMap::from_homography(Homography::from_rows([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]).unwrap()).unwrap();
    /// assert_eq!(m.locate(Point2::new(4.0, 6.0)).unwrap(), Point2::new(2.0, 3.0));
    /// ```
    pub fn locate(&self, image_px: Point2) -> Result<Point2> {
        if !(image_px.x.is_finite() && image_px.y.is_finite()) {
            return Err(Error::NonFinite {
                what: "image_px",
                index: 0,
            });
        }
        let x = self.image_to_floor.matrix() * Vector3::new(image_px.x, image_px.y, 1.0);
        // `H⁻¹·(u, v, 1) = (X, Y, 1)/w` with `w` the third coordinate of `H·(X, Y, 1)`, whose
        // sign is the same for every floor point in front of the camera.
        if !(x.z.abs() > 1e-12 * x.norm()) || x.z * self.front_sign < 0.0 {
            return Err(Error::AtInfinity { index: 0 });
        }
        Ok(Point2::new(x.x / x.z, x.y / x.z))
    }

    /// Image position (px) of a floor point (mm). Errors: [`Error::AtInfinity`] on the
    /// vanishing line.
    ///
    /// ```
    /// use homog_core::{robot::VirtualMap, Homography, Point2};
    /// let m = VirtualMap::from_homography(Homography::identity()).unwrap();
    /// assert_eq!(m.project(Point2::new(1.0, 2.0)).unwrap(), Point2::new(1.0, 2.0));
    /// ```
    pub fn project(&self, floor_mm: Point2) -> Result<Point2> {
        self.floor_to_image
            .try_map(floor_mm)
            .ok_or(Error::AtInfinity { index: 0 })
    }

    /// The camera of the map with square pixels, zero skew and the given principal point (px):
    /// the focal length from the two constraints of the module docs, then
    /// [`VirtualMap::decompose_with_intrinsics`]. Errors: [`Error::Degenerate`] when a floor
    /// axis is parallel to the image plane (`z1·z2 ≈ 0`: the focal length is not determined
    /// by one estimate), [`Error::Inconsistent`] when an `f²` is ≤ 0 or the two focal lengths
    /// differ by more than 10 % (wrong principal point, non-square pixels or a bad map).
    ///
    /// ```
    /// use homog_core::{robot::{CameraPose, Intrinsics, VirtualMap}, Homography, Point2};
    /// let k = Intrinsics { focal_px: 860.0, cx: 320.0, cy: 240.0 };
    /// let cam = CameraPose::from_angles(1130.0, 0.885, -0.26, 0.0, [800.0, -1190.0]).unwrap();
    /// let map = VirtualMap::from_homography(Homography::from_matrix(cam.plane_to_image(&k)).unwrap()).unwrap();
    /// let d = map.decompose(Point2::new(320.0, 240.0)).unwrap();
    /// assert!((d.focal_px - 860.0).abs() < 1e-6 && (d.pose.height_mm - 1130.0).abs() < 1e-6);
    /// ```
    pub fn decompose(&self, principal_point: Point2) -> Result<MapDecomposition> {
        if !(principal_point.x.is_finite() && principal_point.y.is_finite()) {
            return Err(Error::InvalidInput {
                what: "principal_point",
                reason: "must be finite".into(),
            });
        }
        let t = Matrix3::new(
            1.0,
            0.0,
            -principal_point.x,
            0.0,
            1.0,
            -principal_point.y,
            0.0,
            0.0,
            1.0,
        );
        let h = t * self.floor_to_image.matrix();
        let h = h / h.norm();
        let (x1, y1, z1) = (h[(0, 0)], h[(1, 0)], h[(2, 0)]);
        let (x2, y2, z2) = (h[(0, 1)], h[(1, 1)], h[(2, 1)]);
        // z_i ~ (x_i, y_i)/f: compare z1·z2 with the size it would have for a generic view.
        let zz = z1.abs().max(z2.abs());
        if !(z1.abs() * z2.abs() > 1e-6 * zz * zz) || !(zz > 0.0) {
            return Err(Error::degenerate(
                "a floor axis is parallel to the image plane: the focal length is not determined (give it and use the calibrated decomposition)",
            ));
        }
        let f2a = -(x1 * x2 + y1 * y2) / (z1 * z2);
        let f2b = (x1 * x1 + y1 * y1 - x2 * x2 - y2 * y2) / (z2 * z2 - z1 * z1);
        if !(f2a > 0.0 && f2a.is_finite()) {
            return Err(Error::Inconsistent {
                reason: format!(
                    "the orthogonality constraint gives f² = {f2a:.4e} ≤ 0: the principal point or the map is wrong"
                ),
            });
        }
        let fa = f2a.sqrt();
        let (fb, focal_px) = if f2b > 0.0
            && f2b.is_finite()
            && (z2 * z2 - z1 * z1).abs() > 1e-6 * zz * zz
        {
            let fb = f2b.sqrt();
            if (fa - fb).abs() > MAX_FOCAL_DISAGREEMENT * fa.max(fb) {
                return Err(Error::Inconsistent {
                    reason: format!(
                        "the two focal-length estimates disagree: {fa:.1} px and {fb:.1} px (more than {} %)",
                        100.0 * MAX_FOCAL_DISAGREEMENT
                    ),
                });
            }
            // Least squares on both constraints, in f².
            let (a, ca) = (x1 * x2 + y1 * y2, z1 * z2);
            let (b, cb) = (x1 * x1 + y1 * y1 - x2 * x2 - y2 * y2, z1 * z1 - z2 * z2);
            let f2 = -(a * ca + b * cb) / (ca * ca + cb * cb);
            (fb, if f2 > 0.0 { f2.sqrt() } else { fa })
        } else if (z2 * z2 - z1 * z1).abs() <= 1e-6 * zz * zz {
            // |z1| = |z2|: the equal-norm constraint is void; the orthogonality one decides.
            (fa, fa)
        } else {
            return Err(Error::Inconsistent {
                reason: format!(
                    "the equal-norm constraint gives f² = {f2b:.4e} ≤ 0: the principal point or the map is wrong"
                ),
            });
        };
        let k = Intrinsics::new(focal_px, principal_point.x, principal_point.y)?;
        let mut d = self.decompose_with_intrinsics(&k)?;
        d.focal_estimates_px = [fa, fb];
        Ok(d)
    }

    /// The camera of the map for known intrinsics (see the module docs). Errors: input errors,
    /// [`Error::Degenerate`] for a map that is not a view of a plane, [`Error::InvalidInput`]
    /// when the floor coordinates are left-handed (mirrored: the camera comes out below the
    /// floor).
    ///
    /// ```
    /// use homog_core::{robot::{CameraPose, Intrinsics, VirtualMap}, Homography};
    /// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
    /// let cam = CameraPose::from_angles(2000.0, 0.5, 0.3, 0.02, [10.0, 20.0]).unwrap();
    /// let map = VirtualMap::from_homography(Homography::from_matrix(cam.plane_to_image(&k)).unwrap()).unwrap();
    /// let d = map.decompose_with_intrinsics(&k).unwrap();
    /// assert!((d.pose.roll_rad - 0.02).abs() < 1e-9 && (d.pose.position_mm[1] - 20.0).abs() < 1e-6);
    /// ```
    pub fn decompose_with_intrinsics(&self, k: &Intrinsics) -> Result<MapDecomposition> {
        k.validate()?;
        let m = k.inverse_matrix() * self.floor_to_image.matrix();
        let (m1, m2, m3) = (
            m.column(0).into_owned(),
            m.column(1).into_owned(),
            m.column(2).into_owned(),
        );
        let s = m1.norm() + m2.norm();
        if !(s > 0.0) {
            return Err(Error::degenerate("the floor homography has zero columns"));
        }
        let mut lambda = 2.0 / s;
        if m3.z * lambda < 0.0 {
            lambda = -lambda;
        }
        let r1 = m1 * lambda;
        let r2 = m2 * lambda;
        let t = m3 * lambda;
        let approx = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
        let svd = approx.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return Err(Error::Numerical {
                stage: "floor map decomposition SVD",
            });
        };
        let mut r = u * vt;
        if r.determinant() < 0.0 {
            return Err(Error::degenerate(
                "the floor homography is not a rotation and translation",
            ));
        }
        if !(r.iter().all(|v| v.is_finite())) {
            return Err(Error::Numerical {
                stage: "floor map decomposition",
            });
        }
        // Re-orthonormalise exactly (the SVD product is orthonormal to rounding).
        r = Matrix3::from_columns(&[
            r.column(0).normalize(),
            r.column(1).normalize(),
            r.column(2).normalize(),
        ]);
        let c = -(r.transpose() * t);
        if !(c.z > 0.0) {
            return Err(Error::InvalidInput {
                what: "floor coordinates",
                reason: "the camera comes out below the floor: the floor coordinates are mirrored (left-handed); swap X and Y".into(),
            });
        }
        let pose = CameraPose::from_rotation(r, c.z, [c.x, c.y])?;
        Ok(MapDecomposition {
            focal_px: k.focal_px,
            focal_estimates_px: [k.focal_px, k.focal_px],
            intrinsics: *k,
            pose,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h_cam() -> Homography {
        Homography::from_rows([
            [0.4345226126730604, 0.26099546137934276, 92.84680000000003],
            [
                0.052209442271114924,
                -0.1964107045078464,
                247.89989999999997,
            ],
            [-0.00011302691232619717, 0.0004233704999426853, 1.0],
        ])
        .unwrap()
    }

    #[test]
    fn tv8_decomposition() {
        let map = VirtualMap::from_homography(h_cam()).unwrap();
        let d = map.decompose(Point2::new(320.0, 240.0)).unwrap();
        assert!((d.focal_px - 860.5406997).abs() < 1e-6, "{}", d.focal_px);
        assert!((d.focal_estimates_px[0] - 860.5406997).abs() < 1e-6);
        assert!((d.focal_estimates_px[1] - 860.5406997).abs() < 1e-6);
        let p = d.pose;
        assert!(
            (p.position_mm[0] - 800.6250400).abs() < 1e-6,
            "{:?}",
            p.position_mm
        );
        assert!((p.position_mm[1] + 1191.0962189).abs() < 1e-6);
        assert!((p.height_mm - 1130.7413491).abs() < 1e-6);
        assert!((p.tilt_rad.to_degrees() - 50.7221712).abs() < 1e-7);
        assert!((p.pan_axis_rad.to_degrees() + 14.9476027).abs() < 1e-7);
        assert!((p.pan_rad.to_degrees() + 14.9313310).abs() < 1e-7);
        assert!((p.roll_rad.to_degrees() - 0.0257024).abs() < 1e-7);
        // The map reproduces rows 1-3 of the seed's table and its Y vanishing point.
        let rows = [
            ((0.0, 0.0), (92.8468, 247.8999)),
            ((900.0, 0.0), (538.7178, 328.2827)),
            ((0.0, 900.0), (237.3170, 51.5051)),
        ];
        for ((x, y), (u, v)) in rows {
            let f = map.locate(Point2::new(u, v)).unwrap();
            assert!((f - Point2::new(x, y)).norm() < 1e-3, "{f:?}");
        }
        let vp = h_cam().matrix() * Vector3::new(0.0, 1.0, 0.0);
        assert!(
            (vp.x / vp.z - 616.4705888).abs() < 1e-6 && (vp.y / vp.z + 463.9215641).abs() < 1e-6
        );
    }

    #[test]
    fn focal_failures() {
        let map = VirtualMap::from_homography(h_cam()).unwrap();
        // A principal point far off makes the two focal estimates disagree or f² negative.
        assert!(matches!(
            map.decompose(Point2::new(2000.0, -1500.0)),
            Err(Error::Inconsistent { .. })
        ));
        // One-point perspective (X axis parallel to the image plane): f undetermined.
        let k = Intrinsics {
            focal_px: 900.0,
            cx: 320.0,
            cy: 240.0,
        };
        let cam = CameraPose::from_angles(1500.0, 0.8, 0.0, 0.0, [0.0, -1500.0]).unwrap();
        let map =
            VirtualMap::from_homography(Homography::from_matrix(cam.plane_to_image(&k)).unwrap())
                .unwrap();
        assert!(matches!(
            map.decompose(Point2::new(320.0, 240.0)),
            Err(Error::Degenerate { .. })
        ));
        let d = map.decompose_with_intrinsics(&k).unwrap();
        assert!((d.pose.height_mm - 1500.0).abs() < 1e-6);
        // Mirrored floor coordinates.
        let swap = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let mirrored = VirtualMap::from_homography(
            Homography::from_matrix(cam.plane_to_image(&k) * swap).unwrap(),
        )
        .unwrap();
        assert!(matches!(
            mirrored.decompose_with_intrinsics(&k),
            Err(Error::InvalidInput { .. })
        ));
    }

    #[test]
    fn fit_and_locate_with_noise_free_points() {
        let k = Intrinsics {
            focal_px: 800.0,
            cx: 330.0,
            cy: 250.0,
        };
        let cam = CameraPose::from_angles(1400.0, 0.9, 0.4, 0.01, [300.0, -1600.0]).unwrap();
        let floor: Vec<Point2> = [
            (0.0, 0.0),
            (900.0, 0.0),
            (900.0, 900.0),
            (0.0, 900.0),
            (450.0, 300.0),
            (200.0, 700.0),
        ]
        .iter()
        .map(|(x, y)| Point2::new(*x, *y))
        .collect();
        let image: Vec<Point2> = floor
            .iter()
            .map(|p| cam.project(&k, Vector3::new(p.x, p.y, 0.0)).unwrap())
            .collect();
        let map = VirtualMap::fit(&floor, &image).unwrap();
        assert!(map.rms_px < 1e-8);
        let q = cam.project(&k, Vector3::new(600.0, 100.0, 0.0)).unwrap();
        assert!((map.locate(q).unwrap() - Point2::new(600.0, 100.0)).norm() < 1e-6);
        let d = map.decompose(Point2::new(330.0, 250.0)).unwrap();
        assert!((d.focal_px - 800.0).abs() < 1e-6 && (d.pose.tilt_rad - 0.9).abs() < 1e-9);
        // A point above the horizon is not on the floor.
        let up = cam.project(&k, Vector3::new(600.0, 100.0, 0.0)).unwrap()
            - nalgebra::Vector2::new(0.0, 5000.0);
        assert!(map.locate(up).is_err());
        let line: Vec<Point2> = (0..5)
            .map(|i| Point2::new(f64::from(i) * 100.0, 0.0))
            .collect();
        assert!(matches!(
            VirtualMap::fit(&line, &image[..5]),
            Err(Error::Degenerate { .. })
        ));
    }
}
