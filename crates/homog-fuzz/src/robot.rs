//! Target `robot`: the robot inputs (`homog_cli::robot_input`: ellipse files, floor files,
//! calibration JSON, the `--ellipse` and `x,y` flags) and the robot calibrations fed arbitrary
//! floats — `fit_ellipse`, `Ellipse::from_conic` / `from_parameters`, `circle_pose`,
//! `calibrate_camera` (conics of a camera drawn from the bytes, perturbed), `locate_*`, the
//! floor map `VirtualMap::fit` and its decomposition.
//!
//! The first byte picks the mode: 0–3 one of the file readers (the rest written to a temp
//! file), 4 the flag parsers, anything else the float mode.

use homog_cli::input::InputPath;
use homog_cli::robot_input::{
    parse_ellipse_spec, parse_pair, read_calibration, read_ellipses, read_floor,
};
use homog_core::robot::{
    calibrate_camera, circle_pose, fit_ellipse, CalibrationOptions, CameraPose, Ellipse,
    Intrinsics, RobotCalibration, VirtualMap,
};
use homog_core::Point2;
use nalgebra::Matrix3;

use crate::check;
use crate::gen::Gen;
use crate::temp::TempFile;

/// Run the robot target on `data`.
pub fn robot(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    match mode % 8 {
        0..=3 => files(mode % 4, rest),
        4 => flags(rest),
        _ => floats(rest),
    }
}

fn files(which: u8, body: &[u8]) {
    let file = TempFile::new(body, "txt");
    let input = InputPath::File(file.path().to_path_buf());
    let name = input.name();
    let fail = |e: anyhow::Error| {
        check::error(&e);
        assert!(
            format!("{e:#}").contains(&name),
            "error does not name the file: {e:#}"
        );
    };
    match which {
        0 | 1 => match read_ellipses(&input) {
            Ok(list) => list.iter().for_each(ellipse),
            Err(e) => fail(e),
        },
        2 => match read_floor(&input) {
            Ok((floor, image)) => {
                assert_eq!(floor.len(), image.len(), "floor/image lengths");
                floor
                    .iter()
                    .chain(&image)
                    .for_each(|p| check::finite_point(*p, "floor file"));
                floor_map(&floor, &image);
            }
            Err(e) => fail(e),
        },
        _ => match read_calibration(&input) {
            Ok(cal) => calibration(&cal, &[]),
            Err(e) => fail(e),
        },
    }
}

fn flags(body: &[u8]) {
    let text = String::from_utf8_lossy(body);
    match parse_ellipse_spec(&text) {
        Ok(e) => ellipse(&e),
        Err(e) => check::error(&e),
    }
    match parse_pair("--principal-point", &text) {
        Ok(p) => check::finite_point(p, "parse_pair"),
        Err(e) => check::error(&e),
    }
}

/// A valid ellipse: finite centre, positive finite semi-axes (major first), angle in [0, π),
/// unit-norm finite conic.
fn ellipse(e: &Ellipse) {
    check::finite_point(e.center, "ellipse centre");
    let [a, b] = e.axes;
    assert!(
        a.is_finite() && b > 0.0 && a >= b,
        "ellipse axes {:?}",
        e.axes
    );
    assert!(
        (0.0..std::f64::consts::PI).contains(&e.angle),
        "ellipse angle {}",
        e.angle
    );
    assert!(
        e.conic.iter().all(|x| x.is_finite()),
        "ellipse conic {}",
        e.conic
    );
    assert!(
        (e.conic.norm() - 1.0).abs() < 1e-9,
        "ellipse conic norm {}",
        e.conic.norm()
    );
    assert!(
        !e.residual.is_nan() && e.residual >= 0.0,
        "ellipse residual {}",
        e.residual
    );
}

