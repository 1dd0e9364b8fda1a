//! The command line as clap sees it: flags, their help, and nothing resolved yet (that is
//! `config.rs`). Robust flags are the `homog_core::RobustOptions` field names in kebab-case.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

pub mod offside;
pub mod pitch;
pub mod robot;
pub mod serve;

const TOP_AFTER_HELP: &str = "\
Convention: x_dst ~ H · x_src (row-major 3×3, pixels; origin at the centre of the top-left
pixel, x right, y down). FILE may be '-' or omitted for standard input.

Exit codes:
  0  success
  1  valid input, but no model (degenerate data or no consensus), like grep's \"no match\"
  2  usage, I/O, parse and every other error

Examples:
  homog solve matches.txt > H.json
  homog solve --method msac --threshold 2 --format text matches.csv
  homog project --homography H.json points.txt
  homog solve a.txt | homog project --homography - b.txt
  homog warp --homography H.json in.png out.png
  homog demo";

const SOLVE_AFTER_HELP: &str = "\
Input: one correspondence a line, `x_src y_src x_dst y_dst`, separated by whitespace or
commas; an optional header line (a first line that is not all numbers) names the columns;
`#` comments and blank lines are skipped; np.savetxt output works as is. Or JSON:
{\"src\": [[x, y], …], \"dst\": [[x, y], …]} (detected by a leading `{`).

Output (JSON, the default) is itself an H file for `homog project --homography`:
  {\"H\", \"normalization\", \"method\", \"num_points\", and for robust methods \"inliers\",
   \"num_inliers\", \"iterations\", \"sample_draws\", \"score\", \"lo_runs\", \"rms\",
   \"stop_reason\", \"degeneracy\"; \"scales\" for gauss-jordan; \"rms\" and \"covariance\"
   for dlt --refine}

Exit code 1 (and no output) when the data are valid but give no model.

Examples:
  homog solve matches.txt
  homog solve --method dlt --refine pts.csv
  homog solve --columns x1,y1,x2,y2 --quality-column quality matches.csv
  homog solve --method exact --format text four.txt
  homog solve --threshold 2 --seed 7 --max-iterations 5000 - < matches.txt";

const PROJECT_AFTER_HELP: &str = "\
Input: one point `x y` a line (whitespace or commas, optional header, `#` comments); the
output has one `u v` line per input point, written as it is read. Or JSON
{\"points\": [[x, y], …]}.

Examples:
  homog project --homography H.json points.txt
  homog project --homography H.json --inverse --format csv image_points.csv
  homog solve matches.txt | homog project --homography - points.txt";

const INVERT_AFTER_HELP: &str = "\
Examples:
  homog invert H.json > H_inv.json
  homog solve matches.txt | homog invert - --format text";

const COMPOSE_AFTER_HELP: &str = "\
The result applies B first, then A (matrix A·B).

Examples:
  homog compose H_b_to_c.json H_a_to_b.json > H_a_to_c.json";

const WARP_AFTER_HELP: &str = "\
For each output pixel p the input is sampled at H⁻¹·p (bilinear); pixels with no pre-image in
the input are black (transparent with alpha). Formats: PNG, JPEG, BMP, TIFF, TGA (the output
format follows OUT's extension). Images above 100 megapixels or 1 GiB are refused.

Examples:
  homog warp --homography H.json in.png out.png
  homog warp --homography H.json --size 1280x720 frame.jpg top_view.png";

const BATCH_AFTER_HELP: &str = "\
Input: one problem a line, a JSON object
  {\"src\": [[x, y], …], \"dst\": [[x, y], …], \"method\": \"msac\", \"threshold\": 2.0, …}
with the option keys of RobustOptions in snake_case (method, threshold, confidence,
max_iterations, min_iterations, max_sample_draws, seed, quality, refine) and an optional
\"id\" that is echoed back. Keys missing from a line take the value of the flags below.
Blank lines and `#` comments are skipped.

Output: one JSON line per problem, in input order: the `homog solve` object plus \"line\"
(the 1-based input line), or {\"line\": K, \"error\": \"…\"} for a problem that failed.

Exit code: 0 when every problem was solved, 2 when any line was malformed (bad JSON, keys
or values, too few points …), otherwise 1 when any problem had no model.

Examples:
  homog batch problems.jsonl > results.jsonl
  homog batch --method msac --threshold 2 -j 2 --quiet - < problems.jsonl";

const DEMO_AFTER_HELP: &str = "\
Sections: (1) seed 000's Fig. 27 system by Gauss–Jordan next to the thesis' Fig. 28 values;
(2) a robust estimate on a synthetic problem (1000 matches, 50 % outliers, σ = 1 px);
(3) the BostonLib pair of the homogr data set against its hand-made ground truth.

Example:
  homog demo";

/// homog: planar homography estimation (x_dst ~ H · x_src).
#[derive(Debug, Parser)]
#[command(name = "homog", version, propagate_version = true, after_help = TOP_AFTER_HELP)]
pub struct Opts {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Estimate H from correspondences.
    #[command(after_help = SOLVE_AFTER_HELP)]
    Solve(SolveArgs),
    /// Map points through H (or H⁻¹), streaming line by line.
    #[command(after_help = PROJECT_AFTER_HELP)]
    Project(ProjectArgs),
    /// Print the inverse of an H file.
    #[command(after_help = INVERT_AFTER_HELP)]
    Invert(InvertArgs),
    /// Print A ∘ B (apply B first), matrix A·B.
    #[command(after_help = COMPOSE_AFTER_HELP)]
    Compose(ComposeArgs),
    /// Warp an image by H (bilinear, inverse mapping).
    #[command(after_help = WARP_AFTER_HELP)]
    Warp(WarpArgs),
    /// Solve many problems, one JSON object a line, in parallel.
    #[command(after_help = BATCH_AFTER_HELP)]
    Batch(BatchArgs),
    /// Run the main job on built-in data and print a readable report.
    #[command(after_help = DEMO_AFTER_HELP)]
    Demo,
    /// The football pitch model: list its named landmarks.
    Pitch(crate::cli::pitch::PitchArgs),
    /// Tira-teima: calibrate a broadcast frame from a scene file and judge offside (Law 11).
    Offside(crate::cli::offside::OffsideArgs),
    /// Tira-teima: distances on the pitch between clicked ground points of a scene file.
    Distance(crate::cli::offside::DistanceArgs),
    /// Fixed-camera calibration from a cylindrical robot: calibrate, locate, map.
    Robot(crate::cli::robot::RobotArgs),
    /// Tira-teima in a browser: a local web page over the same calibration and offside.
    Serve(crate::cli::serve::ServeArgs),
}

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Seed 000's 12-unknown system (exactly 4 points); H at the seed's scale plus "scales".
    GaussJordan,
    /// Closed-form minimal solver (exactly 4 points).
    Exact,
    /// Normalised DLT on all points (least squares, no outlier rejection).
    Dlt,
    /// RANSAC: inlier count.
    Ransac,
    /// MSAC: truncated quadratic cost.
    Msac,
    /// MAGSAC++: σ-consensus++ quality, LO and polish (threshold = 3.64·σ_max).
    Magsac,
    /// LO-RANSAC: MSAC plus local optimisation (default).
    LoRansac,
    /// Least median of squares: derives its inlier threshold from the median residual (the
    /// threshold option is ignored); at most 50 % outliers.
    Lmeds,
}

/// Scale convention of the printed H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NormalizeArg {
    /// h33 = 1 (unit Frobenius norm when h33 ≈ 0).
    H33,
    /// Unit Frobenius norm.
    Unit,
}

/// Output format of an H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum HFormat {
    /// JSON object with "H" (an H file).
    #[default]
    Json,
    /// 3 lines of 3 numbers separated by spaces.
    Text,
    /// 3 lines of 3 comma-separated numbers.
    Csv,
}

/// Output format of projected points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum PointFormat {
    /// One `u v` line per point.
    #[default]
    Text,
    /// A header `u,v`, then one `u,v` line per point.
    Csv,
    /// {"points": [[u, v], …]}.
    Json,
}

/// The estimation flags shared by `solve` and `batch` (RobustOptions in kebab-case).
#[derive(Debug, Clone, Args)]
pub struct MethodArgs {
    /// Estimation method.
    #[arg(long, value_enum, default_value_t = MethodArg::LoRansac)]
    pub method: MethodArg,
    /// Inlier threshold on the forward transfer error ‖π(H·x_src) − x_dst‖, pixels of the
    /// destination image [default: 3.0; lmeds derives its own].
    #[arg(long, value_name = "PX", allow_negative_numbers = true)]
    pub threshold: Option<f64>,
    /// Confidence of the adaptive termination, in (0, 1) [default: 0.999].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub confidence: Option<f64>,
    /// Cap on scored hypotheses [default: 10000].
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Hypotheses scored before the adaptive termination may stop [default: 0].
    #[arg(long, value_name = "N")]
    pub min_iterations: Option<usize>,
    /// Cap on minimal-sample draws, rejected samples included; 0 = 100 × max-iterations
    /// [default: 0].
    #[arg(long, value_name = "N")]
    pub max_sample_draws: Option<usize>,
    /// Seed of the sampler: same seed, same result [default: 0].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Finish with Levenberg–Marquardt (robust methods: on the inliers, the default; dlt: after
    /// the DLT, reporting "rms" and "covariance").
    #[arg(long, conflicts_with = "no_refine")]
    pub refine: bool,
    /// Skip the final Levenberg–Marquardt refinement.
    #[arg(long)]
    pub no_refine: bool,
    /// Scale of the printed H [default: h33; gauss-jordan: the seed's own scale].
    #[arg(long, value_enum, value_name = "HOW")]
    pub normalize: Option<NormalizeArg>,
}

/// `homog solve`.
#[derive(Debug, Clone, Args)]
pub struct SolveArgs {
    /// Correspondences (`-` or omitted: standard input).
    #[arg(value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// The estimation method and options.
    #[command(flatten)]
    pub method: MethodArgs,
    /// Input column (header name or 0-based index) holding a per-match quality, higher is
    /// better (RobustOptions.quality: PROSAC samples the best matches first and, except with
    /// magsac, may stop once a prefix of them proves the model).
    #[arg(long, value_name = "NAME|INDEX")]
    pub quality_column: Option<String>,
    /// The 4 input columns x_src,y_src,x_dst,y_dst, by header name or 0-based index
    /// (e.g. `--columns x1,y1,x2,y2` or `--columns 0,1,3,4`).
    #[arg(long, value_name = "COLS", value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = HFormat::Json)]
    pub format: HFormat,
}

/// `homog project`.
#[derive(Debug, Clone, Args)]
pub struct ProjectArgs {
    /// The H file (JSON with "H", or 3 lines of 3 numbers; `-` for standard input).
    #[arg(long, short = 'H', value_name = "H_FILE")]
    pub homography: PathBuf,
    /// Map through H⁻¹ instead (destination → source).
    #[arg(long)]
    pub inverse: bool,
    /// Points (`-` or omitted: standard input).
    #[arg(value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// The 2 input columns x,y, by header name or 0-based index.
    #[arg(long, value_name = "COLS", value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = PointFormat::Text)]
    pub format: PointFormat,
}

/// `homog invert`.
#[derive(Debug, Clone, Args)]
pub struct InvertArgs {
    /// The H file (`-` for standard input).
    #[arg(value_name = "H_FILE")]
    pub homography: PathBuf,
    /// Scale of the printed H [default: h33].
    #[arg(long, value_enum, value_name = "HOW")]
    pub normalize: Option<NormalizeArg>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = HFormat::Json)]
    pub format: HFormat,
}

