//! Any coordinate scale: the same problem in pixels and in far-off, scaled units (UTM-like
//! offsets up to 10⁷, scales 10⁻⁴…10⁴, on either side) gives the same answer, measured in the
//! data's own units, to within float64 round-off of the offset coordinates.

use homog_core::{
    estimate_homography, homography_4pt, homography_dlt, refine_homography, Homography, Point2,
    RefineOptions, RobustMethod, RobustOptions,
};
use nalgebra::Matrix3;

/// splitmix64 → uniform [0, 1) and N(0, 1) (Box–Muller).
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A perspective map of the 1280×720 frame (pixels → pixels).
pub fn truth_px() -> Homography {
    Homography::from_rows([[0.92, 0.08, 35.0], [-0.05, 1.04, -22.0], [6e-5, -4e-5, 1.0]]).unwrap()
}

/// `n` correspondences in pixels, σ px of noise on the destination, `outliers` of them replaced.
pub fn problem_px(n: usize, sigma: f64, outliers: usize, seed: u64) -> (Vec<Point2>, Vec<Point2>) {
    let h = truth_px();
    let mut rng = Rng(seed);
    let src: Vec<Point2> = (0..n)
        .map(|_| Point2::new(1280.0 * rng.uniform(), 720.0 * rng.uniform()))
        .collect();
    let dst = src
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i < outliers {
                Point2::new(1280.0 * rng.uniform(), 720.0 * rng.uniform())
            } else {
                h.map(*p) + nalgebra::Vector2::new(sigma * rng.normal(), sigma * rng.normal())
            }
        })
        .collect();
    (src, dst)
}

/// The frame change `w = s·p + o` (e.g. pixels → UTM metres).
#[derive(Clone, Copy, Debug)]
struct Frame {
    s: f64,
    o: [f64; 2],
}

impl Frame {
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
    fn apply(self, p: Point2) -> Point2 {
        Point2::new(self.s * p.x + self.o[0], self.s * p.y + self.o[1])
    }
    fn back(self, p: Point2) -> Point2 {
        Point2::new((p.x - self.o[0]) / self.s, (p.y - self.o[1]) / self.s)
    }
}

const IDENTITY: Frame = Frame {
    s: 1.0,
    o: [0.0, 0.0],
};

/// Scales and offsets: pixels at 0.1 mm … 10 km a pixel, offsets of UTM eastings/northings
/// and of a 10⁷ translation.
fn frames() -> Vec<Frame> {
    let mut v = Vec::new();
    for s in [1e-4, 1e-2, 0.1, 1.0, 1e2, 1e4] {
        for o in [[0.0, 0.0], [5e5, 5e6], [1e7, -1e7], [1e5, 0.0]] {
            v.push(Frame { s, o });
        }
    }
    v
}

/// A problem with `src` in frame `fs` and `dst` in frame `fd`, its truth, and the error of an
/// estimate in pixels: the mean distance, mapped back to destination pixels, between the
/// estimate's and the truth's images of the source points.
struct Scaled {
    fd: Frame,
    src: Vec<Point2>,
    dst: Vec<Point2>,
    truth: Homography,
}

impl Scaled {
    fn new(src_px: &[Point2], dst_px: &[Point2], fs: Frame, fd: Frame) -> Scaled {
        let truth =
            Homography::from_matrix(fd.matrix() * truth_px().matrix() * fs.inverse()).unwrap();
        Scaled {
            fd,
            src: src_px.iter().map(|p| fs.apply(*p)).collect(),
            dst: dst_px.iter().map(|p| fd.apply(*p)).collect(),
            truth,
        }
    }
    /// Mean error (destination pixels) of `h` against the truth over the source points.
    fn error_px(&self, h: &Homography) -> f64 {
        let e: f64 = self
            .src
            .iter()
            .map(|p| (self.fd.back(h.map(*p)) - self.fd.back(self.truth.map(*p))).norm())
            .sum();
        e / self.src.len() as f64
    }
}

/// Round-off allowance, pixels: the inputs themselves are quantised to `ε·|offset|` in their
/// units, i.e. `ε·|o|/s` pixels; the estimates may differ from the centred problem's by a few
/// hundred times that (amplified by the conditioning of the fit), plus 1e-9 px.
fn allowance(f: &[Frame]) -> f64 {
    let q = f
        .iter()
        .map(|f| f64::EPSILON * (f.o[0].abs() + f.o[1].abs() + 1280.0 * f.s) / f.s)
        .fold(0.0, f64::max);
    1e-9 + 1e3 * q
}

fn cases() -> Vec<(Frame, Frame)> {
    let mut v = Vec::new();
    for f in frames() {
        v.push((IDENTITY, f)); // pixels → UTM
        v.push((f, IDENTITY)); // UTM → pixels
    }
    v.push((frames()[5], frames()[22])); // both sides far off
    v
}

