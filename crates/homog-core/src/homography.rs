//! The [`Homography`] type: a 3×3 matrix with the `x_dst ~ H · x_src` convention.
#![deny(clippy::indexing_slicing)] // user matrices arrive here (from_rows …)

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::types::Point2;

/// Relative size below which `h33` is treated as zero when normalising: H is scaled to
/// `h33 = 1` when `|h33| ≥ H33_RELATIVE_TOLERANCE · ‖H‖_F`, else to unit Frobenius norm.
pub const H33_RELATIVE_TOLERANCE: f64 = 1e-8;

/// How a [`Homography`]'s scale was fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Normalization {
    /// Scaled so that `h33 = 1` (the usual case).
    H33,
    /// `|h33|` was below `1e-8·‖H‖_F`, so H was scaled to unit Frobenius norm instead.
    UnitNorm,
    /// Left at the scale the producer gave it (e.g. the seed's Gauss–Jordan form).
    Unnormalized,
}

impl Normalization {
    /// The short name used in JSON output and Python: `"h33"`, `"unit"` or `"none"`.
    ///
    /// ```
    /// assert_eq!(homog_core::Normalization::H33.as_str(), "h33");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            Normalization::H33 => "h33",
            Normalization::UnitNorm => "unit",
            Normalization::Unnormalized => "none",
        }
    }
}

/// A planar homography, `x_dst ~ H · x_src`, row-major 3×3, `f64`.
///
/// Constructed through [`Homography::from_matrix`] (which applies the `h33 = 1` / unit-norm rule
/// of the crate docs) or returned by the estimators. The matrix is always finite and non-singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography {
    m: Matrix3<f64>,
    normalization: Normalization,
}

impl Homography {
    /// The identity map.
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// assert_eq!(Homography::identity().map(Point2::new(3.0, 4.0)), Point2::new(3.0, 4.0));
    /// ```
    pub fn identity() -> Self {
        Homography {
            m: Matrix3::identity(),
            normalization: Normalization::H33,
        }
    }

    /// Build from a matrix and normalise it: `h33 = 1` when `|h33| ≥ 1e-8·‖H‖_F`, else unit
    /// Frobenius norm. Errors on non-finite entries or a singular matrix.
    ///
    /// ```
    /// use homog_core::{Homography, Normalization};
    /// use nalgebra::Matrix3;
    /// let h = Homography::from_matrix(Matrix3::new(2.0, 0.0, 4.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0)).unwrap();
    /// assert_eq!(h.matrix()[(0, 2)], 2.0);
    /// assert_eq!(h.normalization(), Normalization::H33);
    /// assert!(Homography::from_matrix(Matrix3::zeros()).is_err());
    /// ```
    pub fn from_matrix(m: Matrix3<f64>) -> Result<Self> {
        let (m, normalization) = normalize_matrix(&m)?;
        Ok(Homography { m, normalization })
    }

    /// Build from a matrix without rescaling it (still checked for finiteness and singularity).
    ///
    /// ```
    /// use homog_core::{Homography, Normalization};
    /// use nalgebra::Matrix3;
    /// let h = Homography::from_matrix_unnormalized(Matrix3::identity() * 3.0).unwrap();
    /// assert_eq!(h.normalization(), Normalization::Unnormalized);
    /// ```
    pub fn from_matrix_unnormalized(m: Matrix3<f64>) -> Result<Self> {
        check_matrix(&m)?;
        Ok(Homography {
            m,
            normalization: Normalization::Unnormalized,
        })
    }

    /// Build from three rows and normalise (see [`Homography::from_matrix`]).
    ///
    /// ```
    /// use homog_core::Homography;
    /// let h = Homography::from_rows([[1.0, 0.0, 5.0], [0.0, 1.0, -2.0], [0.0, 0.0, 1.0]]).unwrap();
    /// assert_eq!(h.to_rows()[0][2], 5.0);
    /// ```
    pub fn from_rows(rows: [[f64; 3]; 3]) -> Result<Self> {
        Self::from_matrix(Matrix3::from_row_slice(rows.as_flattened()))
    }

