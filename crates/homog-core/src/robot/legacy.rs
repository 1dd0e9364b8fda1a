//! **Legacy:** the seed thesis' in-plane model of the robot disc (seed 001, Appendix A "Caso
//! 1"), kept to reproduce its numbers and to show why it cannot calibrate. Use
//! [`calibrate_camera`](super::calibrate_camera) to calibrate.
//!
//! ## Geometry (2-D, the vertical plane of the optical axis)
//! The camera's optical centre is `h` above the disc plane, its optical axis makes the angle φ
//! with the downward vertical, both robot positions lie on the ray from the camera foot in the
//! viewing direction (no pan relative to the motion, no roll), the disc radius is R, the
//! displacement w, the focal distance d. `l` is the horizontal distance from the camera foot to
//! the **far rim** of disc 2, so the disc centres are at `s_2 = l − R` and `s_1 = l − w − R`.
//! `b` is the image length (same unit as d) of the disc diameter lying in that plane.
//!
//! ## Closed form
//! The seed's per-position equation, with its geometric series summed, is exact perspective:
//! `b = d·|tan(atan((s+R)/h) − φ) − tan(atan((s−R)/h) − φ)|` (signed s and φ; valid while both
//! rim rays are in front of the camera) — [`seed_axis_length`].
//!
//! ## Series form (as the thesis computes it) — [`SeedCase1::evaluate`]
//! With `s` the centre and `s'` the far rim of a position:
//! `α = φ − atan(s/h)`, `D = √(s² + h²)`, `β = atan(s'/h)`,
//! `ζ = atan((b cosα − b cosφ/cos(φ−α)) / (b sinα))` (≡ φ − α), `E = β − ζ`,
//! `dif = tanE·b·sinα`, `k = (b cosα + dif)·Σ_{n<N}(tanE·tan(φ−α))ⁿ / cos(φ−α)` (N = 5 in the
//! thesis), and the closing equation
//! `(b cosα + dif)·2cosα / (2d + k·tanα·cosα·cos(φ−α)) = (2R cos(φ−α) − 2R tanE sin(φ−α)) / (D − R sin(φ−α))`.
//! Its height equation `h = w/(tan(φ−α2) − tan(φ−α))` is an identity once α and α2 are defined,
//! so two equations remain for three unknowns (h, φ, l): **the system is underdetermined**, a
//! whole curve of (h, φ, l) reproduces the two measured axes exactly
//! ([`seed_solution_curve`]). Given l, the 2×2 system in (h, φ) is well posed but can have
//! several roots ([`seed_solve_given_l`] reports them all).

use crate::error::{Error, Result};

/// The seed's in-plane image length of a disc's diameter (see the module docs): `h` camera
/// height above the disc plane, `tilt_rad` φ (signed), `s_mm` signed horizontal distance of the
/// disc centre from the camera foot, `radius_mm` R, `focal` d (the unit of the result).
///
/// Errors: [`Error::InvalidInput`] when a rim ray is not in front of the camera or `h ≤ 0`.
///
/// ```
/// use homog_core::robot::legacy::seed_axis_length;
/// let b = seed_axis_length(2000.0, 59f64.to_radians(), 1100.0, 300.0, 1000.0).unwrap();
/// assert!((b - 313.606962844).abs() < 1e-8);
/// ```
pub fn seed_axis_length(
    h_mm: f64,
    tilt_rad: f64,
    s_mm: f64,
    radius_mm: f64,
    focal: f64,
) -> Result<f64> {
    if !(h_mm > 0.0) {
        return Err(Error::InvalidInput {
            what: "h_mm",
            reason: format!("the camera must be above the disc plane, got {h_mm}"),
        });
    }
    let near = ((s_mm - radius_mm) / h_mm).atan() - tilt_rad;
    let far = ((s_mm + radius_mm) / h_mm).atan() - tilt_rad;
    let half = std::f64::consts::FRAC_PI_2;
    if !(near.abs() < half && far.abs() < half) {
        return Err(Error::InvalidInput {
            what: "geometry",
            reason: "a rim ray is not in front of the camera".into(),
        });
    }
    Ok(focal * (far.tan() - near.tan()).abs())
}

