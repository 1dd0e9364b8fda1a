//! The one integration-test binary of homog-core (ripgrep / nalgebra style).
#![allow(
    clippy::float_cmp,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs
)]

mod bad_input;
mod common;
mod covariance;
mod duplicates;
mod golden;
mod pitch;
mod pitch_pictures;
mod props;
mod ransac;
mod real_data;
mod reliability;
mod robot;
mod robot_image;
mod robust_golden;
mod scale;
mod solvers;
mod workspace_memory;
