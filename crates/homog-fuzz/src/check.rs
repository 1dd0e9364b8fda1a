//! The invariants shared by the targets: what a successful result and an error must look like.

use std::fmt::Display;

use homog_core::{Homography, Normalization, Point2};

/// An error says something: its message (with an `anyhow` context chain, `{:#}`) is not
/// blank. It may span lines where it quotes the input (an unknown key with a newline in it):
/// the CLI prints every message as one line.
pub fn error(e: &impl Display) {
    let msg = format!("{e:#}");
    assert!(!msg.trim().is_empty(), "empty error message");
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

/// Entries small enough that a product of two such matrices cannot overflow.
const COMPOSABLE: f64 = 1e100;

/// The operations on a valid homography: mapping gives a finite point or "at infinity",
/// inversion a valid homography, composition a finite matrix wherever the product cannot
/// overflow (`compose` returns a `Homography`, not a `Result`), normalising a valid one.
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
        Err(e) => error(&e),
    }
    let composable = |h: &Homography| h.matrix().amax() <= COMPOSABLE;
    if let Some(inv) = h.inverse() {
        homography(&inv);
        let id = h.compose(&inv);
        if composable(h) && composable(&inv) {
            assert!(
                id.matrix().iter().all(|x| x.is_finite()),
                "H·H⁻¹ not finite: {}",
                id.matrix()
            );
        }
    }
    let hh = h.compose(h);
    if composable(h) {
        assert!(
            hh.matrix().iter().all(|x| x.is_finite()),
            "H·H not finite: {}",
            hh.matrix()
        );
    }
    for how in [Normalization::H33, Normalization::UnitNorm] {
        homography(&h.normalized(how));
    }
}
