//! Levenberg–Marquardt refinement of a homography on the geometric error, with the covariance
//! of H.
//!
//! * Residuals are in **pixels** of the destination image (forward error `π(H·x_src) − x_dst`),
//!   plus, with [`Residual::Symmetric`], the backward error `π(H⁻¹·x_dst) − x_src` in source
//!   units. The optimisation runs on Hartley-normalised coordinates (for conditioning) but the
//!   residuals are scaled back to pixels, so the cost is exactly the pixel cost.
//! * An optional robust loss ([`Loss::Huber`], [`Loss::Cauchy`], scale in pixels) is applied per
//!   correspondence by iteratively re-weighted least squares.
//! * The parametrisation fixes the largest entry of the normalised H (8 free parameters), so it
//!   never divides by a small `h33`.
//! * **RMS** is the root mean square over all scalar residual components (x and y separately):
//!   for Gaussian noise of σ px per coordinate it approaches σ.
//! * **Covariance** is the 9×9 covariance of row-major `vec(H)` with H scaled to `h33 = 1` (its
//!   last row and column are zero), first order, as the sandwich `A⁻¹ B A⁻¹` of the fit's
//!   estimating equations, propagated through the de-normalisation (see
//!   `Problem::covariance`). The noise model is the mode's: [`Residual::Forward`] — noise on
//!   the destination points only; [`Residual::Symmetric`] — the same noise on both images'
//!   points, whose forward and backward residuals are then correlated (counted once, not
//!   twice); a robust loss — `A` is the weighted normal matrix (`Σ Jᵀ ∂ψ/∂r J`), `B` uses the
//!   variance of the weighted residuals ψ, with Huber's small-sample factor `K²`.
//!   [`Refinement::covariance_unit`] is the same for a noise of 1 px per coordinate (use it
//!   when σ is known, e.g. click noise, or when N = 4 leaves no degrees of freedom);
//!   `covariance = sigma² · covariance_unit`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::error::{Error, Result};
use crate::homography::{Homography, Normalization};
use crate::normalize::Similarity;
use crate::types::{validate_correspondences, Point2};

pub use crate::types::Matrix9;

/// Which geometric error the refinement minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Residual {
    /// `‖π(H·x_src) − x_dst‖` in destination pixels (OpenCV's reprojection error).
    #[default]
    Forward,
    /// Forward plus backward `‖π(H⁻¹·x_dst) − x_src‖` (symmetric transfer error).
    Symmetric,
}

/// Per-correspondence loss on the residual norm `r` (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Loss {
    /// Plain least squares, `r²`.
    #[default]
    Squared,
    /// Huber with the given scale in pixels.
    Huber(f64),
    /// Cauchy (Lorentzian) with the given scale in pixels.
    Cauchy(f64),
}

impl Loss {
    /// `D = ∂ψ/∂r` for `ψ = w(‖r‖²)·r` (2×2: `w·I + 2·(dw/dr²)·r rᵀ`) and the weight `w`.
    fn dpsi(self, r: SVector<f64, 2>) -> (SMatrix<f64, 2, 2>, f64) {
        let r2 = r.norm_squared();
        let (_, w) = self.eval(r2);
        let slope = match self {
            Loss::Squared => 0.0,
            Loss::Huber(k) => {
                let n = r2.sqrt();
                if n <= k {
                    0.0
                } else {
                    -k / (2.0 * n * r2)
                }
            }
            Loss::Cauchy(k) => -w * w / (k * k),
        };
        (
            SMatrix::<f64, 2, 2>::identity() * w + r * r.transpose() * (2.0 * slope),
            w,
        )
    }

    /// `ρ(r²)` and the IRLS weight `ρ'(r²)` (`2ρ'` for the quadratic normalised to 1).
    fn eval(self, r2: f64) -> (f64, f64) {
        match self {
            Loss::Squared => (r2, 1.0),
            Loss::Huber(k) => {
                let r = r2.sqrt();
                if r <= k {
                    (r2, 1.0)
                } else {
                    (2.0 * k * r - k * k, k / r)
                }
            }
            Loss::Cauchy(k) => {
                let k2 = k * k;
                (k2 * (r2 / k2).ln_1p(), 1.0 / (1.0 + r2 / k2))
            }
        }
    }
}

