//! Robot-calibration integration tests (ellipse fit, circle pose, camera, floor map, legacy).

use homog_core::robot::{
    calibrate_camera, fit_ellipse, refine_calibration, CalibrationOptions, CameraPose, Ellipse,
    Intrinsics, RobotCalibration, VirtualMap,
};
use homog_core::{Error, Homography, Point2};
use nalgebra::{Matrix3, Vector3};

/// splitmix64 with Box–Muller normals: a small seeded generator for the noise.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u1 = self.next_f64().max(1e-300);
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Rim points of an ellipse at ~1 px spacing with Gaussian noise σ (px) on u and v.
fn rim_points(e: &Ellipse, sigma: f64, rng: &mut Rng) -> Vec<Point2> {
    let perimeter = std::f64::consts::PI
        * (3.0 * (e.axes[0] + e.axes[1])
            - ((3.0 * e.axes[0] + e.axes[1]) * (e.axes[0] + 3.0 * e.axes[1])).sqrt());
    let n = perimeter.ceil().max(20.0) as usize;
    (0..n)
        .map(|i| {
            let p = e.point_at(2.0 * std::f64::consts::PI * i as f64 / n as f64);
            Point2::new(p.x + sigma * rng.normal(), p.y + sigma * rng.normal())
        })
        .collect()
}

/// The truth pose of `cam` (any Z-up frame) in the calibration's world frame: origin at
/// circle 1, +X toward circle 2.
fn truth_in_world(cam: &CameraPose, p1: [f64; 2], p2: [f64; 2]) -> CameraPose {
    let x = Vector3::new(p2[0] - p1[0], p2[1] - p1[1], 0.0).normalize();
    let z = Vector3::z();
    let y = z.cross(&x);
    let m = Matrix3::from_columns(&[x, y, z]); // world → sim
    let c = m.transpose() * (cam.centre_mm() - Vector3::new(p1[0], p1[1], 0.0));
    CameraPose::from_rotation(cam.r_wc * m, c.z, [c.x, c.y]).unwrap()
}

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

struct Scene {
    k: Intrinsics,
    cam: CameraPose,
    positions: Vec<[f64; 2]>,
    radius: f64,
}

impl Scene {
    fn conics(&self) -> Vec<Matrix3<f64>> {
        self.positions
            .iter()
            .map(|p| self.cam.circle_conic(&self.k, *p, self.radius).unwrap())
            .collect()
    }
    fn fitted(&self, sigma: f64, rng: &mut Rng) -> Vec<Matrix3<f64>> {
        self.conics()
            .iter()
            .map(|c| {
                let e = Ellipse::from_conic(c).unwrap();
                fit_ellipse(&rim_points(&e, sigma, rng)).unwrap().conic
            })
            .collect()
    }
    fn displacement(&self) -> f64 {
        let [a, b] = [self.positions[0], self.positions[1]];
        (b[0] - a[0]).hypot(b[1] - a[1])
    }
    fn options(&self) -> CalibrationOptions {
        let mut o = CalibrationOptions::new(self.radius);
        o.displacement_mm = Some(self.displacement());
        o
    }
}

/// The seed's 12 optical-axis cases (signed centre distances from the camera foot along the
/// line of motion, signed tilt: negative = the optical axis on the other side of the vertical).
const SEED_CASES: [([f64; 2], f64); 12] = [
    ([1100.0, 2100.0], 59.0),
    ([1100.0, 2100.0], 15.0),
    ([1100.0, 2100.0], 39.0),
    ([350.0, 1350.0], -3.0),
    ([-400.0, 600.0], -13.5),
    ([-400.0, 600.0], 18.0),
    ([-400.0, 600.0], -6.0),
    ([-400.0, 600.0], 8.0),
    ([-2100.0, -1100.0], -15.0),
    ([-2100.0, -1100.0], -59.0),
    ([-2100.0, -1100.0], -39.0),
    ([-1350.0, -350.0], 3.0),
];

/// A seed case at height `h` (geometry scaled from H = 2000), the line of motion heading
/// `line_deg` in the simulation frame, the optical axis panned `delta_deg` off it, roll and
/// principal point as given.
fn seed_scene(
    case: usize,
    h: f64,
    line_deg: f64,
    delta_deg: f64,
    roll_deg: f64,
    pp: (f64, f64),
) -> Scene {
    let (s, tilt) = SEED_CASES[case];
    let scale = h / 2000.0;
    let line = line_deg.to_radians();
    let dir = [line.sin(), line.cos()];
    let positions = s
        .iter()
        .map(|si| [si * scale * dir[0], si * scale * dir[1]])
        .collect();
    let axis = if tilt < 0.0 {
        line_deg + 180.0
    } else {
        line_deg
    } + delta_deg;
    let cam = CameraPose::from_angles(
        h,
        tilt.abs().to_radians(),
        axis.to_radians(),
        roll_deg.to_radians(),
        [0.0, 0.0],
    )
    .unwrap();
    Scene {
        k: Intrinsics {
            focal_px: 1000.0,
            cx: pp.0,
            cy: pp.1,
        },
        cam,
        positions,
        radius: 300.0 * scale,
    }
}

