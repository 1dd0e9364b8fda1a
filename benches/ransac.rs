//! criterion: the whole robust loop at the (N, outlier ratio) configurations, fixed
//! seeds, every method.
//!
//! cargo bench --bench ransac
//! HOMOG_FORCE_BASELINE=1 cargo bench --bench ransac     (the portable SSE2 path)
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use homog_core::synth::Problem;
use homog_core::{estimate_homography, RobustMethod, RobustOptions};
use std::hint::black_box;

fn robust(c: &mut Criterion) {
    let mut g = c.benchmark_group("estimate_homography");
    g.sample_size(30);
    for (n, ratio) in [(200usize, 0.3), (1000, 0.5), (1000, 0.8), (5000, 0.5)] {
        // 8 problems per configuration, cycled, so one lucky seed does not decide the number
        let problems: Vec<Problem> = (0..8)
            .map(|s| Problem::generate(n, ratio, 1.0, s))
            .collect();
        let variants = [
            (RobustMethod::LoRansac, true),
            (RobustMethod::LoRansac, false),
            (RobustMethod::Msac, true),
            (RobustMethod::Magsac, true),
            (RobustMethod::Ransac, true),
        ];
        for (method, refine) in variants {
            if (method != RobustMethod::LoRansac || !refine) && !(n == 1000 && ratio == 0.5) {
                continue;
            }
            let name = if refine {
                method.as_str().to_owned()
            } else {
                format!("{method}-no-refine")
            };
            let id = BenchmarkId::new(name, format!("{n}/{:.0}%", ratio * 100.0));
            let mut k = 0usize;
            g.bench_function(id, |b| {
                b.iter(|| {
                    let p = &problems[k % problems.len()];
                    k += 1;
                    let opts = RobustOptions {
                        method,
                        refine,
                        ..Default::default()
                    };
                    estimate_homography(black_box(&p.src), black_box(&p.dst), &opts).ok()
                });
            });
        }
    }
    g.finish();
}

criterion_group!(benches, robust);
criterion_main!(benches);
