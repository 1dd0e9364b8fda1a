//! criterion: a 1920×1080 RGB bilinear warp (the CLI's `homog warp`; target well under 100 ms).
//!
//! cargo bench --bench warp
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, Criterion};
use homog_core::warp::warp_image;
use homog_core::Homography;
use image::{DynamicImage, Rgb, RgbImage};
use std::hint::black_box;

fn warp(c: &mut Criterion) {
    let (w, h) = (1920u32, 1080u32);
    let img = DynamicImage::ImageRgb8(RgbImage::from_fn(w, h, |x, y| {
        Rgb([(x * 7 + y) as u8, (y * 3) as u8, (x ^ y) as u8])
    }));
    let hom = Homography::from_rows([[0.9, 0.05, 30.0], [-0.04, 0.95, 20.0], [2e-5, 1e-5, 1.0]])
        .expect("a valid homography");
    let mut g = c.benchmark_group("warp");
    g.sample_size(10);
    g.bench_function("rgb8_1920x1080_bilinear", |b| {
        b.iter(|| warp_image(black_box(&img), &hom, w, h).ok());
    });
    g.finish();
}

criterion_group!(benches, warp);
criterion_main!(benches);
