//! The one error type of homog-core.
//!
//! The inner robust loop never errors (a degenerate sample simply yields no model); entry points
//! validate their input and return these variants. Python maps them to `homog.HomogError`
//! subclasses and the CLI to exit codes (1 for [`Error::Degenerate`] / [`Error::NoConsensus`],
//! 2 for everything else).

/// Everything that can go wrong in homog-core.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Fewer correspondences than the method needs.
    #[error("too few points: need at least {needed}, got {got}")]
    TooFewPoints {
        /// How many the method needs.
        needed: usize,
        /// How many were given.
        got: usize,
    },
    /// Enough correspondences, but too few distinct ones: the rest repeat a pair exactly
    /// (same source and destination coordinates), which adds no evidence.
    #[error(
        "too few distinct points: need at least {needed}, got {distinct} distinct among {given} \
         (the others are duplicates)"
    )]
    TooFewDistinct {
        /// How many distinct correspondences the method needs.
        needed: usize,
        /// How many distinct ones were given.
        distinct: usize,
        /// How many were given, duplicates included.
        given: usize,
    },
    /// Source and destination (or weights, or quality) have different lengths.
    #[error("length mismatch: {what} has {got} entries, expected {expected}")]
    LengthMismatch {
        /// Which input is mismatched (e.g. `"dst"`, `"weights"`).
        what: &'static str,
        /// The expected length (the number of source points).
        expected: usize,
        /// The length found.
        got: usize,
    },
    /// A coordinate, weight or quality value is NaN or infinite.
    #[error("non-finite value (NaN or infinity) in {what} at index {index}")]
    NonFinite {
        /// Which input holds it (`"src"`, `"dst"`, `"weights"`, `"quality"`, `"H"` …).
        what: &'static str,
        /// The index of the offending point (row).
        index: usize,
    },
    /// The data do not determine a homography (collinear, coincident, folded …).
    #[error("degenerate configuration: {reason}")]
    Degenerate {
        /// A human-readable explanation naming the problem.
        reason: String,
    },
    /// The data are well posed but no model has enough support.
    #[error("no consensus: no model with at least {needed} inliers after {iterations} iterations")]
    NoConsensus {
        /// Hypotheses scored before giving up.
        iterations: usize,
        /// The minimum support a model needs.
        needed: usize,
    },
    /// A numerical stage failed (e.g. a singular matrix where none was expected).
    #[error("numerical failure in {stage}")]
    Numerical {
        /// The stage that failed.
        stage: &'static str,
    },
    /// An option is out of its valid range.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The option's field name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A point maps to (or comes from) the line at infinity.
    #[error("point {index} maps to infinity under the homography")]
    AtInfinity {
        /// The index of the point.
        index: usize,
    },
    /// A name (a pitch landmark, a preset …) that is not known; names the nearest known one.
    #[error("unknown {kind} `{name}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownName {
        /// What kind of name it is (`"landmark"`, `"pitch preset"` …).
        kind: &'static str,
        /// The name as given.
        name: String,
        /// The nearest known name, if one is close.
        suggestion: Option<String>,
    },
    /// An input that is not a number array is malformed or out of range (a pitch size outside
    /// the Laws of the Game, a radius ≤ 0, an empty image …).
    #[error("invalid {what}: {reason}")]
    InvalidInput {
        /// Which input (`"pitch length"`, `"image"`, `"radius_mm"` …).
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// An image could not be read or decoded, or breaks the decoding limits.
    #[error("image error: {reason}")]
    Image {
        /// What went wrong (names the file where there is one).
        reason: String,
    },
    /// Nothing plausible was found where the input should show it (no robot in the image, two
    /// blobs of equal size, a robot cut by the image border …).
    #[error("not detected: {reason}")]
    NotDetected {
        /// Why nothing was accepted.
        reason: String,
    },
    /// Measurements that must agree do not (e.g. the circle poses of a robot calibration
    /// disagree on the floor plane beyond their tolerance).
    #[error("inconsistent measurements: {reason}")]
    Inconsistent {
        /// What disagrees, by how much.
        reason: String,
    },
    /// Two (or more) solutions explain the data equally well and the data cannot tell them
    /// apart.
    #[error("ambiguous solution: {reason}")]
    Ambiguous {
        /// The candidates and why they tie.
        reason: String,
    },
    /// A measured length disagrees with the known one (e.g. the robot's displacement W).
    #[error("scale mismatch: {reason}")]
    ScaleMismatch {
        /// The measured and the expected value.
        reason: String,
    },
}
/// `Result` with [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for a [`Error::Degenerate`] with the given reason (cold: kept out of the hot
    /// code it is called from).
    #[cold]
    #[inline(never)]
    pub(crate) fn degenerate(reason: impl Into<String>) -> Self {
        Error::Degenerate {
            reason: reason.into(),
        }
    }

    /// True for the "valid input, but no model" outcomes (`Degenerate`, `NoConsensus`,
    /// `NotDetected`, `Inconsistent`, `Ambiguous`, `ScaleMismatch`): the CLI's exit code 1.
    ///
    /// ```
    /// use homog_core::Error;
    /// assert!(Error::NoConsensus { iterations: 10, needed: 4 }.is_no_model());
    /// assert!(!Error::TooFewPoints { needed: 4, got: 3 }.is_no_model());
    /// ```
    pub fn is_no_model(&self) -> bool {
        matches!(
            self,
            Error::Degenerate { .. }
                | Error::NoConsensus { .. }
                | Error::NotDetected { .. }
                | Error::Inconsistent { .. }
                | Error::Ambiguous { .. }
                | Error::ScaleMismatch { .. }
        )
    }
}
