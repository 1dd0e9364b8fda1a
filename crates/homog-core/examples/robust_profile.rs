//! Run `estimate_homography` repeatedly on one configuration, for a profiler:
//!
//! cargo build --release -p homog-core --features synth --example robust_profile
//! valgrind --tool=callgrind target/release/examples/robust_profile 1000 0.5 20 [norefine] [cold]
//!
//! `cold` sweeps 4 MB of memory between estimates (as another library's call would), so that a
//! cache simulation (`--cache-sim=yes`) counts what one estimate brings back from memory.
#![allow(clippy::expect_used, clippy::panic)] // a example may stop on a broken setup
use homog_core::synth::Problem;
use homog_core::{estimate_homography, RobustOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(1000, |s| s.parse().expect("N"));
    let ratio: f64 = args
        .get(2)
        .map_or(0.5, |s| s.parse().expect("outlier ratio"));
    let count: u64 = args
        .get(3)
        .map_or(20, |s| s.parse().expect("problem count"));
    let opts = RobustOptions {
        refine: args.get(4).is_none_or(|s| s != "norefine"),
        ..Default::default()
    };
    let problems: Vec<Problem> = (0..count)
        .map(|s| Problem::generate(n, ratio, 1.0, s))
        .collect();
    let cold = args.iter().any(|a| a == "cold");
    let mut sweep = vec![0u64; if cold { 1 << 19 } else { 0 }];
    let mut inliers = 0;
    for p in &problems {
        for (i, w) in sweep.iter_mut().enumerate() {
            *w = w.wrapping_add(i as u64);
        }
        inliers += estimate_homography(&p.src, &p.dst, &opts).map_or(0, |r| r.num_inliers);
    }
    println!("{inliers} {}", sweep.iter().fold(0u64, |a, &w| a ^ w));
}