/// Options of [`refine_homography`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// The error minimised. Default: [`Residual::Forward`].
    pub residual: Residual,
    /// The loss. Default: [`Loss::Squared`].
    pub loss: Loss,
    /// Maximum LM iterations. Default: `50`.
    pub max_iterations: usize,
    /// Relative cost decrease below which it stops. Default: `1e-12`.
    pub tolerance: f64,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            residual: Residual::Forward,
            loss: Loss::Squared,
            max_iterations: 50,
            tolerance: 1e-12,
        }
    }
}

/// The result of [`refine_homography`].
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The refined homography (`h33 = 1` unless that is impossible).
    pub h: Homography,
    /// RMS of the residual components at the start (pixels).
    pub initial_rms: f64,
    /// RMS of the residual components at the end (pixels).
    pub rms: f64,
    /// σ̂, the estimated noise per coordinate, pixels, over `2N − 8` degrees of freedom (0
    /// when N = 4): forward — `sqrt(SSR / (2N − 8))`; symmetric — from the forward residuals
    /// whitened by their covariance `I + AAᵀ` (A the map's 2×2 Jacobian at the point), i.e.
    /// the noise σ of each image's points, not the RMS of the stacked residuals; with a robust
    /// loss — the same of the weighted residuals `ψ = w·r` (the variance the covariance needs;
    /// below σ when the loss down-weights points).
    pub sigma: f64,
    /// Covariance of row-major vec(H) at `h33 = 1` for the estimated noise σ̂.
    pub covariance: Matrix9,
    /// The same covariance for a noise of 1 px per coordinate (scale by σ² for a known σ).
    pub covariance_unit: Matrix9,
    /// LM iterations taken.
    pub iterations: usize,
    /// Whether the fit reached a minimum before `max_iterations`: the relative cost decrease
    /// (or the predicted one) fell below `tolerance`, or the gradient vanished. False when the
    /// iterations ran out or when no damping of the step lowered the cost.
    pub converged: bool,
}

struct Problem<'a> {
    src: Vec<Vector3<f64>>,
    dst: Vec<Vector3<f64>>,
    inv_s: f64,
    inv_d: f64,
    opts: &'a RefineOptions,
}

const DENSE_PATTERN: [[usize; 9]; 2] = [[0, 1, 2, 3, 4, 5, 6, 7, 8], [0, 1, 2, 3, 4, 5, 6, 7, 8]];

/// Accumulated normal equations at one H.
struct Normal {
    jtj: SMatrix<f64, 9, 9>,
    jtr: SVector<f64, 9>,
    cost: f64,
    ssr: f64,
    m: usize,
}

