//! `homog serve`: the tira-teima as a local web page (the server is `crate::serve`).

use anyhow::Result;

use crate::cli::serve::ServeArgs;
use crate::cmd::Status;

/// Run `homog serve` until interrupted.
pub fn run(args: &ServeArgs) -> Result<Status> {
    crate::serve::run(&args.host, args.port, args.open)?;
    Ok(Status::Success)
}
