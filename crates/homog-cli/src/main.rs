//! `homog`: the command-line tool of homog (planar homography estimation).
//!
//! `main` only maps results to exit codes:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success (also: stdout closed early, e.g. `homog project … \| head -1`) |
//! | 1 | valid input, but no model: `homog_core::Error::is_no_model()` (Degenerate, NoConsensus) |
//! | 2 | usage, I/O, parse and every other error |
//!
//! Errors are one line on stderr: `homog: error: points.csv:17: expected 4 numbers, found 3`.

#![deny(clippy::indexing_slicing)] // user files and HTTP requests are read here

mod cli;
mod cmd;
mod config;
mod exit;
mod image_files;
mod offside_json;
mod output;
mod serve;

use homog_cli::{input, robot_input, scene};

use std::io::{self, Write};
use std::process::ExitCode;

use clap::Parser;

use exit::{exit_code_of, one_line};

/// clap's own error, as one line (help and version are printed as clap formats them).
fn clap_exit(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(2)
        }
        _ => {
            let text = e.render().to_string();
            let lines: Vec<&str> = text
                .lines()
                .take_while(|l| !l.starts_with("Usage:"))
                .filter(|l| !l.starts_with("For more information"))
                .collect();
            let msg = one_line(&lines.join("\n"));
            let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
            let _ = writeln!(io::stderr(), "homog: error: {msg} (see --help)");
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let opts = match cli::Opts::try_parse() {
        Ok(o) => o,
        Err(e) => return clap_exit(&e),
    };
    match config::Config::from_opts(opts).and_then(cmd::run) {
        Ok(status) => ExitCode::from(status.code()),
        Err(err) => {
            let code = exit_code_of(&err);
            if code != 0 {
                let _ = writeln!(
                    io::stderr(),
                    "homog: error: {}",
                    one_line(&format!("{err:#}"))
                );
            }
            ExitCode::from(code)
        }
    }
}
