//! criterion: robot calibration from two rim ellipses (fit of ~300 rim points each, circle
//! poses, hypothesis search), and the calibration alone from two conics.
//!
//! cargo bench --bench robot
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, Criterion};
use homog_core::robot::{
    calibrate_camera, fit_ellipse, CalibrationOptions, CameraPose, Ellipse, Intrinsics,
};
use homog_core::Point2;
use std::hint::black_box;

fn robot(c: &mut Criterion) {
    let k = Intrinsics {
        focal_px: 800.0,
        cx: 320.0,
        cy: 240.0,
    };
    let cam = CameraPose::from_angles(
        1300.0,
        48f64.to_radians(),
        -15f64.to_radians(),
        0.0,
        [800.0, -1200.0],
    )
    .expect("a valid pose");
    let conics: Vec<_> = [[0.0, 0.0], [900.0, 0.0]]
        .iter()
        .map(|p| cam.circle_conic(&k, *p, 150.0).expect("an ellipse"))
        .collect();
    // Rim points at ~1 px spacing with a deterministic ±0.3 px wobble.
    let rims: Vec<Vec<Point2>> = conics
        .iter()
        .map(|c| {
            let e = Ellipse::from_conic(c).expect("an ellipse");
            let n = (2.0 * std::f64::consts::PI * e.axes[0]).ceil() as usize;
            (0..n)
                .map(|i| {
                    let p = e.point_at(2.0 * std::f64::consts::PI * i as f64 / n as f64);
                    let k = i as f64;
                    Point2::new(p.x + 0.3 * (5.0 * k).cos(), p.y + 0.3 * (3.0 * k).sin())
                })
                .collect()
        })
        .collect();
    let mut opts = CalibrationOptions::new(150.0);
    opts.displacement_mm = Some(900.0);
    let mut g = c.benchmark_group("robot");
    g.bench_function("calibrate_two_conics", |b| {
        b.iter(|| calibrate_camera(black_box(&conics), &k, &opts).ok());
    });
    g.bench_function("fit_two_rims_and_calibrate", |b| {
        b.iter(|| {
            let fitted: Vec<_> = black_box(&rims)
                .iter()
                .filter_map(|r| fit_ellipse(r).ok().map(|e| e.conic))
                .collect();
            calibrate_camera(&fitted, &k, &opts).ok()
        });
    });
    g.finish();
}

criterion_group!(benches, robot);
criterion_main!(benches);
