//! Golden outputs of the robust estimator: a few hundred seeded problems (N 8…2000, outlier
//! ratio 0…85 %, every method, uniform and PROSAC sampling, degenerate and far-from-origin
//! inputs) whose results — H as exact f64 bits, the inlier mask, `num_inliers`, iterations,
//! sample draws, the stop reason, score and RMS as f64 bits, or the error kind — must be
//! **bit-identical** to the stored ones on the default (run-time detected) CPU path. A
//! restructuring that changes no logic must not move a single bit.
//!
//! The stored outputs are in `tests/data/robust_golden/`: `core.txt` (ransac, msac,
//! lo-ransac, lmeds) and `magsac.txt` (magsac alone, so that a deliberate change of the
//! MAGSAC scorer regenerates only that file), each also as `*_baseline.txt` for the portable
//! kernels, which are checked in a child process with `HOMOG_FORCE_BASELINE=1`. Regenerate
//! with the ignored tests below, e.g.
//! `cargo test --test integration robust_golden::regenerate_magsac -- --ignored` and the same
//! with `HOMOG_FORCE_BASELINE=1` (see `tests/data/README.md`).

use std::fmt::Write as _;

use homog_core::robust::{Isa, Rng};
use homog_core::synth::Problem;
use homog_core::{estimate_homography, Point2, RobustMethod, RobustOptions};

use crate::common::data_dir;

/// One seeded problem and the options it is solved with.
struct Case {
    name: String,
    src: Vec<Point2>,
    dst: Vec<Point2>,
    quality: Option<Vec<f64>>,
    method: RobustMethod,
    max_iterations: usize,
    refine: bool,
}

/// A PROSAC quality that ranks most inliers above most outliers (as a ratio test does).
fn quality(p: &Problem, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed ^ 0x0A11_7E57);
    p.is_inlier
        .iter()
        .map(|&inl| f64::from(u8::from(inl)) + 1.5 * (rng.next_u64() >> 11) as f64 / 2f64.powi(53))
        .collect()
}

/// The cases of one file: every method of `methods` over the same problems.
fn cases(methods: &[RobustMethod]) -> Vec<Case> {
    let sizes = [8usize, 12, 30, 100, 300, 1000, 2000];
    let ratios = [0.0, 0.2, 0.5, 0.7, 0.85];
    let mut out = Vec::new();
    let mut seed = 0u64;
    for &method in methods {
        for (&n, &ratio, rep) in sizes
            .iter()
            .flat_map(|n| ratios.iter().flat_map(move |r| [(n, r, 0), (n, r, 1)]))
        {
            seed += 1;
            let p = Problem::generate(n, ratio, 1.0, seed);
            // PROSAC on every other problem, the other half uniform
            let prosac = seed.is_multiple_of(2);
            let q = prosac.then(|| quality(&p, seed));
            out.push(Case {
                name: format!(
                    "{method}-n{n}-out{:02}-{rep}-{}",
                    (ratio * 100.0) as u32,
                    if prosac { "prosac" } else { "uniform" }
                ),
                src: p.src,
                dst: p.dst,
                quality: q,
                method,
                max_iterations: 10_000,
                refine: true,
            });
        }
        // far from the origin (UTM-like coordinates)
        for (k, (n, ratio)) in [(200usize, 0.3), (1000, 0.6)].into_iter().enumerate() {
            seed += 1;
            let p = Problem::generate(n, ratio, 0.5, seed);
            let far = |v: &[Point2]| -> Vec<Point2> {
                v.iter()
                    .map(|a| Point2::new(a.x + 4.5e5, a.y + 5.2e6))
                    .collect()
            };
            out.push(Case {
                name: format!("{method}-far{k}"),
                src: far(&p.src),
                dst: far(&p.dst),
                quality: None,
                method,
                max_iterations: 10_000,
                refine: true,
            });
        }
        seed += 1;
        let p = Problem::generate(500, 0.4, 1.0, seed);
        out.push(Case {
            name: format!("{method}-norefine"),
            src: p.src,
            dst: p.dst,
            quality: None,
            method,
            max_iterations: 10_000,
            refine: false,
        });
        seed += 1;
        let p = Problem::generate(800, 0.8, 1.0, seed);
        out.push(Case {
            name: format!("{method}-cap"),
            src: p.src,
            dst: p.dst,
            quality: None,
            method,
            max_iterations: 20,
            refine: true,
        });
        // degenerate: all on a line; a line plus two points off it; one cluster; repeats
        let line: Vec<Point2> = (0..60)
            .map(|i| Point2::new(10.0 * f64::from(i), 3.0 * f64::from(i) + 7.0))
            .collect();
        let line_dst: Vec<Point2> = line
            .iter()
            .map(|a| Point2::new(1.1 * a.x + 5.0, 0.9 * a.y - 2.0))
            .collect();
        let mut bent = line.clone();
        bent.extend([Point2::new(300.0, 500.0), Point2::new(50.0, 400.0)]);
        let mut bent_dst = line_dst.clone();
        bent_dst.extend([Point2::new(335.0, 448.0), Point2::new(60.0, 358.0)]);
        let mut rng = Rng::new(seed);
        let mut uni = || (rng.next_u64() >> 11) as f64 / 2f64.powi(53);
        let cluster: Vec<Point2> = (0..50)
            .map(|_| Point2::new(640.0 + 0.5 * uni(), 360.0 + 0.5 * uni()))
            .collect();
        let cluster_dst: Vec<Point2> = cluster
            .iter()
            .map(|a| Point2::new(a.x + 0.3 * uni(), a.y + 0.3 * uni()))
            .collect();
        let p = Problem::generate(5, 0.0, 0.0, seed);
        let repeated =
            |v: &[Point2]| -> Vec<Point2> { v.iter().cycle().take(40).copied().collect() };
        for (name, src, dst) in [
            ("line", line, line_dst),
            ("line-plus-two", bent, bent_dst),
            ("cluster", cluster, cluster_dst),
            ("repeats", repeated(&p.src[..3]), repeated(&p.dst[..3])),
            ("repeats5", repeated(&p.src), repeated(&p.dst)),
        ] {
            out.push(Case {
                name: format!("{method}-{name}"),
                src,
                dst,
                quality: None,
                method,
                max_iterations: 10_000,
                refine: true,
            });
        }
    }
    out
}

