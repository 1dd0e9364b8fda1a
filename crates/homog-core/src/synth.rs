//! Seeded synthetic problems with ground truth (feature `synth`): the distribution of the
//! peer benchmark — a real perspective H over a 1280×720 image (corners displaced by up to
//! ±150 px), sources uniform over the image, Gaussian noise σ on inlier destinations, and
//! outliers uniform over the image plus a 100 px margin.

use crate::homography::Homography;
use crate::robust::Rng;
use crate::solvers::homography_4pt;
use crate::types::Point2;

/// Image width of the synthetic scenes.
pub const WIDTH: f64 = 1280.0;
/// Image height of the synthetic scenes.
pub const HEIGHT: f64 = 720.0;

/// A synthetic correspondence problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Ground-truth homography.
    pub h: Homography,
    /// Source points.
    pub src: Vec<Point2>,
    /// Destination points (noisy inliers and outliers).
    pub dst: Vec<Point2>,
    /// Which correspondences are inliers.
    pub is_inlier: Vec<bool>,
}

impl Problem {
    /// Mean distance between `h` and the truth over the true inliers (`e_gt`, pixels).
    ///
    /// ```
    /// let p = homog_core::synth::Problem::generate(100, 0.3, 1.0, 7);
    /// assert_eq!(p.error_to_truth(&p.h), 0.0);
    /// ```
    pub fn error_to_truth(&self, h: &Homography) -> f64 {
        let (mut s, mut k) = (0.0, 0usize);
        for (p, inl) in self.src.iter().zip(&self.is_inlier) {
            if *inl {
                s += (h.map(*p) - self.h.map(*p)).norm();
                k += 1;
            }
        }
        s / k.max(1) as f64
    }

    /// Generate `n` correspondences with `round(outlier_ratio·n)` outliers, noise `sigma` px.
    ///
    /// ```
    /// let p = homog_core::synth::Problem::generate(200, 0.5, 1.0, 1);
    /// assert_eq!(p.is_inlier.iter().filter(|b| !**b).count(), 100);
    /// ```
    pub fn generate(n: usize, outlier_ratio: f64, sigma: f64, seed: u64) -> Problem {
        let mut rng = Rng::new(seed ^ 0x005E_ED0F_5EED);
        let mut uni = move |a: f64, b: f64| {
            a + (b - a) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        };
        let corners = [
            Point2::new(0.0, 0.0),
            Point2::new(WIDTH, 0.0),
            Point2::new(WIDTH, HEIGHT),
            Point2::new(0.0, HEIGHT),
        ];
        let h = loop {
            let moved: Vec<Point2> = corners
                .iter()
                .map(|c| Point2::new(c.x + uni(-150.0, 150.0), c.y + uni(-150.0, 150.0)))
                .collect();
            if let Ok(h) = homography_4pt(&corners, &moved) {
                break h;
            }
        };
        let src: Vec<Point2> = (0..n)
            .map(|_| Point2::new(uni(0.0, WIDTH), uni(0.0, HEIGHT)))
            .collect();
        let n_out = (outlier_ratio * n as f64).round() as usize;
        // choose outliers by a partial Fisher–Yates shuffle
        let mut idx: Vec<usize> = (0..n).collect();
        for i in 0..n_out.min(n) {
            let j = i + (uni(0.0, 1.0) * (n - i) as f64) as usize;
            idx.swap(i, j.min(n - 1));
        }
        let mut is_inlier = vec![true; n];
        for &i in &idx[..n_out.min(n)] {
            is_inlier[i] = false;
        }
        let mut dst = Vec::with_capacity(n);
        for (p, inl) in src.iter().zip(&is_inlier) {
            if *inl {
                let q = h.map(*p);
                let (gx, gy) = gauss_pair(&mut uni);
                dst.push(Point2::new(q.x + sigma * gx, q.y + sigma * gy));
            } else {
                dst.push(Point2::new(
                    uni(-100.0, WIDTH + 100.0),
                    uni(-100.0, HEIGHT + 100.0),
                ));
            }
        }
        Problem {
            h,
            src,
            dst,
            is_inlier,
        }
    }
}

/// Two independent standard normal deviates (Box–Muller).
pub(crate) fn gauss_pair(uni: &mut impl FnMut(f64, f64) -> f64) -> (f64, f64) {
    let (a, b) = (uni(f64::MIN_POSITIVE, 1.0), uni(0.0, 1.0));
    let r = (-2.0 * a.ln()).sqrt();
    let t = std::f64::consts::TAU * b;
    (r * t.cos(), r * t.sin())
}