#[test]
fn dlt_and_refine_match_the_centred_problem_at_any_scale() {
    let (s, d) = problem_px(40, 0.7, 0, 11);
    let base = Scaled::new(&s, &d, IDENTITY, IDENTITY);
    let e_dlt = base.error_px(&homography_dlt(&base.src, &base.dst, None).unwrap());
    let start = homography_dlt(&base.src, &base.dst, None).unwrap();
    let r0 = refine_homography(&base.src, &base.dst, &start, &RefineOptions::default()).unwrap();
    let e_lm = base.error_px(&r0.h);
    assert!(e_dlt > 0.05 && e_lm > 0.05, "{e_dlt} {e_lm}"); // a noisy problem
    let mut worst: f64 = 0.0;
    for (fs, fd) in cases() {
        let p = Scaled::new(&s, &d, fs, fd);
        let tol = allowance(&[fs, fd]);
        let h =
            homography_dlt(&p.src, &p.dst, None).unwrap_or_else(|e| panic!("{fs:?} {fd:?}: {e}"));
        let e = p.error_px(&h);
        assert!(
            (e - e_dlt).abs() <= tol,
            "dlt {fs:?} {fd:?}: {e} vs {e_dlt} (tol {tol})"
        );
        let r = refine_homography(&p.src, &p.dst, &h, &RefineOptions::default())
            .unwrap_or_else(|e| panic!("{fs:?} {fd:?}: {e}"));
        let e2 = p.error_px(&r.h);
        assert!(
            (e2 - e_lm).abs() <= tol,
            "refine {fs:?} {fd:?}: {e2} vs {e_lm} (tol {tol})"
        );
        // the RMS is in destination units: pixels × s
        assert!(
            (r.rms / fd.s - r0.rms).abs() <= tol + 1e-9 * r0.rms,
            "rms {fs:?} {fd:?}: {} vs {}",
            r.rms / fd.s,
            r0.rms
        );
        worst = worst.max((e - e_dlt).abs()).max((e2 - e_lm).abs());
    }
    eprintln!(
        "dlt/refine: centred errors {e_dlt:.4} / {e_lm:.4} px, worst deviation {worst:.2e} px"
    );
}

#[test]
fn minimal_solver_is_exact_at_any_scale() {
    let (s, d) = problem_px(4, 0.0, 0, 5);
    for (fs, fd) in cases() {
        let p = Scaled::new(&s, &d, fs, fd);
        let h = homography_4pt(&p.src, &p.dst).unwrap_or_else(|e| panic!("{fs:?} {fd:?}: {e}"));
        let e = p.error_px(&h);
        assert!(e <= allowance(&[fs, fd]), "{fs:?} {fd:?}: {e}");
    }
}

#[test]
fn robust_estimate_matches_the_centred_problem_at_any_scale() {
    for method in [
        RobustMethod::default(),
        RobustMethod::Magsac,
        RobustMethod::Lmeds,
    ] {
        robust_matches_the_centred_problem(method);
    }
}

fn robust_matches_the_centred_problem(method: RobustMethod) {
    let (s, d) = problem_px(300, 0.5, 90, 23);
    let base = Scaled::new(&s, &d, IDENTITY, IDENTITY);
    let opts = RobustOptions {
        method,
        ..RobustOptions::default()
    };
    let r0 = estimate_homography(&base.src, &base.dst, &opts).unwrap();
    let e0 = base.error_px(&r0.h);
    let mut worst: f64 = 0.0;
    for (fs, fd) in cases() {
        let p = Scaled::new(&s, &d, fs, fd);
        let o = RobustOptions {
            threshold: opts.threshold * fd.s,
            ..opts
        };
        let r = estimate_homography(&p.src, &p.dst, &o)
            .unwrap_or_else(|e| panic!("{fs:?} {fd:?}: {e}"));
        let e = p.error_px(&r.h);
        let tol = allowance(&[fs, fd]).max(1e-6);
        assert!(
            (e - e0).abs() <= tol,
            "{method:?} {fs:?} {fd:?}: {e} vs {e0} (tol {tol})"
        );
        assert_eq!(r.inliers, r0.inliers, "{method:?} {fs:?} {fd:?}");
        // score is in destination units² (pixels² × s²), RMS in destination units
        // (relative to the round-off of the inputs: LMedS's threshold follows their median)
        let rel = (r.score / (fd.s * fd.s) - r0.score).abs() / r0.score;
        assert!(
            rel < 1e-6 + 1e-2 * tol,
            "score {method:?} {fs:?} {fd:?}: {} vs {}",
            r.score / (fd.s * fd.s),
            r0.score
        );
        assert!(
            (r.rms / fd.s - r0.rms).abs() < (1e-6 + 1e-2 * tol) * r0.rms.max(1.0),
            "rms {method:?} {fs:?} {fd:?}"
        );
        worst = worst.max((e - e0).abs());
    }
    eprintln!("robust {method:?}: centred error {e0:.4} px, worst deviation {worst:.2e} px");
}