impl Problem<'_> {
    /// Residual blocks for one correspondence: forward, then (optionally) backward.
    fn eval(&self, h: &Matrix3<f64>, with_jac: bool) -> Option<Normal> {
        let g = if self.opts.residual == Residual::Symmetric {
            Some(h.try_inverse()?)
        } else {
            None
        };
        let mut n = Normal {
            jtj: SMatrix::zeros(),
            jtr: SVector::zeros(),
            cost: 0.0,
            ssr: 0.0,
            m: 0,
        };
        // Forward blocks: with p = (x, y, 1), q = H·p, (a, b) = π(q), the Jacobian rows are
        // u: (p, 0, −a·p)/w and v: (0, p, −b·p)/w (times 1/s_d), so Σ JᵀWJ needs only four
        // weighted moment sums of ppᵀ (24 products a point instead of 72).
        let mut mom = [[0.0f64; 6]; 4];
        let mut grad = [[0.0f64; 3]; 3];
        for (p, y) in self.src.iter().zip(&self.dst) {
            let q = h * p;
            if !(q.z.abs() > 1e-300) {
                return None;
            }
            let iw = 1.0 / q.z;
            let (a, b) = (q.x * iw, q.y * iw);
            let r = [(a - y.x) * self.inv_d, (b - y.y) * self.inv_d];
            let r2 = r[0] * r[0] + r[1] * r[1];
            let (rho, wl) = self.opts.loss.eval(r2);
            n.cost += rho;
            n.ssr += r2;
            n.m += 2;
            if with_jac {
                let s = self.inv_d * iw;
                let f0 = wl * s * s;
                let pp = [p.x * p.x, p.x * p.y, p.x, p.y * p.y, p.y, 1.0];
                let f = [f0, f0 * a, f0 * b, f0 * (a * a + b * b)];
                for (m, fk) in mom.iter_mut().zip(f) {
                    for (e, v) in m.iter_mut().zip(pp) {
                        *e += fk * v;
                    }
                }
                let g0 = wl * s;
                let gu = g0 * r[0];
                let gv = g0 * r[1];
                let gw = -(a * gu + b * gv);
                for k in 0..3 {
                    grad[0][k] += gu * p[k];
                    grad[1][k] += gv * p[k];
                    grad[2][k] += gw * p[k];
                }
            }
            if let Some(g) = &g {
                let q2 = g * y;
                if !(q2.z.abs() > 1e-300) {
                    return None;
                }
                let (a2, b2) = (q2.x / q2.z, q2.y / q2.z);
                let r2 = [(a2 - p.x) * self.inv_s, (b2 - p.y) * self.inv_s];
                let mut jac2 = [[0.0f64; 9]; 2];
                if with_jac {
                    // dq2/dh_jk = −G[:, j]·q2_k ; Dπ = [[1/w, 0, −a/w], [0, 1/w, −b/w]]
                    let iw = self.inv_s / q2.z;
                    for j in 0..3 {
                        let gc = Vector3::new(g[(0, j)], g[(1, j)], g[(2, j)]);
                        let du = (gc.x - a2 * gc.z) * iw;
                        let dv = (gc.y - b2 * gc.z) * iw;
                        for k in 0..3 {
                            jac2[0][3 * j + k] = -du * q2[k];
                            jac2[1][3 * j + k] = -dv * q2[k];
                        }
                    }
                }
                self.accumulate(&mut n, r2, &jac2, with_jac, &DENSE_PATTERN);
            }
        }
        if with_jac {
            let sym = |a: &[f64; 6]| [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]];
            let (s0, sa, sb, sr) = (sym(&mom[0]), sym(&mom[1]), sym(&mom[2]), sym(&mom[3]));
            for r in 0..3 {
                for c in 0..3 {
                    n.jtj[(r, c)] += s0[r][c];
                    n.jtj[(3 + r, 3 + c)] += s0[r][c];
                    n.jtj[(r, 6 + c)] -= sa[r][c];
                    n.jtj[(6 + c, r)] -= sa[r][c];
                    n.jtj[(3 + r, 6 + c)] -= sb[r][c];
                    n.jtj[(6 + c, 3 + r)] -= sb[r][c];
                    n.jtj[(6 + r, 6 + c)] += sr[r][c];
                }
                n.jtr[r] += grad[0][r];
                n.jtr[3 + r] += grad[1][r];
                n.jtr[6 + r] += grad[2][r];
            }
        }
        Some(n)
    }

    /// Add one dense residual block (the backward error's two rows).
    #[inline]
    fn accumulate<const K: usize>(
        &self,
        n: &mut Normal,
        r: [f64; 2],
        jac: &[[f64; 9]; 2],
        with_jac: bool,
        pattern: &[[usize; K]; 2],
    ) {
        let r2 = r[0] * r[0] + r[1] * r[1];
        let (rho, w) = self.opts.loss.eval(r2);
        n.cost += rho;
        n.ssr += r2;
        n.m += 2;
        if with_jac {
            for row in 0..2 {
                for &i in &pattern[row] {
                    let ji = jac[row][i] * w;
                    n.jtr[i] += ji * r[row];
                    for &j in &pattern[row] {
                        n.jtj[(i, j)] += ji * jac[row][j];
                    }
                }
            }
        }
    }
}