fn check_against_truth(scene: &Scene, cal: &RobotCalibration, label: &str) -> (f64, f64, f64) {
    let truth = truth_in_world(&scene.cam, scene.positions[0], scene.positions[1]);
    let dh = (cal.pose.height_mm - truth.height_mm) / truth.height_mm;
    let dt = (cal.pose.tilt_rad - truth.tilt_rad).to_degrees();
    let dp = wrap_deg((cal.pose.pan_rad - truth.pan_rad).to_degrees());
    assert!(
        dh.abs() < 0.005,
        "{label}: height {} vs {}",
        cal.pose.height_mm,
        truth.height_mm
    );
    assert!(dt.abs() < 0.25, "{label}: tilt error {dt}°");
    assert!(dp.abs() < 0.25, "{label}: pan error {dp}°");
    (dh.abs(), dt.abs(), dp.abs())
}

#[test]
fn exact_conics_recover_every_seed_case() {
    for case in 0..12 {
        let scene = seed_scene(case, 2000.0, 0.0, 0.0, 0.0, (320.0, 240.0));
        let cal = calibrate_camera(&scene.conics(), &scene.k, &scene.options()).unwrap();
        let truth = truth_in_world(&scene.cam, scene.positions[0], scene.positions[1]);
        assert!(
            (cal.pose.height_mm - 2000.0).abs() < 1e-6,
            "case {}",
            case + 1
        );
        assert!(
            (cal.pose.tilt_rad - truth.tilt_rad).abs() < 1e-9,
            "case {}",
            case + 1
        );
        assert!(wrap_deg((cal.pose.pan_rad - truth.pan_rad).to_degrees()).abs() < 1e-7);
        assert!((cal.pose.position_mm[0] - truth.position_mm[0]).abs() < 1e-6);
        assert!((cal.pose.position_mm[1] - truth.position_mm[1]).abs() < 1e-6);
    }
}

#[test]
fn fitted_rims_over_a_grid_of_poses() {
    let mut rng = Rng(0x5EED_0001);
    let heights = [1500.0, 2000.0, 3000.0];
    let pps = [(320.0, 240.0), (301.5, 262.0), (347.0, 223.5)];
    let (mut worst_h, mut worst_t, mut worst_p) = (0.0f64, 0.0f64, 0.0f64);
    for case in 0..12 {
        let variants = [
            // In the seed's plane: no pan off the line, no roll.
            (heights[case % 3], 0.0, 0.0, 0.0, pps[0]),
            // Off-plane pan, roll, principal point off centre, the line heading elsewhere.
            (
                heights[(case + 1) % 3],
                35.0,
                if case % 2 == 0 { 12.0 } else { -15.0 },
                if case % 2 == 0 { 2.0 } else { -2.0 },
                pps[1 + case % 2],
            ),
        ];
        for (v, (h, line, delta, roll, pp)) in variants.into_iter().enumerate() {
            let scene = seed_scene(case, h, line, delta, roll, pp);
            let conics = scene.fitted(0.3, &mut rng);
            let label = format!("case {} variant {v}", case + 1);
            let cal = calibrate_camera(&conics, &scene.k, &scene.options())
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            let (dh, dt, dp) = check_against_truth(&scene, &cal, &label);
            worst_h = worst_h.max(dh);
            worst_t = worst_t.max(dt);
            worst_p = worst_p.max(dp);
        }
    }
    // The errors are noise, not zero (the test exercises the fit) and well inside the bounds.
    assert!(worst_h > 0.0 && worst_t > 0.0);
    eprintln!(
        "grid worst: height {:.3} %, tilt {worst_t:.3}°, pan {worst_p:.3}°",
        100.0 * worst_h
    );
}

