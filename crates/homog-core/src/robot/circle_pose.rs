//! Closed-form pose of a circle of known radius from its image conic (Safaee-Rad et al. 1992,
//! Kanatani, Chen et al. 2004).
//!
//! `Q = KᵀCK` is the cone through the optical centre and the image ellipse (a ray x of the
//! camera frame meets the ellipse iff `xᵀQx = 0`). Its eigenvalues, sign-normalised and sorted
//! `λ1 ≥ λ2 > 0 > λ3` with eigenvectors v1, v2, v3, give
//!
//! ```text
//! g   = √(−λ1·λ3)
//! H   = r·λ2 / g                        distance optical centre → circle plane (unique)
//! s_w = √((λ1−λ2)/(λ1−λ3)),  c_w = √((λ2−λ3)/(λ1−λ3))
//! n_σ = σ·s_w·v1 + c_w·v3               σ = ±1: the two plane normals
//! c_σ = (r/g)·(σ·λ3·s_w·v1 + λ1·c_w·v3) the two circle centres (camera frame, mm)
//! ```
//!
//! each pair flipped so that `c.z > 0`; then `n·c = H` and n points from the camera toward the
//! plane. The distance is the same for both candidates; only the orientation and the centre
//! are two-fold, and they merge for a frontal view (`λ1 = λ2`).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::Intrinsics;
use crate::error::{Error, Result};

/// Relative eigenvalue gap `(λ1 − λ2)/λ1` below which a view is frontal (the two candidates
/// coincide).
pub const FRONTAL_TOLERANCE: f64 = 1e-9;

/// One of the two solutions of [`circle_pose()`], in camera coordinates (x right, y down, z
/// forward).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleCandidate {
    /// Unit normal of the circle plane, pointing from the camera toward the plane.
    pub normal: Vector3<f64>,
    /// Centre of the circle (mm), `normal·centre_mm = distance_mm`.
    pub centre_mm: Vector3<f64>,
}

/// The pose of a circle of known radius seen by a calibrated camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CirclePose {
    /// Distance of the optical centre from the circle's plane (mm), the same for both
    /// candidates.
    pub distance_mm: f64,
    /// The two (plane normal, centre) solutions, `σ = +1` first.
    pub candidates: [CircleCandidate; 2],
    /// True when the view is frontal (`(λ1 − λ2) < 1e-9·λ1`): the two candidates coincide.
    pub frontal: bool,
}

