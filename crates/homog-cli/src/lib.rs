//! The input side of the `homog` command-line tool as a library: the point-file, H-file and
//! scene-file parsers. The binary (`src/main.rs`) is the only intended user; the fuzz targets
//! and the bad-input tests call these parsers directly, without a process per input.

#![deny(clippy::indexing_slicing)] // every byte here comes from a user file

pub mod input;
pub mod robot_input;
pub mod scene;
