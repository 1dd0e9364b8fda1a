//! Ellipse fit to rim edge points: the numerically stable direct least-squares fit of
//! Fitzgibbon, Pilu & Fisher (1999) in the formulation of Halir & Flusser (1998), on
//! Hartley-style normalised points.
//!
//! The fit minimises the algebraic distance `Σ (a x² + b xy + c y² + d x + e y + f)²` under the
//! ellipse constraint `4ac − b² = 1`, which makes the answer an ellipse whenever the points allow
//! one at all. Steps:
//! 1. normalise: `m = mean(p)`, `s = √2 / mean‖p − m‖`, `x = s(u − m_u)`, `y = s(v − m_v)`;
//! 2. `D1 = [x², xy, y²]`, `D2 = [x, y, 1]`, `S1 = D1ᵀD1`, `S2 = D1ᵀD2`, `S3 = D2ᵀD2`;
//! 3. `T = −S3⁻¹S2ᵀ`, `M = S1 + S2·T`, `M'` with rows `(M₃/2, −M₂, M₁/2)`;
//! 4. the eigenvector `a₁ = (a, b, c)` of `M'` with `4ac − b² > 0`, `(d, e, f) = T·a₁`;
//! 5. de-normalise `C = TnᵀCnTn` and scale to `‖C‖_F = 1`.
//!
//! Only the edge points of one circle's rim belong in the fit (for a cylinder: its top rim,
//! never the outline of its silhouette, whose axes are much larger than the rim's).

use nalgebra::{Matrix2, Matrix3, SymmetricEigen, Vector2, Vector3};

use crate::error::{Error, Result};
use crate::types::{check_finite_points, Point2};

/// Iterations allowed to the Schur decomposition of the ellipse fit's 3×3 eigenproblem (it
/// converges in a few dozen on any real point set).
const SCHUR_MAX_ITERATIONS: usize = 1000;

/// Fewest points the fit accepts (a conic has 5 degrees of freedom; use ≥ 20 in practice).
pub const MIN_ELLIPSE_POINTS: usize = 6;

/// An ellipse in the image (pixels, u right, v down).
///
/// * `center` — centre `(u0, v0)` in px;
/// * `axes` — semi-axes `[major, minor]` in px (`major ≥ minor > 0`);
/// * `angle` — direction of the major axis in **radians**, measured from the +u axis toward +v
///   (clockwise on screen, since v points down), in `[0, π)`;
/// * `conic` — the symmetric 3×3 matrix C with `pᵀCp = 0` on the ellipse for `p = (u, v, 1)`,
///   scaled to `‖C‖_F = 1` with a positive definite upper-left 2×2 block (`pᵀCp < 0` inside);
/// * `residual` — RMS Sampson distance of the fitted points to the conic in px
///   (`pᵀCp / ‖∇(pᵀCp)‖`, the first-order geometric distance); 0 for an ellipse given by its
///   parameters or conic rather than fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Centre `(u0, v0)` (px).
    pub center: Point2,
    /// Semi-axes `[major, minor]` (px).
    pub axes: [f64; 2],
    /// Major-axis direction from +u toward +v (rad, in `[0, π)`).
    pub angle: f64,
    /// Conic matrix, `‖C‖_F = 1`, upper-left block positive definite.
    pub conic: Matrix3<f64>,
    /// RMS Sampson distance of the fitted points (px); 0 when not fitted.
    pub residual: f64,
}

