//! criterion: the minimal solver (with its checks), the DLT on both back ends, one scoring
//! pass and the LM refinement.
//!
//! cargo bench --bench solvers            (add `-- --save-baseline main` to keep a baseline)
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use homog_core::synth::Problem;
use homog_core::{homography_dlt_with, refine_homography, solve_4pt, DltBackend, RefineOptions};
use std::hint::black_box;

/// Four points as the minimal solver takes them.
type Sample = [[f64; 2]; 4];

fn minimal(c: &mut Criterion) {
    // 1024 well-conditioned samples from exact data
    let p = Problem::generate(4096, 0.0, 0.0, 1);
    let samples: Vec<(Sample, Sample)> = (0..1024)
        .map(|k| {
            let s = std::array::from_fn(|i| [p.src[4 * k + i].x, p.src[4 * k + i].y]);
            let d = std::array::from_fn(|i| [p.dst[4 * k + i].x, p.dst[4 * k + i].y]);
            (s, d)
        })
        .collect();
    let mut g = c.benchmark_group("homography_4pt");
    g.throughput(Throughput::Elements(samples.len() as u64));
    g.bench_function("closed_form_with_checks_x1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (s, d) in &samples {
                if let Ok(h) = solve_4pt(black_box(s), black_box(d)) {
                    acc += h[0];
                }
            }
            acc
        });
    });
    g.finish();
}

fn scoring(c: &mut Criterion) {
    use homog_core::robust::{msac_score, Isa, SoaData};
    let mut g = c.benchmark_group("score_one_hypothesis");
    for n in [200usize, 1000, 5000] {
        let p = Problem::generate(n, 0.5, 1.0, 4);
        let d = SoaData::from_points(&p.src, &p.dst);
        let h = p.h.to_row_major();
        let mut isas = vec![("sse2_baseline", Isa::Baseline)];
        if let isa @ Isa::Avx2Fma(_) = Isa::detect() {
            isas.push(("avx2_runtime", isa));
        }
        for (name, isa) in isas {
            g.bench_with_input(BenchmarkId::new(name, n), &d, |b, d| {
                b.iter(|| msac_score(isa, black_box(&h), black_box(d), 9.0));
            });
        }
    }
    g.finish();
}

fn dlt(c: &mut Criterion) {
    let mut g = c.benchmark_group("homography_dlt");
    g.sample_size(20);
    for n in [8usize, 32, 64, 100, 1_000, 10_000, 1_000_000] {
        let p = Problem::generate(n, 0.0, 1.0, 2);
        g.throughput(Throughput::Elements(n as u64));
        for (name, backend) in [
            ("nalgebra", DltBackend::Nalgebra),
            ("faer", DltBackend::Faer),
        ] {
            if n == 1_000_000 && backend == DltBackend::Nalgebra {
                continue; // a 2e6×9 dense SVD in nalgebra is not a sensible path
            }
            g.bench_with_input(BenchmarkId::new(name, n), &p, |b, p| {
                b.iter(|| {
                    homography_dlt_with(black_box(&p.src), black_box(&p.dst), None, backend).ok()
                });
            });
        }
    }
    g.finish();
}

fn refine(c: &mut Criterion) {
    let mut g = c.benchmark_group("refine_homography");
    for n in [100usize, 1000] {
        let p = Problem::generate(n, 0.0, 1.0, 3);
        let h0 = homography_dlt_with(&p.src, &p.dst, None, DltBackend::Auto).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| refine_homography(&p.src, &p.dst, &h0, &RefineOptions::default()).ok());
        });
    }
    g.finish();
}

criterion_group!(benches, minimal, scoring, dlt, refine);
criterion_main!(benches);
