//! Golden vectors from tests/data/golden/ (made by tests/data/generate_golden.py).

use crate::common::{load_json, mat, pts, rel_diff};
use homog_core::{
    homography_4pt, homography_dlt, homography_dlt_with, homography_gauss_jordan, DltBackend,
};

#[test]
fn seed_fig27_gauss_jordan_reproduces_the_exact_solution() {
    let g = load_json("golden/seed000_fig27.json");
    let sol = homography_gauss_jordan(&pts(&g["src"]), &pts(&g["dst"])).unwrap();
    let want = mat(&g["h_seed_scale"]);
    assert!(rel_diff(&sol.h, &want) < 1e-9, "{}", sol.h);
    for (i, s) in g["scales"].as_array().unwrap().iter().enumerate() {
        let s = s.as_f64().unwrap();
        assert!(
            (sol.scales[i] - s).abs() <= 1e-9 * s.abs(),
            "s{} = {}",
            i + 1,
            sol.scales[i]
        );
    }
    // the seed's own scale: h33 = −0.9576…
    assert!((sol.h[(2, 2)] + 0.9576198929324066).abs() < 1e-9);
}

#[test]
fn seed_fig27_matches_fig28_printed_values() {
    let g = load_json("golden/seed000_fig27.json");
    let sol = homography_gauss_jordan(&pts(&g["src"]), &pts(&g["dst"])).unwrap();
    let printed: Vec<f64> = g["fig28_printed_h"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (k, p) in printed.iter().enumerate() {
        let got = sol.h[(k / 3, k % 3)];
        let tol = (0.02 * p.abs()).max(0.005);
        assert!((got - p).abs() <= tol, "h[{k}] = {got}, Fig. 28 prints {p}");
    }
    let printed_s: Vec<f64> = g["fig28_printed_scales"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (k, p) in printed_s.iter().enumerate() {
        assert!(
            (sol.scales[k] - p).abs() <= (0.02 * p.abs()).max(0.005),
            "s{} = {}",
            k + 1,
            sol.scales[k]
        );
    }
}

#[test]
fn seed_fig27_every_solver_agrees() {
    let g = load_json("golden/seed000_fig27.json");
    let (s, d) = (pts(&g["src"]), pts(&g["dst"]));
    let want = mat(&g["h_normalized"]);
    let gj = homography_gauss_jordan(&s, &d)
        .unwrap()
        .homography()
        .unwrap();
    let fast = homography_4pt(&s, &d).unwrap();
    let dlt = homography_dlt(&s, &d, None).unwrap();
    for (name, h) in [("gauss-jordan", gj), ("4pt", fast), ("dlt", dlt)] {
        assert!(rel_diff(h.matrix(), &want) < 1e-9, "{name}: {}", h.matrix());
    }
    // every pitch point maps exactly onto its image point
    for (p, q) in s.iter().zip(&d) {
        assert!((fast.map(*p) - q).norm() < 1e-9);
    }
}

#[test]
fn exact_vectors_reproduce_numpy() {
    for name in ["exact_0_n4", "exact_1_n8", "exact_2_n50", "exact_3_n500"] {
        let g = load_json(&format!("golden/{name}.json"));
        let (s, d) = (pts(&g["src"]), pts(&g["dst"]));
        let want = mat(&g["h_expected"]);
        for backend in [DltBackend::Nalgebra, DltBackend::Faer] {
            let h = homography_dlt_with(&s, &d, None, backend).unwrap();
            assert!(rel_diff(h.matrix(), &want) < 1e-9, "{name} {backend:?}");
        }
        if s.len() == 4 {
            assert!(rel_diff(homography_4pt(&s, &d).unwrap().matrix(), &want) < 1e-9);
            let gj = homography_gauss_jordan(&s, &d)
                .unwrap()
                .homography()
                .unwrap();
            assert!(rel_diff(gj.matrix(), &want) < 1e-9);
        }
    }
}
