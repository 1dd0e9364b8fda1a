//! # homog-core — fast, robust planar homography estimation
//!
//! ## Conventions (the one place they are written; every doc repeats them)
//! * A homography `H` is a 3×3 real matrix, **row-major**, mapping a source point to a
//!   destination point: **`x_dst ~ H · x_src`** in homogeneous coordinates,
//!   `(u, v) = (h1·p / h3·p, h2·p / h3·p)` with `p = (x, y, 1)`.
//! * Returned H is scaled to **`h33 = 1`** when `|h33| ≥ 1e-8·‖H‖_F`, otherwise to unit
//!   Frobenius norm, and the [`Homography`] says which ([`Normalization`]). Never a silent
//!   division by a near-zero `h33`. The seed-form solver ([`homography_gauss_jordan`]) keeps the
//!   seed's own scale.
//! * Image coordinates: pixels, origin at the centre of the top-left pixel, x right, y down.
//!   Pitch coordinates: metres, origin at a corner, x along the touchline, y along the goal line.
//! * Thresholds are in pixels of the destination image (forward transfer error
//!   `‖π(H·x_src) − x_dst‖`) unless an option says otherwise.
//! * All arithmetic is `f64`. Name both frames in APIs (`pitch_to_image`, `image_to_pitch`).
//!
//! ## Map
//! * [`solvers`] — [`homography_gauss_jordan`] (seed 000's 12-unknown system),
//!   [`homography_4pt`] (closed-form minimal solver with sample checks), [`homography_dlt`]
//!   (normalised DLT, nalgebra for small N, faer for large N).
//! * [`refine_homography`] — Levenberg–Marquardt with covariance of H.
//! * [`estimate_homography`] — the robust loop ([`robust`]: samplers, scorers, SPRT, LO,
//!   termination, degeneracy).
//!
//! ## Features
//! * `image` (default) — the `warp` module: warping images (`image`, `imageproc`,
//!   `ab_glyph`).
//! * `rayon` (default) — the warp's rows in parallel.
//! * `synth` — seeded synthetic problems with ground truth (tests, benches, demos).
//!
//! With `default-features = false` the crate depends only on nalgebra, faer and thiserror:
//! every solver, the refinement and the robust estimator are there.
//!
//! ```
//! use homog_core::{homography_4pt, Point2};
//! let src = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0)];
//! let dst = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 2.0), Point2::new(0.0, 2.0)];
//! let h = homography_4pt(&src, &dst).unwrap();           // x_dst ~ H · x_src
//! assert!((h.map(Point2::new(0.5, 0.5)) - Point2::new(1.0, 1.0)).norm() < 1e-12);
//! ```

#![deny(missing_docs)]
#![warn(rustdoc::broken_intra_doc_links)]

mod error;
mod estimate;
mod homography;
#[cfg(feature = "image")]
pub mod image_io;
mod normalize;
pub mod pitch;
mod refine;
pub mod robot;
pub mod robust;
pub mod solvers;
#[cfg(feature = "synth")]
pub mod synth;
mod types;
/// Warping an image by a homography (bilinear, inverse mapping): [`warp::warp_image`].
/// Needs the `image` feature (default on); rows run in parallel with the `rayon` feature.
#[cfg(feature = "image")]
pub mod warp;
mod well_posed;

/// The linear-algebra crate of the public API ([`Homography::from_matrix`] takes a
/// [`nalgebra::Matrix3`], [`Refinement::covariance`] is a nalgebra matrix): re-exported so that
/// users need not pick a matching version.
pub use nalgebra;

/// The README's Rust example, compiled and run as a doc-test.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

pub use error::{Error, Result};
pub use estimate::estimate_homography;
#[doc(hidden)]
pub use estimate::thread_workspace_bytes;
pub use homography::{
    relative_determinant, Homography, Normalization, H33_RELATIVE_TOLERANCE,
    SINGULAR_RELATIVE_TOLERANCE,
};
pub use normalize::Similarity;
pub use refine::{refine_homography, Loss, Matrix9, RefineOptions, Refinement, Residual};
pub use robust::{
    Degeneracy, RobustMethod, RobustOptions, RobustReport, StopReason, MIN_CONSENSUS,
};
pub use solvers::{
    homography_4pt, homography_dlt, homography_dlt_with, homography_gauss_jordan, solve_4pt,
    DltBackend, SampleRejection, SeedSolution,
};
pub use types::{validate_correspondences, Point2, MAX_COORDINATE};
