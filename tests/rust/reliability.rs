//! Reliability properties (proptest) of the robust estimator and of `map`/`inverse`, on
//! problems that leave the 1280×720 pixel frame: the synthetic benchmark problem moved into a
//! frame `w = s·p + o` on either side, scales 10⁻³…10³, offsets up to ±10⁶.
//!
//! * every correspondence the estimator reports as an inlier has a forward residual under its
//!   returned H below the threshold;
//! * the same seed gives bit-identical reports (two calls, one process);
//! * the portable path (`HOMOG_FORCE_BASELINE=1`) and the AVX2+FMA path agree on the inliers
//!   and to 1e-9 on H — checked in two child processes of this test binary, since the kernel
//!   is chosen once per process (on a CPU without AVX2 both children run the portable path);
//! * `inverse(H).map(H.map(p)) ≈ p` wherever both maps are defined, within the round-off that
//!   the magnitudes involved allow.

use homog_core::synth::Problem;
use homog_core::{estimate_homography, Homography, Point2, RobustMethod, RobustOptions};
use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{RngSeed, TestRunner};

/// The frame change `w = s·p + o` (pixels → metres, UTM, …).
#[derive(Clone, Copy, Debug)]
struct Frame {
    s: f64,
    o: [f64; 2],
}

impl Frame {
    fn apply(self, p: Point2) -> Point2 {
        Point2::new(self.s * p.x + self.o[0], self.s * p.y + self.o[1])
    }
    fn matrix(self) -> Matrix3<f64> {
        Matrix3::new(
            self.s, 0.0, self.o[0], 0.0, self.s, self.o[1], 0.0, 0.0, 1.0,
        )
    }
    fn inverse(self) -> Matrix3<f64> {
        let k = 1.0 / self.s;
        Matrix3::new(
            k,
            0.0,
            -self.o[0] * k,
            0.0,
            k,
            -self.o[1] * k,
            0.0,
            0.0,
            1.0,
        )
    }
}

/// Scale 10⁻³…10³ (log-uniform) and offsets up to ±10⁶; one case in four stays in pixels.
fn frame() -> impl Strategy<Value = Frame> {
    prop_oneof![
        1 => Just(Frame { s: 1.0, o: [0.0, 0.0] }),
        3 => (-3.0f64..3.0, -1e6f64..1e6, -1e6f64..1e6).prop_map(|(e, a, b)| Frame {
            s: 10f64.powf(e),
            o: [a, b],
        }),
    ]
}

/// The (source, destination) frames: a far one (see [`frame`]) on one side, the other scaled
/// only (10⁻³…10³). Far offsets on both sides at once (10⁶ at a scale of 10⁻³ is 10⁹ pixels
/// away) multiply past what a float64 matrix represents: the map's determinant is then
/// round-off, and H is refused as singular by design.
fn frames() -> impl Strategy<Value = (Frame, Frame)> {
    (frame(), -3.0f64..3.0, any::<bool>()).prop_map(|(far, e, far_source)| {
        let near = Frame {
            s: 10f64.powf(e),
            o: [0.0, 0.0],
        };
        if far_source {
            (far, near)
        } else {
            (near, far)
        }
    })
}

fn method() -> impl Strategy<Value = RobustMethod> {
    // LMedS derives its own threshold from the median residual: not the options' threshold
    prop::sample::select(vec![
        RobustMethod::Ransac,
        RobustMethod::Msac,
        RobustMethod::Magsac,
        RobustMethod::LoRansac,
    ])
}

/// A robust problem: the synthetic benchmark problem (`n` points, σ = 1 px, a share of
/// outliers) with its source and destination moved into frames of their own.
#[derive(Clone, Debug)]
struct Case {
    src: Vec<Point2>,
    dst: Vec<Point2>,
    /// 3 px in destination units.
    threshold: f64,
    method: RobustMethod,
    refine: bool,
    /// PROSAC quality (the true inliers first, with noise) or uniform sampling.
    quality: Option<Vec<f64>>,
    seed: u64,
    /// The source and destination frames (for the failure message).
    frames: (Frame, Frame),
}

