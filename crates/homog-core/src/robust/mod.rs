//! The robust estimator, written once, with its strategies as separate pieces (the vocabulary
//! of OpenCV's USAC, the economy of PoseLib).
//!
//! | piece | file | choices |
//! |---|---|---|
//! | sampler | `sampler.rs` | [`UniformSampler`] (seeded), [`ProsacSampler`] (quality-sorted) |
//! | minimal solver + sample checks | `solvers/minimal.rs` | closed form, collinearity + orientation |
//! | scorer | `scorer.rs`, `lmeds.rs` | [`RansacScorer`], [`MsacScorer`] (default), [`MagsacScorer`]; [`LmedsScorer`] (median, its own search loop) |
//! | σ-consensus++ (MAGSAC++) | `sigma_consensus.rs` | [`SigmaConsensusScorer`] (the `magsac` method's quality), its weights and IRLS polish |
//! | verification | `sprt.rs`, `kernel.rs` | SPRT + exact early bail, runtime-dispatched AVX2 kernel |
//! | local optimisation | `local_opt.rs` | iterated weighted DLT on each new best |
//! | termination | `termination.rs` | adaptive by confidence, capped by `max_iterations` |
//! | data | `prepare.rs` | scrambled rows, SoA, Hartley-normalised: a moments pass, then one gather |
//! | polish | `estimate.rs` | DLT refits until the inlier set is stable, then LM |
//! | degeneracy | `degeneracy.rs` | off-line count, DLT conditioning, spread |
//!
//! **Why the split?** Each piece can be tested and benchmarked alone, a new scorer or sampler
//! is a new type rather than a fork of the loop, and the loop (`driver.rs`) is monomorphised
//! per combination, so the split costs nothing at run time.

mod degeneracy;
mod driver;
mod inliers;
mod kernel;
mod lmeds;
mod local_opt;
mod options;
mod polish;
mod prepare;
mod report;
mod sampler;
mod scorer;
// σ-consensus++: the MAGSAC++ weights, quality and IRLS
mod sigma_consensus;
mod simd;
mod sprt;
mod termination;

pub(crate) use degeneracy::assess;
pub use degeneracy::{CONDITIONING_TOLERANCE, OFF_LINE_FACTOR, SPREAD_FACTOR};
pub(crate) use driver::{run, LoopConfig, LoopResult};
pub(crate) use kernel::cost_of;
pub use kernel::{msac_score, Isa, SoaData};
pub(crate) use lmeds::search as lmeds_search;
pub use lmeds::{LmedsScorer, LMEDS_INLIER_RATIO, LMEDS_INLIER_SIGMAS, LMEDS_SIGMA_FACTOR};
pub(crate) use local_opt::{normal_matrix, refit, spectrum, LoScratch, Matrix9, POLISH_MAX_ROUNDS};
pub use options::{
    RobustMethod, RobustOptions, DEFAULT_CONFIDENCE, DEFAULT_DRAWS_PER_ITERATION,
    DEFAULT_MAX_ITERATIONS, DEFAULT_THRESHOLD,
};
pub(crate) use polish::lm_forward;
pub(crate) use prepare::{load, Scramble};
pub use report::{Degeneracy, RobustReport, StopReason};
pub use sampler::{ProsacSampler, Rng, Sampler, UniformSampler, PROSAC_T_N};
pub use scorer::{MagsacScorer, MsacScorer, RansacScorer, Scorer};
// σ-consensus++:
pub(crate) use sigma_consensus::irls as sigma_irls;
pub use sigma_consensus::{
    loss as sigma_loss, weight as sigma_weight, SigmaConsensusScorer, DOF as SIGMA_DOF,
    IRLS_ROUNDS as SIGMA_IRLS_ROUNDS, SIGMA_QUANTILE,
};
pub use termination::required_iterations;
