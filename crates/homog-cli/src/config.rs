//! Parsed flags → resolved configuration (fd's `Opts` → `Config` split): defaults come from
//! homog-core's `RobustOptions::default()`, ranges are checked with `RobustOptions::validate`,
//! and flags that do not apply to the chosen method are usage errors.

use anyhow::{anyhow, bail, Result};
use homog_core::{Normalization, RobustMethod, RobustOptions};

use crate::cli::{self, Command, HFormat, MethodArg, NormalizeArg, Opts, PointFormat};
use crate::input::{Column, InputPath};

/// What the method settings are called in messages: CLI flags or batch keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Naming {
    /// `--max-iterations`.
    Flags,
    /// `max_iterations`.
    Keys,
}

impl Naming {
    /// The name of a `RobustOptions` field in this style.
    pub fn name(self, field: &str) -> String {
        match self {
            Naming::Flags => format!("--{}", field.replace('_', "-")),
            Naming::Keys => field.to_string(),
        }
    }
}

/// The kebab-case name of a method (the `--method` value and the `"method"` output field).
pub fn method_name(m: MethodArg) -> &'static str {
    match m {
        MethodArg::GaussJordan => "gauss-jordan",
        MethodArg::Exact => "exact",
        MethodArg::Dlt => "dlt",
        MethodArg::Ransac => RobustMethod::Ransac.as_str(),
        MethodArg::Msac => RobustMethod::Msac.as_str(),
        MethodArg::Magsac => RobustMethod::Magsac.as_str(),
        MethodArg::LoRansac => RobustMethod::LoRansac.as_str(),
        MethodArg::Lmeds => RobustMethod::Lmeds.as_str(),
    }
}

fn robust_method(m: MethodArg) -> Option<RobustMethod> {
    match m {
        MethodArg::Ransac => Some(RobustMethod::Ransac),
        MethodArg::Msac => Some(RobustMethod::Msac),
        MethodArg::Magsac => Some(RobustMethod::Magsac),
        MethodArg::LoRansac => Some(RobustMethod::LoRansac),
        MethodArg::Lmeds => Some(RobustMethod::Lmeds),
        MethodArg::GaussJordan | MethodArg::Exact | MethodArg::Dlt => None,
    }
}

/// Unresolved method settings: CLI flags, or a batch line over the flags.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodSpec {
    /// The method.
    pub method: MethodArg,
    /// `threshold`.
    pub threshold: Option<f64>,
    /// `confidence`.
    pub confidence: Option<f64>,
    /// `max_iterations`.
    pub max_iterations: Option<usize>,
    /// `min_iterations`.
    pub min_iterations: Option<usize>,
    /// `max_sample_draws`.
    pub max_sample_draws: Option<usize>,
    /// `seed`.
    pub seed: Option<u64>,
    /// `refine` (`--refine` / `--no-refine`).
    pub refine: Option<bool>,
    /// `--normalize`.
    pub normalize: Option<NormalizeArg>,
}

impl MethodSpec {
    /// From the shared clap flags.
    pub fn from_args(a: &cli::MethodArgs) -> Self {
        MethodSpec {
            method: a.method,
            threshold: a.threshold,
            confidence: a.confidence,
            max_iterations: a.max_iterations,
            min_iterations: a.min_iterations,
            max_sample_draws: a.max_sample_draws,
            seed: a.seed,
            refine: if a.refine {
                Some(true)
            } else if a.no_refine {
                Some(false)
            } else {
                None
            },
            normalize: a.normalize,
        }
    }

    /// Resolve into a solver. `has_quality` says whether a quality column / key was given.
    /// Errors are usage errors, worded with `naming`.
    pub fn resolve(&self, naming: Naming, has_quality: bool) -> Result<Solver, String> {
        let normalize = self.normalize.map(|n| match n {
            NormalizeArg::H33 => Normalization::H33,
            NormalizeArg::Unit => Normalization::UnitNorm,
        });
        let method = if let Some(m) = robust_method(self.method) {
            let d = RobustOptions::default();
            let o = RobustOptions {
                method: m,
                threshold: self.threshold.unwrap_or(d.threshold),
                confidence: self.confidence.unwrap_or(d.confidence),
                max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
                min_iterations: self.min_iterations.unwrap_or(d.min_iterations),
                max_sample_draws: self.max_sample_draws.unwrap_or(d.max_sample_draws),
                seed: self.seed.unwrap_or(d.seed),
                quality: None,
                refine: self.refine.unwrap_or(d.refine),
            };
            o.validate().map_err(|e| match e {
                homog_core::Error::InvalidOption { name, reason } => {
                    format!("{}: {reason}", naming.name(name))
                }
                other => other.to_string(),
            })?;
            SolverMethod::Robust(o)
        } else {
            let robust_only = [
                ("threshold", self.threshold.is_some()),
                ("confidence", self.confidence.is_some()),
                ("max_iterations", self.max_iterations.is_some()),
                ("min_iterations", self.min_iterations.is_some()),
                ("max_sample_draws", self.max_sample_draws.is_some()),
                ("seed", self.seed.is_some()),
                ("quality", has_quality),
            ];
            let given: Vec<String> = robust_only
                .iter()
                .filter(|(_, set)| *set)
                .map(|(f, _)| match (naming, *f) {
                    (Naming::Flags, "quality") => "--quality-column".to_string(),
                    _ => naming.name(f),
                })
                .collect();
            if !given.is_empty() {
                return Err(format!(
                        "{} only applies to the robust methods (ransac, msac, magsac, lo-ransac, lmeds), not {}",
                        given.join(", "),
                        method_name(self.method)
                    ));
            }
            match self.method {
                MethodArg::Dlt => SolverMethod::Dlt {
                    refine: self.refine.unwrap_or(false),
                },
                m if self.refine == Some(true) => {
                    return Err(format!(
                        "{} applies to dlt and the robust methods, not {}",
                        naming.name("refine"),
                        method_name(m)
                    ));
                }
                MethodArg::GaussJordan => SolverMethod::GaussJordan,
                _ => SolverMethod::Exact,
            }
        };
        Ok(Solver { method, normalize })
    }
}

