//! Median wall time of `estimate_homography` per configuration and method variant, with the
//! loop's statistics — a quick check without criterion:
//!
//! cargo run --release -p homog-core --features synth --example robust_timing
#![allow(clippy::expect_used, clippy::panic)] // a example may stop on a broken setup
use homog_core::synth::Problem;
use homog_core::{estimate_homography, RobustMethod, RobustOptions};
use std::time::Instant;

fn main() {
    for (n, ratio) in [(200usize, 0.3), (1000, 0.5), (1000, 0.8), (5000, 0.5)] {
        let problems: Vec<Problem> = (0..20)
            .map(|s| Problem::generate(n, ratio, 1.0, s))
            .collect();
        for (name, opts) in [
            ("lo-ransac", RobustOptions::default()),
            (
                "lo-ransac, refine=false",
                RobustOptions {
                    refine: false,
                    ..Default::default()
                },
            ),
            (
                "msac",
                RobustOptions {
                    method: RobustMethod::Msac,
                    ..Default::default()
                },
            ),
        ] {
            let mut times = Vec::new();
            let (mut iterations, mut e_gt, mut fails) = (0usize, 0.0, 0usize);
            for rep in 0..5 {
                for p in &problems {
                    let t = Instant::now();
                    let r = estimate_homography(&p.src, &p.dst, &opts);
                    times.push(t.elapsed().as_secs_f64() * 1e6);
                    if rep == 0 {
                        match r {
                            Ok(r) if p.error_to_truth(&r.h) < 5.0 => {
                                iterations += r.iterations;
                                e_gt += p.error_to_truth(&r.h);
                            }
                            _ => fails += 1,
                        }
                    }
                }
            }
            times.sort_by(f64::total_cmp);
            let ok = (problems.len() - fails).max(1);
            println!(
                "N={n:5} outliers={:3.0}% {name:24} median {:8.1} µs  iterations {:6}  e_gt {:.3} px  fails {fails}",
                ratio * 100.0,
                times[times.len() / 2],
                iterations / ok,
                e_gt / ok as f64
            );
        }
    }
}