    /// The matrix.
    ///
    /// ```
    /// assert_eq!(homog_core::Homography::identity().matrix()[(2, 2)], 1.0);
    /// ```
    pub fn matrix(&self) -> &Matrix3<f64> {
        &self.m
    }

    /// The matrix as three rows (row-major).
    ///
    /// ```
    /// assert_eq!(homog_core::Homography::identity().to_rows()[1], [0.0, 1.0, 0.0]);
    /// let rows = [[2.0, 0.5, 7.0], [0.1, 3.0, -4.0], [1e-3, 2e-3, 1.0]];
    /// assert_eq!(homog_core::Homography::from_rows(rows).unwrap().to_rows(), rows);
    /// ```
    pub fn to_rows(&self) -> [[f64; 3]; 3] {
        // nalgebra converts a matrix to its columns: those of the transpose are the rows
        self.m.transpose().into()
    }

    /// The matrix row-major as 9 numbers.
    ///
    /// ```
    /// assert_eq!(homog_core::Homography::identity().to_row_major()[4], 1.0);
    /// let h = homog_core::Homography::from_rows([[2.0, 0.5, 7.0], [0.1, 3.0, -4.0], [1e-3, 2e-3, 1.0]]);
    /// assert_eq!(h.unwrap().to_row_major(), [2.0, 0.5, 7.0, 0.1, 3.0, -4.0, 1e-3, 2e-3, 1.0]);
    /// ```
    pub fn to_row_major(&self) -> [f64; 9] {
        let mut out = [0.0; 9];
        // nalgebra iterates column-major: the transpose's columns are the rows
        for (o, v) in out.iter_mut().zip(self.m.transpose().iter()) {
            *o = *v;
        }
        out
    }

    /// Which scale convention the matrix carries.
    ///
    /// ```
    /// use homog_core::{Homography, Normalization};
    /// assert_eq!(Homography::identity().normalization(), Normalization::H33);
    /// ```
    pub fn normalization(&self) -> Normalization {
        self.normalization
    }