impl Case {
    fn options(&self) -> RobustOptions<'_> {
        RobustOptions {
            method: self.method,
            threshold: self.threshold,
            refine: self.refine,
            quality: self.quality.as_deref(),
            seed: self.seed,
            ..RobustOptions::default()
        }
    }
}

fn case() -> impl Strategy<Value = Case> {
    (
        20usize..300,
        0.0f64..0.6,
        any::<u64>(),
        frames(),
        method(),
        any::<bool>(),
        any::<bool>(),
        any::<u64>(),
    )
        .prop_map(
            |(n, outliers, problem_seed, (fs, fd), method, refine, prosac, seed)| {
                let p = Problem::generate(n, outliers, 1.0, problem_seed);
                let quality = prosac.then(|| {
                    // informative but imperfect: inliers score higher on average
                    (p.is_inlier.iter().enumerate())
                        .map(|(i, inl)| {
                            f64::from(u8::from(*inl)) + ((i * 7919) % 101) as f64 / 50.0
                        })
                        .collect()
                });
                Case {
                    src: p.src.iter().map(|q| fs.apply(*q)).collect(),
                    dst: p.dst.iter().map(|q| fd.apply(*q)).collect(),
                    threshold: 3.0 * fd.s,
                    method,
                    refine,
                    quality,
                    seed,
                    frames: (fs, fd),
                }
            },
        )
}

/// `‖π(H·x_src) − x_dst‖`, or `None` where `x_src` maps to infinity.
fn forward_residual(h: &Homography, src: Point2, dst: Point2) -> Option<f64> {
    h.try_map(src).map(|q| (q - dst).norm())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5EED_0017),
        ..ProptestConfig::default()
    })]

    /// The inlier mask is a promise about the returned H: every marked correspondence is within
    /// the threshold under it (and the count agrees with the mask).
    #[test]
    fn reported_inliers_are_within_the_threshold(c in case()) {
        let r = estimate_homography(&c.src, &c.dst, &c.options());
        // at most 60 % outliers among ≥ 20 points, σ = 1 px, 3 px threshold: always solvable
        let r = match r {
            Ok(r) => r,
            Err(e) => return Err(TestCaseError::fail(format!("{:?}: {e}", c.frames))),
        };
        prop_assert_eq!(r.inliers.len(), c.src.len());
        let marked = r.inliers.iter().filter(|b| **b).count();
        prop_assert!(r.num_inliers <= marked && r.num_inliers >= 4);
        for (i, inl) in r.inliers.iter().enumerate() {
            if *inl {
                let e = forward_residual(&r.h, c.src[i], c.dst[i]);
                prop_assert!(
                    e.is_some_and(|e| e < c.threshold),
                    "{:?} {:?}: inlier {} has residual {:?} ≥ threshold {}",
                    c.method, c.frames, i, e, c.threshold
                );
            }
        }
    }

    /// The same seed, the same report, to the bit (two calls in one process: no state carried
    /// from one call to the next, e.g. in thread-local scratch).
    #[test]
    fn the_same_seed_gives_bit_identical_reports(c in case()) {
        let a = estimate_homography(&c.src, &c.dst, &c.options());
        let b = estimate_homography(&c.src, &c.dst, &c.options());
        match (a, b) {
            (Ok(a), Ok(b)) => {
                let bits = |r: &homog_core::RobustReport| r.h.to_row_major().map(f64::to_bits);
                prop_assert_eq!(bits(&a), bits(&b));
                prop_assert_eq!(&a.inliers, &b.inliers);
                prop_assert_eq!(a.num_inliers, b.num_inliers);
                prop_assert_eq!(a.iterations, b.iterations);
                prop_assert_eq!(a.sample_draws, b.sample_draws);
                prop_assert_eq!(a.lo_runs, b.lo_runs);
                prop_assert_eq!(a.score.to_bits(), b.score.to_bits());
                prop_assert_eq!(a.rms.to_bits(), b.rms.to_bits());
            }
            (a, b) => prop_assert!(false, "{:?} / {:?}", a.err(), b.err()),
        }
    }
}