/// Refine `initial` by Levenberg–Marquardt (see the module docs for residuals, RMS and the
/// covariance). Needs N ≥ 4 correspondences.
///
/// ```
/// use homog_core::{refine_homography, Homography, Point2, RefineOptions};
/// let truth = Homography::from_rows([[1.0, 0.1, 5.0], [0.0, 0.9, -4.0], [1e-4, 0.0, 1.0]]).unwrap();
/// let src: Vec<Point2> = (0..30).map(|i| Point2::new((i * 53 % 640) as f64, (i * 97 % 480) as f64)).collect();
/// let dst: Vec<Point2> = src.iter().map(|p| truth.map(*p)).collect();
/// let start = Homography::from_rows([[1.01, 0.1, 6.0], [0.0, 0.9, -4.5], [1e-4, 0.0, 1.0]]).unwrap();
/// let r = refine_homography(&src, &dst, &start, &RefineOptions::default()).unwrap();
/// assert!(r.rms < 1e-8 && r.rms < r.initial_rms);
/// ```
pub fn refine_homography(
    src: &[Point2],
    dst: &[Point2],
    initial: &Homography,
    opts: &RefineOptions,
) -> Result<Refinement> {
    validate_correspondences(src, dst, 4)?;
    validate_options(opts)?;
    // fewer than 4 distinct pairs or a collinear side leave H undetermined: LM would return
    // an arbitrary matrix of the solution family as if it were the answer
    crate::well_posed::check_well_posed(src, dst, 4)?;
    let ts = Similarity::hartley(src, None)
        .ok_or_else(|| Error::degenerate("all source points coincide"))?;
    let td = Similarity::hartley(dst, None)
        .ok_or_else(|| Error::degenerate("all destination points coincide"))?;
    let prob = Problem {
        src: src.iter().map(|p| ts.apply(*p).to_homogeneous()).collect(),
        dst: dst.iter().map(|p| td.apply(*p).to_homogeneous()).collect(),
        inv_s: 1.0 / ts.scale,
        inv_d: 1.0 / td.scale,
        opts,
    };
    let mut hn = td.matrix() * initial.matrix() * ts.inverse_matrix();
    // Fix the largest entry (row-major index `kf`) to 1.
    let kf = (0..9)
        .max_by(|&i, &j| {
            hn[(i / 3, i % 3)]
                .abs()
                .total_cmp(&hn[(j / 3, j % 3)].abs())
        })
        .unwrap_or(8);
    hn /= hn[(kf / 3, kf % 3)];
    let free: [usize; 8] = std::array::from_fn(|i| if i < kf { i } else { i + 1 });

    let start = prob.eval(&hn, true).ok_or_else(|| {
        Error::degenerate("a point maps to infinity under the initial homography")
    })?;
    let initial_rms = (start.ssr / start.m as f64).sqrt();
    let fit = lm_iterate(&prob, hn, start, &free);
    let hn = fit.hn;
    let h_orig = td.inverse_matrix() * hn * ts.matrix();
    let h = Homography::from_matrix(h_orig)?;
    let rms = (fit.cur.ssr / fit.cur.m as f64).sqrt();

    let cov = prob.covariance(&hn, &free)?;
    let covariance_unit = denormalised_covariance(&cov.unit, &h_orig, &h, &ts, &td);
    let covariance = covariance_unit * (cov.sigma * cov.sigma);
    // σ̂ and the scaled covariance overflow (NaN from ∞·0) where the unit one does not, on
    // residuals near f64's range.
    if !(cov.sigma.is_finite() && rms.is_finite())
        || covariance_unit
            .iter()
            .chain(covariance.iter())
            .any(|v| !v.is_finite())
    {
        return Err(Error::Numerical {
            stage: "covariance",
        });
    }
    Ok(Refinement {
        h,
        initial_rms,
        rms,
        sigma: cov.sigma,
        covariance,
        covariance_unit,
        iterations: fit.iterations,
        converged: fit.converged,
    })
}

/// The option checks of [`refine_homography`].
fn validate_options(opts: &RefineOptions) -> Result<()> {
    if opts.max_iterations == 0 {
        return Err(Error::InvalidOption {
            name: "max_iterations",
            reason: "must be at least 1".into(),
        });
    }
    if !(opts.tolerance >= 0.0 && opts.tolerance.is_finite()) {
        return Err(Error::InvalidOption {
            name: "tolerance",
            reason: format!("must be non-negative and finite, got {}", opts.tolerance),
        });
    }
    match opts.loss {
        Loss::Huber(k) | Loss::Cauchy(k) if !(k > 0.0 && k.is_finite()) => {
            Err(Error::InvalidOption {
                name: "loss",
                reason: format!("the loss scale must be positive and finite, got {k}"),
            })
        }
        _ => Ok(()),
    }
}