    /// Re-scale with a chosen convention: `H33` (falling back to unit norm when `h33 ≈ 0`),
    /// `UnitNorm`, or `Unnormalized` (unchanged).
    ///
    /// ```
    /// use homog_core::{Homography, Normalization};
    /// let h = Homography::identity().normalized(Normalization::UnitNorm);
    /// assert!((h.matrix().norm() - 1.0).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn normalized(&self, how: Normalization) -> Self {
        match how {
            Normalization::Unnormalized => *self,
            Normalization::H33 => {
                let (m, normalization) =
                    normalize_matrix(&self.m).unwrap_or((self.m, self.normalization));
                Homography { m, normalization }
            }
            Normalization::UnitNorm => Homography {
                m: unit_norm(&self.m),
                normalization: Normalization::UnitNorm,
            },
        }
    }

    /// Map a point. A point on the vanishing line maps to non-finite coordinates; use
    /// [`Homography::try_map`] to detect it.
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let h = Homography::from_rows([[2.0, 0.0, 1.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
    /// assert_eq!(h.map(Point2::new(1.0, 1.0)), Point2::new(3.0, 2.0));
    /// ```
    pub fn map(&self, p: Point2) -> Point2 {
        let q = self.m * Vector3::new(p.x, p.y, 1.0);
        Point2::new(q.x / q.z, q.y / q.z)
    }

    /// Map a point, or `None` when it lies on (or numerically at) the vanishing line.
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let h = Homography::from_rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]).unwrap();
    /// assert!(h.try_map(Point2::new(-1.0, 0.0)).is_none());
    /// assert!(h.try_map(Point2::new(1.0, 0.0)).is_some());
    /// ```
    pub fn try_map(&self, p: Point2) -> Option<Point2> {
        let m = &self.m;
        let w = m[(2, 0)] * p.x + m[(2, 1)] * p.y + m[(2, 2)];
        let scale = (m[(2, 0)] * p.x).abs() + (m[(2, 1)] * p.y).abs() + m[(2, 2)].abs();
        if !(w.abs() > 1e-14 * scale) {
            return None;
        }
        let q = Point2::new(
            (m[(0, 0)] * p.x + m[(0, 1)] * p.y + m[(0, 2)]) / w,
            (m[(1, 0)] * p.x + m[(1, 1)] * p.y + m[(1, 2)]) / w,
        );
        (q.x.is_finite() && q.y.is_finite()).then_some(q)
    }

    /// Map many points; errors with [`Error::AtInfinity`] naming the first point that maps to
    /// infinity, or [`Error::NonFinite`] for a non-finite input.
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let out = Homography::identity().map_points(&[Point2::new(1.0, 2.0)]).unwrap();
    /// assert_eq!(out[0], Point2::new(1.0, 2.0));
    /// ```
    pub fn map_points(&self, pts: &[Point2]) -> Result<Vec<Point2>> {
        crate::types::check_finite_points(pts, "points")?;
        // sized once (collecting into a Result grows the Vec by reallocation: a third of the
        // time of `project` from Python went there)
        let mut out = Vec::with_capacity(pts.len());
        for (index, p) in pts.iter().enumerate() {
            out.push(self.try_map(*p).ok_or(Error::AtInfinity { index })?);
        }
        Ok(out)
    }

    /// The inverse map (normalised by the same rule), or `None` when numerically singular.
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let h = Homography::from_rows([[2.0, 0.1, 5.0], [0.0, 1.5, -3.0], [1e-3, 0.0, 1.0]]).unwrap();
    /// let p = Point2::new(10.0, 20.0);
    /// let back = h.inverse().unwrap().map(h.map(p));
    /// assert!((back - p).norm() < 1e-9);
    /// ```
    pub fn inverse(&self) -> Option<Homography> {
        // LU with partial pivoting, not the cofactor formula: with far-off coordinates (e.g.
        // UTM metres, offsets 10⁶ times the data's extent) the cofactors' 2×2 differences
        // cancel to a few digits, while LU keeps the inverse map at round-off of the data.
        let inv = self.m.lu().try_inverse()?;
        if !inv.iter().all(|v| v.is_finite()) || !(inv.amax() > 0.0) {
            return None;
        }
        // The inverse of an accepted map is a map: no second singularity test. Judged on the
        // inverse's own entries it would measure the round-off of the inversion, and a map
        // between two far-off frames (offsets of 10⁷ at a scale of 10⁻³) passes it while its
        // inverse does not.
        let (inv, n) = scaled_for_norm(&inv);
        Some(match self.normalization {
            Normalization::UnitNorm => Homography {
                m: unit_norm(&inv),
                normalization: Normalization::UnitNorm,
            },
            _ if inv.m33.abs() >= H33_RELATIVE_TOLERANCE * n => Homography {
                m: inv / inv.m33,
                normalization: Normalization::H33,
            },
            _ => Homography {
                m: unit_norm(&inv),
                normalization: Normalization::UnitNorm,
            },
        })
    }

    /// Composition `self ∘ first`: the map that applies `first`, then `self` (matrix
    /// `self · first`).
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let a = Homography::from_rows([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
    /// let b = Homography::from_rows([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
    /// // scale by 2, then shift by 1
    /// assert_eq!(a.compose(&b).map(Point2::new(1.0, 1.0)), Point2::new(3.0, 2.0));
    /// ```
    #[must_use]
    pub fn compose(&self, first: &Homography) -> Homography {
        let mut m = self.m * first.m;
        if !m.iter().all(|v| v.is_finite()) {
            // two valid maps at huge scales: the product overflowed; the map is scale-free, so
            // multiply the factors scaled to their largest entry 1
            m = (self.m / self.m.amax()) * (first.m / first.m.amax());
        }
        self_normalized(m, Normalization::H33).unwrap_or(Homography {
            m,
            normalization: Normalization::Unnormalized,
        })
    }

    /// Forward transfer error `‖H·src − dst‖` in destination units (∞ at the vanishing line).
    ///
    /// ```
    /// use homog_core::{Homography, Point2};
    /// let e = Homography::identity().transfer_error(Point2::new(0.0, 0.0), Point2::new(3.0, 4.0));
    /// assert_eq!(e, 5.0);
    /// ```
    pub fn transfer_error(&self, src: Point2, dst: Point2) -> f64 {
        self.try_map(src)
            .map_or(f64::INFINITY, |q| (q - dst).norm())
    }
}

fn self_normalized(m: Matrix3<f64>, how: Normalization) -> Option<Homography> {
    match how {
        Normalization::UnitNorm => {
            check_matrix(&m).ok()?;
            Some(Homography {
                m: unit_norm(&m),
                normalization: Normalization::UnitNorm,
            })
        }
        _ => Homography::from_matrix(m).ok(),
    }
}

/// `(m, ‖m‖_F)`, with `m` first scaled to its largest entry 1 when its norm would over- or
/// underflow (a valid map given at a huge or tiny scale, entries of 1e300): a homography is
/// scale-free. Matrices of ordinary scale are returned as they are, bit for bit.
fn scaled_for_norm(m: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let n = m.norm();
    if n.is_finite() && n >= 1e-150 {
        (*m, n)
    } else {
        let s = m / m.amax();
        let n = s.norm();
        (s, n)
    }
}

fn unit_norm(m: &Matrix3<f64>) -> Matrix3<f64> {
    let (m, n) = scaled_for_norm(m);
    // Fix the sign: h33 ≥ 0, or (when h33 ≈ 0) the largest-magnitude entry positive.
    let h33 = m.m33;
    let pivot = if h33.abs() >= H33_RELATIVE_TOLERANCE * n {
        h33
    } else {
        m.iter()
            .copied()
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a })
    };
    if pivot < 0.0 {
        -m / n
    } else {
        m / n
    }
}