#[test]
fn far_off_matrices_are_accepted_by_constructors_inverse_and_compose() {
    for (fs, fd) in cases() {
        let m = fd.matrix() * truth_px().matrix() * fs.inverse();
        let rows: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        let h = Homography::from_rows(rows).unwrap_or_else(|e| panic!("{fs:?} {fd:?}: {e}"));
        Homography::from_matrix_unnormalized(m).unwrap();
        let inv = h
            .inverse()
            .unwrap_or_else(|| panic!("inverse {fs:?} {fd:?}"));
        let p_px = Point2::new(400.0, 300.0);
        let p = fs.apply(p_px);
        let q = h.try_map(p).unwrap();
        let back = fs.back(inv.try_map(q).unwrap());
        let tol = allowance(&[fs, fd]);
        assert!((back - p_px).norm() < tol, "{fs:?} {fd:?}: {back:?}");
        // compose with the frame changes back to pixels: the pixel map again
        let to_px = Homography::from_matrix(fd.inverse()).unwrap();
        let from_px = Homography::from_matrix(fs.matrix()).unwrap();
        let px = to_px.compose(&h.compose(&from_px));
        let e = (px.map(p_px) - truth_px().map(p_px)).norm();
        assert!(e < tol, "{fs:?} {fd:?}: {e}");
    }
}

#[test]
fn singular_matrices_are_still_refused_at_any_scale() {
    for f in frames() {
        // rank 2: the third row a combination of the first two, at pixel↔UTM magnitudes
        let a = f.matrix() * truth_px().matrix();
        let mut m = a;
        for c in 0..3 {
            m[(2, c)] = 0.3 * a[(0, c)] - 0.7 * a[(1, c)];
        }
        assert!(Homography::from_matrix(m).is_err(), "{f:?}");
    }
}

mod props {
    use super::{allowance, Frame, Scaled};
    use homog_core::{homography_dlt, Point2};
    use proptest::prelude::*;

    /// A frame far outside the 1280×720 pixel frame: scale 10⁻⁴…10⁴, offsets up to ±10⁷.
    fn frame() -> impl Strategy<Value = Frame> {
        (-4.0f64..4.0, -1e7f64..1e7, -1e7f64..1e7).prop_map(|(e, a, b)| Frame {
            s: 10f64.powf(e),
            o: [a, b],
        })
    }

    fn points(n: usize) -> impl Strategy<Value = Vec<Point2>> {
        prop::collection::vec((0.0f64..1280.0, 0.0f64..720.0), n)
            .prop_map(|v| v.into_iter().map(|(x, y)| Point2::new(x, y)).collect())
    }

    /// Round-off of evaluating a far-off H itself, destination pixels: the output carries
    /// `ε·|o_d|/s_d` of rounding, amplified by the cancellation in `w = h₃₁x + h₃₂y + h₃₃`, whose
    /// terms are `|o_s|/(s_s·1280)` times the perspective part (≈ 0.1 over the frame).
    fn evaluation_roundoff(fs: Frame, fd: Frame) -> f64 {
        let out = (fd.o[0].abs() + fd.o[1].abs()) / fd.s + 2000.0;
        let cancel = 1.0 + 0.1 * (fs.o[0].abs() + fs.o[1].abs()) / (fs.s * 1280.0);
        8.0 * f64::EPSILON * out * cancel
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Exact data in any frames on either side: the DLT recovers the map to round-off of
        /// the offset coordinates, measured in destination pixels.
        #[test]
        fn dlt_is_exact_in_any_frames(
            far in frame(),
            e in -4.0f64..4.0,
            to_far in any::<bool>(),
            src in points(12),
        ) {
            // one side far off (pixels → UTM or UTM → pixels), the other scaled only: both
            // sides at 10⁷ offsets and extreme scales multiply past what an f64 H represents
            let near = Frame { s: 10f64.powf(e), o: [0.0, 0.0] };
            let (fs, fd) = if to_far { (near, far) } else { (far, near) };
            let dst: Vec<Point2> = src.iter().map(|p| super::truth_px().map(*p)).collect();
            let p = Scaled::new(&src, &dst, fs, fd);
            let h = homography_dlt(&p.src, &p.dst, None).unwrap();
            let e = p.error_px(&h);
            let tol = allowance(&[fs, fd]) + evaluation_roundoff(fs, fd);
            prop_assert!(e <= tol, "{:?} {:?}: {} (tol {})", fs, fd, e, tol);
            // and its inverse maps back
            let inv = h.inverse().unwrap();
            let back = fs.back(inv.map(p.dst[0]));
            let tol_back = allowance(&[fs, fd]) + evaluation_roundoff(fd, fs);
            prop_assert!((back - src[0]).norm() <= 10.0 * tol_back);
        }
    }
}