/// Scale a conic to `‖C‖_F = 1` with a positive definite upper-left 2×2 block and check that
/// it is a real, non-degenerate ellipse.
pub(crate) fn normalise_conic(c: &Matrix3<f64>) -> Result<Matrix3<f64>> {
    let sym = (c + c.transpose()) * 0.5;
    // scaled by the largest entry first: the norm of tiny entries underflows (subnormal
    // squares), which left ‖C‖_F visibly off 1
    let big = sym.amax();
    if !(big > 0.0 && big.is_finite()) {
        return Err(Error::degenerate("the conic is zero or not finite"));
    }
    let sym = sym / big;
    let norm = sym.norm();
    let mut s = sym / norm;
    if s[(0, 0)] + s[(1, 1)] < 0.0 {
        s = -s;
    }
    let a = Matrix2::new(s[(0, 0)], s[(0, 1)], s[(1, 0)], s[(1, 1)]);
    let det_a = a.determinant();
    if !(det_a > 1e-14 * a.norm_squared()) {
        return Err(Error::degenerate(format!(
            "the conic is not an ellipse (det of its quadratic part = {det_a:.3e})"
        )));
    }
    let centre = -(a
        .try_inverse()
        .ok_or_else(|| Error::degenerate("singular ellipse"))?
        * Vector2::new(s[(0, 2)], s[(1, 2)]));
    let f0 = s[(2, 2)] + s[(0, 2)] * centre.x + s[(1, 2)] * centre.y;
    if !(f0 < 0.0) {
        return Err(Error::degenerate(
            "the conic is an imaginary ellipse or a point (no real points)",
        ));
    }
    Ok(s)
}

impl Ellipse {
    /// The ellipse of a conic matrix (any scale or sign; symmetrised). Errors with
    /// [`Error::Degenerate`] unless C is a real, non-degenerate ellipse.
    ///
    /// ```
    /// use homog_core::robot::Ellipse;
    /// // u²/4 + v² = 1: centre (0, 0), semi-axes 2 and 1 along u.
    /// let c = nalgebra::Matrix3::new(0.25, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
    /// let e = Ellipse::from_conic(&c).unwrap();
    /// assert!((e.axes[0] - 2.0).abs() < 1e-12 && (e.axes[1] - 1.0).abs() < 1e-12 && e.angle.abs() < 1e-12);
    /// let hyperbola = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    /// assert!(Ellipse::from_conic(&hyperbola).is_err());
    /// ```
    pub fn from_conic(conic: &Matrix3<f64>) -> Result<Self> {
        let c = normalise_conic(conic)?;
        let a = Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]);
        let centre = -(a
            .try_inverse()
            .ok_or_else(|| Error::degenerate("singular ellipse"))?
            * Vector2::new(c[(0, 2)], c[(1, 2)]));
        let f0 = c[(2, 2)] + c[(0, 2)] * centre.x + c[(1, 2)] * centre.y;
        let eig = SymmetricEigen::new(a);
        // The major axis belongs to the smaller eigenvalue of the quadratic part.
        let (imin, imax) = if eig.eigenvalues[0] <= eig.eigenvalues[1] {
            (0, 1)
        } else {
            (1, 0)
        };
        let major = (-f0 / eig.eigenvalues[imin]).sqrt();
        let minor = (-f0 / eig.eigenvalues[imax]).sqrt();
        // A conic of (nearly) vanishing curvature passes the checks of `normalise_conic` but
        // its axes or centre overflow f64.
        if !(major.is_finite() && minor > 0.0 && centre.x.is_finite() && centre.y.is_finite()) {
            return Err(Error::degenerate(
                "the ellipse's axes or centre are beyond f64's range",
            ));
        }
        let v = eig.eigenvectors.column(imin);
        let angle = v[1].atan2(v[0]).rem_euclid(std::f64::consts::PI);
        let angle = if angle >= std::f64::consts::PI {
            0.0
        } else {
            angle
        };
        Ok(Ellipse {
            center: Point2::new(centre.x, centre.y),
            axes: [major, minor],
            angle,
            conic: c,
            residual: 0.0,
        })
    }

    /// The ellipse of centre `center` (px), semi-axes `axes` (px, either order: the larger is
    /// the major axis) and angle `angle` (rad) of the **first** axis from +u toward +v.
    ///
    /// ```
    /// use homog_core::{robot::Ellipse, Point2};
    /// let e = Ellipse::from_parameters(Point2::new(320.0, 240.0), [70.0, 120.0], 0.2).unwrap();
    /// assert!((e.axes[0] - 120.0).abs() < 1e-9);
    /// assert!((e.angle - (0.2 + std::f64::consts::FRAC_PI_2)).abs() < 1e-9);
    /// ```
    pub fn from_parameters(center: Point2, axes: [f64; 2], angle: f64) -> Result<Self> {
        if !(center.x.is_finite() && center.y.is_finite() && angle.is_finite()) {
            return Err(Error::InvalidInput {
                what: "ellipse",
                reason: "centre and angle must be finite".into(),
            });
        }
        if !axes.iter().all(|a| *a > 0.0 && a.is_finite()) {
            return Err(Error::InvalidInput {
                what: "ellipse",
                reason: format!("semi-axes must be positive and finite, got {axes:?}"),
            });
        }
        let (s, co) = angle.sin_cos();
        let rot = Matrix2::new(co, -s, s, co);
        let a =
            rot * Matrix2::new(
                1.0 / (axes[0] * axes[0]),
                0.0,
                0.0,
                1.0 / (axes[1] * axes[1]),
            ) * rot.transpose();
        let cv = Vector2::new(center.x, center.y);
        let ac = a * cv;
        let c = Matrix3::new(
            a[(0, 0)],
            a[(0, 1)],
            -ac.x,
            a[(1, 0)],
            a[(1, 1)],
            -ac.y,
            -ac.x,
            -ac.y,
            cv.dot(&ac) - 1.0,
        );
        Self::from_conic(&c)
    }

    /// The point at parameter `t` (rad): `center + a·cos t·d1 + b·sin t·d2`, with d1 the major
    /// axis direction and d2 the minor one (d2 = d1 rotated by +90°, toward +v).
    ///
    /// ```
    /// use homog_core::{robot::Ellipse, Point2};
    /// let e = Ellipse::from_parameters(Point2::new(10.0, 20.0), [5.0, 3.0], 0.0).unwrap();
    /// assert!((e.point_at(0.0) - Point2::new(15.0, 20.0)).norm() < 1e-9);
    /// ```
    pub fn point_at(&self, t: f64) -> Point2 {
        let (s, c) = self.angle.sin_cos();
        let (st, ct) = t.sin_cos();
        let du = self.axes[0] * ct;
        let dv = self.axes[1] * st;
        Point2::new(
            self.center.x + du * c - dv * s,
            self.center.y + du * s + dv * c,
        )
    }

    /// Sampson distance (px) of an image point to the conic: `pᵀCp / ‖∇(pᵀCp)‖` with the
    /// gradient `2·(Cp)₁,₂`; negative inside the ellipse.
    ///
    /// ```
    /// use homog_core::{robot::Ellipse, Point2};
    /// let e = Ellipse::from_parameters(Point2::new(0.0, 0.0), [10.0, 10.0], 0.0).unwrap();
    /// // (121/100 − 1) / (2·11/100) = 0.21 / 0.22
    /// assert!((e.sampson_distance(Point2::new(11.0, 0.0)) - 0.21 / 0.22).abs() < 1e-9);
    /// ```
    pub fn sampson_distance(&self, p: Point2) -> f64 {
        sampson(&self.conic, p)
    }
}

