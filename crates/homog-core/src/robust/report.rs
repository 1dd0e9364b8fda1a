//! [`RobustReport`]: what [`crate::estimate_homography`] returns.

use crate::homography::Homography;

/// Why the robust loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// The adaptive termination reached the requested confidence.
    Converged,
    /// `max_iterations` hypotheses were scored.
    MaxIterations,
    /// `max_sample_draws` samples were drawn (most failed the sample checks).
    MaxSampleDraws,
}

impl StopReason {
    /// Snake-case name for JSON and Python (`"converged"`, `"max_iterations"`,
    /// `"max_sample_draws"`).
    ///
    /// ```
    /// assert_eq!(homog_core::StopReason::Converged.as_str(), "converged");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::MaxSampleDraws => "max_sample_draws",
        }
    }
}

/// The degeneracy diagnostics of the final consensus set (see `degeneracy.rs`: off-line
/// inliers, DLT conditioning, spread). A set that fails them is
/// reported as [`crate::Error::Degenerate`]; these are the numbers of one that passed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Degeneracy {
    /// Inliers farther than `threshold` from the inliers' dominant line (destination image).
    /// At least 2 are needed to fix a homography.
    pub off_line_inliers: usize,
    /// `σ8 / σ1` of the inliers' normalised DLT design matrix (0 = rank deficient).
    pub conditioning: f64,
    /// `σ8 / σ9`: how far the solution stands out of the noise (∞ on exact data).
    pub singular_gap: f64,
    /// RMS distance of the destination inliers from their centroid, pixels.
    pub spread: f64,
}

/// The result of [`crate::estimate_homography`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobustReport {
    /// The homography, `x_dst ~ H · x_src`, `h33 = 1` (or unit norm, see its normalization).
    pub h: Homography,
    /// Inlier mask, one entry per input correspondence (forward error < threshold under `h`;
    /// every copy of a repeated pair is marked alike).
    pub inliers: Vec<bool>,
    /// Number of distinct correspondences among the inliers: the number of `true` entries in
    /// `inliers`, except that a pair repeated exactly (same source and destination
    /// coordinates) counts once — copies add no evidence.
    pub num_inliers: usize,
    /// Hypotheses scored (samples rejected by the sample checks excluded).
    pub iterations: usize,
    /// Minimal samples drawn, rejected ones included.
    pub sample_draws: usize,
    /// The final model's cost under the method's scorer, summed over all correspondences
    /// (lower is better): in destination units² (pixels² for pixel data) for MSAC, LO-RANSAC,
    /// MAGSAC and LMedS (each outlier costs `threshold²`), the number of outliers for RANSAC.
    pub score: f64,
    /// Local-optimisation runs.
    pub lo_runs: usize,
    /// RMS of the inliers' forward residual components (pixels, per coordinate).
    pub rms: f64,
    /// Why the loop stopped.
    pub stop_reason: StopReason,
    /// The degeneracy diagnostics of the consensus set.
    pub degeneracy: Degeneracy,
}