/// A resolved estimation method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverMethod {
    /// `homography_gauss_jordan`.
    GaussJordan,
    /// `homography_4pt`.
    Exact,
    /// `homography_dlt`, then `refine_homography` when `refine`.
    Dlt {
        /// Run LM after the DLT.
        refine: bool,
    },
    /// `estimate_homography` (quality is attached at call time).
    Robust(RobustOptions<'static>),
}

/// A resolved solver: method and output scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    /// The method.
    pub method: SolverMethod,
    /// The scale of the printed H; `None`: h33 (gauss-jordan: the seed's scale).
    pub normalize: Option<Normalization>,
}

/// `homog solve`.
#[derive(Debug, Clone)]
pub struct SolveConfig {
    /// Input.
    pub input: InputPath,
    /// Solver.
    pub solver: Solver,
    /// `--columns`.
    pub columns: Option<Vec<Column>>,
    /// `--quality-column`.
    pub quality_column: Option<Column>,
    /// `--format`.
    pub format: HFormat,
}

/// `homog project`.
#[derive(Debug, Clone)]
pub struct ProjectConfig {
    /// The H file.
    pub homography: InputPath,
    /// Map through H⁻¹.
    pub inverse: bool,
    /// The points.
    pub input: InputPath,
    /// `--columns`.
    pub columns: Option<Vec<Column>>,
    /// `--format`.
    pub format: PointFormat,
}

/// `homog invert` / `homog compose`.
#[derive(Debug, Clone)]
pub struct HOpConfig {
    /// One (invert) or two (compose: A, B) H files.
    pub inputs: Vec<InputPath>,
    /// `--normalize`.
    pub normalize: Normalization,
    /// `--format`.
    pub format: HFormat,
}

/// `homog warp`.
#[derive(Debug, Clone)]
pub struct WarpConfig {
    /// The H file.
    pub homography: InputPath,
    /// Input image.
    pub input: std::path::PathBuf,
    /// Output image.
    pub output: std::path::PathBuf,
    /// Output size; `None`: the input's.
    pub size: Option<(u32, u32)>,
}

/// `homog batch`.
#[derive(Debug, Clone)]
pub struct BatchConfig {
    /// Input.
    pub input: InputPath,
    /// Defaults for keys a line leaves out.
    pub defaults: MethodSpec,
    /// Worker threads (`None`: rayon's default).
    pub threads: Option<usize>,
    /// `--quiet`.
    pub quiet: bool,
}

/// A resolved command.
#[derive(Debug, Clone)]
pub enum Config {
    /// `homog solve`.
    Solve(SolveConfig),
    /// `homog project`.
    Project(ProjectConfig),
    /// `homog invert`.
    Invert(HOpConfig),
    /// `homog compose`.
    Compose(HOpConfig),
    /// `homog warp`.
    Warp(WarpConfig),
    /// `homog batch`.
    Batch(BatchConfig),
    /// `homog demo`.
    Demo,
    /// `homog pitch …` (resolved in `cmd/pitch.rs`).
    Pitch(crate::cli::pitch::PitchArgs),
    /// `homog offside` (resolved in `cmd/offside.rs`).
    Offside(crate::cli::offside::OffsideArgs),
    /// `homog distance` (resolved in `cmd/offside.rs`).
    Distance(crate::cli::offside::DistanceArgs),
    /// `homog robot …` (resolved in `cmd/robot.rs`).
    Robot(crate::cli::robot::RobotArgs),
    /// `homog serve` (resolved in `cmd/serve.rs`).
    Serve(crate::cli::serve::ServeArgs),
}

fn columns(c: Option<&Vec<String>>) -> Option<Vec<Column>> {
    c.map(|v| v.iter().map(|s| Column::parse(s)).collect())
}

fn normalization(n: Option<NormalizeArg>) -> Normalization {
    match n {
        Some(NormalizeArg::Unit) => Normalization::UnitNorm,
        Some(NormalizeArg::H33) | None => Normalization::H33,
    }
}

