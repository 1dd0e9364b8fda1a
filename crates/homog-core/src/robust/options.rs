//! [`RobustOptions`] and [`RobustMethod`]: the knobs of [`crate::estimate_homography`].
//!
//! Field names are the Python keywords (`homog.estimate_homography(..., threshold=3.0)`) and,
//! in kebab-case, the CLI flags (`homog solve --max-iterations 5000`).

use crate::error::{Error, Result};

/// Default inlier threshold, pixels of forward transfer error.
pub const DEFAULT_THRESHOLD: f64 = 3.0;
/// Default confidence of the adaptive termination.
pub const DEFAULT_CONFIDENCE: f64 = 0.999;
/// Default cap on scored hypotheses.
pub const DEFAULT_MAX_ITERATIONS: usize = 10_000;
/// Default cap on minimal-sample draws (rejected samples included), as a multiple of
/// `max_iterations`.
pub const DEFAULT_DRAWS_PER_ITERATION: usize = 100;

/// The robust method: presets of sampler, scorer and local optimisation (not forks of the loop).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RobustMethod {
    /// Classic RANSAC: inlier count, no local optimisation.
    Ransac,
    /// MSAC: truncated quadratic cost, no local optimisation.
    Msac,
    /// MAGSAC++ (Barath et al., CVPR 2020; σ-consensus++: `robust/sigma_consensus.rs`): the
    /// MAGSAC++ quality as the loop's score (the residual likelihood marginalised over the noise
    /// scale σ ∈ (0, σ_max], `threshold = 3.64·σ_max`), LO by σ-weighted DLT refits, and a
    /// polish of σ-consensus++ IRLS plus σ-weighted LM over two thresholds. The most accurate
    /// method on hard real matches (homogr_sift), about 3× the default's time.
    // σ-consensus++: (doc)
    Magsac,
    /// LO-RANSAC: MSAC cost plus an iterated DLT refit on the inliers of each new best
    /// (the default: the most accurate and the fastest in our benchmarks).
    #[default]
    LoRansac,
    /// Least median of squares (OpenCV's `LMEDS`): the sampled model with the smallest median
    /// squared residual; the inlier threshold is derived from that median
    /// (`2.5 · 1.4826 · (1 + 5/(N − 4)) · √median`), so `threshold` is ignored. Breaks down
    /// beyond 50 % outliers.
    Lmeds,
}

impl RobustMethod {
    /// Every method, in documentation order.
    pub const ALL: [RobustMethod; 5] = [
        RobustMethod::Ransac,
        RobustMethod::Msac,
        RobustMethod::Magsac,
        RobustMethod::LoRansac,
        RobustMethod::Lmeds,
    ];

    /// The kebab-case name (`"lo-ransac"`), as Python and the CLI spell it.
    ///
    /// ```
    /// assert_eq!(homog_core::RobustMethod::LoRansac.as_str(), "lo-ransac");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            RobustMethod::Ransac => "ransac",
            RobustMethod::Msac => "msac",
            RobustMethod::Magsac => "magsac",
            RobustMethod::LoRansac => "lo-ransac",
            RobustMethod::Lmeds => "lmeds",
        }
    }
}

impl std::str::FromStr for RobustMethod {
    type Err = Error;

    /// Parse a kebab-case name.
    ///
    /// ```
    /// use homog_core::RobustMethod;
    /// assert_eq!("msac".parse::<RobustMethod>().unwrap(), RobustMethod::Msac);
    /// assert!("bogus".parse::<RobustMethod>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        RobustMethod::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| Error::InvalidOption {
                name: "method",
                reason: format!(
                    "unknown method {s:?} (expected ransac, msac, magsac, lo-ransac or lmeds)"
                ),
            })
    }
}

