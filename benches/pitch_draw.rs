//! criterion: the tira-teima pictures on a 1920×1080 synthetic broadcast frame — drawing the
//! offside overlay (markings through H, landmarks with labels, the two lines and the verdict),
//! the bird's-eye view over the rectified frame, rendering the frame itself, and the line snap
//! from a 1 px-off calibration.
//!
//! cargo bench --bench pitch_draw
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, Criterion};
use homog_core::pitch::birds_eye::{birds_eye, BirdsEyeOptions};
use homog_core::pitch::overlay::{ClickedLandmark, OffsideMark, Overlay};
use homog_core::pitch::render::{render_broadcast_frame, Figure, RenderOptions};
use homog_core::pitch::snap::{snap_to_lines, SnapOptions};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::Pitch;
use homog_core::{homography_dlt, Point2};
use image::Rgb;
use std::hint::black_box;

fn pictures(c: &mut Criterion) {
    let pitch = Pitch::default();
    let cam = BroadcastCamera::new(
        [62.0, -42.0, 24.0],
        Point2::new(86.0, 32.0),
        42.0,
        1920,
        1080,
    )
    .unwrap();
    let attacker = Point2::new(88.3, 27.0);
    let defenders = [Point2::new(103.5, 34.0), Point2::new(88.0, 41.0)];
    let kit = |feet, shirt| Figure {
        feet,
        shirt: Rgb(shirt),
        shorts: Rgb([240, 240, 240]),
    };
    let figures = [
        kit(attacker, [200, 30, 40]),
        kit(defenders[0], [30, 70, 190]),
        kit(defenders[1], [30, 70, 190]),
    ];
    let opts = RenderOptions::default();
    let frame = render_broadcast_frame(&pitch, &cam.h, 1920, 1080, &figures, None, &opts).unwrap();
    let mut overlay = Overlay::new(pitch, cam.h);
    for (l, q) in cam.visible_landmarks(&pitch, 10.0) {
        overlay.landmarks.push(ClickedLandmark {
            name: l.name.to_string(),
            pitch: l.position,
            image: q,
            residual_px: 0.7,
        });
    }
    overlay.attackers.push(attacker);
    overlay.defenders.extend(defenders);
    overlay.offside = Some(OffsideMark {
        line_x: 88.0,
        attacker,
        margin_m: 0.3,
        ci95_m: (0.16, 0.45),
        verdict: "OFFSIDE".into(),
    });
    c.bench_function("draw offside overlay 1920x1080", |b| {
        b.iter_batched_ref(
            || frame.clone(),
            |img| overlay.draw(black_box(img)).unwrap(),
            criterion::BatchSize::LargeInput,
        );
    });
    c.bench_function("bird's-eye view over the frame (920x624)", |b| {
        b.iter(|| {
            birds_eye(
                black_box(&overlay),
                Some(&frame),
                &BirdsEyeOptions::default(),
            )
            .unwrap()
        });
    });
    c.bench_function("render broadcast frame 1920x1080", |b| {
        b.iter(|| {
            render_broadcast_frame(&pitch, black_box(&cam.h), 1920, 1080, &figures, None, &opts)
                .unwrap()
        });
    });
    // A calibration about a pixel off: the visible landmarks nudged by a fixed pattern.
    let vis = cam.visible_landmarks(&pitch, 10.0);
    let src: Vec<Point2> = vis.iter().map(|(l, _)| l.position).collect();
    let dst: Vec<Point2> = vis
        .iter()
        .enumerate()
        .map(|(i, (_, q))| q + nalgebra::Vector2::new((i % 3) as f64 - 1.0, (i % 2) as f64 - 0.5))
        .collect();
    let clicked = homography_dlt(&src, &dst, None).unwrap();
    c.bench_function("line snap 1920x1080", |b| {
        b.iter(|| {
            snap_to_lines(&frame, &pitch, black_box(&clicked), &SnapOptions::default()).unwrap()
        });
    });
}

criterion_group!(benches, pictures);
criterion_main!(benches);