fn one_stdin(inputs: &[&InputPath]) -> Result<()> {
    if inputs.iter().filter(|i| i.is_stdin()).count() > 1 {
        bail!("standard input ('-') can be read only once");
    }
    Ok(())
}

/// Parse `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = || {
        anyhow!("--size: expected WIDTHxHEIGHT with positive integers (e.g. 1280x720), got {s:?}")
    };
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

impl Config {
    /// Resolve the parsed command line.
    pub fn from_opts(opts: Opts) -> Result<Config> {
        Ok(match opts.command {
            Command::Solve(a) => {
                let quality_column = a.quality_column.as_deref().map(Column::parse);
                let solver = MethodSpec::from_args(&a.method)
                    .resolve(Naming::Flags, quality_column.is_some())
                    .map_err(|e| anyhow!(e))?;
                Config::Solve(SolveConfig {
                    input: InputPath::from_arg(a.input.as_deref()),
                    solver,
                    columns: columns(a.columns.as_ref()),
                    quality_column,
                    format: a.format,
                })
            }
            Command::Project(a) => {
                let homography = InputPath::from_arg(Some(&a.homography));
                let input = InputPath::from_arg(a.input.as_deref());
                one_stdin(&[&homography, &input])?;
                Config::Project(ProjectConfig {
                    homography,
                    inverse: a.inverse,
                    input,
                    columns: columns(a.columns.as_ref()),
                    format: a.format,
                })
            }
            Command::Invert(a) => Config::Invert(HOpConfig {
                inputs: vec![InputPath::from_arg(Some(&a.homography))],
                normalize: normalization(a.normalize),
                format: a.format,
            }),
            Command::Compose(a) => {
                let inputs = vec![
                    InputPath::from_arg(Some(&a.a)),
                    InputPath::from_arg(Some(&a.b)),
                ];
                one_stdin(&inputs.iter().collect::<Vec<_>>())?;
                Config::Compose(HOpConfig {
                    inputs,
                    normalize: normalization(a.normalize),
                    format: a.format,
                })
            }
            Command::Warp(a) => Config::Warp(WarpConfig {
                homography: InputPath::from_arg(Some(&a.homography)),
                input: a.input,
                output: a.output,
                size: a.size.as_deref().map(parse_size).transpose()?,
            }),
            Command::Batch(a) => {
                let defaults = MethodSpec::from_args(&a.method);
                // Check the flags once up front (a line may still override them).
                defaults
                    .resolve(Naming::Flags, false)
                    .map_err(|e| anyhow!(e))?;
                if a.threads == Some(0) {
                    bail!("--threads: must be at least 1");
                }
                Config::Batch(BatchConfig {
                    input: InputPath::from_arg(a.input.as_deref()),
                    defaults,
                    threads: a.threads,
                    quiet: a.quiet,
                })
            }
            Command::Demo => Config::Demo,
            Command::Pitch(a) => Config::Pitch(a),
            Command::Offside(a) => Config::Offside(a),
            Command::Distance(a) => Config::Distance(a),
            Command::Robot(a) => Config::Robot(a),
            Command::Serve(a) => Config::Serve(a),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn method_names_are_the_core_names() {
        for m in MethodArg::value_variants() {
            let clap_name = m.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(clap_name, method_name(*m));
            if let Some(r) = robust_method(*m) {
                assert_eq!(r.as_str(), clap_name);
            }
        }
        for r in RobustMethod::ALL {
            assert!(MethodArg::from_str(r.as_str(), false).is_ok());
        }
    }

    fn spec(method: MethodArg) -> MethodSpec {
        MethodSpec {
            method,
            threshold: None,
            confidence: None,
            max_iterations: None,
            min_iterations: None,
            max_sample_draws: None,
            seed: None,
            refine: None,
            normalize: None,
        }
    }

    #[test]
    fn defaults_are_the_core_defaults() {
        let s = spec(MethodArg::LoRansac)
            .resolve(Naming::Flags, false)
            .unwrap();
        assert_eq!(s.method, SolverMethod::Robust(RobustOptions::default()));
        let s = spec(MethodArg::Dlt).resolve(Naming::Flags, false).unwrap();
        assert_eq!(s.method, SolverMethod::Dlt { refine: false });
    }

    #[test]
    fn misplaced_and_bad_options() {
        let mut s = spec(MethodArg::Dlt);
        s.threshold = Some(2.0);
        let e = s.resolve(Naming::Flags, true).unwrap_err();
        assert!(
            e.starts_with("--threshold, --quality-column only applies"),
            "{e}"
        );
        let mut s = spec(MethodArg::Exact);
        s.refine = Some(true);
        assert!(s
            .resolve(Naming::Keys, false)
            .unwrap_err()
            .starts_with("refine applies"));
        let mut s = spec(MethodArg::Msac);
        s.confidence = Some(1.5);
        let e = s.resolve(Naming::Flags, false).unwrap_err();
        assert!(e.starts_with("--confidence: must be in (0, 1)"), "{e}");
    }

    #[test]
    fn sizes() {
        assert_eq!(parse_size("1280x720").unwrap(), (1280, 720));
        assert!(parse_size("0x5").is_err());
        assert!(parse_size("12").is_err());
    }
}
