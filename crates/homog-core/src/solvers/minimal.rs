//! The fast minimal solver: H from exactly four correspondences in closed form.
//!
//! With `A = [p0 p1 p2]` (homogeneous source points as columns) and `λ'_i` the determinant of
//! `A` with column `i` replaced by `p3` (Cramer), the source basis map is `A·diag(λ)`; likewise
//! `B, μ'` in the destination. Then
//! `H ∝ B · diag(μ'0 λ'1 λ'2, μ'1 λ'0 λ'2, μ'2 λ'0 λ'1) · adj(A)` — no division, no pivoting.
//! The same eight triplet determinants give both sample checks for free:
//! * **collinearity** — a triplet whose determinant is below
//!   [`COLLINEAR_TOLERANCE`]` · (bounding-box diagonal)²` in either image means no model;
//! * **orientation** (Chum, Werner, Matas 2004, "Enhancing RANSAC by generalized model
//!   optimization"; the oriented constraint) — `sign(λ'_i μ'_i)` must equal
//!   `sign(det A · det B)` for all three `i`: all four triplets keep their orientation (a proper
//!   map) or all flip it (a mirrored map, which is valid). Otherwise the map folds the plane
//!   through the line at infinity, and no real camera produces it.

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::normalize::Similarity;
use crate::types::{validate_correspondences, Point2};

/// Collinearity tolerance: a triplet is collinear when `|det| ≤ COLLINEAR_TOLERANCE · diag²`
/// (`det` is twice the triangle's signed area, `diag` the sample's bounding-box diagonal).
pub const COLLINEAR_TOLERANCE: f64 = 1e-4;

/// Why a minimal sample yields no model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleRejection {
    /// Three of the four source points are (nearly) collinear.
    CollinearSource,
    /// Three of the four destination points are (nearly) collinear.
    CollinearDestination,
    /// The triplet orientations disagree: the map would fold the plane.
    Orientation,
}

impl SampleRejection {
    /// A sentence naming the problem.
    ///
    /// ```
    /// use homog_core::SampleRejection;
    /// assert!(SampleRejection::Orientation.describe().contains("orientation"));
    /// ```
    pub fn describe(self) -> &'static str {
        match self {
            SampleRejection::CollinearSource => "three of the four source points are collinear",
            SampleRejection::CollinearDestination => {
                "three of the four destination points are collinear"
            }
            SampleRejection::Orientation => {
                "the point orientations disagree between the images (the map would fold the plane through the line at infinity)"
            }
        }
    }
}

