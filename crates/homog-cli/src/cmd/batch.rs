//! `homog batch`: one problem per JSON line, solved in parallel (rayon), one result JSON line
//! per problem in input order.
//!
//! A line's keys are the `RobustOptions` field names (snake_case) plus `src`, `dst`, `method`
//! and an optional `id` echoed back; missing keys take the command-line flags' values. A failed
//! line gives `{"line": K, "error": "…"}`. Exit code: 2 if any line was malformed (anything but
//! "no model"), else 1 if any line had no model, else 0.

use std::io::{self, BufRead, IsTerminal, Write};

use anyhow::{Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Map, Value};

use crate::cli::MethodArg;
use crate::cmd::{solve, Status};
use crate::config::{BatchConfig, MethodSpec, Naming, Solver};
use crate::exit::exit_code_of;
use crate::input::{check_lengths, numbers_of, points_of};
use crate::output::{self, SolveReport};

/// Keys a line may have besides the `RobustOptions` field names.
const EXTRA_KEYS: [&str; 3] = ["src", "dst", "id"];

#[derive(Serialize)]
struct Solved<'a> {
    line: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    id: Option<&'a Value>,
    #[serde(flatten)]
    report: &'a SolveReport,
}

#[derive(Serialize)]
struct Failed<'a> {
    line: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    id: Option<&'a Value>,
    error: String,
}

/// A parsed line.
struct Problem {
    src: Vec<homog_core::Point2>,
    dst: Vec<homog_core::Point2>,
    quality: Option<Vec<f64>>,
    solver: Solver,
}

fn get_f64(obj: &Map<String, Value>, key: &str) -> Result<Option<f64>, String> {
    obj.get(key)
        .map(|v| {
            v.as_f64()
                .ok_or_else(|| format!("\"{key}\" must be a number"))
        })
        .transpose()
}

fn get_u64(obj: &Map<String, Value>, key: &str) -> Result<Option<u64>, String> {
    obj.get(key)
        .map(|v| {
            v.as_u64()
                .ok_or_else(|| format!("\"{key}\" must be a non-negative integer"))
        })
        .transpose()
}

fn get_usize(obj: &Map<String, Value>, key: &str) -> Result<Option<usize>, String> {
    get_u64(obj, key)?
        .map(|v| usize::try_from(v).map_err(|_| format!("\"{key}\" is too large")))
        .transpose()
}

fn parse_problem(obj: &Map<String, Value>, defaults: &MethodSpec) -> Result<Problem, String> {
    if let Some(k) = obj.keys().find(|k| {
        !homog_core::RobustOptions::FIELD_NAMES.contains(&k.as_str())
            && !EXTRA_KEYS.contains(&k.as_str())
    }) {
        return Err(format!(
            "unknown key \"{k}\" (expected {}, {})",
            EXTRA_KEYS.join(", "),
            homog_core::RobustOptions::FIELD_NAMES.join(", ")
        ));
    }
    let src = points_of(obj, "src")?;
    let dst = points_of(obj, "dst")?;
    check_lengths(("src", src.len()), ("dst", dst.len()))?;
    let mut spec = *defaults;
    if let Some(m) = obj.get("method") {
        let s = m.as_str().ok_or("\"method\" must be a string")?;
        spec.method = MethodArg::from_str(s, false).map_err(|_| {
            format!("unknown method \"{s}\" (expected gauss-jordan, exact, dlt, ransac, msac, magsac, lo-ransac or lmeds)")
        })?;
    }
    spec.threshold = get_f64(obj, "threshold")?.or(spec.threshold);
    spec.confidence = get_f64(obj, "confidence")?.or(spec.confidence);
    spec.max_iterations = get_usize(obj, "max_iterations")?.or(spec.max_iterations);
    spec.min_iterations = get_usize(obj, "min_iterations")?.or(spec.min_iterations);
    spec.max_sample_draws = get_usize(obj, "max_sample_draws")?.or(spec.max_sample_draws);
    spec.seed = get_u64(obj, "seed")?.or(spec.seed);
    if let Some(r) = obj.get("refine") {
        spec.refine = Some(r.as_bool().ok_or("\"refine\" must be true or false")?);
    }
    let quality = match obj.get("quality") {
        None | Some(Value::Null) => None,
        Some(_) => {
            let q = numbers_of(obj, "quality")?;
            check_lengths(("quality", q.len()), ("src", src.len()))?;
            Some(q)
        }
    };
    let solver = spec.resolve(Naming::Keys, quality.is_some())?;
    Ok(Problem {
        src,
        dst,
        quality,
        solver,
    })
}

