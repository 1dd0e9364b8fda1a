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
mod image_files;
mod offside_json;
mod output;
mod serve;

use homog_cli::{input, robot_input, scene};

use std::io::{self, Write};
use std::process::ExitCode;

use clap::Parser;

/// True when the error is a write to a closed pipe.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}

/// The exit code of an error: 0 for a broken pipe, 1 for a core "no model" error, else 2.
pub fn exit_code_of(err: &anyhow::Error) -> u8 {
    if is_broken_pipe(err) {
        return 0;
    }
    let no_model = err.chain().any(|c| {
        c.downcast_ref::<homog_core::Error>()
            .is_some_and(homog_core::Error::is_no_model)
    });
    if no_model {
        1
    } else {
        2
    }
}

/// Messages are one line.
fn one_line(msg: &str) -> String {
    msg.split(['\n', '\r'])
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn exit_codes() {
        let no_model = anyhow::Error::new(homog_core::Error::NoConsensus {
            iterations: 5,
            needed: 5,
        });
        assert_eq!(exit_code_of(&no_model), 1);
        let degenerate: anyhow::Result<()> =
            Err(homog_core::Error::Degenerate { reason: "x".into() }.into());
        assert_eq!(exit_code_of(&degenerate.context("pts.txt").unwrap_err()), 1);
        let few = anyhow::Error::new(homog_core::Error::TooFewPoints { needed: 4, got: 3 });
        assert_eq!(exit_code_of(&few), 2);
        assert_eq!(exit_code_of(&anyhow::anyhow!("pts.txt:3: bad")), 2);
        let pipe =
            anyhow::Error::new(io::Error::from(io::ErrorKind::BrokenPipe)).context("writing");
        assert_eq!(exit_code_of(&pipe), 0);
    }

    #[test]
    fn messages_are_one_line() {
        assert_eq!(one_line("a\n  b\r\n\nc"), "a b c");
    }
}