/// The auxiliary quantities of one position of the series form (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedPosition {
    /// α: angle between the optical axis and the ray to the disc centre.
    pub alpha: f64,
    /// D: distance camera → disc centre.
    pub distance: f64,
    /// β: ray angle of the far rim from the vertical.
    pub beta: f64,
    /// ζ: ray angle of the centre from the vertical (≡ φ − α).
    pub zeta: f64,
    /// E = β − ζ: angle subtended by the far radius.
    pub e: f64,
    /// dif = tanE·b·sinα.
    pub dif: f64,
    /// k = (b cosα + dif)·Σ(tanE·tan(φ−α))ⁿ / cos(φ−α).
    pub k: f64,
    /// Closing equation LHS − RHS.
    pub residual: f64,
    /// The b that satisfies the closing equation exactly (its inversion; with the infinite
    /// series this is [`seed_axis_length`]).
    pub b_inverted: f64,
}

/// The inputs of the series form (Appendix A "Caso 1"): lengths in one unit, φ in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedCase1 {
    /// h: camera height above the disc plane.
    pub h: f64,
    /// l: horizontal distance camera foot → far rim of disc 2.
    pub l: f64,
    /// φ: tilt from the downward vertical (rad).
    pub tilt_rad: f64,
    /// d: focal distance.
    pub focal: f64,
    /// w: displacement between the positions.
    pub w: f64,
    /// R: disc radius.
    pub radius: f64,
    /// b, b2: measured in-plane image axis lengths of positions 1 and 2.
    pub b: [f64; 2],
    /// Number of terms of the geometric series (5 in the thesis).
    pub terms: usize,
}

/// The series form evaluated at both positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedEvaluation {
    /// Positions 1 and 2.
    pub positions: [SeedPosition; 2],
    /// h from the thesis' height equation `w/(tan(φ−α2) − tan(φ−α))` (an identity).
    pub h_from_alphas: f64,
}

impl SeedCase1 {
    /// Evaluate the series form at both positions (see the module docs).
    ///
    /// ```
    /// use homog_core::robot::legacy::SeedCase1;
    /// let c = SeedCase1 { h: 2000.0, l: 2400.0, tilt_rad: 59f64.to_radians(), focal: 1000.0,
    ///     w: 1000.0, radius: 300.0, b: [313.607, 151.067], terms: 5 };
    /// let e = c.evaluate();
    /// assert!((e.positions[0].k - 349.688849286).abs() < 1e-8);
    /// ```
    pub fn evaluate(&self) -> SeedEvaluation {
        let centres = [self.l - self.w - self.radius, self.l - self.radius];
        let rims = [self.l - self.w, self.l];
        let phi = self.tilt_rad;
        let (d, r, h) = (self.focal, self.radius, self.h);
        let pos = |i: usize| {
            let b = self.b[i];
            let s = centres[i];
            let alpha = phi - (s / h).atan();
            let distance = s.hypot(h);
            let beta = (rims[i] / h).atan();
            let zeta = ((b * alpha.cos() - b * phi.cos() / (phi - alpha).cos())
                / (b * alpha.sin()))
            .atan();
            let e = beta - zeta;
            let dif = e.tan() * b * alpha.sin();
            let q = e.tan() * (phi - alpha).tan();
            let series: f64 = (0..self.terms).map(|n| q.powi(n as i32)).sum();
            let k = (b * alpha.cos() + dif) * series / (phi - alpha).cos();
            let rhs = (2.0 * r * (phi - alpha).cos() - 2.0 * r * e.tan() * (phi - alpha).sin())
                / (distance - r * (phi - alpha).sin());
            let lhs = (b * alpha.cos() + dif) * 2.0 * alpha.cos()
                / (2.0 * d + k * alpha.tan() * alpha.cos() * (phi - alpha).cos());
            // LHS = 2bP cosα / (2d + bPS sinα) with P = cosα + tanE sinα: linear-fractional in b.
            let p = alpha.cos() + e.tan() * alpha.sin();
            let b_inverted = 2.0 * d * rhs / (p * (2.0 * alpha.cos() - rhs * series * alpha.sin()));
            SeedPosition {
                alpha,
                distance,
                beta,
                zeta,
                e,
                dif,
                k,
                residual: lhs - rhs,
                b_inverted,
            }
        };
        let positions = [pos(0), pos(1)];
        let h_from_alphas =
            self.w / ((phi - positions[1].alpha).tan() - (phi - positions[0].alpha).tan());
        SeedEvaluation {
            positions,
            h_from_alphas,
        }
    }
}

/// The measured in-plane axes with what the seed's model needs besides them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedAxes {
    /// b1, b2: in-plane image axis lengths of positions 1 and 2 (unit of `focal`).
    pub b: [f64; 2],
    /// w: displacement between the positions.
    pub w: f64,
    /// R: disc radius.
    pub radius: f64,
    /// d: focal distance.
    pub focal: f64,
}