#[test]
fn camera_foot_offset_and_more_positions() {
    // The motion line passes 300 mm beside the camera foot; four positions (a square).
    let k = Intrinsics {
        focal_px: 900.0,
        cx: 330.0,
        cy: 235.0,
    };
    let cam =
        CameraPose::from_angles(1800.0, 50f64.to_radians(), 0.3, 0.01, [300.0, -1600.0]).unwrap();
    let scene = Scene {
        k,
        cam,
        positions: vec![[0.0, 0.0], [900.0, 0.0], [900.0, 900.0], [0.0, 900.0]],
        radius: 250.0,
    };
    let mut rng = Rng(7);
    let cal = calibrate_camera(&scene.fitted(0.3, &mut rng), &k, &scene.options()).unwrap();
    check_against_truth(&scene, &cal, "square");
    assert_eq!(cal.positions_mm.len(), 4);
    assert!(
        (cal.positions_mm[2][0] - 900.0).abs() < 15.0
            && (cal.positions_mm[2][1] - 900.0).abs() < 15.0
    );
    assert!(cal.diagnostics.margin_deg > 2.0 && cal.diagnostics.spread_deg < 1.0);
}

#[test]
fn failure_outcomes() {
    let scene = seed_scene(0, 2000.0, 0.0, 0.0, 0.0, (320.0, 240.0));
    let conics = scene.conics();
    // Wrong focal length: the positions disagree on the plane.
    let wrong_f = Intrinsics {
        focal_px: 1300.0,
        ..scene.k
    };
    let err = calibrate_camera(&conics, &wrong_f, &scene.options()).unwrap_err();
    assert!(matches!(err, Error::Inconsistent { .. }), "{err}");
    // Wrong W: the scale check fails.
    let mut o = scene.options();
    o.displacement_mm = Some(1100.0);
    let err = calibrate_camera(&conics, &scene.k, &o).unwrap_err();
    assert!(matches!(err, Error::ScaleMismatch { .. }), "{err}");
    // The same position twice.
    let err = calibrate_camera(&[conics[0], conics[0]], &scene.k, &scene.options()).unwrap_err();
    assert!(matches!(err, Error::Degenerate { .. }), "{err}");
    // Near-frontal: a small disc at two positions close to the nadir of a camera looking
    // almost straight down: both plane orientations fit every ellipse to within a degree.
    let cam = CameraPose::from_angles(2500.0, 0.3f64.to_radians(), 0.0, 0.0, [0.0, 0.0]).unwrap();
    let near = Scene {
        k: scene.k,
        cam,
        positions: vec![[-45.0, 10.0], [45.0, 10.0]],
        radius: 40.0,
    };
    let err = calibrate_camera(&near.conics(), &near.k, &near.options()).unwrap_err();
    assert!(matches!(err, Error::Ambiguous { .. }), "{err}");
    // Too few positions, bad inputs.
    assert!(matches!(
        calibrate_camera(&conics[..1], &scene.k, &scene.options()),
        Err(Error::TooFewPoints { .. })
    ));
    let mut bad = scene.options();
    bad.radius_mm = 0.0;
    assert!(matches!(
        calibrate_camera(&conics, &scene.k, &bad),
        Err(Error::InvalidInput { .. })
    ));
}

#[test]
fn locating_new_positions_by_conic_and_by_floor_map() {
    let k = Intrinsics {
        focal_px: 1000.0,
        cx: 320.0,
        cy: 240.0,
    };
    let cam = CameraPose::from_angles(2200.0, 45f64.to_radians(), -0.2, 0.015, [-200.0, -2000.0])
        .unwrap();
    let corners = [[0.0, 0.0], [900.0, 0.0], [900.0, 900.0], [0.0, 900.0]];
    let scene = Scene {
        k,
        cam,
        positions: corners.to_vec(),
        radius: 300.0,
    };
    let mut rng = Rng(99);
    let cal = calibrate_camera(&scene.fitted(0.3, &mut rng)[..2], &k, &scene.options()).unwrap();
    let target = [400.0, 650.0];
    let e = Ellipse::from_conic(&cam.circle_conic(&k, target, 300.0).unwrap()).unwrap();
    let fitted = fit_ellipse(&rim_points(&e, 0.3, &mut rng)).unwrap();
    let by_conic = cal.locate_ellipse(&fitted).unwrap();
    assert!(
        (by_conic.position_mm[0] - target[0]).abs() < 10.0,
        "{:?}",
        by_conic.position_mm
    );
    assert!(
        (by_conic.position_mm[1] - target[1]).abs() < 10.0,
        "{:?}",
        by_conic.position_mm
    );
    assert!(by_conic.normal_error_deg < 1.0);
    // The floor map from the four corners' imaged rim centres.
    let centre_px = |p: [f64; 2]| cam.project(&k, Vector3::new(p[0], p[1], 0.0)).unwrap();
    let floor: Vec<Point2> = corners.iter().map(|c| Point2::new(c[0], c[1])).collect();
    let image: Vec<Point2> = corners.iter().map(|c| centre_px(*c)).collect();
    let map = VirtualMap::fit(&floor, &image).unwrap();
    let by_map = map.locate(centre_px(target)).unwrap();
    assert!((by_map - Point2::new(target[0], target[1])).norm() < 1e-6);
    // The calibrated camera's own map agrees with the fitted one near the square.
    let own = cal.virtual_map().unwrap();
    assert!((own.locate(centre_px(target)).unwrap() - by_map).norm() < 15.0);
}