/// The error kind: the variant's name.
fn kind(e: &homog_core::Error) -> String {
    let d = format!("{e:?}");
    d.split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or_default()
        .to_string()
}

/// One line of output: the case's name, then `ok` and the report, or `err` and the kind.
fn run(c: &Case) -> String {
    let opts = RobustOptions {
        method: c.method,
        max_iterations: c.max_iterations,
        refine: c.refine,
        quality: c.quality.as_deref(),
        seed: 3,
        ..RobustOptions::default()
    };
    let mut line = c.name.clone();
    match estimate_homography(&c.src, &c.dst, &opts) {
        Ok(r) => {
            line += " ok h=";
            let h = r.h.to_row_major();
            let bits: Vec<String> = h.iter().map(|v| format!("{:016x}", v.to_bits())).collect();
            line += &bits.join(",");
            // the mask as hex digits, 4 inputs each (input 4k + b is bit b of digit k)
            let mask: String = r
                .inliers
                .chunks(4)
                .map(|c| {
                    let d = c
                        .iter()
                        .enumerate()
                        .fold(0u32, |a, (b, &m)| a | (u32::from(m) << b));
                    char::from_digit(d, 16).unwrap()
                })
                .collect();
            write!(
                line,
                " inliers={} iterations={} draws={} stop={} score={:016x} rms={:016x} mask={mask}",
                r.num_inliers,
                r.iterations,
                r.sample_draws,
                r.stop_reason.as_str(),
                r.score.to_bits(),
                r.rms.to_bits()
            )
            .unwrap();
        }
        Err(e) => {
            write!(line, " err {}", kind(&e)).unwrap();
        }
    }
    line
}

/// The stored outputs of `name` (`"core"`, `"magsac"`) for the kernels this process runs:
/// `NAME.txt` for the AVX2 + FMA path, `NAME_baseline.txt` for the portable one (their last
/// bits differ: the AVX2 path fuses multiply-adds).
fn file(name: &str) -> std::path::PathBuf {
    let suffix = match Isa::detect() {
        Isa::Baseline => "_baseline",
        Isa::Avx2Fma(_) => "",
    };
    data_dir()
        .join("robust_golden")
        .join(format!("{name}{suffix}.txt"))
}

const CORE: [RobustMethod; 4] = [
    RobustMethod::Ransac,
    RobustMethod::Msac,
    RobustMethod::LoRansac,
    RobustMethod::Lmeds,
];
const MAGSAC: [RobustMethod; 1] = [RobustMethod::Magsac];

fn check(name: &str, methods: &[RobustMethod]) {
    let path = file(name);
    let stored = std::fs::read_to_string(&path).unwrap();
    let stored: Vec<&str> = stored.lines().collect();
    let cases = cases(methods);
    assert_eq!(stored.len(), cases.len(), "{name}: the case list changed");
    let mut failed = Vec::new();
    for (c, want) in cases.iter().zip(stored) {
        let got = run(c);
        if got != want {
            failed.push(format!("{}\n  got  {got:.200}\n  want {want:.200}", c.name));
        }
    }
    assert!(
        failed.is_empty(),
        "{}: {} of {} cases differ:\n{}",
        path.display(),
        failed.len(),
        cases.len(),
        failed.join("\n")
    );
}

fn regenerate(name: &str, methods: &[RobustMethod]) {
    let text: String = cases(methods).iter().map(|c| run(c) + "\n").collect();
    std::fs::create_dir_all(file(name).parent().unwrap()).unwrap();
    std::fs::write(file(name), text).unwrap();
}

#[test]
fn ransac_msac_lo_ransac_and_lmeds_are_bit_identical_to_the_stored_outputs() {
    check("core", &CORE);
}

#[test]
fn magsac_is_bit_identical_to_the_stored_outputs() {
    check("magsac", &MAGSAC);
}

/// Both tests above again in a child process forced onto the portable kernels
/// (`HOMOG_FORCE_BASELINE=1`), against the `_baseline` files: on an AVX2 machine this is the
/// only run of the portable path.
#[test]
fn the_portable_path_is_bit_identical_too() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "robust_golden::",
            "--skip",
            "robust_golden::the_portable_path",
            "--test-threads=2",
        ])
        .env("HOMOG_FORCE_BASELINE", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("test result: ok. 2 passed"), "{text}");
}

/// Writes `core.txt` (or, with `HOMOG_FORCE_BASELINE=1`, `core_baseline.txt`) from the
/// current code.
#[test]
#[ignore = "writes tests/data/robust_golden/core*.txt"]
fn regenerate_core() {
    regenerate("core", &CORE);
}

/// Writes `magsac.txt` (or, with `HOMOG_FORCE_BASELINE=1`, `magsac_baseline.txt`) from the
/// current code.
#[test]
#[ignore = "writes tests/data/robust_golden/magsac*.txt"]
fn regenerate_magsac() {
    regenerate("magsac", &MAGSAC);
}