#[inline(always)]
fn det3(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

#[inline(always)]
fn diag_sq(p: &[[f64; 2]; 4]) -> f64 {
    let (mut x0, mut x1, mut y0, mut y1) = (p[0][0], p[0][0], p[0][1], p[0][1]);
    for q in &p[1..] {
        x0 = x0.min(q[0]);
        x1 = x1.max(q[0]);
        y0 = y0.min(q[1]);
        y1 = y1.max(q[1]);
    }
    (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0)
}

/// The four triplet determinants `[det(p0,p1,p2), λ'0, λ'1, λ'2]`.
#[inline(always)]
fn triplets(p: &[[f64; 2]; 4]) -> [f64; 4] {
    [
        det3(p[0], p[1], p[2]),
        det3(p[3], p[1], p[2]),
        det3(p[0], p[3], p[2]),
        det3(p[0], p[1], p[3]),
    ]
}

#[inline(always)]
#[allow(clippy::needless_bitwise_bool)] // deliberate: branch-free, see below
fn checks(
    ls: &[f64; 4],
    ms: &[f64; 4],
    s: &[[f64; 2]; 4],
    d: &[[f64; 2]; 4],
) -> Result<(), SampleRejection> {
    let ts = COLLINEAR_TOLERANCE * diag_sq(s);
    let td = COLLINEAR_TOLERANCE * diag_sq(d);
    // Every test is evaluated and combined with `&` (no short circuit): one data-dependent
    // branch per sample instead of up to eleven, which the predictor cannot learn (most
    // samples of outlier-rich data fail one test or another). `!(x > t)` rejects NaN.
    let big = |v: &[f64; 4], t: f64| {
        (v[0].abs() > t) & (v[1].abs() > t) & (v[2].abs() > t) & (v[3].abs() > t)
    };
    let o = ls[0] * ms[0] > 0.0;
    let oriented =
        (o == (ls[1] * ms[1] > 0.0)) & (o == (ls[2] * ms[2] > 0.0)) & (o == (ls[3] * ms[3] > 0.0));
    if big(ls, ts) & big(ms, td) & oriented {
        return Ok(());
    }
    Err(if !big(ls, ts) {
        SampleRejection::CollinearSource
    } else if !big(ms, td) {
        SampleRejection::CollinearDestination
    } else {
        SampleRejection::Orientation
    })
}

/// Run only the sample checks.
#[inline]
pub(crate) fn check_sample(s: &[[f64; 2]; 4], d: &[[f64; 2]; 4]) -> Result<(), SampleRejection> {
    checks(&triplets(s), &triplets(d), s, d)
}

/// The raw minimal solver used inside the robust loop: H (row-major, arbitrary scale) or the
/// reason the sample gives no model. No allocation, no division.
///
/// ```
/// use homog_core::solve_4pt;
/// let s = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let d = [[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]];
/// let h = solve_4pt(&s, &d).unwrap();
/// // maps (1, 1) to (3, 3)
/// let w = h[6] + h[7] + h[8];
/// assert!(((h[0] + h[1] + h[2]) / w - 3.0).abs() < 1e-12);
/// assert!(solve_4pt(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]], &d).is_err());
/// ```
#[inline(always)]
pub fn solve_4pt(s: &[[f64; 2]; 4], d: &[[f64; 2]; 4]) -> Result<[f64; 9], SampleRejection> {
    let l = triplets(s);
    let m = triplets(d);
    checks(&l, &m, s, d)?;
    // diag(μ'0 λ'1 λ'2, μ'1 λ'0 λ'2, μ'2 λ'0 λ'1)
    let k = [m[1] * l[2] * l[3], m[2] * l[1] * l[3], m[3] * l[1] * l[2]];
    // rows of adj(A): a1×a2, a2×a0, a0×a1 with a_i = (x_i, y_i, 1)
    let cross = |a: [f64; 2], b: [f64; 2]| [a[1] - b[1], b[0] - a[0], a[0] * b[1] - b[0] * a[1]];
    let c = [cross(s[1], s[2]), cross(s[2], s[0]), cross(s[0], s[1])];
    let mut h = [0.0f64; 9];
    for i in 0..3 {
        let q = [d[i][0] * k[i], d[i][1] * k[i], k[i]];
        for r in 0..3 {
            for col in 0..3 {
                h[3 * r + col] += q[r] * c[i][col];
            }
        }
    }
    Ok(h)
}

/// H from exactly four correspondences (closed form), normalised to `h33 = 1` (or unit norm).
///
/// Errors with [`Error::Degenerate`] naming the problem when three points are collinear in
/// either image or the orientations disagree (a folding map), plus the usual input errors.
///
/// ```
/// use homog_core::{homography_4pt, Point2};
/// let s = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0)];
/// let d = [Point2::new(10.0, 10.0), Point2::new(30.0, 12.0), Point2::new(28.0, 35.0), Point2::new(9.0, 30.0)];
/// let h = homography_4pt(&s, &d).unwrap();
/// assert!((h.map(s[2]) - d[2]).norm() < 1e-9);
/// let line = [Point2::new(0.0, 0.0), Point2::new(1.0, 1.0), Point2::new(2.0, 2.0), Point2::new(0.0, 1.0)];
/// assert!(homography_4pt(&line, &d).is_err());
/// ```
pub fn homography_4pt(src: &[Point2], dst: &[Point2]) -> Result<Homography> {
    solve_exact_4(src, dst).map_err(|e| crate::well_posed::explain_degenerate(src, dst, 4, e))
}

fn solve_exact_4(src: &[Point2], dst: &[Point2]) -> Result<Homography> {
    validate_correspondences(src, dst, 4)?;
    if src.len() != 4 {
        return Err(Error::InvalidOption {
            name: "src",
            reason: format!(
                "the minimal solver takes exactly 4 correspondences, got {} (use homography_dlt)",
                src.len()
            ),
        });
    }
    // Solved on Hartley-normalised points (centroid at 0, RMS distance √2) and mapped back:
    // the closed form's cross products `x_a·y_b − x_b·y_a` lose every digit of the data's
    // extent to cancellation when the coordinates carry a large offset (e.g. UTM metres), and
    // the checks are invariant under the similarity anyway.
    let ts = Similarity::hartley(src, None)
        .ok_or_else(|| Error::degenerate("all source points coincide"))?;
    let td = Similarity::hartley(dst, None)
        .ok_or_else(|| Error::degenerate("all destination points coincide"))?;
    let s: [[f64; 2]; 4] = std::array::from_fn(|i| {
        let p = ts.apply(src[i]);
        [p.x, p.y]
    });
    let d: [[f64; 2]; 4] = std::array::from_fn(|i| {
        let p = td.apply(dst[i]);
        [p.x, p.y]
    });
    let h = solve_4pt(&s, &d).map_err(|r| Error::degenerate(r.describe()))?;
    crate::homography::check_matrix(&Matrix3::from_row_slice(&h))?;
    Homography::from_matrix(td.inverse_matrix() * Matrix3::from_row_slice(&h) * ts.matrix())
}