/// [`relative_determinant`] at or below which a matrix counts as singular: `4·ε` (ε = 2⁻⁵²),
/// the size of the round-off in evaluating the determinant of a matrix whose exact determinant
/// is 0 (its six terms are each rounded once or twice; stored rank-2 matrices measure ≤ 1.5·ε).
/// A valid map passes far above it: pixels → UTM metres at 0.1 m/px with offsets of 5·10⁶ m
/// measures ≈ 3·10⁻⁷; a perspective map at 10⁻⁴ units/px with offsets of 10⁷ ≈ 7·10⁻¹⁵
/// (that extreme, an offset 10¹¹ times the scale, is the approach of the limit of the test).
pub const SINGULAR_RELATIVE_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// `|det H| / Σ|terms of det H|`: how far the six products of the determinant's expansion are
/// from cancelling, in `[0, 1]`. Unlike `det(H/‖H‖_F)` it does not depend on the units of
/// either image: scaling rows or columns of H (pixels ↔ metres, any `diag(s, s, 1)` on either
/// side) scales the determinant and every term alike, and a translation of the destination
/// (`H ← [I t; 0 1]·H`, e.g. a UTM offset) adds only terms that cancel in pairs when H is
/// affine. A value near round-off (`≈ 1e-16`) means a relative change of the entries of that
/// order makes H singular: the matrix is singular to working precision.
///
/// ```
/// use homog_core::relative_determinant;
/// use nalgebra::Matrix3;
/// // pixels → UTM metres: 0.1 m/px, offsets 5·10⁵ / 5·10⁶ m
/// let utm = Matrix3::new(0.1, 0.0, 5e5, 0.0, 0.1, 5e6, 0.0, 0.0, 1.0);
/// assert_eq!(relative_determinant(&utm), 1.0);
/// assert_eq!(relative_determinant(&Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0)), 0.0);
/// ```
pub fn relative_determinant(m: &Matrix3<f64>) -> f64 {
    let t = |a: (usize, usize), b: (usize, usize), c: (usize, usize)| m[a] * m[b] * m[c];
    let terms = [
        t((0, 0), (1, 1), (2, 2)),
        t((0, 1), (1, 2), (2, 0)),
        t((0, 2), (1, 0), (2, 1)),
        -t((0, 2), (1, 1), (2, 0)),
        -t((0, 0), (1, 2), (2, 1)),
        -t((0, 1), (1, 0), (2, 2)),
    ];
    let magnitude: f64 = terms.iter().map(|v| v.abs()).sum();
    if !(magnitude > 0.0) || !magnitude.is_finite() {
        return 0.0;
    }
    // the cofactor form (one rounding per 2×2 minor) for the value, the terms for the scale
    (m.determinant().abs() / magnitude).min(1.0)
}