/// Sampson distance of `p` to the conic `c` (px).
pub(crate) fn sampson(c: &Matrix3<f64>, p: Point2) -> f64 {
    let x = Vector3::new(p.x, p.y, 1.0);
    let cx = c * x;
    let e = x.dot(&cx);
    let g = 2.0 * (cx.x * cx.x + cx.y * cx.y).sqrt();
    if g > 0.0 {
        e / g
    } else {
        f64::INFINITY
    }
}

/// The null vector of a (rank-2) 3×3 matrix: the largest cross product of two of its rows.
fn null_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let r0 = m.row(0).transpose();
    let r1 = m.row(1).transpose();
    let r2 = m.row(2).transpose();
    let cands = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let mut best = cands[0];
    for c in &cands[1..] {
        if c.norm_squared() > best.norm_squared() {
            best = *c;
        }
    }
    best
}

/// Fit an ellipse to `points` (px) by normalised direct least squares (see the module docs).
///
/// Errors: [`Error::TooFewPoints`] below 6 points, [`Error::NonFinite`] for a NaN/∞
/// coordinate, [`Error::Degenerate`] for collinear or coincident points or when the best conic
/// is not a real ellipse.
///
/// ```
/// use homog_core::{robot::{fit_ellipse, Ellipse}, Point2};
/// let truth = Ellipse::from_parameters(Point2::new(320.0, 240.0), [120.0, 70.0], 0.4).unwrap();
/// let pts: Vec<Point2> = (0..40).map(|k| truth.point_at(k as f64 * 0.157)).collect();
/// let e = fit_ellipse(&pts).unwrap();
/// assert!((e.center - truth.center).norm() < 1e-9 && (e.axes[1] - 70.0).abs() < 1e-9);
/// assert!(e.residual < 1e-9);
/// ```
pub fn fit_ellipse(points: &[Point2]) -> Result<Ellipse> {
    if points.len() < MIN_ELLIPSE_POINTS {
        return Err(Error::TooFewPoints {
            needed: MIN_ELLIPSE_POINTS,
            got: points.len(),
        });
    }
    check_finite_points(points, "points")?;
    let n = points.len() as f64;
    let mu = points
        .iter()
        .fold(Vector2::zeros(), |acc, p| acc + p.coords)
        / n;
    let mean_dist = points.iter().map(|p| (p.coords - mu).norm()).sum::<f64>() / n;
    if !(mean_dist > 0.0) {
        return Err(Error::degenerate("all ellipse points coincide"));
    }
    let s = std::f64::consts::SQRT_2 / mean_dist;
    let mut s1 = Matrix3::<f64>::zeros();
    let mut s2 = Matrix3::<f64>::zeros();
    let mut s3 = Matrix3::<f64>::zeros();
    for p in points {
        let x = s * (p.x - mu.x);
        let y = s * (p.y - mu.y);
        let d1 = Vector3::new(x * x, x * y, y * y);
        let d2 = Vector3::new(x, y, 1.0);
        s1 += d1 * d1.transpose();
        s2 += d1 * d2.transpose();
        s3 += d2 * d2.transpose();
    }
    // S3 is the scatter of (x, y, 1): singular (to rounding) exactly when the points are
    // collinear. Its scale is ~N after normalisation.
    let s3_eig = SymmetricEigen::new(s3);
    let s3_min = s3_eig.eigenvalues.min();
    if !(s3_min > 1e-10 * n) {
        return Err(Error::degenerate(
            "the ellipse points are collinear (their scatter matrix is singular)",
        ));
    }
    let s3_inv = s3
        .try_inverse()
        .ok_or_else(|| Error::degenerate("the ellipse points are collinear"))?;
    let t = -(s3_inv * s2.transpose());
    let m = s1 + s2 * t;
    let mp = Matrix3::from_rows(&[m.row(2) * 0.5, -m.row(1), m.row(0) * 0.5]);
    if !mp.iter().all(|v| v.is_finite()) {
        return Err(Error::degenerate(
            "the ellipse points' scatter is not finite (coordinates too large)",
        ));
    }
    // A bounded Schur iteration: nalgebra's `complex_eigenvalues` iterates without a limit and
    // never returns on some extreme (finite) matrices.
    let eigenvalues = nalgebra::linalg::Schur::try_new(mp, f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .ok_or_else(|| {
            Error::degenerate(
                "no ellipse fits the points (the eigenvalue iteration did not converge)",
            )
        })?
        .complex_eigenvalues();
    let mut best: Option<(f64, Vector3<f64>)> = None;
    for lambda in eigenvalues.iter() {
        if lambda.im.abs() > 1e-9 * (1.0 + lambda.re.abs()) {
            continue;
        }
        let v = null_vector(&(mp - Matrix3::identity() * lambda.re));
        let norm2 = v.norm_squared();
        if !(norm2 > 0.0) {
            continue;
        }
        let cond = (4.0 * v[0] * v[2] - v[1] * v[1]) / norm2;
        if cond > 0.0 && best.is_none_or(|(c, _)| cond > c) {
            best = Some((cond, v));
        }
    }
    let (_, a1) = best.ok_or_else(|| {
        Error::degenerate("no ellipse fits the points (no eigenvector satisfies 4ac − b² > 0)")
    })?;
    let a2 = t * a1;
    let cn = Matrix3::new(
        a1[0],
        a1[1] / 2.0,
        a2[0] / 2.0,
        a1[1] / 2.0,
        a1[2],
        a2[1] / 2.0,
        a2[0] / 2.0,
        a2[1] / 2.0,
        a2[2],
    );
    let tn = Matrix3::new(s, 0.0, -s * mu.x, 0.0, s, -s * mu.y, 0.0, 0.0, 1.0);
    let c = tn.transpose() * cn * tn;
    let mut e = Ellipse::from_conic(&c)?;
    let ss = points
        .iter()
        .map(|p| sampson(&e.conic, *p).powi(2))
        .sum::<f64>();
    e.residual = (ss / n).sqrt();
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tv6(noise: bool) -> Vec<Point2> {
        let (s25, c25) = 25f64.to_radians().sin_cos();
        (0..40)
            .map(|k| {
                let t = 2.0 * std::f64::consts::PI * f64::from(k) / 40.0;
                let kf = f64::from(k);
                let (nu, nv) = if noise {
                    (0.3 * (5.0 * kf).cos(), 0.3 * (3.0 * kf).sin())
                } else {
                    (0.0, 0.0)
                };
                Point2::new(
                    320.0 + 120.0 * t.cos() * c25 - 70.0 * t.sin() * s25 + nu,
                    240.0 + 120.0 * t.cos() * s25 + 70.0 * t.sin() * c25 + nv,
                )
            })
            .collect()
    }

    #[test]
    fn tv6_noisy_points() {
        let pts = tv6(true);
        assert!((pts[0] - Point2::new(429.056934444, 290.714191409)).norm() < 1e-8);
        let e = fit_ellipse(&pts).unwrap();
        assert!((e.center - Point2::new(320.010287161, 240.004627006)).norm() < 1e-8);
        assert!((e.axes[0] - 120.015309043).abs() < 1e-8);
        assert!((e.axes[1] - 69.998359209).abs() < 1e-8);
        assert!((e.angle.to_degrees() - 24.998572905).abs() < 1e-8);
        assert!((e.conic.norm() - 1.0).abs() < 1e-12);
        assert!(e.residual > 0.05 && e.residual < 0.5, "{}", e.residual);
    }

    #[test]
    fn tv6_exact_points() {
        let e = fit_ellipse(&tv6(false)).unwrap();
        assert!((e.center - Point2::new(320.0, 240.0)).norm() < 1e-9);
        assert!((e.axes[0] - 120.0).abs() < 1e-9 && (e.axes[1] - 70.0).abs() < 1e-9);
        assert!((e.angle.to_degrees() - 25.0).abs() < 1e-9);
        assert!(e.residual < 1e-9);
    }

    #[test]
    fn failures_are_typed() {
        let pts = tv6(false);
        assert!(matches!(
            fit_ellipse(&pts[..5]),
            Err(Error::TooFewPoints { needed: 6, got: 5 })
        ));
        let line: Vec<Point2> = (0..20)
            .map(|i| Point2::new(f64::from(i), 2.0 * f64::from(i) + 1.0))
            .collect();
        assert!(matches!(fit_ellipse(&line), Err(Error::Degenerate { .. })));
        let same = vec![Point2::new(3.0, 4.0); 10];
        assert!(matches!(fit_ellipse(&same), Err(Error::Degenerate { .. })));
        let mut bad = pts.clone();
        bad[3].x = f64::NAN;
        assert!(matches!(
            fit_ellipse(&bad),
            Err(Error::NonFinite { index: 3, .. })
        ));
        // Points of a hyperbola: the constrained fit still returns an ellipse (that is its
        // design), but a poor one, and its residual says so.
        let hyp: Vec<Point2> = (0..20)
            .map(|i| {
                let t = f64::from(i) * 0.2 - 2.0;
                let sgn = if i % 2 == 0 { 1.0 } else { -1.0 };
                Point2::new(sgn * t.cosh(), t.sinh())
            })
            .collect();
        assert!(fit_ellipse(&hyp).unwrap().residual > 0.1);
    }

    #[test]
    fn parameters_round_trip() {
        let e = Ellipse::from_parameters(Point2::new(-3.0, 7.0), [40.0, 25.0], 2.5).unwrap();
        assert!((e.angle - 2.5).abs() < 1e-12);
        for k in 0..12 {
            let p = e.point_at(f64::from(k) * 0.5);
            assert!(e.sampson_distance(p).abs() < 1e-9);
        }
        let back = Ellipse::from_conic(&(e.conic * -3.0)).unwrap();
        assert!((back.conic - e.conic).norm() < 1e-12);
    }
}
