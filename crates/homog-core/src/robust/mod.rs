//! The robust estimator, written once, with its strategies as separate pieces (the vocabulary
//! of OpenCV's USAC, the economy of PoseLib).
//!
//! In the order a call runs them:
//!
//! | piece | file | what it holds |
//! |---|---|---|
//! | data | `prepare.rs` | the scrambled row order (a Weyl walk), the Hartley-normalised SoA rows: a moments pass, then one normalising pass (SSE2 and AVX2 beside the portable code) |
//! | sampler | `sampler.rs`, `ranking.rs` | `UniformSampler` (seeded), `ProsacSampler` (quality-sorted; the data ranked by a radix sort), the seeded [`Rng`] |
//! | minimal solver + sample checks | `solvers/minimal.rs` | closed form, collinearity + orientation |
//! | scorer | `scorer.rs`, `lmeds.rs` | `RansacScorer`, `MsacScorer` (default), `TukeyScorer`; [`LmedsScorer`] (median, its own search loop) |
//! | verification | `sprt.rs`, `kernel.rs` | SPRT; the scoring kernel with the exact early bail |
//! | the loop | `driver.rs` | `hypothesise_and_verify`: sample, solve, score, verify, LO, terminate |
//! | local optimisation | `local_opt.rs` | the weighted DLT refit (normal matrix from moment sums, inverse iteration) of LO and the polish |
//! | termination | `termination.rs` | [`required_draws`]: adaptive by confidence, capped by `max_iterations`; with PROSAC also its own stop on a prefix of the ranked data ([`prosac_non_random`]) |
//! | inlier sets | `inliers.rs` | compaction of a model's inliers, row masks |
//! | linear algebra | `linalg.rs` | the block (Schur complement) solver of a DLT normal matrix, inverse iteration |
//! | σ-consensus++ (MAGSAC++) | `sigma_consensus.rs` | the MAGSAC++ weights, the loss the `magsac` method scores with (`SigmaConsensusScorer`), its IRLS polish |
//! | polish | `polish.rs`, `lm.rs` | DLT rounds until the inlier set is stable, consensus, degeneracy verdict with fallback, LM, final mask |
//! | degeneracy | `degeneracy.rs` | off-line count, the DLT spectrum and conditioning, spread |
//! | workspace | `workspace.rs` | every buffer of a call, reused per thread |
//! | instruction set | `isa.rs` | [`Isa`]: baseline or AVX2 + FMA (a token only run-time detection makes), `isa_dispatch!` |
//! | options, report | `options.rs`, `report.rs` | [`RobustOptions`], [`RobustReport`] |
//!
//! Kernels are leaves: each takes slices and returns numbers, its AVX2 body beside its
//! portable twin in the file of its concept.
//!
//! The sampler and scorer traits are crate-internal on purpose: a sampler draws row indices
//! of the loop's scrambled copy of the data and a scorer sees squared residuals in its
//! Hartley-normalised frame, neither of which a caller sees; the public choice is
//! [`RobustMethod`], a preset of sampler, scorer and local optimisation.
//!
//! **Why the split?** Each piece can be tested and benchmarked alone, a new scorer or sampler
//! is a new type rather than a fork of the loop, and the loop (`driver.rs`) is monomorphised
//! per combination, so the split costs nothing at run time.

mod degeneracy;
mod driver;
mod inliers;
mod isa;
mod kernel;
mod linalg;
mod lm;
mod lmeds;
mod local_opt;
mod options;
mod polish;
mod prepare;
mod ranking;
mod report;
mod sampler;
mod scorer;
mod sigma_consensus;
mod sprt;
mod termination;
mod workspace;

pub use degeneracy::{CONDITIONING_TOLERANCE, OFF_LINE_FACTOR, SPREAD_FACTOR};
pub(crate) use driver::{hypothesise_and_verify, LoopConfig};
pub use isa::{Avx2FmaToken, Isa};
pub use kernel::{msac_score, SoaData};
pub(crate) use lmeds::search as lmeds_search;
pub use lmeds::{LmedsScorer, LMEDS_INLIER_RATIO, LMEDS_INLIER_SIGMAS, LMEDS_SIGMA_FACTOR};
pub use options::{
    RobustMethod, RobustOptions, DEFAULT_CONFIDENCE, DEFAULT_DRAWS_PER_ITERATION,
    DEFAULT_MAX_ITERATIONS, DEFAULT_THRESHOLD,
};
pub use polish::MIN_CONSENSUS;
pub(crate) use polish::{polish, PolishSetup, Polished};
pub(crate) use prepare::{load, Scramble};
pub(crate) use ranking::rank_by_quality;
pub use report::{Degeneracy, RobustReport, StopReason};
pub(crate) use sampler::{ProsacSampler, Sampler, UniformSampler};
pub use sampler::{Rng, PROSAC_T_N};
pub(crate) use scorer::{MsacScorer, RansacScorer, Scorer};
pub(crate) use sigma_consensus::SigmaConsensusScorer;
pub use sigma_consensus::{
    loss as sigma_loss, weight as sigma_weight, DOF as SIGMA_DOF, IRLS_ROUNDS as SIGMA_IRLS_ROUNDS,
    SIGMA_QUANTILE,
};
pub use termination::{
    prosac_non_random, required_draws, PROSAC_MIN_PREFIX, PROSAC_NON_RANDOM_PSI,
};
pub(crate) use workspace::{Scratch, Workspace, KEEP_ROWS};