/// Pose of the circle of radius `radius_mm` whose image is the conic `conic` (px, any scale),
/// seen by a camera with intrinsics `k` (see the module docs).
///
/// Errors: [`Error::InvalidInput`] for a non-positive radius or bad intrinsics,
/// [`Error::Degenerate`] when the conic is not a real ellipse, the cone is not elliptic (not exactly two eigenvalues of one
/// sign: not the image of a circle in front of the camera) or the plane is seen edge-on.
///
/// ```
/// use homog_core::robot::{circle_pose, CameraPose, Intrinsics};
/// let k = Intrinsics { focal_px: 1000.0, cx: 0.0, cy: 0.0 };
/// let cam = CameraPose::from_angles(2000.0, 59f64.to_radians(), 0.0, 0.0, [0.0, 0.0]).unwrap();
/// let c = cam.circle_conic(&k, [0.0, 1100.0], 300.0).unwrap();
/// let pose = circle_pose(&c, &k, 300.0).unwrap();
/// assert!((pose.distance_mm - 2000.0).abs() < 1e-6);
/// ```
pub fn circle_pose(conic: &Matrix3<f64>, k: &Intrinsics, radius_mm: f64) -> Result<CirclePose> {
    k.validate()?;
    if !(radius_mm > 0.0 && radius_mm.is_finite()) {
        return Err(Error::InvalidInput {
            what: "radius_mm",
            reason: format!("the radius must be positive and finite, got {radius_mm}"),
        });
    }
    if !conic.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            what: "conic",
            index: 0,
        });
    }
    // Only a real ellipse in the image can be the image of a whole circle in front of the camera.
    let conic = super::ellipse::normalise_conic(conic)?;
    let km = k.matrix();
    let q = km.transpose() * conic * km;
    let qn = q.norm();
    if !(qn > 0.0) {
        return Err(Error::degenerate("the conic is zero"));
    }
    let eig = SymmetricEigen::new(q / qn);
    let mut pairs: Vec<(f64, Vector3<f64>)> = (0..3)
        .map(|i| (eig.eigenvalues[i], eig.eigenvectors.column(i).into_owned()))
        .collect();
    let positives = pairs.iter().filter(|(l, _)| *l > 0.0).count();
    let negatives = pairs.iter().filter(|(l, _)| *l < 0.0).count();
    match (positives, negatives) {
        (2, 1) => {}
        (1, 2) => pairs.iter_mut().for_each(|p| p.0 = -p.0),
        _ => {
            return Err(Error::degenerate(
                "the cone of the conic is not elliptic (not the image of a circle in front of the camera)",
            ))
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (l1, v1) = pairs[0];
    let (l2, _) = pairs[1];
    let (l3, v3) = pairs[2];
    if !(l2 > 1e-12 * l1) {
        return Err(Error::degenerate("the circle plane is seen edge-on"));
    }
    let g = (-l1 * l3).sqrt();
    let distance_mm = radius_mm * l2 / g;
    let s_w = ((l1 - l2) / (l1 - l3)).max(0.0).sqrt();
    let c_w = ((l2 - l3) / (l1 - l3)).max(0.0).sqrt();
    let make = |sigma: f64| {
        let mut n = v1 * (sigma * s_w) + v3 * c_w;
        let mut c = (v1 * (sigma * l3 * s_w) + v3 * (l1 * c_w)) * (radius_mm / g);
        if c.z < 0.0 {
            n = -n;
            c = -c;
        }
        CircleCandidate {
            normal: n.normalize(),
            centre_mm: c,
        }
    };
    let candidates = [make(1.0), make(-1.0)];
    if !(distance_mm > 0.0 && distance_mm.is_finite())
        || candidates.iter().any(|c| !(c.centre_mm.z > 0.0))
    {
        return Err(Error::degenerate(
            "the circle pose puts the circle behind the camera",
        ));
    }
    Ok(CirclePose {
        distance_mm,
        candidates,
        frontal: (l1 - l2) < FRONTAL_TOLERANCE * l1,
    })
}

#[cfg(test)]
mod tests {
    use super::super::CameraPose;
    use super::*;

    fn k1000() -> Intrinsics {
        Intrinsics {
            focal_px: 1000.0,
            cx: 0.0,
            cy: 0.0,
        }
    }

    fn close(a: Vector3<f64>, b: [f64; 3], tol: f64) -> bool {
        (a - Vector3::from(b)).norm() < tol
    }

    #[test]
    fn tv4a() {
        let cam =
            CameraPose::from_angles(2000.0, 59f64.to_radians(), 0.0, 0.0, [0.0, 0.0]).unwrap();
        let c = cam.circle_conic(&k1000(), [0.0, 1100.0], 300.0).unwrap();
        let c = c / c[(2, 2)];
        assert!((c[(0, 0)] / 3.0922550815059544e-06 - 1.0).abs() < 1e-9);
        assert!((c[(1, 1)] / 2.958086504327622e-06 - 1.0).abs() < 1e-9);
        assert!((c[(1, 2)] / -0.0017813569091656952 - 1.0).abs() < 1e-9);
        assert!(c[(0, 1)].abs() < 1e-18 && c[(0, 2)].abs() < 1e-15);
        let p = circle_pose(&c, &k1000(), 300.0).unwrap();
        assert!((p.distance_mm - 2000.0).abs() < 1e-6);
        assert!(!p.frontal);
        let truth = p
            .candidates
            .iter()
            .find(|c| close(c.normal, [0.0, 0.8571673007021, 0.5150380749100], 1e-9))
            .unwrap();
        assert!(close(
            truth.centre_mm,
            [0.0, 1147.792719003, 1972.960180592],
            1e-6
        ));
        let other = p
            .candidates
            .iter()
            .find(|c| close(c.normal, [0.0, 0.0385023979420, 0.9992585077710], 1e-9))
            .unwrap();
        assert!(close(
            other.centre_mm,
            [0.0, 1176.189154432, 1956.164377806],
            1e-6
        ));
    }

    #[test]
    fn tv4b() {
        let cam = CameraPose::from_angles(
            1500.0,
            35f64.to_radians(),
            20f64.to_radians(),
            1.5f64.to_radians(),
            [0.0, 0.0],
        )
        .unwrap();
        let c = cam.circle_conic(&k1000(), [400.0, 900.0], 300.0).unwrap();
        let c = c / c[(2, 2)];
        let want = [
            [
                -4.146812290736926e-05,
                6.278424860048796e-07,
                0.001609815021210441,
            ],
            [
                6.278424860048796e-07,
                -5.879372285382269e-05,
                0.0025347605668182777,
            ],
            [0.001609815021210441, 0.0025347605668182777, 1.0],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (c[(i, j)] - want[i][j]).abs() < 1e-9 * want[i][j].abs(),
                    "{i}{j}"
                );
            }
        }
        let e = super::super::Ellipse::from_conic(&c).unwrap();
        assert!(
            (e.center.x - 39.47966853577).abs() < 1e-7
                && (e.center.y - 43.53436822537).abs() < 1e-7
        );
        assert!(
            (e.axes[0] - 168.297687363).abs() < 1e-7 && (e.axes[1] - 141.275527278).abs() < 1e-7
        );
        assert!((e.angle.to_degrees() - 2.072651888).abs() < 1e-7);
        let p = circle_pose(&c, &k1000(), 300.0).unwrap();
        assert!((p.distance_mm - 1500.0).abs() < 1e-6);
        let found = |n: [f64; 3], c: [f64; 3]| {
            p.candidates
                .iter()
                .any(|k| close(k.normal, n, 1e-9) && close(k.centre_mm, c, 1e-6))
        };
        assert!(found(
            [0.0150144807250, 0.5733798860317, 0.8191520442890],
            [69.48899470886, 53.72143567305, 1792.284934647]
        ));
        assert!(found(
            [0.0495794918596, -0.5015668436254, 0.8636970391072],
            [68.02777492541, 99.16430914445, 1790.401815691]
        ));
    }

    #[test]
    fn frontal_and_failures() {
        let cam = CameraPose::from_angles(1000.0, 0.0, 0.0, 0.0, [0.0, 0.0]).unwrap();
        let c = cam.circle_conic(&k1000(), [0.0, 0.0], 100.0).unwrap();
        let p = circle_pose(&c, &k1000(), 100.0).unwrap();
        assert!(p.frontal && (p.distance_mm - 1000.0).abs() < 1e-6);
        assert!((p.candidates[0].normal - p.candidates[1].normal).norm() < 1e-6);
        let hyperbola = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(matches!(
            circle_pose(&hyperbola, &k1000(), 100.0),
            Err(Error::Degenerate { .. })
        ));
        assert!(matches!(
            circle_pose(&c, &k1000(), -1.0),
            Err(Error::InvalidInput { .. })
        ));
    }
}