/// Check finiteness and non-singularity of a candidate homography matrix: singular when
/// [`relative_determinant`] is at most [`SINGULAR_RELATIVE_TOLERANCE`], a test that does not
/// depend on the coordinates' units or offsets.
pub(crate) fn check_matrix(m: &Matrix3<f64>) -> Result<()> {
    if let Some(i) = m.iter().position(|v| !v.is_finite()) {
        // nalgebra iterates column-major; report the row-major index.
        let (r, c) = (i % 3, i / 3);
        return Err(Error::NonFinite {
            what: "H",
            index: r * 3 + c,
        });
    }
    let a = m.amax();
    if !(a > 0.0) {
        return Err(Error::degenerate("the homography matrix is zero"));
    }
    // scaled first (by the largest entry, whose norm cannot overflow), so that the products of
    // the terms cannot overflow or underflow
    let s = m / a;
    let rel = relative_determinant(&(s / s.norm()));
    if rel <= SINGULAR_RELATIVE_TOLERANCE {
        return Err(Error::degenerate(format!(
            "the homography matrix is singular (|det| / Σ|terms of det| = {rel:.3e})"
        )));
    }
    Ok(())
}

/// Apply the normalisation rule to a raw matrix: `h33 = 1` when `|h33| ≥ 1e-8·‖H‖_F`, else
/// unit Frobenius norm (see [`H33_RELATIVE_TOLERANCE`]).
pub(crate) fn normalize_matrix(m: &Matrix3<f64>) -> Result<(Matrix3<f64>, Normalization)> {
    check_matrix(m)?;
    let (m, n) = scaled_for_norm(m);
    let h33 = m.m33;
    if h33.abs() >= H33_RELATIVE_TOLERANCE * n {
        Ok((m / h33, Normalization::H33))
    } else {
        Ok((unit_norm(&m), Normalization::UnitNorm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_of_a_map_between_far_off_frames_exists_and_maps_back() {
        // x_dst = (1e7, 2e7) + P · (x_src − (7e6, 1.3e7)) / 1e-3: both frames far from the
        // origin, the source in units 1000× finer than the destination's
        let t = |a: f64, b: f64, s: f64| Matrix3::new(s, 0.0, a, 0.0, s, b, 0.0, 0.0, 1.0);
        let p = Matrix3::new(1.1, 0.05, 3.0, -0.02, 0.95, -4.0, 2e-4, -1e-4, 1.0);
        let src_frame = t(7e6, 1.3e7, 1e-3);
        let m = t(1e7, 2e7, 1.0) * p * src_frame.try_inverse().unwrap();
        let h = Homography::from_matrix(m).unwrap();
        let inv = h.inverse().expect("the inverse of an accepted map");
        for (u, v) in [(0.0, 0.0), (640.0, 360.0), (1280.0, 0.0), (0.0, 720.0)] {
            let x = src_frame * nalgebra::Vector3::new(u, v, 1.0);
            let q = Point2::new(x.x, x.y);
            let back = inv.map(h.map(q));
            // the raw matrix at these offsets resolves the map to a few 1e-13 of the
            // coordinates' magnitude (its entries cancel to that), not to their ulp
            assert!(
                (back - q).norm() < 1e-12 * q.coords.norm(),
                "{q:?} -> {back:?}"
            );
        }
    }

    #[test]
    fn tiny_h33_falls_back_to_unit_norm() {
        let m = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1e-12);
        let h = Homography::from_matrix(m).unwrap();
        assert_eq!(h.normalization(), Normalization::UnitNorm);
        assert!((h.matrix().norm() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn non_finite_matrix_is_rejected() {
        let mut m = Matrix3::identity();
        m[(1, 2)] = f64::NAN;
        assert_eq!(
            Homography::from_matrix(m),
            Err(Error::NonFinite {
                what: "H",
                index: 5
            })
        );
    }
}
