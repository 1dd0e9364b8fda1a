//! Calibration of `refine_homography`'s covariance: over many noisy draws of the same problem,
//! the mean Mahalanobis² of the truth under the reported covariance is the number of free
//! parameters, 8 (χ²₈), in every mode — forward (noise on the destination points), symmetric
//! (noise on both images) and Huber (forward, the loss scale inside the noise). Each fit starts
//! several pixels off the DLT (`perturbed`): the covariance is evaluated where the refinement
//! ends, so a refinement that did not reach the optimum fails the calibration.

use homog_core::{
    homography_dlt, refine_homography, Homography, Loss, Point2, RefineOptions, Residual,
};
use nalgebra::{SMatrix, SVector};

use crate::common::perturbed;
use crate::scale::Rng;

const DRAWS: usize = 600;
const N: usize = 30;
const SIGMA: f64 = 1.0;

fn truth() -> Homography {
    Homography::from_rows([[0.9, 0.12, 40.0], [-0.06, 1.05, -15.0], [2e-4, -1e-4, 1.0]]).unwrap()
}

/// Mean Mahalanobis² of the truth's `vec(H)` (h33 = 1, 8 entries), and the mean σ̂ / σ.
fn calibration(opts: RefineOptions, noise_on_source: bool, seed: u64) -> (f64, f64) {
    let h = truth();
    let mut rng = Rng(seed);
    let src_true: Vec<Point2> = (0..N)
        .map(|_| Point2::new(640.0 * rng.uniform(), 480.0 * rng.uniform()))
        .collect();
    let dst_true: Vec<Point2> = src_true.iter().map(|p| h.map(*p)).collect();
    let t = SVector::<f64, 8>::from_fn(|i, _| h.to_row_major()[i]);
    let (mut m2, mut sig) = (0.0, 0.0);
    for _ in 0..DRAWS {
        let mut jitter =
            |p: &Point2| Point2::new(p.x + SIGMA * rng.normal(), p.y + SIGMA * rng.normal());
        let dst: Vec<Point2> = dst_true.iter().map(&mut jitter).collect();
        let src: Vec<Point2> = if noise_on_source {
            src_true.iter().map(&mut jitter).collect()
        } else {
            src_true.clone()
        };
        let start = perturbed(&homography_dlt(&src, &dst, None).unwrap());
        let r = refine_homography(&src, &dst, &start, &opts).unwrap();
        assert!(
            r.rms < r.initial_rms,
            "{opts:?}: {} ≥ {}",
            r.rms,
            r.initial_rms
        );
        assert!(
            r.converged,
            "{opts:?} {} {} {}",
            r.iterations, r.rms, r.initial_rms
        );
        let e = SVector::<f64, 8>::from_fn(|i, _| r.h.to_row_major()[i]) - t;
        let c = SMatrix::<f64, 8, 8>::from_fn(|i, j| r.covariance[(i, j)]);
        let ci = c.try_inverse().unwrap();
        m2 += (e.transpose() * ci * e)[(0, 0)];
        sig += r.sigma / SIGMA;
    }
    (m2 / DRAWS as f64, sig / DRAWS as f64)
}

fn check(name: &str, (m2, sig): (f64, f64)) {
    eprintln!("{name}: mean Mahalanobis² {m2:.2} (χ²₈: 8), mean σ̂/σ {sig:.3}");
    assert!((m2 - 8.0).abs() <= 0.8, "{name}: mean Mahalanobis² {m2}");
    assert!((sig - 1.0).abs() <= 0.05, "{name}: σ̂/σ {sig}");
}

#[test]
fn forward_covariance_is_calibrated() {
    check("forward", calibration(RefineOptions::default(), false, 1));
}

#[test]
fn symmetric_covariance_is_calibrated() {
    let opts = RefineOptions {
        residual: Residual::Symmetric,
        ..RefineOptions::default()
    };
    check("symmetric", calibration(opts, true, 2));
}

#[test]
fn huber_covariance_is_calibrated() {
    let opts = RefineOptions {
        loss: Loss::Huber(2.0 * SIGMA),
        // re-weighted Gauss–Newton converges linearly: more than the default 50 iterations
        // to reach the relative tolerance of 1e-12
        max_iterations: 1000,
        ..RefineOptions::default()
    };
    let (m2, sig) = calibration(opts, false, 3);
    // σ̂ is Huber's scale of ψ (smaller than σ when points are down-weighted): only the
    // Mahalanobis² is checked
    eprintln!("huber: mean Mahalanobis² {m2:.2} (χ²₈: 8), mean σ̂_ψ/σ {sig:.3}");
    assert!((m2 - 8.0).abs() <= 0.8, "huber: mean Mahalanobis² {m2}");
}