impl std::fmt::Display for RobustMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Options of [`crate::estimate_homography`]. Construct with struct-update syntax:
/// `RobustOptions { threshold: 2.0, ..Default::default() }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustOptions<'a> {
    /// The robust method. Default: [`RobustMethod::LoRansac`].
    pub method: RobustMethod,
    /// Inlier threshold on the forward transfer error `‖π(H·x_src) − x_dst‖`, pixels of the
    /// destination image (validated, but not used, by [`RobustMethod::Lmeds`], which derives
    /// its own from the median residual). Default: `3.0`.
    pub threshold: f64,
    /// Confidence that an all-inlier sample was drawn before stopping, in (0, 1).
    /// Default: `0.999`.
    pub confidence: f64,
    /// Cap on scored hypotheses (samples rejected by the sample checks do not count).
    /// Default: `10000`.
    pub max_iterations: usize,
    /// Hypotheses scored before the adaptive termination may stop. Default: `0`.
    pub min_iterations: usize,
    /// Cap on minimal-sample draws, rejected samples included; `0` means
    /// `100 × max_iterations`. Default: `0`.
    pub max_sample_draws: usize,
    /// Seed of the sampler: the same seed gives the same result; another seed, another sample
    /// sequence. Default: `0`.
    pub seed: u64,
    /// Per-match quality, **higher is better** (e.g. the negated ratio-test value). When
    /// given, PROSAC sampling draws from the best matches first, and with the hard-threshold
    /// methods (`Ransac`, `Msac`, `LoRansac`) the search may also stop on PROSAC's own
    /// criterion: once some prefix of the best-ranked matches (at least
    /// [`PROSAC_MIN_PREFIX`](crate::robust::PROSAC_MIN_PREFIX)) holds more of the model's
    /// inliers than a wrong model would, and enough samples were drawn within it for the
    /// `confidence` at that prefix's inlier ratio. A quality that ranks inliers first thus ends
    /// the search after a few samples; one that says nothing about them changes nothing but
    /// the order of the samples. Default: `None`.
    pub quality: Option<&'a [f64]>,
    /// Finish with Levenberg–Marquardt on the forward error after the DLT polish (over the
    /// points within 2 × threshold, Tukey-weighted; the inlier mask is then recomputed).
    /// Default: `true`.
    pub refine: bool,
}

impl Default for RobustOptions<'_> {
    fn default() -> Self {
        RobustOptions {
            method: RobustMethod::default(),
            threshold: DEFAULT_THRESHOLD,
            confidence: DEFAULT_CONFIDENCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            min_iterations: 0,
            max_sample_draws: 0,
            seed: 0,
            quality: None,
            refine: true,
        }
    }
}

impl RobustOptions<'_> {
    /// The names of the fields, as the Python keywords and (kebab-cased) CLI flags use them.
    pub const FIELD_NAMES: [&'static str; 9] = [
        "method",
        "threshold",
        "confidence",
        "max_iterations",
        "min_iterations",
        "max_sample_draws",
        "seed",
        "quality",
        "refine",
    ];

    /// Check every option's range.
    ///
    /// ```
    /// use homog_core::RobustOptions;
    /// assert!(RobustOptions::default().validate().is_ok());
    /// assert!(RobustOptions { threshold: -1.0, ..Default::default() }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        let bad = |name, reason: String| Err(Error::InvalidOption { name, reason });
        if !(self.threshold > 0.0 && self.threshold.is_finite()) {
            return bad(
                "threshold",
                format!("must be positive and finite, got {}", self.threshold),
            );
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return bad(
                "confidence",
                format!("must be in (0, 1), got {}", self.confidence),
            );
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be at least 1".into());
        }
        if self.min_iterations > self.max_iterations {
            return bad(
                "min_iterations",
                format!(
                    "{} exceeds max_iterations = {}",
                    self.min_iterations, self.max_iterations
                ),
            );
        }
        Ok(())
    }

    /// The effective cap on sample draws.
    pub(crate) fn draw_cap(&self) -> usize {
        if self.max_sample_draws == 0 {
            self.max_iterations
                .saturating_mul(DEFAULT_DRAWS_PER_ITERATION)
        } else {
            self.max_sample_draws
        }
    }
}
