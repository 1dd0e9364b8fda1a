//! proptest round-trip properties.

use homog_core::{
    homography_4pt, homography_dlt, homography_gauss_jordan, Homography, Point2, Similarity,
};
use proptest::prelude::*;

/// A well-conditioned perspective H: the 1280×720 image corners moved by up to ±150 px.
fn homography() -> impl Strategy<Value = Homography> {
    prop::array::uniform8(-150.0f64..150.0).prop_filter_map("degenerate", |d| {
        let c = [
            Point2::new(0.0, 0.0),
            Point2::new(1280.0, 0.0),
            Point2::new(1280.0, 720.0),
            Point2::new(0.0, 720.0),
        ];
        let m: Vec<Point2> = (0..4)
            .map(|i| Point2::new(c[i].x + d[2 * i], c[i].y + d[2 * i + 1]))
            .collect();
        homography_4pt(&c, &m).ok()
    })
}

/// Points spread over the image, away from collinearity (a jittered grid).
fn points(n: usize) -> impl Strategy<Value = Vec<Point2>> {
    prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), n).prop_map(move |v| {
        let side = (n as f64).sqrt().ceil() as usize;
        v.iter()
            .enumerate()
            .map(|(i, (a, b))| {
                let (gx, gy) = ((i % side) as f64, (i / side) as f64);
                Point2::new(
                    (gx + 0.2 + 0.6 * a) * 1280.0 / side as f64,
                    (gy + 0.2 + 0.6 * b) * 720.0 / side as f64,
                )
            })
            .collect()
    })
}

fn rel(a: &Homography, b: &Homography) -> f64 {
    crate::common::rel_diff(a.matrix(), b.matrix())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn exact_solvers_recover_h(h in homography(), src in points(4)) {
        let dst: Vec<Point2> = src.iter().map(|p| h.map(*p)).collect();
        let fast = homography_4pt(&src, &dst).unwrap();
        let gj = homography_gauss_jordan(&src, &dst).unwrap().homography().unwrap();
        let dlt = homography_dlt(&src, &dst, None).unwrap();
        prop_assert!(rel(&fast, &h) < 1e-9, "4pt {}", rel(&fast, &h));
        prop_assert!(rel(&gj, &fast) < 1e-9, "gj vs 4pt {}", rel(&gj, &fast));
        prop_assert!(rel(&dlt, &fast) < 1e-9, "dlt vs 4pt {}", rel(&dlt, &fast));
    }

    #[test]
    fn dlt_recovers_h_from_many_points(h in homography(), src in points(30)) {
        let dst: Vec<Point2> = src.iter().map(|p| h.map(*p)).collect();
        prop_assert!(rel(&homography_dlt(&src, &dst, None).unwrap(), &h) < 1e-9);
    }

    #[test]
    fn inverse_round_trip(h in homography(), src in points(20)) {
        let inv = h.inverse().unwrap();
        for p in &src {
            prop_assert!((inv.map(h.map(*p)) - p).norm() < 1e-8);
        }
        prop_assert!(rel(&h.compose(&inv), &Homography::identity()) < 1e-12);
    }

    #[test]
    fn dlt_is_covariant_under_similarities(
        h in homography(), src in points(12),
        s1 in 0.1f64..10.0, s2 in 0.1f64..10.0,
        cx in -2e3f64..2e3, cy in -2e3f64..2e3, dx in -2e3f64..2e3, dy in -2e3f64..2e3,
        noise in prop::collection::vec(-0.5f64..0.5, 24),
    ) {
        let dst: Vec<Point2> = src.iter().enumerate()
            .map(|(i, p)| { let q = h.map(*p); Point2::new(q.x + noise[2 * i], q.y + noise[2 * i + 1]) })
            .collect();
        let t1 = Similarity { scale: s1, centre: Point2::new(cx, cy) };
        let t2 = Similarity { scale: s2, centre: Point2::new(dx, dy) };
        let a = homography_dlt(&src, &dst, None).unwrap();
        let src_t: Vec<Point2> = src.iter().map(|p| t1.apply(*p)).collect();
        let dst_t: Vec<Point2> = dst.iter().map(|p| t2.apply(*p)).collect();
        let b = homography_dlt(&src_t, &dst_t, None).unwrap();
        // b ≅ T2 · a · T1⁻¹
        let expect = Homography::from_matrix(t2.matrix() * a.matrix() * t1.inverse_matrix()).unwrap();
        prop_assert!(rel(&b, &expect) < 1e-7, "{}", rel(&b, &expect));
    }
}