fn floats(data: &[u8]) {
    let mut g = Gen::new(data);
    let k = Intrinsics {
        focal_px: if g.flag() { g.option(800.0) } else { 800.0 },
        cx: 320.0 + g.small(),
        cy: 240.0 + g.small(),
    };
    // An ellipse fitted to points on a noisy ellipse, or to arbitrary points.
    let n = g.upto(24);
    let points: Vec<Point2> = if g.flag() {
        let (c, a, b, t) = (g.point(), g.option(50.0), g.option(20.0), g.small());
        (0..n)
            .map(|i| {
                let s = i as f64 / n.max(1) as f64 * std::f64::consts::TAU;
                let noise = g.small() / 256.0;
                let (x, y) = (a * s.cos() + noise, b * s.sin());
                Point2::new(
                    c.x + x * t.cos() - y * t.sin(),
                    c.y + x * t.sin() + y * t.cos(),
                )
            })
            .collect()
    } else {
        g.points(n)
    };
    match fit_ellipse(&points) {
        Ok(e) => ellipse(&e),
        Err(e) => check::error(&e),
    }
    match Ellipse::from_parameters(g.point(), [g.option(40.0), g.option(30.0)], g.small()) {
        Ok(e) => ellipse(&e),
        Err(e) => check::error(&e),
    }
    let raw = Matrix3::from_fn(|_, _| g.small());
    match Ellipse::from_conic(&raw) {
        Ok(e) => ellipse(&e),
        Err(e) => check::error(&e),
    }
    match circle_pose(&raw, &k, g.option(150.0)) {
        Ok(p) => {
            assert!(
                p.distance_mm.is_finite(),
                "circle_pose distance {}",
                p.distance_mm
            );
            for c in &p.candidates {
                assert!(
                    c.normal
                        .iter()
                        .chain(c.centre_mm.iter())
                        .all(|x| x.is_finite()),
                    "circle_pose candidate"
                );
            }
        }
        Err(e) => check::error(&e),
    }

    // The camera calibration from the rims of a robot seen by a camera drawn from the bytes.
    let radius = if g.flag() { g.option(150.0) } else { 150.0 };
    let pose = CameraPose::from_angles(
        g.option(1300.0),
        0.8 + g.small() / 64.0,
        g.small(),
        g.small() / 64.0,
        [g.small() * 4.0, -1200.0 + g.small() * 4.0],
    );
    let m = 2 + g.upto(5);
    let mut conics: Vec<Matrix3<f64>> = Vec::with_capacity(m);
    let mut positions = Vec::with_capacity(m);
    for i in 0..m {
        let at = [i as f64 * 600.0 + g.small() * 8.0, g.small() * 8.0];
        let conic = match &pose {
            Ok(p) if !g.byte().is_multiple_of(8) => p.circle_conic(&k, at, radius).ok(),
            _ => None,
        };
        let conic = conic.unwrap_or_else(|| Matrix3::from_fn(|_, _| g.small()));
        let jitter = g.small() * 1e-6;
        conics.push(conic.map(|x| x * (1.0 + jitter)));
        positions.push(at);
    }
    let mut opts = CalibrationOptions::new(radius);
    opts.robot_height_mm = if g.flag() { g.option(100.0) } else { 0.0 };
    opts.displacement_mm = g.flag().then_some(600.0);
    if g.flag() {
        opts.max_spread_deg = g.option(1.0);
        opts.min_margin_deg = g.option(2.0);
        opts.max_height_disagreement = g.option(0.02);
        opts.max_scale_error = g.option(0.02);
    }
    match calibrate_camera(&conics, &k, &opts) {
        Ok(cal) => calibration(&cal, &conics),
        Err(e) => check::error(&e),
    }
    let floor: Vec<Point2> = positions.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let image = g.points(floor.len());
    floor_map(&floor, &image);
}

/// A calibration's numbers are finite, and locating its own conics gives finite positions.
fn calibration(cal: &RobotCalibration, conics: &[Matrix3<f64>]) {
    let p = &cal.pose;
    assert!(
        p.height_mm.is_finite() && p.tilt_rad.is_finite(),
        "pose {p:?}"
    );
    assert!(cal.height_above_floor_mm().is_finite() || !cal.robot_height_mm.is_finite());
    for c in conics {
        match cal.locate_conic(c) {
            Ok(l) => {
                assert!(l.position_mm.iter().all(|x| x.is_finite()), "located {l:?}");
                assert!(
                    l.distance_mm.is_finite(),
                    "located distance {}",
                    l.distance_mm
                );
            }
            Err(e) => check::error(&e),
        }
    }
    match cal.virtual_map() {
        Ok(v) => {
            check::homography(&v.floor_to_image);
            check::homography(&v.image_to_floor);
        }
        Err(e) => check::error(&e),
    }
    for q in [Point2::new(320.0, 240.0), Point2::new(0.0, 479.0)] {
        match cal.image_to_plane(q) {
            Ok(p) => check::finite_point(p, "image_to_plane"),
            Err(e) => check::error(&e),
        }
    }
}

/// `VirtualMap::fit` on floor / image pairs, then locating, projecting and decomposing.
fn floor_map(floor: &[Point2], image: &[Point2]) {
    match VirtualMap::fit(floor, image) {
        Ok(v) => {
            check::homography(&v.floor_to_image);
            check::homography(&v.image_to_floor);
            assert!(
                v.rms_px.is_finite() && v.rms_px >= 0.0,
                "floor map rms {}",
                v.rms_px
            );
            for p in image.iter().take(4) {
                match v.locate(*p) {
                    Ok(q) => check::finite_point(q, "locate"),
                    Err(e) => check::error(&e),
                }
            }
            match v.decompose(Point2::new(320.0, 240.0)) {
                Ok(d) => assert!(
                    d.focal_px.is_finite() && d.focal_px > 0.0,
                    "focal {}",
                    d.focal_px
                ),
                Err(e) => check::error(&e),
            }
        }
        Err(e) => check::error(&e),
    }
}
