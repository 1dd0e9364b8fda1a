//! criterion: robot detection on a rendered 640×480 image (target < 20 ms) and the whole
//! calibration from two PNG files — decode, detect, calibrate (target < 50 ms).
//!
//! cargo bench --bench robot_detect
#![allow(clippy::expect_used, clippy::panic)] // a benchmark may stop on a broken setup

use criterion::{criterion_group, criterion_main, Criterion};
use homog_core::image_io::read_image;
use homog_core::robot::detect::{detect_robot, DetectOptions};
use homog_core::robot::from_images::calibrate_from_images;
use homog_core::robot::render::RobotScene;
use homog_core::robot::{CalibrationOptions, CameraPose, Intrinsics};
use image::DynamicImage;
use std::hint::black_box;

fn robot_detect(c: &mut Criterion) {
    let k = Intrinsics::new(380.0, 319.5, 239.5).expect("valid intrinsics");
    let pose = CameraPose::from_angles(2000.0, 0.6, 1.5, 0.01, [-1300.0, 50.0]).expect("a pose");
    let dir = std::env::temp_dir().join(format!("homog_bench_robot_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let paths: Vec<_> = [[0.0, 0.0], [500.0, 0.0]]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let img = RobotScene::new(k, pose, 180.0, 200.0, *p)
                .render()
                .expect("rendered")
                .image;
            let path = dir.join(format!("robot_{}.png", i + 1));
            img.save(&path).expect("saved");
            path
        })
        .collect();
    let first = read_image(&paths[0]).expect("decoded");
    let opts = DetectOptions::default();
    let mut cal = CalibrationOptions::new(180.0);
    cal.robot_height_mm = 200.0;
    cal.displacement_mm = Some(500.0);

    let mut g = c.benchmark_group("robot");
    g.sample_size(20);
    g.bench_function("detect_640x480", |b| {
        b.iter(|| detect_robot(black_box(&first), &opts).ok());
    });
    g.bench_function("calibrate_from_two_png_files", |b| {
        b.iter(|| {
            let images: Vec<DynamicImage> = paths
                .iter()
                .map(|p| read_image(p).expect("decoded"))
                .collect();
            calibrate_from_images(black_box(&images), 380.0, None, &cal, &opts).ok()
        });
    });
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, robot_detect);
criterion_main!(benches);