impl SeedAxes {
    /// Residuals `b_model − b_measured` of the closed form at (h, φ, l).
    fn residuals(&self, h: f64, phi: f64, l: f64) -> Option<[f64; 2]> {
        let s2 = l - self.radius;
        let s1 = s2 - self.w;
        let b1 = seed_axis_length(h, phi, s1, self.radius, self.focal).ok()?;
        let b2 = seed_axis_length(h, phi, s2, self.radius, self.focal).ok()?;
        Some([b1 - self.b[0], b2 - self.b[1]])
    }
}

/// A root of the seed's system: camera height, tilt and far-rim distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedRoot {
    /// h (unit of the inputs).
    pub h: f64,
    /// φ (rad).
    pub tilt_rad: f64,
    /// l.
    pub l: f64,
    /// Largest |b_model − b| at the root.
    pub residual: f64,
}

/// Newton on two residuals in two unknowns `x`, the third fixed inside `f`; numeric Jacobian.
fn newton2(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    mut x: [f64; 2],
    scale: [f64; 2],
) -> Option<[f64; 2]> {
    for _ in 0..100 {
        let r = f(x)?;
        let mut jac = [[0.0; 2]; 2];
        for j in 0..2 {
            let step = 1e-7 * scale[j];
            let mut xp = x;
            xp[j] += step;
            let mut xm = x;
            xm[j] -= step;
            let (rp, rm) = (f(xp)?, f(xm)?);
            for i in 0..2 {
                jac[i][j] = (rp[i] - rm[i]) / (2.0 * step);
            }
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if !(det.abs() > 0.0) || !det.is_finite() {
            return None;
        }
        let dx = [
            (jac[1][1] * r[0] - jac[0][1] * r[1]) / det,
            (-jac[1][0] * r[0] + jac[0][0] * r[1]) / det,
        ];
        // Damped step: never more than a quarter of the scale at once.
        let lim = dx
            .iter()
            .zip(&scale)
            .map(|(d, s)| d.abs() / (0.25 * s))
            .fold(1.0, f64::max);
        x = [x[0] - dx[0] / lim, x[1] - dx[1] / lim];
        if dx[0].abs() < 1e-13 * scale[0] && dx[1].abs() < 1e-13 * scale[1] {
            return Some(x);
        }
    }
    let r = f(x)?;
    (r[0].abs().max(r[1].abs()) < 1e-9).then_some(x)
}

/// All roots (h, φ) of the seed's closed-form system for a **given** far-rim distance `l`,
/// found by Newton from a grid of starting heights and tilts (h₀ ∈ {0.25, 0.5, 1, 2, 4}·l,
/// φ₀ = 5°…85°), sorted by h. Several roots are common: for the Appendix-A "Caso 1" axes the
/// true (2000, 59°) has a spurious twin near (722, 31°). Errors: [`Error::InvalidInput`] for
/// non-positive inputs, [`Error::NotDetected`] when no root is found.
///
/// ```
/// use homog_core::robot::legacy::{seed_solve_given_l, SeedAxes};
/// let ax = SeedAxes { b: [313.606962844, 151.066998674], w: 1000.0, radius: 300.0, focal: 1000.0 };
/// let roots = seed_solve_given_l(&ax, 2400.0).unwrap();
/// assert!(roots.iter().any(|r| (r.h - 2000.0).abs() < 1e-5));
/// assert!(roots.len() >= 2);
/// ```
pub fn seed_solve_given_l(axes: &SeedAxes, l: f64) -> Result<Vec<SeedRoot>> {
    validate_axes(axes)?;
    if !(l > 0.0 && l.is_finite()) {
        return Err(Error::InvalidInput {
            what: "l",
            reason: format!("must be positive, got {l}"),
        });
    }
    let f = |x: [f64; 2]| axes.residuals(x[0], x[1], l);
    let mut roots: Vec<SeedRoot> = Vec::new();
    for hf in [0.25, 0.5, 1.0, 2.0, 4.0] {
        for t in (5..=85).step_by(10) {
            let x0 = [hf * l, f64::from(t).to_radians()];
            let Some(x) = newton2(&f, x0, [l, 1.0]) else {
                continue;
            };
            if !(x[0] > 0.0 && x[1].abs() < std::f64::consts::FRAC_PI_2) {
                continue;
            }
            let Some(r) = f(x) else { continue };
            let residual = r[0].abs().max(r[1].abs());
            if residual > 1e-9 * axes.b[0].max(axes.b[1]) {
                continue;
            }
            if roots
                .iter()
                .all(|q| (q.h - x[0]).abs() > 1e-6 * l || (q.tilt_rad - x[1]).abs() > 1e-8)
            {
                roots.push(SeedRoot {
                    h: x[0],
                    tilt_rad: x[1],
                    l,
                    residual,
                });
            }
        }
    }
    if roots.is_empty() {
        return Err(Error::NotDetected {
            reason: "no (h, tilt) reproduces the two axes for this l".into(),
        });
    }
    roots.sort_by(|a, b| a.h.total_cmp(&b.h));
    Ok(roots)
}

/// The point of the seed's solution curve at a chosen height `h`: the (φ, l) that reproduce
/// both axes exactly, by Newton from `tilt_guess_rad` and `l_guess`. That this succeeds for a
/// whole range of h is the underdetermination of the seed's system. Errors:
/// [`Error::InvalidInput`] for bad inputs, [`Error::NotDetected`] when Newton does not
/// converge.
///
/// ```
/// use homog_core::robot::legacy::{seed_solution_curve, SeedAxes};
/// let ax = SeedAxes { b: [313.607, 151.067], w: 1000.0, radius: 300.0, focal: 1000.0 };
/// let r = seed_solution_curve(&ax, 1500.0, 0.9, 2300.0).unwrap();
/// assert!((r.tilt_rad.to_degrees() - 47.930168601).abs() < 1e-6);
/// ```
pub fn seed_solution_curve(
    axes: &SeedAxes,
    h: f64,
    tilt_guess_rad: f64,
    l_guess: f64,
) -> Result<SeedRoot> {
    validate_axes(axes)?;
    if !(h > 0.0 && h.is_finite() && tilt_guess_rad.is_finite() && l_guess.is_finite()) {
        return Err(Error::InvalidInput {
            what: "h",
            reason: "h must be positive, the guesses finite".into(),
        });
    }
    let f = |x: [f64; 2]| axes.residuals(h, x[0], x[1]);
    let x = newton2(&f, [tilt_guess_rad, l_guess], [1.0, h]).ok_or_else(|| Error::NotDetected {
        reason: format!("no point of the solution curve found near h = {h}"),
    })?;
    let r = f(x).ok_or_else(|| Error::NotDetected {
        reason: "the curve point leaves the valid geometry".into(),
    })?;
    Ok(SeedRoot {
        h,
        tilt_rad: x[0],
        l: x[1],
        residual: r[0].abs().max(r[1].abs()),
    })
}

fn validate_axes(a: &SeedAxes) -> Result<()> {
    if [a.b[0], a.b[1], a.w, a.radius, a.focal]
        .iter()
        .all(|v| *v > 0.0 && v.is_finite())
    {
        Ok(())
    } else {
        Err(Error::InvalidInput {
            what: "seed axes",
            reason: "b1, b2, w, R and d must be positive and finite".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caso1() -> SeedCase1 {
        SeedCase1 {
            h: 2000.0,
            l: 2400.0,
            tilt_rad: 59f64.to_radians(),
            focal: 1000.0,
            w: 1000.0,
            radius: 300.0,
            b: [313.607, 151.067],
            terms: 5,
        }
    }

    #[test]
    fn tv1_appendix_a_caso_1() {
        let e = caso1().evaluate();
        let [p1, p2] = e.positions;
        let deg = f64::to_degrees;
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() < tol;
        assert!(
            close(deg(p1.alpha), 30.189206257, 1e-8) && close(deg(p2.alpha), 12.602818973, 1e-8)
        );
        assert!(close(p1.distance, 2282.542442103, 1e-8) && close(p2.distance, 2900.0, 1e-9));
        assert!(close(deg(p1.beta), 34.992020199, 1e-8) && close(deg(p2.beta), 50.194428908, 1e-8));
        assert!(close(deg(p1.zeta), 28.810793743, 1e-8) && close(deg(p2.zeta), 46.397181027, 1e-8));
        assert!(close(deg(p1.e), 6.181226456, 1e-8) && close(deg(p2.e), 3.797247880, 1e-8));
        assert!(close(p1.dif, 17.079369625, 1e-8) && close(p2.dif, 2.187710081, 1e-8));
        assert!(close(p1.k, 349.688849286, 1e-8) && close(p2.k, 233.192504668, 1e-8));
        assert!(close(e.h_from_alphas, 2000.0, 1e-8));
        assert!(
            close(p1.residual / 3.784385191e-8, 1.0, 1e-6),
            "{}",
            p1.residual
        );
        assert!(
            close(p2.residual / 5.305276052e-9, 1.0, 1e-6),
            "{}",
            p2.residual
        );
        assert!(close(p1.b_inverted, 313.6069447, 1e-7) && close(p2.b_inverted, 151.0669943, 1e-7));
        // The thesis' printed digits.
        assert_eq!(format!("{:.3}", deg(p1.alpha)), "30.189");
        assert_eq!(format!("{:.4}", p1.k), "349.6888");
        assert_eq!(format!("{:.4}", p2.k), "233.1925");
        // With the series summed to convergence the inversion is the closed form.
        let mut full = caso1();
        full.terms = 200;
        let f = full.evaluate();
        assert!(close(f.positions[0].b_inverted, 313.606962844, 1e-8));
        assert!(close(f.positions[1].b_inverted, 151.066998674, 1e-8));
    }

    #[test]
    fn tv2_closed_form_is_exact_perspective() {
        let rows: [(f64, f64, [f64; 2], [f64; 2]); 8] = [
            (
                59.0,
                1000.0,
                [1100.0, 2100.0],
                [313.606962844, 151.066998674],
            ),
            (15.0, 1000.0, [1100.0, 2100.0], [244.544788, 196.032436]),
            (39.0, 1000.0, [1100.0, 2100.0], [239.457984, 145.720303]),
            (-10.0, 1000.0, [1100.0, 2100.0], [379.661164, 466.351826]),
            (-35.0, 800.0, [-800.0, 1100.0], [219.755420, 974.436035]),
            (40.0, 800.0, [-800.0, 1100.0], [961.104596, 192.901605]),
            (-5.0, 1000.0, [-800.0, 1100.0], [282.244662, 333.695098]),
            (10.0, 1000.0, [-800.0, 1100.0], [358.343998, 257.201553]),
        ];
        for (i, (phi, d, s, b)) in rows.iter().enumerate() {
            let tol = if i == 0 { 1e-9 } else { 1e-6 };
            for j in 0..2 {
                let got = seed_axis_length(2000.0, phi.to_radians(), s[j], 300.0, *d).unwrap();
                assert!((got - b[j]).abs() < tol, "row {i}: {got} vs {}", b[j]);
            }
        }
    }

    #[test]
    fn tv3_non_uniqueness() {
        let ax = SeedAxes {
            b: [313.607, 151.067],
            w: 1000.0,
            radius: 300.0,
            focal: 1000.0,
        };
        let triplets = [
            (1500.0, 47.930168601, 2247.800793),
            (1800.0, 54.407839059, 2313.419869),
            (2000.0, 59.000011277, 2400.000134),
            (2200.0, 64.027553620, 2530.018494),
            (2500.0, 73.403954389, 2856.626340),
        ];
        for (h, phi, l) in triplets {
            // Every triplet reproduces the measured axes (to the printed digits of the triplet).
            let r = ax.residuals(h, f64::to_radians(phi), l).unwrap();
            assert!(r[0].abs() < 1e-5 && r[1].abs() < 1e-5, "{h}: {r:?}");
            // And the curve solver finds each from a rough guess.
            let c = seed_solution_curve(&ax, h, 0.9, 2400.0).unwrap();
            assert!(c.residual < 1e-9);
            assert!(
                (c.tilt_rad.to_degrees() - phi).abs() < 1e-6,
                "{h}: {}",
                c.tilt_rad.to_degrees()
            );
            assert!((c.l - l).abs() < 1e-4, "{h}: {}", c.l);
        }
    }

    #[test]
    fn given_l_has_a_spurious_root() {
        let ax = SeedAxes {
            b: [313.607, 151.067],
            w: 1000.0,
            radius: 300.0,
            focal: 1000.0,
        };
        let roots = seed_solve_given_l(&ax, 2400.0).unwrap();
        assert!(roots
            .iter()
            .any(|r| (r.h - 2000.0).abs() < 0.01 && (r.tilt_rad.to_degrees() - 59.0).abs() < 1e-4));
        assert!(roots
            .iter()
            .any(|r| (r.h - 722.0).abs() < 1.0 && (r.tilt_rad.to_degrees() - 31.0).abs() < 0.1));
    }
}
