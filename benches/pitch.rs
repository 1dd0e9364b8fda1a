//! criterion: the tira-teima's calibration + offside verdict with its interval, from 20 clicks
//! (first order) and from 4 clicks (first order, and the image-space sampling that the
//! automatic rule picks at exactly 4 landmarks).
//!
//! cargo bench --bench pitch
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, Criterion};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::{
    calibrate_pitch, Attacking, CalibrationOptions, Click, Pitch, UncertaintyMethod,
};
use homog_core::Point2;
use std::hint::black_box;

fn tira_teima(c: &mut Criterion) {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [52.5, -45.0, 30.0],
        Point2::new(70.0, 34.0),
        60.0,
        1920,
        1080,
    )
    .unwrap();
    // 20 clicks: the visible landmarks, then visible pitch points of a 5 m grid.
    let mut clicks: Vec<Click> = cam
        .visible_landmarks(&pitch, 10.0)
        .iter()
        .map(|(l, q)| Click::landmark(&pitch, l.name, *q).unwrap())
        .collect();
    'grid: for i in 0..22 {
        for j in 0..14 {
            if clicks.len() >= 20 {
                break 'grid;
            }
            let p = Point2::new(2.5 + 5.0 * f64::from(i), 2.0 + 5.0 * f64::from(j));
            if let Some(q) = cam.project(p).filter(|q| cam.in_image(*q, 10.0)) {
                clicks.push(Click::point(p, q));
            }
        }
    }
    clicks.truncate(20);
    assert_eq!(clicks.len(), 20);
    let four: Vec<Click> = [
        "centre_mark",
        "right_penalty_area_top_corner",
        "right_penalty_area_bottom_corner",
        "right_penalty_mark",
    ]
    .iter()
    .map(|n| Click::landmark(&pitch, n, cam.project(pitch.landmark(n).unwrap()).unwrap()).unwrap())
    .collect();
    let px = |x: f64, y: f64| cam.project(Point2::new(x, y)).unwrap();
    let (att, defs, ball) = (
        px(90.0, 30.0),
        [px(102.0, 34.0), px(88.5, 44.0)],
        px(75.0, 20.0),
    );
    let mut g = c.benchmark_group("pitch_calibrate_offside");
    let cases = [
        ("20_clicks_first_order", &clicks, UncertaintyMethod::Auto),
        ("4_clicks_first_order", &four, UncertaintyMethod::FirstOrder),
        ("4_clicks_sampled", &four, UncertaintyMethod::Auto),
    ];
    for (name, cl, method) in cases {
        let opts = CalibrationOptions {
            uncertainty: method,
            ..CalibrationOptions::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                let cal = calibrate_pitch(black_box(cl), &opts).unwrap();
                black_box(
                    cal.offside(att, &defs, Some(ball), Attacking::Right)
                        .unwrap(),
                )
            });
        });
    }
    g.finish();
}

criterion_group!(benches, tira_teima);
criterion_main!(benches);
