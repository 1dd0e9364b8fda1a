//! The bodies of the fuzz targets: one `pub fn <target>(data: &[u8])` per target of
//! `fuzz/fuzz_targets/`, each feeding the bytes to an entry point of homog and asserting its
//! contract — no panic, and either a typed error or a finite, self-consistent result.
//!
//! The same functions run on stable in `tests/replay.rs`, over every stored corpus input
//! (`fuzz/corpus/<target>/`) and every minimised crash (`fuzz/regressions/<target>/`): that
//! replay is the regression test CI runs. How to run a target and add a regression:
//! `fuzz/README.md`.
//!
//! A failed assertion here is a bug in homog (or in the invariant stated): libFuzzer reports
//! it as a crash like any panic.
//!
//! ```
//! // any bytes are a valid input: the function panics only when homog breaks its contract
//! homog_fuzz::h_file(b"1 0 5\n0 1 0\n0 0 1\n");
//! homog_fuzz::h_file(&[0xff, 0x00, b'[', b'{']);
//! ```

// A fuzz target's contract is enforced by panicking: libFuzzer records a panic as a crash.
#![allow(clippy::panic, clippy::expect_used, clippy::unwrap_used)]

mod check;
mod estimators;
mod gen;
mod h_file;
mod image;
mod point_file;
mod robot;
mod scene;
mod temp;

pub use estimators::estimators;
pub use h_file::h_file;
pub use image::image;
pub use point_file::point_file;
pub use robot::robot;
pub use scene::scene;

/// The names of the targets, as in `fuzz/fuzz_targets/<name>.rs` and the corpus directories.
pub const TARGETS: [&str; 6] = [
    "h_file",
    "point_file",
    "scene",
    "robot",
    "image",
    "estimators",
];

/// Run the target called `name` on `data` (the replay test's dispatch).
///
/// ```
/// homog_fuzz::run("h_file", b"{\"H\": [1, 0, 0, 0, 1, 0, 0, 0, 1]}");
/// ```
///
/// # Panics
/// On an unknown `name`, or when the target's invariants fail.
pub fn run(name: &str, data: &[u8]) {
    match name {
        "h_file" => h_file(data),
        "estimators" => estimators(data),
        "point_file" => point_file(data),
        "scene" => scene(data),
        "robot" => robot(data),
        "image" => image(data),
        other => panic!("unknown fuzz target {other:?}"),
    }
}
