//! Shared helpers of the integration tests.

use homog_core::{Homography, Point2};
use std::path::PathBuf;

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

pub fn pts(v: &serde_json::Value) -> Vec<Point2> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| Point2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

pub fn mat(v: &serde_json::Value) -> nalgebra::Matrix3<f64> {
    let flat: Vec<f64> = if v[0].is_array() {
        v.as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    } else {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    nalgebra::Matrix3::from_row_slice(&flat)
}

pub fn load_json(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(data_dir().join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Max relative difference of two matrices (entry-wise, relative to the larger norm).
pub fn rel_diff(a: &nalgebra::Matrix3<f64>, b: &nalgebra::Matrix3<f64>) -> f64 {
    (a - b).abs().max() / a.abs().max().max(b.abs().max())
}

/// Max distance between two homographies' images of a grid over a 1280×720 image.
pub fn grid_error(a: &Homography, b: &Homography) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..=16 {
        for j in 0..=9 {
            let p = Point2::new(80.0 * f64::from(i), 80.0 * f64::from(j));
            worst = worst.max((a.map(p) - b.map(p)).norm());
        }
    }
    worst
}

/// A refinement start several pixels off `h` (in destination pixels: a 1 % zoom, a little
/// shear and perspective, a (4, −3) px shift). On clean data the DLT is already within a
/// fraction of a pixel of the optimum, so a refinement test started from it passes whether or
/// not the refinement does anything; from this start it must move to the optimum.
pub fn perturbed(h: &Homography) -> Homography {
    let s = nalgebra::Matrix3::new(1.01, 0.005, 4.0, -0.004, 0.99, -3.0, 1e-5, -1e-5, 1.0);
    Homography::from_matrix(s * h.matrix()).unwrap()
}

/// A homogr pair: tentative matches, validation points, ground truth A→B.
pub struct HomogrPair {
    pub name: String,
    pub x1: Vec<Point2>,
    pub x2: Vec<Point2>,
    pub v1: Vec<Point2>,
    pub v2: Vec<Point2>,
    pub h: Homography,
}

impl HomogrPair {
    /// Symmetric transfer error under the ground truth (the loaders' inlier rule is < 3 px).
    pub fn sym_err(&self, i: usize) -> f64 {
        let inv = self.h.inverse().unwrap();
        let f = (self.h.map(self.x1[i]) - self.x2[i]).norm();
        let b = (inv.map(self.x2[i]) - self.x1[i]).norm();
        f.max(b)
    }

    pub fn validation_error(&self, h: &Homography) -> f64 {
        self.v1
            .iter()
            .zip(&self.v2)
            .map(|(a, b)| (h.map(*a) - b).norm())
            .sum::<f64>()
            / self.v1.len() as f64
    }
}

/// The 16 homogr pairs of `tests/data/homogr` (a test fails, never skips, without them).
pub fn load_homogr() -> Vec<HomogrPair> {
    let dir = data_dir().join("homogr");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let n = e.ok()?.file_name().into_string().ok()?;
            n.strip_suffix("_pts.txt").map(str::to_owned)
        })
        .collect();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let text = std::fs::read_to_string(dir.join(format!("{name}_pts.txt"))).unwrap();
        let (mut x1, mut x2, mut v1, mut v2) = (vec![], vec![], vec![], vec![]);
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            let (a, b) = (
                Point2::new(v[0] / v[2], v[1] / v[2]),
                Point2::new(v[3] / v[5], v[4] / v[5]),
            );
            if v[6] == 0.0 {
                x1.push(a);
                x2.push(b);
            } else {
                v1.push(a);
                v2.push(b);
            }
        }
        let model_text = std::fs::read_to_string(dir.join(format!("{name}_model.txt"))).unwrap();
        let m: Vec<f64> = model_text
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        let b_to_a = nalgebra::Matrix3::from_row_slice(&m);
        let h = Homography::from_matrix(b_to_a.try_inverse().unwrap()).unwrap();
        out.push(HomogrPair {
            name,
            x1,
            x2,
            v1,
            v2,
            h,
        });
    }
    assert_eq!(out.len(), 16, "homogr pairs in {}", dir.display());
    out
}

/// One homogr_sift pair: SIFT ratio-test matches (best first) and the homogr ground truth.
pub struct SiftPair {
    pub name: String,
    pub x1: Vec<Point2>,
    pub x2: Vec<Point2>,
    /// Lowe's ratio of each match (lower is better).
    pub ratio: Vec<f64>,
    /// The pair's homogr validation points and model.
    pub truth: HomogrPair,
}

impl SiftPair {
    /// The matches with ratio below `max_ratio`: (src, dst, quality = 1 − ratio).
    pub fn below(&self, max_ratio: f64) -> (Vec<Point2>, Vec<Point2>, Vec<f64>) {
        let keep: Vec<usize> = (0..self.ratio.len())
            .filter(|&i| self.ratio[i] < max_ratio)
            .collect();
        (
            keep.iter().map(|&i| self.x1[i]).collect(),
            keep.iter().map(|&i| self.x2[i]).collect(),
            keep.iter().map(|&i| 1.0 - self.ratio[i]).collect(),
        )
    }
}

/// The 16 homogr_sift pairs of `tests/data/homogr_sift`, scored by the homogr ground truth.
pub fn load_homogr_sift() -> Vec<SiftPair> {
    let dir = data_dir().join("homogr_sift");
    load_homogr()
        .into_iter()
        .map(|truth| {
            let path = dir.join(format!("{}_matches.csv", truth.name));
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let (mut x1, mut x2, mut ratio) = (vec![], vec![], vec![]);
            for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
                let v: Vec<f64> = line.split(',').map(|t| t.trim().parse().unwrap()).collect();
                x1.push(Point2::new(v[0], v[1]));
                x2.push(Point2::new(v[2], v[3]));
                ratio.push(v[4]);
            }
            SiftPair {
                name: truth.name.clone(),
                x1,
                x2,
                ratio,
                truth,
            }
        })
        .collect()
}