/// Solve one line: its JSON output and its status.
fn solve_line(line: usize, text: &str, defaults: &MethodSpec) -> (String, Status) {
    let failed = |id: Option<&Value>, error: String, status: Status| {
        let json = serde_json::to_string(&Failed { line, id, error }).unwrap_or_default();
        (json, status)
    };
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            let msg = e.to_string();
            let msg = msg.rfind(" at line ").map_or(msg.as_str(), |i| &msg[..i]);
            return failed(
                None,
                format!("malformed JSON at column {}: {msg}", e.column()),
                Status::Error,
            );
        }
    };
    let Some(obj) = value.as_object() else {
        return failed(None, "expected a JSON object".into(), Status::Error);
    };
    let id = obj.get("id");
    let problem = match parse_problem(obj, defaults) {
        Ok(p) => p,
        Err(e) => return failed(id, e, Status::Error),
    };
    match solve::solve(
        &problem.src,
        &problem.dst,
        problem.quality.as_deref(),
        &problem.solver,
    ) {
        Ok(report) => {
            let json = serde_json::to_string(&Solved {
                line,
                id,
                report: &report,
            })
            .unwrap_or_default();
            (json, Status::Success)
        }
        Err(e) => {
            let status = if exit_code_of(&e) == 1 {
                Status::NoModel
            } else {
                Status::Error
            };
            failed(id, format!("{e:#}"), status)
        }
    }
}

fn progress_bar(len: usize, quiet: bool) -> ProgressBar {
    if quiet || !io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} problems, {elapsed} (eta {eta})")
    {
        pb.set_style(style);
    }
    pb
}

/// Run `homog batch`.
pub fn run(cfg: &BatchConfig) -> Result<Status> {
    let name = cfg.input.name();
    let mut reader = cfg.input.open()?;
    let mut lines = Vec::new();
    let mut buf = String::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        let n = reader
            .read_line(&mut buf)
            .with_context(|| format!("{name}:{}", line_no + 1))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let t = buf.trim();
        if !t.is_empty() && !t.starts_with('#') {
            lines.push((line_no, t.to_string()));
        }
    }
    let pb = progress_bar(lines.len(), cfg.quiet);
    let solve_all = || -> Vec<(String, Status)> {
        lines
            .par_iter()
            .map(|(k, text)| {
                let r = solve_line(*k, text, &cfg.defaults);
                pb.inc(1);
                r
            })
            .collect()
    };
    let results = match cfg.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("starting the worker threads")?
            .install(solve_all),
        None => solve_all(),
    };
    pb.finish_and_clear();

    let mut out = output::stdout();
    for (json, _) in &results {
        out.write_all(json.as_bytes())?;
        out.write_all(b"\n")?;
    }
    out.flush()?;
    let malformed = results.iter().filter(|r| r.1 == Status::Error).count();
    let no_model = results.iter().filter(|r| r.1 == Status::NoModel).count();
    if malformed + no_model > 0 && !cfg.quiet {
        let _ = writeln!(
            io::stderr(),
            "homog: batch: {} of {} problems failed ({malformed} malformed, {no_model} with no model)",
            malformed + no_model,
            results.len()
        );
    }
    Ok(results.iter().map(|r| r.1).max().unwrap_or(Status::Success))
}