/// Where the LM iteration ended.
struct Fit {
    /// The normalised H (entry `kf` fixed to 1).
    hn: Matrix3<f64>,
    /// Its normal equations.
    cur: Normal,
    iterations: usize,
    /// The cost's relative decrease (or the predicted one) fell below the tolerance, or the
    /// gradient vanished; false when `max_iterations` ran out or no damping gave a decrease.
    converged: bool,
}

/// Levenberg–Marquardt on the 8 `free` entries of `hn`, from its normal equations `cur`.
fn lm_iterate(prob: &Problem<'_>, mut hn: Matrix3<f64>, mut cur: Normal, free: &[usize; 8]) -> Fit {
    let opts = prob.opts;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < opts.max_iterations {
        iterations += 1;
        let a = SMatrix::<f64, 8, 8>::from_fn(|i, j| cur.jtj[(free[i], free[j])]);
        let g = SVector::<f64, 8>::from_fn(|i, _| cur.jtr[free[i]]);
        if g.norm() <= 1e-15 * (1.0 + cur.cost) {
            converged = true;
            break;
        }
        let mut improved = false;
        for _ in 0..12 {
            let mut damped = a;
            for i in 0..8 {
                damped[(i, i)] += lambda * a[(i, i)].max(1e-12);
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let delta = chol.solve(&(-g));
            // Gauss–Newton's predicted decrease of the cost (½·Σρ scale: −gᵀδ): below the
            // tolerance the minimum is reached, and no trial needs to be evaluated.
            let predicted = -g.dot(&delta);
            if predicted <= opts.tolerance * cur.cost {
                converged = true;
                break;
            }
            let mut trial = hn;
            for (i, &k) in free.iter().enumerate() {
                trial[(k / 3, k % 3)] += delta[i];
            }
            // Evaluated with its Jacobian: an accepted step is the next linearisation point,
            // so no second pass is needed (the first trial is accepted almost always).
            match prob.eval(&trial, true) {
                Some(t) if t.cost < cur.cost => {
                    let rel = (cur.cost - t.cost) / cur.cost.max(1e-300);
                    hn = trial;
                    cur = t;
                    lambda = (lambda * 0.1).max(1e-12);
                    improved = true;
                    if rel < opts.tolerance || delta.norm() < 1e-14 {
                        converged = true;
                    }
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        // every damping failed to lower the cost: stuck, not converged
        if converged || !improved {
            break;
        }
    }
    Fit {
        hn,
        cur,
        iterations,
        converged,
    }
}

/// The covariance of the free entries in the normalised frame (9×9, the fixed entry's row and
/// column zero) for a unit noise, and the estimated noise σ̂ (see [`Problem::covariance`]).
struct Covariance {
    unit: Matrix9,
    sigma: f64,
}

impl Problem<'_> {
    /// First-order covariance of the estimate, as the sandwich `A⁻¹ B A⁻¹` of the estimating
    /// equations `Σ Jᵢᵀ ψᵢ = 0` (ψ = w·r, the loss's weighted residual, per residual block):
    ///
    /// * `A = Σ Jᵢᵀ Dᵢ Jᵢ` with `Dᵢ = ∂ψ/∂r = w·I + 2·(dw/dr²)·r rᵀ` (plain least squares: I,
    ///   so `A = JᵀJ`; Huber beyond its scale: `(k/‖r‖)(I − r̂r̂ᵀ)`);
    /// * `B = Σ Jᵢᵀ Sᵢ Jᵢ`, `Sᵢ` the covariance of a correspondence's residuals for a noise of
    ///   1 px per coordinate: forward — the destination point's noise, `I`; symmetric — both
    ///   points' noise, which the forward `f ≈ Aᵢeₓ − e_y` and backward `b ≈ Bᵢe_y − eₓ`
    ///   residuals share (`Aᵢ`, `Bᵢ` the 2×2 Jacobians of the forward and backward maps):
    ///   `S = [[I + AAᵀ, −(A + Bᵀ)], [−(Aᵀ + B), I + BBᵀ]]`, nearly rank 2 — the two residuals
    ///   are not independent;
    /// * σ̂² from the forward residuals whitened by their covariance (`I` forward, `I + AAᵀ`
    ///   symmetric), of ψ with a robust loss (Huber's variance of ψ), over `2N − 8` degrees of
    ///   freedom (0 when `N = 4`).
    fn covariance(&self, hn: &Matrix3<f64>, free: &[usize; 8]) -> Result<Covariance> {
        let symmetric = self.opts.residual == Residual::Symmetric;
        let g = if symmetric {
            hn.try_inverse().ok_or(Error::Numerical {
                stage: "covariance",
            })?
        } else {
            Matrix3::identity()
        };
        let mut a = SMatrix::<f64, 8, 8>::zeros();
        let mut b = SMatrix::<f64, 8, 8>::zeros();
        let mut whitened = 0.0;
        let mut slopes = Vec::with_capacity(2 * self.src.len());
        for (p, y) in self.src.iter().zip(&self.dst) {
            let fwd = Block::of(hn, p, y, self.inv_d, self.inv_s, free);
            let (df, wf) = self.opts.loss.dpsi(fwd.r);
            a += fwd.j.transpose() * df * fwd.j;
            slopes.push(df);
            let psi_f = fwd.r * wf;
            if symmetric {
                let bwd = Block::of(&g, y, p, self.inv_s, self.inv_d, free);
                // d r_b / d h = −(d r_b / d g)·(d g / d h), d g / d h_jk = −G[:, j] G[k, :]
                let jb = bwd.jacobian_through_inverse(&g, free);
                let (db, _) = self.opts.loss.dpsi(bwd.r);
                a += jb.transpose() * db * jb;
                slopes.push(db);
                let (fa, ba) = (fwd.dmap, bwd.dmap);
                let i2 = SMatrix::<f64, 2, 2>::identity();
                let sff = i2 + fa * fa.transpose();
                let sbb = i2 + ba * ba.transpose();
                let sfb = -(fa + ba.transpose());
                b += fwd.j.transpose() * sff * fwd.j
                    + jb.transpose() * sbb * jb
                    + fwd.j.transpose() * sfb * jb
                    + jb.transpose() * sfb.transpose() * fwd.j;
                let c = sff.try_inverse().ok_or(Error::Numerical {
                    stage: "covariance",
                })?;
                whitened += (psi_f.transpose() * c * psi_f)[(0, 0)];
            } else {
                b += fwd.j.transpose() * fwd.j;
                whitened += psi_f.norm_squared();
            }
        }
        let ai = a
            .try_inverse()
            .ok_or_else(|| Error::degenerate("the refinement's normal matrix is singular"))?;
        let c8 = ai * b * ai * huber_correction(&slopes).powi(2);
        let mut unit = Matrix9::zeros();
        for (i, &ki) in free.iter().enumerate() {
            for (j, &kj) in free.iter().enumerate() {
                unit[(ki, kj)] = 0.5 * (c8[(i, j)] + c8[(j, i)]);
            }
        }
        let dof = (2 * self.src.len()).saturating_sub(8);
        let sigma = if dof > 0 {
            (whitened / dof as f64).sqrt()
        } else {
            0.0
        };
        Ok(Covariance { unit, sigma })
    }
}

/// One forward residual block `r = (π(M·p) − y)·inv` (pixels) with its Jacobian over the 8
/// free entries of M and the 2×2 Jacobian of the map itself in pixels per pixel.
struct Block {
    r: SVector<f64, 2>,
    j: SMatrix<f64, 2, 8>,
    dmap: SMatrix<f64, 2, 2>,
    /// `π(M·p)` in normalised coordinates, and `p`.
    ab: [f64; 2],
    iw: f64,
    p: Vector3<f64>,
    inv_out: f64,
}

impl Block {
    /// `inv_out` is 1/(scale of the output side), `inv_in` 1/(scale of the input side).
    fn of(
        m: &Matrix3<f64>,
        p: &Vector3<f64>,
        y: &Vector3<f64>,
        inv_out: f64,
        inv_in: f64,
        free: &[usize; 8],
    ) -> Block {
        let q = m * p;
        let iw = 1.0 / q.z;
        let (a, b) = (q.x * iw, q.y * iw);
        let r = SVector::<f64, 2>::new((a - y.x) * inv_out, (b - y.y) * inv_out);
        let full = |row: usize, col: usize| -> f64 {
            let (jr, k) = (col / 3, col % 3);
            let v = if jr == row {
                p[k]
            } else if jr == 2 {
                -[a, b][row] * p[k]
            } else {
                0.0
            };
            v * iw * inv_out
        };
        let j = SMatrix::<f64, 2, 8>::from_fn(|row, c| full(row, free[c]));
        let k = iw * inv_out / inv_in;
        let dmap =
            SMatrix::<f64, 2, 2>::from_fn(|row, c| (m[(row, c)] - [a, b][row] * m[(2, c)]) * k);
        Block {
            r,
            j,
            dmap,
            ab: [a, b],
            iw,
            p: *p,
            inv_out,
        }
    }

    /// This block's Jacobian over the free entries of H when it was evaluated at `g = H⁻¹`:
    /// `∂G/∂h_jk = −G[:, j]·G[k, :]`, so `∂q/∂h_jk = −G[:, j]·(G·p)_k`.
    fn jacobian_through_inverse(&self, g: &Matrix3<f64>, free: &[usize; 8]) -> SMatrix<f64, 2, 8> {
        let gq = g * self.p;
        let [a, b] = self.ab;
        let inv_out = self.inv_out;
        SMatrix::<f64, 2, 8>::from_fn(|row, c| {
            let col = free[c];
            let (jr, k) = (col / 3, col % 3);
            let d = [g[(0, jr)] - a * g[(2, jr)], g[(1, jr)] - b * g[(2, jr)]][row];
            -d * gq[k] * self.iw * inv_out
        })
    }
}

/// The normalised frame's covariance `cn` of `vec(Hn)` carried to `vec(H)` of the returned
/// homography: `H' = Td⁻¹ Hn Ts` is linear in `Hn` (`vec(H') = K vec(Hn)`), then the
/// Jacobian of the normalisation (`h33 = 1`, or unit norm).
fn denormalised_covariance(
    cn: &Matrix9,
    h_orig: &Matrix3<f64>,
    h: &Homography,
    ts: &Similarity,
    td: &Similarity,
) -> Matrix9 {
    let tdi = td.inverse_matrix();
    let tsm = ts.matrix();
    let k = Matrix9::from_fn(|row, col| {
        let (a, b) = (row / 3, row % 3);
        let (j, kk) = (col / 3, col % 3);
        tdi[(a, j)] * tsm[(kk, b)]
    });
    let hv = SVector::<f64, 9>::from_fn(|i, _| h_orig[(i / 3, i % 3)]);
    let gmat = if h.normalization() == Normalization::H33 {
        let h33 = hv[8];
        let hh = hv / h33;
        let mut g = Matrix9::identity();
        for i in 0..9 {
            g[(i, 8)] -= hh[i];
        }
        g / h33
    } else {
        let nn = hv.norm();
        let u = hv / nn;
        (Matrix9::identity() - u * u.transpose()) / nn
    };
    let jmap = gmat * k;
    let c = jmap * cn * jmap.transpose();
    let mut c = (c + c.transpose()) * 0.5;
    if h.normalization() == Normalization::H33 {
        for i in 0..9 {
            c[(8, i)] = 0.0;
            c[(i, 8)] = 0.0;
        }
    }
    c
}

/// Huber's small-sample correction `K = 1 + (p/m)·Var(ψ')/E(ψ')²` of an M-estimator's
/// covariance (Huber, *Robust Statistics*, 1981, §7.6), `p = 8` parameters, the `ψ'` being the
/// eigenvalues of the residual blocks' `D = ∂ψ/∂r` (`m` of them): 1 for plain least squares
/// (every `ψ' = 1`), above 1 when the loss down-weights part of the points, whose residuals
/// then pull the estimate less than the first-order sandwich assumes.
fn huber_correction(slopes: &[SMatrix<f64, 2, 2>]) -> f64 {
    let eig: Vec<f64> = slopes
        .iter()
        .flat_map(|d| {
            // symmetric 2×2: mean ± sqrt(((a − c)/2)² + b²)
            let (a, b, c) = (d[(0, 0)], 0.5 * (d[(0, 1)] + d[(1, 0)]), d[(1, 1)]);
            let (m, r) = (0.5 * (a + c), (0.25 * (a - c) * (a - c) + b * b).sqrt());
            [m + r, m - r]
        })
        .collect();
    let m = eig.len() as f64;
    let mean = eig.iter().sum::<f64>() / m;
    let var = eig.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / m;
    if mean > 0.0 {
        1.0 + (8.0 / m) * var / (mean * mean)
    } else {
        1.0
    }
}