/// `homog compose`.
#[derive(Debug, Clone, Args)]
pub struct ComposeArgs {
    /// H file of A, applied second (`-` for standard input).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// H file of B, applied first (`-` for standard input).
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Scale of the printed H [default: h33].
    #[arg(long, value_enum, value_name = "HOW")]
    pub normalize: Option<NormalizeArg>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = HFormat::Json)]
    pub format: HFormat,
}

/// `homog warp`.
#[derive(Debug, Clone, Args)]
pub struct WarpArgs {
    /// The H file mapping input pixels to output pixels (`-` for standard input).
    #[arg(long, short = 'H', value_name = "H_FILE")]
    pub homography: PathBuf,
    /// Input image.
    #[arg(value_name = "IN")]
    pub input: PathBuf,
    /// Output image (format from the extension).
    #[arg(value_name = "OUT")]
    pub output: PathBuf,
    /// Output size WIDTHxHEIGHT [default: the input's size].
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
}

/// `homog batch`.
#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// Problems, one JSON object a line (`-` or omitted: standard input).
    #[arg(value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Defaults for the keys a line leaves out.
    #[command(flatten)]
    pub method: MethodArgs,
    /// Worker threads [default: one per core].
    #[arg(long, short = 'j', value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar and no summary on standard error.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}