/// A perspective map of the pixel frame (corners moved by up to ±400 px: strong perspective,
/// a vanishing line not far outside the frame) carried into the frames of [`frames`].
fn far_homography() -> impl Strategy<Value = (Homography, Frame)> {
    (prop::array::uniform8(-400.0f64..400.0), frames()).prop_filter_map(
        "degenerate corners",
        |(d, (fs, fd))| {
            let c = [
                Point2::new(0.0, 0.0),
                Point2::new(1280.0, 0.0),
                Point2::new(1280.0, 720.0),
                Point2::new(0.0, 720.0),
            ];
            let moved: Vec<Point2> = (0..4)
                .map(|i| Point2::new(c[i].x + d[2 * i], c[i].y + d[2 * i + 1]))
                .collect();
            let h = homog_core::homography_4pt(&c, &moved).ok()?;
            let m = fd.matrix() * h.matrix() * fs.inverse();
            Some((Homography::from_matrix(m).ok()?, fs))
        },
    )
}

/// Componentwise `|M|·v`.
fn abs_mul(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    m.abs() * v.abs()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5EED_0018),
        ..ProptestConfig::default()
    })]

    /// `inverse(H).map(H.map(p)) ≈ p` for points anywhere (inside the frame, far outside it,
    /// next to the vanishing line), wherever both maps are defined. The allowance is the
    /// first-order round-off of the two products in homogeneous coordinates,
    /// `ε·|H⁻¹|·|H|·|(p, 1)|` (a perturbation of `H·x` by `ε·|H|·|x|` moves `H⁻¹·H·x = c·x` by
    /// `|H⁻¹|` times that), dehomogenised by `c`, times 16 for the rounding of the inverse
    /// itself. (The observed error stays below 1/30 of `64·ε·…`, i.e. about 2ε·…; 16 leaves
    /// a margin of 8.) It does not grow near the vanishing line: there `H·x` is small, not inexact.
    #[test]
    fn inverse_maps_back_wherever_defined(
        (h, fs) in far_homography(),
        pts in prop::collection::vec((-20_000.0f64..20_000.0, -20_000.0f64..20_000.0), 32),
        near_line in prop::collection::vec((-1e-6f64..1e-6, -5e3f64..5e3), 8),
    ) {
        let inv = h.inverse().expect("a perspective map of the frame is invertible");
        let m = h.matrix();
        let mi = inv.matrix();
        let c = (mi * m)[(2, 2)];
        prop_assert!(c.abs() > 0.0);
        // points on a pixel grid far beyond the frame, and points within 1e-6 (relative) of
        // the vanishing line h₃·x = 0, all in the source frame
        let mut src: Vec<Point2> = pts.iter().map(|&(x, y)| fs.apply(Point2::new(x, y))).collect();
        let (a, b, k) = (m[(2, 0)], m[(2, 1)], m[(2, 2)]);
        for &(rel, t) in &near_line {
            // a point of the line (foot of the origin) plus t along it, then off it by rel
            let n2 = a * a + b * b;
            let foot = Point2::new(-k * a / n2, -k * b / n2);
            let normal = Vector2::new(a, b) / n2.sqrt();
            let along = Vector2::new(-normal.y, normal.x);
            let scale = foot.coords.norm() + fs.s * 1e4;
            src.push(foot + along * (t * fs.s) + normal * (rel * scale));
        }
        let mut checked = 0;
        for p in src {
            let Some(q) = h.try_map(p) else { continue };
            let Some(back) = inv.try_map(q) else { continue };
            let x = Vector3::new(p.x, p.y, 1.0);
            let bound = abs_mul(mi, &abs_mul(m, &x));
            let allowance = 16.0 * f64::EPSILON
                * (bound.x + bound.y + (p.x.abs() + p.y.abs()) * bound.z) / c.abs();
            let e = (back - p).norm();
            prop_assert!(e <= allowance, "{:?} → {:?} → {:?}: error {} > {}", p, q, back, e, allowance);
            checked += 1;
        }
        // the vanishing line lies outside the grid's bulk: most points are defined
        prop_assert!(checked >= 24, "only {} points mapped", checked);
    }
}

/// The seeded robust problems the two ISA children solve (the same in every process: proptest's
/// deterministic runner).
const ISA_CASES: usize = 120;