#[test]
fn tv7_seed_chapter8_map_and_its_legacy_offset() {
    let h_seed = Homography::from_rows([
        [0.49541222222, 0.26099546138, 92.8468],
        [0.08931422222, -0.19641070451, 247.8999],
        [0.0, 0.00042337050, 1.0],
    ])
    .unwrap();
    let map = VirtualMap::from_homography(h_seed).unwrap();
    // Table 8-1 rows 4-6 (image px) → floor mm.
    let rows = [
        ((311.2321, 116.0344), (274.6633, 636.9603)),
        ((406.6699, 207.9741), (575.8757, 321.1679)),
        ((141.8194, 37.8671), (-258.1519, 880.1259)),
    ];
    for ((u, v), (x, y)) in rows {
        let p = map.locate(Point2::new(u, v)).unwrap();
        assert!(
            (p.x - x).abs() < 2e-3 && (p.y - y).abs() < 2e-3,
            "{p:?} vs ({x}, {y})"
        );
    }
    let corner = map.project(Point2::new(900.0, 900.0)).unwrap();
    assert!((corner - Point2::new(560.1702, 109.7099)).norm() < 2e-3);
    let d = h_seed.matrix() * Vector3::new(-1.0, 1.0, 0.0);
    assert!((d.x / d.z + 553.6918).abs() < 2e-3 && (d.y / d.z + 674.8815).abs() < 2e-3);
    let p = h_seed.matrix() * Vector3::new(0.0, 1.0, 0.0);
    assert!((p.x / p.z - 616.4705888).abs() < 1e-3 && (p.y / p.z + 463.9215641).abs() < 1e-3);
    // Legacy check only: the thesis' Ycalc is this map plus a constant +16.79 mm (a bug: its
    // defining point (0, 0) maps to Y = 16.79).
    const SEED_Y_OFFSET_MM: f64 = 16.79;
    let seed_rows = [
        ((92.8468, 247.8999), (0.0, 16.79)),
        ((538.7178, 328.2827), (900.0, 16.79)),
        ((237.3170, 51.5051), (0.0, 916.79)),
        ((311.2321, 116.0344), (274.65, 653.77)),
        ((141.8194, 37.8671), (-258.15, 896.9)),
    ];
    for ((u, v), (xs, ys)) in seed_rows {
        let p = map.locate(Point2::new(u, v)).unwrap();
        assert!((p.x - xs).abs() < 0.02, "{p:?}");
        assert!(
            (p.y + SEED_Y_OFFSET_MM - ys).abs() < 0.05,
            "{p:?} vs seed {ys}"
        );
    }
}

#[test]
fn refinement_on_rim_points_lowers_the_residual_and_the_errors() {
    let mut rng = Rng(0xD00D);
    let (mut closed, mut refined) = (0.0, 0.0);
    for case in [0usize, 2, 4, 7, 9, 11] {
        let scene = seed_scene(case, 2000.0, 20.0, 8.0, 1.0, (310.0, 250.0));
        let rims: Vec<Vec<Point2>> = scene
            .conics()
            .iter()
            .map(|c| rim_points(&Ellipse::from_conic(c).unwrap(), 0.5, &mut rng))
            .collect();
        let conics: Vec<_> = rims.iter().map(|r| fit_ellipse(r).unwrap().conic).collect();
        let cal = calibrate_camera(&conics, &scene.k, &scene.options()).unwrap();
        let r = refine_calibration(&cal, &rims).unwrap();
        assert!(r.rms_px <= r.initial_rms_px, "case {}", case + 1);
        assert!(
            r.rms_px > 0.3 && r.rms_px < 0.8,
            "case {}: {}",
            case + 1,
            r.rms_px
        );
        let label = format!("refined case {}", case + 1);
        closed += check_against_truth(&scene, &cal, &label).0;
        refined += check_against_truth(&scene, &r.calibration, &label).0;
    }
    eprintln!("sum of relative height errors: closed form {closed:.2e}, refined {refined:.2e}");
    assert!(
        refined < closed,
        "refined {refined} vs closed form {closed}"
    );
    // Mismatched inputs are refused.
    let scene = seed_scene(0, 2000.0, 0.0, 0.0, 0.0, (320.0, 240.0));
    let cal = calibrate_camera(&scene.conics(), &scene.k, &scene.options()).unwrap();
    assert!(matches!(
        refine_calibration(&cal, &[vec![Point2::origin(); 10]]),
        Err(Error::LengthMismatch { .. })
    ));
}
