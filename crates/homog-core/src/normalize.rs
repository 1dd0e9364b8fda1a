//! Hartley normalisation: the similarity that moves a point set's centroid to the origin and
//! scales its mean distance from it to √2 (Hartley, "In defense of the eight-point algorithm",
//! 1997; Hartley & Zisserman §4.4.4).
#![deny(clippy::indexing_slicing)] // sees every user point set

use nalgebra::Matrix3;

use crate::types::Point2;

/// An isotropic similarity `p ↦ s·(p − c)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Scale `s`.
    pub scale: f64,
    /// Centre `c` (the weighted centroid of the set it was made from).
    pub centre: Point2,
}

impl Similarity {
    /// Hartley normalisation of a (optionally weighted) point set; `None` when all points
    /// coincide (zero spread), the weights sum to zero or there is not one weight per point.
    ///
    /// ```
    /// use homog_core::{Similarity, Point2};
    /// let pts = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(0.0, 2.0), Point2::new(2.0, 2.0)];
    /// let t = Similarity::hartley(&pts, None).unwrap();
    /// let mean: f64 = pts.iter().map(|p| t.apply(*p).coords.norm()).sum::<f64>() / 4.0;
    /// assert!((mean - 2f64.sqrt()).abs() < 1e-12);
    /// assert!(Similarity::hartley(&[Point2::new(1.0, 1.0); 4], None).is_none());
    /// ```
    pub fn hartley(pts: &[Point2], weights: Option<&[f64]>) -> Option<Similarity> {
        if weights.is_some_and(|w| w.len() != pts.len()) {
            return None;
        }
        let weight = |i: usize| weights.map_or(1.0, |w| w.get(i).copied().unwrap_or(0.0));
        let (mut sw, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for (i, p) in pts.iter().enumerate() {
            let w = weight(i);
            sw += w;
            cx += w * p.x;
            cy += w * p.y;
        }
        if !(sw > 0.0) {
            return None;
        }
        let c = Point2::new(cx / sw, cy / sw);
        let mut md = 0.0;
        for (i, p) in pts.iter().enumerate() {
            let w = weight(i);
            md += w * (p - c).norm();
        }
        md /= sw;
        let span = c.x.abs().max(c.y.abs()).max(1.0);
        if !(md > 1e-12 * span) || !md.is_finite() {
            return None;
        }
        Some(Similarity {
            scale: std::f64::consts::SQRT_2 / md,
            centre: c,
        })
    }

    /// The similarity that moves `n` points' centroid `c` to the origin and scales their
    /// **RMS** distance from it to √2 — the variant of Hartley's normalisation that needs no
    /// square root per point — plus the flatness `λmin / λmax` of their 2×2 scatter (0 for
    /// exactly collinear points), from the centred second moments `[Σdx², Σdx·dy, Σdy²]`,
    /// which the robust estimator accumulates while it copies the data. `None` when the points
    /// coincide (RMS distance ≤ 1e-12 of the centroid's magnitude) or a moment is not finite.
    pub(crate) fn rms_with_flatness(
        n: usize,
        c: [f64; 2],
        m: [f64; 3],
    ) -> Option<(Similarity, f64)> {
        let (cx, cy) = (c[0], c[1]);
        let [sxx, sxy, syy] = m;
        let tr = sxx + syy;
        let rms = (tr / n as f64).sqrt();
        let span = cx.abs().max(cy.abs()).max(1.0);
        if !(rms > 1e-12 * span) || !rms.is_finite() || !sxy.is_finite() {
            return None;
        }
        let det = sxx * syy - sxy * sxy;
        let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
        let (lmax, lmin) = (0.5 * tr + disc, (0.5 * tr - disc).max(0.0));
        // λmin from the determinant is more accurate when it is tiny
        let lmin = lmin.min((det / lmax).max(0.0));
        Some((
            Similarity {
                scale: std::f64::consts::SQRT_2 / rms,
                centre: Point2::new(cx, cy),
            },
            lmin / lmax,
        ))
    }

    /// Apply to a point.
    ///
    /// ```
    /// use homog_core::{Similarity, Point2};
    /// let t = Similarity { scale: 2.0, centre: Point2::new(1.0, 1.0) };
    /// assert_eq!(t.apply(Point2::new(2.0, 3.0)), Point2::new(2.0, 4.0));
    /// ```
    pub fn apply(&self, p: Point2) -> Point2 {
        Point2::new(
            self.scale * (p.x - self.centre.x),
            self.scale * (p.y - self.centre.y),
        )
    }

    /// The 3×3 matrix `T` of the similarity.
    ///
    /// ```
    /// use homog_core::{Similarity, Point2};
    /// let t = Similarity { scale: 2.0, centre: Point2::new(1.0, 0.0) };
    /// assert_eq!(t.matrix()[(0, 2)], -2.0);
    /// ```
    pub fn matrix(&self) -> Matrix3<f64> {
        let s = self.scale;
        Matrix3::new(
            s,
            0.0,
            -s * self.centre.x,
            0.0,
            s,
            -s * self.centre.y,
            0.0,
            0.0,
            1.0,
        )
    }

    /// The 3×3 matrix `T⁻¹`.
    ///
    /// ```
    /// use homog_core::{Similarity, Point2};
    /// let t = Similarity { scale: 2.0, centre: Point2::new(1.0, 3.0) };
    /// assert!((t.matrix() * t.inverse_matrix() - nalgebra::Matrix3::identity()).norm() < 1e-15);
    /// ```
    pub fn inverse_matrix(&self) -> Matrix3<f64> {
        let r = 1.0 / self.scale;
        Matrix3::new(r, 0.0, self.centre.x, 0.0, r, self.centre.y, 0.0, 0.0, 1.0)
    }
}
