//! `homog solve`: correspondences → H (and the robust report).

use std::io::{IsTerminal, Write};

use anyhow::{bail, Result};
use homog_core::{
    estimate_homography, homography_4pt, homography_dlt, homography_gauss_jordan,
    refine_homography, Homography, Normalization, Point2, RefineOptions, RobustOptions,
};

use crate::cmd::Status;
use crate::config::{SolveConfig, Solver, SolverMethod};
use crate::input::{read_correspondences, InputPath};
use crate::output::{self, DegeneracyJson, SolveReport};

/// What `homog solve` prints to stderr before it waits for correspondences typed on a terminal
/// (otherwise a user who forgot the FILE sees nothing happen).
pub const STDIN_HINT: &str = "homog solve: reading correspondences from the terminal \
     (x_src y_src x_dst y_dst a line, Ctrl-D to end); pass a FILE or pipe one in (see --help)";

/// The hint to print: only when the input is standard input and that is a terminal.
pub fn stdin_hint(input: &InputPath, stdin_is_terminal: bool) -> Option<&'static str> {
    (input.is_stdin() && stdin_is_terminal).then_some(STDIN_HINT)
}

/// Run `homog solve`.
pub fn run(cfg: &SolveConfig) -> Result<Status> {
    if let Some(hint) = stdin_hint(&cfg.input, std::io::stdin().is_terminal()) {
        eprintln!("{hint}");
    }
    let data = read_correspondences(
        &cfg.input,
        cfg.columns.as_deref(),
        cfg.quality_column.as_ref(),
    )?;
    let report = solve(&data.src, &data.dst, data.quality.as_deref(), &cfg.solver)?;
    let mut out = output::stdout();
    output::write_h(&mut out, cfg.format, &report.h, &report)?;
    out.flush()?;
    Ok(Status::Success)
}

fn exactly_four(n: usize, method: &str) -> Result<()> {
    // Fewer than 4 is left to homog-core's TooFewPoints.
    if n > 4 {
        bail!(
            "method {method} takes exactly 4 correspondences, got {n} (use dlt or a robust method)"
        );
    }
    Ok(())
}

/// Solve one problem. Core errors are kept in the error chain (for the exit code).
pub fn solve(
    src: &[Point2],
    dst: &[Point2],
    quality: Option<&[f64]>,
    solver: &Solver,
) -> Result<SolveReport> {
    let n = src.len();
    let scaled = |h: &Homography| h.normalized(solver.normalize.unwrap_or(Normalization::H33));
    Ok(match solver.method {
        SolverMethod::GaussJordan => {
            exactly_four(n, "gauss-jordan")?;
            let sol = homography_gauss_jordan(src, dst)?;
            let h = match solver.normalize {
                None => Homography::from_matrix_unnormalized(sol.h)?,
                Some(how) => Homography::from_matrix_unnormalized(sol.h)?.normalized(how),
            };
            let mut r =
                SolveReport::basic(h.to_rows(), h.normalization().as_str(), "gauss-jordan", n);
            r.scales = Some(sol.scales);
            r
        }
        SolverMethod::Exact => {
            exactly_four(n, "exact")?;
            let h = scaled(&homography_4pt(src, dst)?);
            SolveReport::basic(h.to_rows(), h.normalization().as_str(), "exact", n)
        }
        SolverMethod::Dlt { refine } => {
            let h = homography_dlt(src, dst, None)?;
            if refine {
                let r = refine_homography(src, dst, &h, &RefineOptions::default())?;
                let h = scaled(&r.h);
                let mut rep = SolveReport::basic(h.to_rows(), h.normalization().as_str(), "dlt", n);
                rep.rms = Some(r.rms);
                // nalgebra converts a matrix to its columns: the transpose's are the rows
                let rows: [[f64; 9]; 9] = r.covariance.transpose().into();
                rep.covariance = Some(rows.to_vec());
                rep
            } else {
                let h = scaled(&h);
                SolveReport::basic(h.to_rows(), h.normalization().as_str(), "dlt", n)
            }
        }
        SolverMethod::Robust(o) => {
            let opts = RobustOptions { quality, ..o };
            let r = estimate_homography(src, dst, &opts)?;
            let h = scaled(&r.h);
            let mut rep = SolveReport::basic(
                h.to_rows(),
                h.normalization().as_str(),
                o.method.as_str(),
                n,
            );
            rep.num_inliers = Some(r.num_inliers);
            rep.inliers = Some(r.inliers);
            rep.iterations = Some(r.iterations);
            rep.sample_draws = Some(r.sample_draws);
            rep.score = Some(r.score);
            rep.lo_runs = Some(r.lo_runs);
            rep.rms = Some(r.rms);
            rep.stop_reason = Some(r.stop_reason.as_str());
            rep.degeneracy = Some(DegeneracyJson::from(r.degeneracy));
            rep
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stdin_hint_only_for_a_terminal_on_standard_input() {
        assert_eq!(stdin_hint(&InputPath::Stdin, true), Some(STDIN_HINT));
        assert_eq!(stdin_hint(&InputPath::Stdin, false), None);
        assert_eq!(stdin_hint(&InputPath::File("m.txt".into()), true), None);
        assert!(!STDIN_HINT.contains('\n'));
    }
}
