//! Seed 000's explicit 12-unknown linear system (Starosky 2003, Fig. 16), solved by
//! Gauss–Jordan elimination with partial pivoting (the thesis' Quadro 4).
//!
//! Unknowns `h11 … h33, s1, s2, s3`. For the first three points `H·p_i − s_i·q_i = 0` (three rows
//! each); for the fourth the scale is fixed, `H·p_4 = q_4`. The solution keeps the seed's own
//! scale (the one that makes `s4 = 1`), so `h33` is generally not 1.

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::solvers::minimal::{check_sample, SampleRejection};
use crate::types::{validate_correspondences, Point2};

/// Relative pivot tolerance: a pivot below `PIVOT_TOLERANCE · max|A|` means a singular system.
pub const PIVOT_TOLERANCE: f64 = 1e-12;

/// The seed-form solution: H at the seed's scale and the three scale factors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedSolution {
    /// H at the seed's scale (`H·p_4 = q_4` exactly, homogeneous coordinate 1).
    pub h: Matrix3<f64>,
    /// The scale factors `s1, s2, s3` of the first three points.
    pub scales: [f64; 3],
}

impl SeedSolution {
    /// H normalised by the crate's rule (`h33 = 1`, or unit norm).
    ///
    /// ```
    /// use homog_core::{homography_gauss_jordan, Point2};
    /// let s = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0)];
    /// let d = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 2.0), Point2::new(0.0, 2.0)];
    /// let h = homography_gauss_jordan(&s, &d).unwrap().homography().unwrap();
    /// assert!((h.matrix()[(0, 0)] - 2.0).abs() < 1e-12);
    /// ```
    pub fn homography(&self) -> Result<Homography> {
        Homography::from_matrix(self.h)
    }
}

/// Solve the seed's 12×12 system for exactly four correspondences.
///
/// Returns H at the seed's scale and `s1, s2, s3`. Errors: [`Error::TooFewPoints`] /
/// [`Error::InvalidOption`] for a count other than 4, [`Error::NonFinite`], and
/// [`Error::Degenerate`] when three points are collinear or a pivot vanishes.
///
/// ```
/// use homog_core::{homography_gauss_jordan, Point2};
/// // Seed 000, Fig. 27 (pitch metres → image pixels)
/// let pitch = [Point2::new(93.5, 21.0), Point2::new(93.5, 57.66), Point2::new(104.5, 28.34), Point2::new(110.0, 75.0)];
/// let image = [Point2::new(-119.0, -90.0), Point2::new(-147.0, 32.0), Point2::new(63.0, -40.0), Point2::new(34.5, 54.0)];
/// let sol = homography_gauss_jordan(&pitch, &image).unwrap();
/// assert!((sol.h[(0, 0)] - 9.349207674238633).abs() < 1e-8);
/// assert!((sol.scales[0] - 0.44800559525716377).abs() < 1e-10);
/// ```
pub fn homography_gauss_jordan(src: &[Point2], dst: &[Point2]) -> Result<SeedSolution> {
    solve_seed_form(src, dst).map_err(|e| crate::well_posed::explain_degenerate(src, dst, 4, e))
}

fn solve_seed_form(src: &[Point2], dst: &[Point2]) -> Result<SeedSolution> {
    validate_correspondences(src, dst, 4)?;
    if src.len() != 4 {
        return Err(Error::InvalidOption {
            name: "src",
            reason: format!(
                "the Gauss–Jordan form takes exactly 4 correspondences, got {}",
                src.len()
            ),
        });
    }
    let s: [[f64; 2]; 4] = std::array::from_fn(|i| [src[i].x, src[i].y]);
    let d: [[f64; 2]; 4] = std::array::from_fn(|i| [dst[i].x, dst[i].y]);
    match check_sample(&s, &d) {
        Ok(()) | Err(SampleRejection::Orientation) => {}
        Err(r) => return Err(Error::degenerate(r.describe())),
    }

    // Augmented system [A | b], 12 × 13.
    let mut a = [[0.0f64; 13]; 12];
    for i in 0..4 {
        let (x, y) = (s[i][0], s[i][1]);
        let q = [d[i][0], d[i][1], 1.0];
        for k in 0..3 {
            let row = &mut a[3 * i + k];
            row[3 * k] = x;
            row[3 * k + 1] = y;
            row[3 * k + 2] = 1.0;
            if i < 3 {
                row[9 + i] = -q[k];
            } else {
                row[12] = q[k];
            }
        }
    }
    let amax = a
        .iter()
        .flat_map(|r| r[..12].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..12 {
        let piv = (col..12)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if !(a[piv][col].abs() > PIVOT_TOLERANCE * amax) {
            return Err(Error::degenerate(format!(
                "the 12-unknown system is singular (pivot {col} = {:.3e})",
                a[piv][col]
            )));
        }
        a.swap(col, piv);
        let inv = 1.0 / a[col][col];
        for v in &mut a[col][col..] {
            *v *= inv;
        }
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r == col {
                continue;
            }
            let f = row[col];
            if f != 0.0 {
                for c in col..13 {
                    row[c] -= f * pivot_row[c];
                }
            }
        }
    }
    let x: [f64; 12] = std::array::from_fn(|i| a[i][12]);
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical {
            stage: "Gauss–Jordan back-substitution",
        });
    }
    let h = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    crate::homography::check_matrix(&h)?;
    Ok(SeedSolution {
        h,
        scales: [x[9], x[10], x[11]],
    })
}
