//! Homography solvers: free functions, testable and benchmarkable without the robust loop.
//!
//! | function | points | method | reference |
//! |---|---|---|---|
//! | [`homography_gauss_jordan`] | exactly 4 | seed 000's explicit 12-unknown system, Gauss–Jordan with partial pivoting | Starosky 2003, Fig. 16 / Quadro 4 |
//! | [`homography_4pt`] | exactly 4 | closed form from the two projective bases, with collinearity and orientation checks | Hartley & Zisserman §2.3, Chum et al. 2005 (oriented constraint) |
//! | [`homography_dlt`] | N ≥ 4 | Hartley-normalised DLT, optional weights; nalgebra SVD for small N, faer blocked QR for large N | Hartley & Zisserman Alg. 4.2 |
//!
//! All take `src` and `dst` with the crate's convention `x_dst ~ H · x_src`.

pub(crate) mod dlt;
mod gauss_jordan;
pub(crate) mod minimal;

pub use dlt::{homography_dlt, homography_dlt_with, DltBackend, DLT_FAER_MIN_POINTS};
pub use gauss_jordan::{homography_gauss_jordan, SeedSolution};
pub use minimal::{homography_4pt, solve_4pt, SampleRejection};
