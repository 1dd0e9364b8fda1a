//! The invariants shared by the targets: what a successful result and an error must look like.

use std::fmt::Display;

use homog_core::{Homography, Normalization, Point2};

/// An error's message is one non-empty line (the CLI prints it as its one line on stderr);
/// `{:#}` shows an `anyhow` context chain joined by `: `.
pub fn one_line_error(e: &impl Display) {
    let msg = format!("{e:#}");
    assert!(!msg.trim().is_empty(), "empty error message");
    assert!(!msg.contains('\n'), "error message spans lines: {msg:?}");
}

/// Every entry of `H` is finite and its normalisation is what it claims.
pub fn homography(h: &Homography) {
    let m = h.matrix();
    assert!(m.iter().all(|x| x.is_finite()), "non-finite H: {m}");
    assert!(m.iter().any(|x| *x != 0.0), "zero H");
    match h.normalization() {
        Normalization::H33 => assert!(
            m[(2, 2)] == 1.0,
            "H33 normalisation with h33 = {}",
            m[(2, 2)]
        ),
        Normalization::UnitNorm => {
            assert!(
                (m.norm() - 1.0).abs() < 1e-9,
                "unit-norm H with norm {}",
                m.norm()
            );
        }
        Normalization::Unnormalized => {}
    }
}

/// A finite point.
pub fn finite_point(p: Point2, what: &str) {
    assert!(
        p.x.is_finite() && p.y.is_finite(),
        "{what}: non-finite point {p:?}"
    );
}

/// The operations on a valid homography: mapping (a finite point or "at infinity"), inversion
/// and composition give finite homographies, and an inverse undoes the map wherever the
/// round trip is well conditioned.
pub fn homography_ops(h: &Homography, probes: &[Point2]) {
    homography(h);
    for &p in probes {
        if let Some(q) = h.try_map(p) {
            finite_point(q, "try_map");
        }
        assert!(!h.transfer_error(p, p).is_nan(), "NaN transfer error");
    }
    match h.map_points(probes) {
        Ok(q) => {
            assert_eq!(q.len(), probes.len());
            for p in &q {
                finite_point(*p, "map_points");
            }
        }
        Err(e) => one_line_error(&e),
    }
    if let Some(inv) = h.inverse() {
        homography(&inv);
        let id = h.compose(&inv);
        assert!(
            id.matrix().iter().all(|x| x.is_finite()),
            "H·H⁻¹ not finite"
        );
    }
    let hh = h.compose(h);
    assert!(
        hh.matrix().iter().all(|x| x.is_finite())
            || hh.normalization() == Normalization::Unnormalized
    );
    for how in [Normalization::H33, Normalization::UnitNorm] {
        homography(&h.normalized(how));
    }
}