fn isa_cases() -> Vec<Case> {
    let mut runner = TestRunner::deterministic();
    let strategy = case();
    (0..ISA_CASES)
        .map(|_| {
            strategy
                .new_tree(&mut runner)
                .expect("the case strategy has no filter")
                .current()
        })
        .collect()
}

/// The child's side of [`baseline_and_avx2_paths_agree`]: solves [`isa_cases`] and prints one
/// line per case, H as the bits of its 9 entries (full precision) and the mask as 0/1.
/// Run only as a child process (`--ignored`).
#[test]
#[ignore = "the child process of baseline_and_avx2_paths_agree"]
fn isa_child() {
    for (i, c) in isa_cases().iter().enumerate() {
        match estimate_homography(&c.src, &c.dst, &c.options()) {
            Ok(r) => {
                let h: Vec<String> =
                    r.h.to_row_major()
                        .iter()
                        .map(|v| format!("{:016x}", v.to_bits()))
                        .collect();
                let mask: String = r
                    .inliers
                    .iter()
                    .map(|b| if *b { '1' } else { '0' })
                    .collect();
                println!("isa-case {i} ok {} {mask}", h.join(","));
            }
            Err(e) => println!("isa-case {i} err {e}"),
        }
    }
}

/// One child's answers, by case: `Ok((H row-major, mask))` or the error's text.
type Answers = Vec<Result<([f64; 9], String), String>>;

fn run_isa_child(force_baseline: bool) -> Answers {
    let exe = std::env::current_exe().expect("the test binary's path");
    let mut cmd = std::process::Command::new(exe);
    cmd.args([
        "reliability::isa_child",
        "--exact",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
    ]);
    if force_baseline {
        cmd.env("HOMOG_FORCE_BASELINE", "1");
    } else {
        cmd.env_remove("HOMOG_FORCE_BASELINE");
    }
    let out = cmd.output().expect("the child process starts");
    assert!(
        out.status.success(),
        "child (baseline: {force_baseline}) failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    let answers: Answers = text
        .lines()
        // (libtest may print the test's name in front of the first line)
        .filter_map(|l| l.split_once("isa-case ").map(|(_, rest)| rest))
        .map(|l| {
            let mut f = l.splitn(4, ' ');
            let (_, kind, rest) = (f.next(), f.next(), f.next().unwrap_or(""));
            if kind == Some("ok") {
                let mask = f.next().unwrap_or("").to_string();
                let mut h = [0.0; 9];
                for (slot, hex) in h.iter_mut().zip(rest.split(',')) {
                    *slot = f64::from_bits(u64::from_str_radix(hex, 16).expect("hex bits"));
                }
                Ok((h, mask))
            } else {
                Err(l.to_string())
            }
        })
        .collect();
    assert_eq!(answers.len(), ISA_CASES, "child output:\n{text}");
    answers
}

/// `HOMOG_FORCE_BASELINE=1` (the portable SSE2 kernels) and the run-time-detected AVX2+FMA
/// kernels give the same inliers and H to 1e-9 (relative, Frobenius) on seeded problems at any
/// scale, each path in a process of its own.
#[test]
fn baseline_and_avx2_paths_agree() {
    let baseline = run_isa_child(true);
    let native = run_isa_child(false);
    let mut solved = 0;
    for (i, (a, b)) in baseline.iter().zip(&native).enumerate() {
        match (a, b) {
            (Ok((ha, ma)), Ok((hb, mb))) => {
                assert_eq!(ma, mb, "case {i}: inlier masks differ");
                let diff: f64 = ha.iter().zip(hb).map(|(x, y)| (x - y).powi(2)).sum();
                let norm: f64 = ha.iter().map(|x| x * x).sum();
                let rel = (diff / norm).sqrt();
                assert!(rel <= 1e-9, "case {i}: H differs by {rel:e}");
                solved += 1;
            }
            (a, b) => assert_eq!(a, b, "case {i}"),
        }
    }
    // every case is solvable (see `reported_inliers_are_within_the_threshold`)
    assert_eq!(
        solved, ISA_CASES,
        "only {solved} of {ISA_CASES} cases solved"
    );
}
