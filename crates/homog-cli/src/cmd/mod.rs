//! One file per subcommand. Each `run` returns the [`Status`] that becomes the exit code;
//! errors go back to `main.rs`, which prints them and picks the code.

pub mod batch;
pub mod compose;
pub mod demo;
pub mod demo_robot;
pub mod demo_section;
pub mod demo_tira_teima;
pub mod invert;
pub mod offside;
pub mod pitch;
pub mod project;
pub mod robot;
pub mod serve;
pub mod solve;
pub mod warp;

use anyhow::Result;

use crate::config::Config;

/// How a command ended; the value is the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// 0: success.
    Success = 0,
    /// 1: valid input but no model (`homog_core::Error::is_no_model`).
    NoModel = 1,
    /// 2: usage, I/O, parse or any other error.
    Error = 2,
}

impl Status {
    /// The process exit code.
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// Run a resolved command.
pub fn run(cfg: Config) -> Result<Status> {
    match cfg {
        Config::Solve(c) => solve::run(&c),
        Config::Project(c) => project::run(&c),
        Config::Invert(c) => invert::run(&c),
        Config::Compose(c) => compose::run(&c),
        Config::Warp(c) => warp::run(&c),
        Config::Batch(c) => batch::run(&c),
        Config::Demo => demo::run(),
        Config::Pitch(a) => pitch::run(&a),
        Config::Offside(a) => offside::run_offside(&a),
        Config::Distance(a) => offside::run_distance(&a),
        Config::Robot(a) => robot::run(&a),
        Config::Serve(a) => serve::run(&a),
    }
}
